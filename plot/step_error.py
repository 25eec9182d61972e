#!/usr/bin/env python3
"""The price of the ray step, from `brickyard step-error --out FILE.json`: per step, the image's PSNR against a render
at a quarter of the step, and the CPU reference raycaster's render time, both against the step."""

import argparse
import json
import os
import sys

import summary as s


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("result", help="the JSON file brickyard step-error --out wrote")
    parser.add_argument("-o", "--output", help="image to write (default: step_error.png next to the result)")
    args = parser.parse_args()
    if args.output is None:
        args.output = os.path.join(os.path.dirname(os.path.abspath(args.result)), "step_error.png")
    try:
        with open(args.result, encoding="utf-8") as f:
            data = json.load(f)
        rows = sorted(data["steps"], key=lambda r: r["step"])
    except (OSError, ValueError, KeyError, TypeError) as e:
        s.fail(f"{args.result}: expected the JSON of brickyard step-error --out, got {e}")
    if not rows:
        s.fail(f"{args.result}: expected at least one step")
    plt = s.pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    finite = [r for r in rows if r.get("psnr_db") is not None]
    ax.plot([r["step"] for r in finite], [r["psnr_db"] for r in finite], "o-", label="PSNR against step / 4")
    ax.set_xscale("log", base=2)
    ax.set_xlabel("ray step (voxels, log)")
    ax.set_ylabel("PSNR (dB)")
    time = ax.twinx()
    time.plot([r["step"] for r in rows], [r["render_s"] for r in rows], "s--", color="tab:red", label="render time")
    time.set_yscale("log")
    time.set_ylabel("CPU render time (s, log)")
    lines = ax.get_legend_handles_labels()
    more = time.get_legend_handles_labels()
    ax.legend(lines[0] + more[0], lines[1] + more[1], loc="upper right", fontsize=8)
    ax.set_title(f"{data.get('volume_source', '')} {data.get('transfer_function', '')}: image error against step")
    s.save(fig, args.output)
    return 0


if __name__ == "__main__":
    sys.exit(main())
