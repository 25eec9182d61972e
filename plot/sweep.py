#!/usr/bin/env python3
"""Any metric of a brickyard run against any swept key, one line per value of another swept key.

RESULTS is the summary.json that `brickyard run --out DIR` wrote (or DIR itself, or a saved --json output). Points
that share the x value and the group value (because a third key is swept too, camera seeds say) are averaged, with a
band of the 95% confidence interval of their mean (Student's t). A point that is the only one of its place and carries
"metrics_ci95" (the half-width of its metric over its camera seeds) gets that band instead. The image goes to
-o, else beside the summary: sweep-METRIC-by-X[-per-GROUP].png."""

import argparse
import math
import os
import statistics

import summary as s

# Two-sided 95% quantiles of Student's t for 1..30 degrees of freedom; beyond, the normal's 1.96.
T95 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145, 2.131,
       2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042]


def t95(df):
    return T95[df - 1] if df <= len(T95) else 1.96


def safe_name(text):
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in text)


def is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def cell(points, metric, path):
    """(mean, half-width or None, count) of the metric over the points of one place on the plot."""
    values = [s.metric(p, metric, path) for p in points]
    if len(values) > 1:
        half = t95(len(values) - 1) * statistics.stdev(values) / math.sqrt(len(values))
        return statistics.fmean(values), half, len(values)
    ci = points[0].get("metrics_ci95")
    half = ci.get(metric) if isinstance(ci, dict) else None
    return values[0], half if is_number(half) else None, 1


def setup_text(points):
    """"costs model fitted, r 0.203 ms" when every point shares them, else empty."""
    texts = set()
    for p in points:
        costs = p.get("costs") if isinstance(p.get("costs"), dict) else {}
        source = costs.get("model") if costs.get("source") == "model" else costs.get("trace", "trace")
        texts.add(f"costs {costs.get('source', '?')} {source}, r {p.get('r_ms', '?')} ms")
    return texts.pop() if len(texts) == 1 else ""


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("results", help="summary.json of brickyard run --out DIR, or DIR")
    parser.add_argument("--x", required=True, help="the swept key on the x axis (e.g. cluster.devices)")
    parser.add_argument("--group", help="a swept key: one line per value (e.g. scene.brick_size)")
    parser.add_argument("--metric", default="mean_max_render_ms",
                        help="a key of the points' metrics (default mean_max_render_ms)")
    parser.add_argument("-o", "--output", help="image to write (default: beside the summary)")
    parser.add_argument("--log-y", action="store_true", help="a logarithmic y axis")
    args = parser.parse_args()

    path = args.results
    if os.path.isdir(path):
        path = os.path.join(path, "summary.json")
    if not os.path.isfile(path):
        s.fail(f"{path}: expected a brickyard summary.json (brickyard run --out DIR), got no such file")
    data = s.load(path)
    points = data["points"]
    if not points:
        s.fail(f"{path}: expected at least one finished point, got none")
    if args.group == args.x:
        s.fail(f"--group: expected a key other than --x, got {args.group}")
    keys = {args.x} | ({args.group} if args.group else set())

    # group value -> x value -> points, in the order the values first appear; sorted below.
    lines = {}
    for p in points:
        x = s.param(p, args.x, path)
        g = s.param(p, args.group, path) if args.group else None
        s.metric(p, args.metric, path)
        lines.setdefault(s.label(g) if args.group else "", {"value": g, "at": {}})["at"].setdefault(
            s.label(x), {"value": x, "points": []})["points"].append(p)
    rest = sorted({k for p in points for k in p.get("params", {}) if k not in keys})

    xs = sorted({s.label(v["value"]): v["value"] for line in lines.values() for v in line["at"].values()}.values(),
                key=s.sort_key)
    numeric = all(is_number(x) for x in xs)
    position = {s.label(x): (x if numeric else i) for i, x in enumerate(xs)}

    plt = s.pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    shared = 1
    for n, (name, line) in enumerate(sorted(lines.items(), key=lambda item: s.sort_key(item[1]["value"]))):
        at = sorted(line["at"].items(), key=lambda item: s.sort_key(item[1]["value"]))
        stats = [cell(v["points"], args.metric, path) for _, v in at]
        shared = max(shared, max(c for _, _, c in stats))
        x = [position[k] for k, _ in at]
        y = [m for m, _, _ in stats]
        color = f"C{n % 10}"
        label = f"{args.group}={name}" if args.group else args.metric
        ax.plot(x, y, "o-", color=color, label=label)
        if any(h is not None for _, h, _ in stats):
            ax.fill_between(x, [m - (h or 0) for m, h, _ in stats], [m + (h or 0) for m, h, _ in stats], color=color,
                            alpha=0.2, linewidth=0)
    ax.set_xlabel(args.x)
    ax.set_ylabel(args.metric)
    if numeric:
        ax.set_xticks(xs)
    else:
        ax.set_xticks(range(len(xs)))
        ax.set_xticklabels([s.label(x) for x in xs], rotation=20, ha="right")
    if args.log_y:
        ax.set_yscale("log")
    else:
        ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    if args.group or shared > 1:
        ax.legend(fontsize="small")
    notes = [t for t in [setup_text(points)] if t]
    if shared > 1:
        notes.append(f"mean over {', '.join(rest)} (up to {shared} points each), band: 95% CI of the mean")
    elif any(isinstance(p.get("metrics_ci95"), dict) for p in points):
        notes.append("band: 95% CI over camera seeds")
    title = f"{data.get('experiment', '')}: {args.metric} against {args.x}"
    ax.set_title(title + ("\n" + "; ".join(notes) if notes else ""), fontsize="medium")

    output = args.output
    if output is None:
        name = f"sweep-{safe_name(args.metric)}-by-{safe_name(args.x)}"
        if args.group:
            name += f"-per-{safe_name(args.group)}"
        output = os.path.join(os.path.dirname(os.path.abspath(path)), name + ".png")
    s.save(fig, output)


if __name__ == "__main__":
    main()
