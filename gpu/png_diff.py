#!/usr/bin/env python3
"""How far two of brickyard's PNG frames are apart, channel by channel (standard library only).

usage: python3 gpu/png_diff.py A.png B.png
prints one JSON line: width, height, the largest and the mean absolute difference of the 8-bit channels, and
a_sum, the sum of A's channels (0 for an empty frame). Reads the PNGs that gpu/image.cpp writes: 8-bit RGB,
not interlaced, every row unfiltered. Anything else, or frames of different sizes: one line, exit 2.
Importable: pixels(path) and compare(a_path, b_path).
"""
import json
import struct
import sys
import zlib


class PngError(ValueError):
    pass


def pixels(path):
    """(width, height, bytes of the RGB channels, row after row) of a PNG as gpu/image.cpp writes it."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise PngError(f"{path}: {e.strerror}") from None
    if data[:8] != b"\x89PNG\r\n\x1a\n" or len(data) < 33 or data[12:16] != b"IHDR":
        raise PngError(f"{path}: expected a PNG file")
    w, h, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", data[16:29])
    if (depth, colour, interlace) != (8, 2, 0):
        raise PngError(f"{path}: expected 8-bit RGB without interlacing, got depth {depth}, colour type {colour}")
    at, idat = 8, b""
    while at + 8 <= len(data):
        length, kind = struct.unpack(">I4s", data[at:at + 8])
        if kind == b"IDAT":
            idat += data[at + 8:at + 8 + length]
        at += 12 + length
    try:
        raw = zlib.decompress(idat)
    except zlib.error:
        raise PngError(f"{path}: expected zlib image data") from None
    stride = 1 + 3 * w
    if len(raw) != stride * h or any(raw[y * stride] != 0 for y in range(h)):
        raise PngError(f"{path}: expected {h} unfiltered rows of {w} RGB pixels")
    return w, h, b"".join(raw[y * stride + 1:(y + 1) * stride] for y in range(h))


def compare(a_path, b_path):
    wa, ha, a = pixels(a_path)
    wb, hb, b = pixels(b_path)
    if (wa, ha) != (wb, hb):
        raise PngError(f"{a_path} is {wa}x{ha}, {b_path} is {wb}x{hb}: expected frames of one size")
    d = [abs(x - y) for x, y in zip(a, b)]
    return {"width": wa, "height": ha, "largest": max(d, default=0), "mean": sum(d) / max(len(d), 1),
            "a_sum": sum(a)}


def main(argv):
    if len(argv) != 3:
        print("usage: python3 gpu/png_diff.py A.png B.png", file=sys.stderr)
        return 2
    try:
        print(json.dumps(compare(argv[1], argv[2])))
    except PngError as e:
        print(f"png_diff: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
