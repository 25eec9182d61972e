#!/usr/bin/env python3
"""Fig. 9 of the paper from a summary of experiments/scaling.json: the mean of the per-frame maximum and minimum
device render time against the device count, with the redundancy factor (Eq. 3) on a second axis."""

import summary as s


def main():
    args = s.arguments(__doc__, "fig9.png")
    data = s.load(args.summary)
    rows = sorted((s.param(p, "cluster.devices", args.summary), p["metrics"]) for p in data["points"])
    if not rows:
        s.fail(f"{args.summary}: expected at least one finished point")
    plt = s.pyplot()
    devices = [d for d, _ in rows]
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(devices, [m["mean_max_render_ms"] for _, m in rows], "o-", label="max device render time")
    ax.plot(devices, [m["mean_min_render_ms"] for _, m in rows], "s--", label="min device render time")
    ax.set_xlabel("devices")
    ax.set_ylabel("mean over the camera path (ms)")
    ax.set_xticks(devices)
    ax.set_ylim(bottom=0)
    redundancy = ax.twinx()
    redundancy.plot(devices, [m["redundancy"] for _, m in rows], "^:", color="tab:green", label="redundancy (Eq. 3)")
    redundancy.set_ylabel("redundancy factor")
    redundancy.set_ylim(bottom=0)
    lines = ax.get_legend_handles_labels()
    more = redundancy.get_legend_handles_labels()
    ax.legend(lines[0] + more[0], lines[1] + more[1], loc="upper right")
    ax.set_title(f"{data.get('experiment', '')}: render time and redundancy against devices")
    s.save(fig, args.output)


if __name__ == "__main__":
    main()
