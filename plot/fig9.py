#!/usr/bin/env python3
"""Fig. 9 of the paper from a summary of experiments/scaling.json: the mean of the per-frame maximum and minimum
device render time against the device count, with the redundancy factor (Eq. 3) on a second axis."""

import summary as s


def main():
    args = s.arguments(__doc__, "fig9.png")
    data = s.load(args.summary)
    # One set of lines per combination of the other swept keys (a sweep of devices × brick size, say).
    groups = {}
    for p in data["points"]:
        devices = s.param(p, "cluster.devices", args.summary)
        row = (devices, s.metric(p, "mean_max_render_ms", args.summary), s.metric(p, "mean_min_render_ms", args.summary),
               s.metric(p, "redundancy", args.summary))
        groups.setdefault(s.others(p, {"cluster.devices"}), []).append(row)
    if not groups:
        s.fail(f"{args.summary}: expected at least one finished point")
    plt = s.pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    redundancy = ax.twinx()
    devices = sorted({r[0] for rows in groups.values() for r in rows}, key=s.sort_key)
    for n, (group, rows) in enumerate(groups.items()):
        rows.sort(key=lambda r: s.sort_key(r[0]))
        x = [r[0] for r in rows]
        suffix = f" ({group})" if group else ""
        color = f"C{n % 10}"
        ax.plot(x, [r[1] for r in rows], "o-", color=color, label="max device render time" + suffix)
        ax.plot(x, [r[2] for r in rows], "s--", color=color, label="min device render time" + suffix)
        redundancy.plot(x, [r[3] for r in rows], "^:", color="tab:green" if not group else color,
                        label="redundancy (Eq. 3)" + suffix)
    ax.set_xlabel("devices")
    ax.set_ylabel("mean over the camera path (ms)")
    ax.set_xticks(devices)
    ax.set_ylim(bottom=0)
    redundancy.set_ylabel("redundancy factor")
    redundancy.set_ylim(bottom=0)
    lines = ax.get_legend_handles_labels()
    more = redundancy.get_legend_handles_labels()
    ax.legend(lines[0] + more[0], lines[1] + more[1], loc="upper right", fontsize="small" if len(groups) > 1 else None)
    ax.set_title(f"{data.get('experiment', '')}: render time and redundancy against devices")
    s.save(fig, args.output)


if __name__ == "__main__":
    main()
