#!/usr/bin/env python3
"""Fig. 10 of the paper from a summary of experiments/variants.json: the mean of the per-frame maximum device render
time against the device count, one line per policy variant."""

import summary as s


def main():
    args = s.arguments(__doc__, "fig10.png")
    data = s.load(args.summary)
    lines = {}
    for p in data["points"]:
        variant = s.param(p, "policy.variant", args.summary)
        lines.setdefault(variant, []).append((s.param(p, "cluster.devices", args.summary),
                                              s.metric(p, "mean_max_render_ms", args.summary)))
    if not lines:
        s.fail(f"{args.summary}: expected at least one finished point")
    plt = s.pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    devices = sorted({d for values in lines.values() for d, _ in values}, key=s.sort_key)
    for variant, values in lines.items():
        values.sort(key=lambda v: s.sort_key(v[0]))
        ax.plot([d for d, _ in values], [ms for _, ms in values], "o-", label=variant)
    ax.set_xlabel("devices")
    ax.set_ylabel("mean max device render time (ms)")
    ax.set_xticks(devices)
    ax.set_ylim(bottom=0)
    ax.legend()
    ax.set_title(f"{data.get('experiment', '')}: variants against devices")
    s.save(fig, args.output)


if __name__ == "__main__":
    main()
