#!/usr/bin/env python3
"""Fig. 8 of the paper from a measured trace (data/README.md): for the first frames of the camera path, the frame's
total render time of whole bricks as measured and as estimated (the previous frame's), their relative difference,
and the largest difference of any whole-brick job, in ms and relative to the job's measured time. Prints, over all
frames of the trace, the statistics that `brickyard calibrate` prints for the previous frame as the estimate."""

import argparse
import os
import sys

import summary as s

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data"))


def order_stat(values, q):
    """The q-quantile as brickyard's calibration takes it: the element at index min(n - 1, floor(q * n))."""
    import numpy as np

    v = np.sort(values)
    return float(v[min(len(v) - 1, int(q * len(v)))])


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("trace", help="a trace written by brickyard trace (e.g. data/trace-352.bytrace)")
    parser.add_argument("-o", "--output",
                        help="image to write (default: fig8-TRACE.png in the current directory, never next to the "
                             "trace, which is usually in data/)")
    parser.add_argument("--frames", type=int, default=50,
                        help="frames to draw, from the first (default 50, as the paper)")
    args = parser.parse_args()
    if args.frames < 2:
        s.fail(f"--frames: expected at least 2 frames to draw, got {args.frames}")
    if not os.path.isfile(args.trace):
        s.fail(f"{args.trace}: expected a brickyard trace file, got {'a directory' if os.path.isdir(args.trace) else 'no such file'}")
    stem = os.path.splitext(os.path.basename(args.trace))[0]
    output = args.output or f"fig8-{stem}.png"
    try:
        import numpy as np
        from read_trace import read_trace
    except ImportError as e:
        print(f"skipped: numpy is not importable ({e}); install python3-numpy", file=sys.stderr)
        sys.exit(s.SKIP)
    try:
        t = read_trace(args.trace)
    except (OSError, ValueError) as e:
        s.fail(f"{args.trace}: expected a brickyard trace, got {e}")
    costs = t["costs"]
    frames = costs.shape[0]
    if frames < 2:
        s.fail(f"{args.trace}: expected at least 2 frames, got {frames}")
    whole = costs[:, t["brick_offset"][:-1].astype(np.int64)]  # the first box of each brick is the whole brick
    total = whole.sum(axis=1)

    # Over all frames, as `brickyard calibrate` reports it (every box for the jobs, whole bricks for the total).
    now, before = costs[1:], costs[:-1]
    job = (np.abs(before - now) / np.where(now > 0, now, 1.0))[now > 0]
    frame = (np.abs(total[:-1] - total[1:]) / total[1:])[total[1:] > 0]
    print(f"previous frame as the estimate: per job median {100 * order_stat(job, 0.5):.2f}% "
          f"p95 {100 * order_stat(job, 0.95):.2f}%; frame total median {100 * order_stat(frame, 0.5):.2f}% "
          f"p95 {100 * order_stat(frame, 0.95):.2f}% ({frames} frames)")

    n = min(args.frames, frames)
    f = np.arange(1, n)
    measured, estimated = total[1:n], total[: n - 1]
    diff = np.abs(whole[1:n] - whole[: n - 1])
    safe = np.where(whole[1:n] > 0, whole[1:n], np.inf)
    plt = s.pyplot()
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(f, measured, "-", color="tab:cyan", label="total measured (ms)")
    ax.plot(f, estimated, "--", color="tab:blue", label="total estimated = previous frame (ms)")
    ax.plot(f, diff.max(axis=1), "-", color="tab:orange", label="largest job difference (ms)")
    ax.set_xlabel("frame")
    ax.set_ylabel("ms")
    ax.set_ylim(bottom=0)
    rel = ax.twinx()
    rel.plot(f, 100 * np.abs(estimated - measured) / measured, ":", color="darkkhaki", label="total difference (%)")
    rel.plot(f, 100 * (diff / safe).max(axis=1), ":", color="gray", label="largest job difference (%)")
    rel.set_ylabel("difference relative to the measured time (%)")
    rel.set_ylim(bottom=0)
    lines = ax.get_legend_handles_labels()
    more = rel.get_legend_handles_labels()
    ax.legend(lines[0] + more[0], lines[1] + more[1], loc="upper center", bbox_to_anchor=(0.5, -0.15), ncol=2,
              fontsize="small")
    h = t["header"]
    ax.set_title(f"estimated against measured, {h.get('brick_size', '?')}³ bricks, {h.get('gpu', '?')}",
                 fontsize="medium")
    s.save(fig, output)


if __name__ == "__main__":
    main()
