#!/usr/bin/env python3
"""Table 1 of the paper as bars from a summary of experiments/table1.json: each variant's mean maximum render time
as a ratio to Standard at the same device count, ours beside the paper's, for 8 and 4 devices."""

import summary as s


def main():
    args = s.arguments(__doc__, "table1.png")
    data = s.load(args.summary)
    comparison = data.get("comparison")
    if not comparison or not comparison.get("rows"):
        s.fail(f"{args.summary}: expected a Table 1 comparison (an experiment with \"compare\": \"table1\")")
    plt = s.pyplot()
    columns = [d for d in (8, 4) if any(r["devices"] == d for r in comparison["rows"])]
    fig, axes = plt.subplots(1, len(columns), figsize=(6 * len(columns), 4), squeeze=False)
    for ax, devices in zip(axes[0], columns):
        rows = [r for r in comparison["rows"] if r["devices"] == devices]
        names = [r["paper_name"].replace(" & ", " &\n") for r in rows]
        x = range(len(rows))
        ours = [r["ours_ratio"] if r["ours_ratio"] is not None else 0 for r in rows]
        ax.bar([i - 0.2 for i in x], ours, width=0.4, label="brickyard")
        ax.bar([i + 0.2 for i in x], [r["paper_ratio"] for r in rows], width=0.4, label="paper (GTX 285)")
        ax.axhline(1.0, color="gray", linewidth=0.8)
        ax.set_xticks(list(x))
        ax.set_xticklabels(names, rotation=30, ha="right", fontsize=8)
        ax.set_ylabel("mean max render time / Standard")
        ax.set_title(f"{devices} devices")
        ax.legend()
    error = comparison.get("mean_relative_error_of_ratios")
    if error is not None:
        fig.suptitle(f"Table 1: mean relative error of our ratios {100 * error:.1f}%")
    s.save(fig, args.output)


if __name__ == "__main__":
    main()
