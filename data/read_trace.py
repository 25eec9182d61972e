#!/usr/bin/env python3
"""Read a brickyard trace with numpy (format: data/README.md).

    from read_trace import read_trace
    t = read_trace("data/trace-352.bytrace")
    t["costs"]          # frames x boxes, milliseconds (float32, float16 or log8 in the file)
    t["boxes"]          # structured: brick, level[3], index[3]
    t["brick_offset"]   # boxes of brick b: brick_offset[b] .. brick_offset[b+1]
    t["poses"]          # frames x 2 x 3: eye, focus
    t["header"]         # provenance and parameters, strings

Run as a script it prints a short summary (key=value lines).
"""
import sys
import zlib

import numpy as np

BOX = np.dtype([("brick", "<u4"), ("level", "u1", 3), ("pad", "u1"), ("index", "<u2", 3), ("pad2", "<u2")])


def _unescape(s):
    out, i = [], 0
    while i < len(s):
        if s[i] == "\\" and i + 1 < len(s):
            out.append("\n" if s[i + 1] == "n" else s[i + 1])
            i += 2
        else:
            out.append(s[i])
            i += 1
    return "".join(out)


def read_trace(path):
    raw = open(path, "rb").read()
    if raw[:8] != b"BRICKYTR":
        raise ValueError(f"{path}: not a brickyard trace")
    version, enc, frames, boxes, bricks, poses, hdr, crc = np.frombuffer(raw, "<u4", 8, 8)
    if version != 1 or zlib.crc32(raw[40:]) != crc:
        raise ValueError(f"{path}: unsupported version or checksum mismatch")
    header = dict(line.split("=", 1) for line in raw[40:40 + hdr].decode().splitlines() if line)
    header = {k: _unescape(v) for k, v in header.items()}
    off = (40 + int(hdr) + 7) // 8 * 8
    box = np.frombuffer(raw, BOX, int(boxes), off)
    off += 16 * int(boxes)
    brick_offset = np.frombuffer(raw, "<u4", int(bricks) + 1, off)
    off = (off + 4 * (int(bricks) + 1) + 7) // 8 * 8
    pose = np.frombuffer(raw, "<f8", 6 * int(poses), off).reshape(int(poses), 2, 3)
    off += 48 * int(poses)
    n = int(frames) * int(boxes)
    if enc == 3:
        costs = _log8_costs(path, raw, off, n)
    elif enc in (1, 2):
        costs = np.frombuffer(raw, "<f2" if enc == 2 else "<f4", n, off).astype(np.float64)
    else:
        raise ValueError(f"{path}: unknown cost encoding {enc}")
    return {"header": header, "boxes": box, "brick_offset": brick_offset, "poses": pose,
            "costs": costs.reshape(int(frames), int(boxes))}


def _log8_costs(path, raw, off, n):
    """Code 0 is 0 ms, code c >= 1 is exp(ln lo + (c - 1) step) ms rounded to float32, as the C++ reader does."""
    lo, step = np.frombuffer(raw, "<f8", 2, off)
    f32 = np.finfo(np.float32)
    # The C++ reader's checks: lo a positive float32 (from its smallest subnormal), step >= 0, code 255 a float32.
    if not (np.isfinite(lo) and f32.smallest_subnormal <= lo <= f32.max and np.isfinite(step) and step >= 0):
        raise ValueError(f"{path}: log8 cost range: expected lo_ms a positive float32 and step >= 0, got {lo!r}, {step!r}")
    with np.errstate(over="ignore"):
        top = np.exp(np.log(lo) + 254 * step)
    if not top <= f32.max:
        raise ValueError(f"{path}: log8 cost range: expected code 255 within float32, got {top!r} ms")
    table = np.zeros(256)
    table[1:] = np.exp(np.log(lo) + np.arange(255) * step).astype(np.float32)
    return table[np.frombuffer(raw, "u1", n, off + 16)]


if __name__ == "__main__":
    t = read_trace(sys.argv[1])
    b = t["boxes"][-1]
    print(f"frames={t['costs'].shape[0]}")
    print(f"boxes={t['costs'].shape[1]}")
    print(f"bricks={len(t['brick_offset']) - 1}")
    print(f"cost_sum={t['costs'].sum():.9g}")
    print(f"last_box={b['brick']} {b['level'][0]},{b['level'][1]},{b['level'][2]}")
    print(f"brick_size={t['header']['brick_size']}")
    if len(t["poses"]):
        print("eye0=" + ",".join(repr(float(v)) for v in t["poses"][0, 0]))
    for key in ("gpu", "driver", "cuda", "date", "command"):  # one line each: backslashes and newlines escaped
        print(f"{key}=" + t["header"][key].replace("\\", "\\\\").replace("\n", "\\n"))
