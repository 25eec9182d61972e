#!/usr/bin/python3
"""Every figure that applies to a results directory written by `brickyard run --out DIR`.

    /usr/bin/python3 plot/all.py RESULTS_DIR OUT_DIR [--point N] [--frame N]

Reads only the result files (summary.json; frames.csv, config.json and events-frameN.csv where they are there) and
draws into OUT_DIR whichever of these the results allow:

  fig7.png          one point's minimum and maximum device render time along the camera path, and their ratio
  fig8.png          one point's estimated (the previous frame's) against actual total render time per frame
  fig9.png          maximum and minimum render time and redundancy against devices, one line set per policy
  fig10.png         maximum render time against devices, one line per policy
  table1.png        Table 1 ratios beside the paper's (a summary with a Table 1 comparison)
  baselines.png     frame time, maximum render time, bytes moved and scheduler time per frame against devices, one
                    line per policy and one column per network (a sweep of policies)
  gantt-frameN.png  each device's jobs, the transfers into it and compositing in frame N (events-frameN.csv)
  distribution.png  which bricks each device holds, on the brick grid (a summary with distributions)

Where a summary point carries several camera seeds ("metrics_ci95"), the lines get 95% confidence bands. A missing or
malformed file is one line on stderr and exit code 2; without matplotlib the exit code is 77.
"""

import argparse
import csv
import glob
import json
import math
import os
import re
import sys

from summary import pyplot  # matplotlib with the Agg backend, or exit 77 saying how to install it


def fail(message):
    print(f"plot/all.py: {message}", file=sys.stderr)
    sys.exit(2)


# ---- reading -------------------------------------------------------------------------------------------------------


def read_json(path, required):
    if not os.path.exists(path):
        if required:
            fail(f"{path}: expected a file written by brickyard run --out, got none")
        return None
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        fail(f"{path}: expected JSON, got {e}")


def read_summary(path):
    summary = read_json(path, True)
    if not isinstance(summary, dict) or not isinstance(summary.get("points"), list):
        fail(f"{path}: expected a brickyard summary (an object with \"points\"), got {type(summary).__name__}")
    for i, p in enumerate(summary["points"]):
        if not isinstance(p, dict) or not isinstance(p.get("metrics"), dict) or not isinstance(p.get("params"), dict):
            fail(f"{path}: /points/{i}: expected an object with \"params\" and \"metrics\"")
        for key in ("index",):
            if not isinstance(p.get(key), int):
                fail(f"{path}: /points/{i}/{key}: expected an integer, got {json.dumps(p.get(key))}")
    return summary


def read_csv(path, required_columns):
    """Rows as dicts of floats (empty cells: None), or None when the file is not there."""
    if not os.path.exists(path):
        return None
    try:
        with open(path, encoding="utf-8", newline="") as f:
            reader = csv.reader(f)
            header = next(reader, None)
            if header is None:
                fail(f"{path}: expected a header line, got an empty file")
            missing = [c for c in required_columns if c not in header]
            if missing:
                fail(f"{path}: expected the columns {', '.join(missing)}, got {','.join(header)}")
            rows = []
            for n, cells in enumerate(reader, start=2):
                if len(cells) != len(header):
                    fail(f"{path}: line {n}: expected {len(header)} cells, got {len(cells)}")
                row = {}
                for name, cell in zip(header, cells):
                    if cell == "":
                        row[name] = None
                        continue
                    try:
                        row[name] = float(cell)
                    except ValueError:
                        row[name] = cell
                rows.append(row)
            return rows
    except OSError as e:
        fail(f"{path}: expected a readable CSV file, got {e}")


# ---- what a point is ------------------------------------------------------------------------------------------------


def policy_label(params):
    """The policy a point ran: a baseline's name, else the paper's variant; None when the sweep does not vary it."""
    policy = params.get("policy")
    baseline = params.get("policy.baseline")
    variant = params.get("policy.variant")
    if isinstance(policy, dict):
        baseline = policy.get("baseline", baseline)
        variant = policy.get("variant", variant)
    if baseline not in (None, "none"):
        return baseline
    return variant


def network_label(params):
    n = params.get("cluster.network")
    if isinstance(n, dict):
        bw = n.get("bandwidth_gbps")
        lat = n.get("latency_us")
        return f"{bw:g} Gb/s, {lat:g} us" if isinstance(bw, (int, float)) and isinstance(lat, (int, float)) else str(n)
    return None


def devices_of(point):
    d = point["params"].get("cluster.devices")
    return d if isinstance(d, int) else None


def other_params(params, ignore):
    return json.dumps({k: v for k, v in params.items() if k not in ignore}, sort_keys=True)


def ci(point, metric):
    half = point.get("metrics_ci95", {})
    return half.get(metric) if isinstance(half, dict) and isinstance(half.get(metric), (int, float)) else None


def series(points, key_of):
    """{label: [(devices, point)]} sorted by devices, for points whose devices are swept."""
    lines = {}
    for p in points:
        d = devices_of(p)
        if d is None:
            continue
        lines.setdefault(key_of(p), []).append((d, p))
    for v in lines.values():
        v.sort(key=lambda dp: dp[0])
    return lines


def draw_line(ax, values, metric, label, style="o-", color=None, scale=1.0):
    x = [d for d, _ in values]
    y = [p["metrics"][metric] * scale for _, p in values]
    (line,) = ax.plot(x, y, style, label=label, color=color)
    half = [ci(p, metric) for _, p in values]
    if all(h is not None for h in half):
        ax.fill_between(x, [a - h * scale for a, h in zip(y, half)], [a + h * scale for a, h in zip(y, half)],
                        color=line.get_color(), alpha=0.2, linewidth=0)
    return line


def save(fig, out_dir, name, written):
    path = os.path.join(out_dir, name)
    fig.savefig(path, dpi=90, bbox_inches="tight")
    written.append(path)


# ---- figures --------------------------------------------------------------------------------------------------------


def fig7(plt, rows, point, out_dir, written):
    x = [r["frame"] for r in rows]
    hi = [r["max_render_ms"] for r in rows]
    lo = [r["min_render_ms"] for r in rows]
    fig, (a, b) = plt.subplots(2, 1, figsize=(7, 5), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    a.plot(x, hi, "-", lw=0.7, label="max device render time")
    a.plot(x, lo, "-", lw=0.7, label="min device render time")
    a.set_ylabel("ms")
    a.set_ylim(bottom=0)
    a.legend(fontsize="small")
    b.plot(x, [l_ / h if h else math.nan for l_, h in zip(lo, hi)], "-", lw=0.7, color="tab:green")
    b.set_ylabel("min / max")
    b.set_ylim(0, 1.05)
    b.set_xlabel("frame")
    a.set_title(f"Fig. 7: point {point['index']} ({params_text(point['params'])})", fontsize="medium")
    save(fig, out_dir, "fig7.png", written)


def fig8(plt, rows, devices, point, out_dir, written):
    totals = [sum(r[f"render_ms_d{d}"] or 0 for d in range(devices)) for r in rows]
    if len(totals) < 2:
        return
    x = [r["frame"] for r in rows][1:]
    actual, estimated = totals[1:], totals[:-1]
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(x, actual, "-", lw=0.7, label="actual: the frame's render time over all devices")
    ax.plot(x, estimated, "--", lw=0.7, label="estimated: the previous frame's")
    ax.set_xlabel("frame")
    ax.set_ylabel("ms")
    ax.set_ylim(bottom=0)
    rel = ax.twinx()
    rel.plot(x, [100 * abs(e - a) / a if a else math.nan for e, a in zip(estimated, actual)], ":", lw=0.7,
             color="gray", label="difference (%)")
    rel.set_ylabel("difference relative to actual (%)")
    rel.set_ylim(bottom=0)
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = rel.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, fontsize="small", loc="upper center", bbox_to_anchor=(0.5, -0.15), ncol=2)
    ax.set_title(f"Fig. 8: estimated against actual, point {point['index']}", fontsize="medium")
    save(fig, out_dir, "fig8.png", written)


POLICY_KEYS = {"cluster.devices", "policy", "policy.variant", "policy.baseline"}


def fig9_and_10(plt, points, point, out_dir, written):
    """Fig. 9 for the chosen point's policy and other swept values; Fig. 10 for every policy at its other values."""
    rest = other_params(point["params"], POLICY_KEYS)
    same = [p for p in points if other_params(p["params"], POLICY_KEYS) == rest]
    lines = {k: v for k, v in series(same, lambda p: policy_label(p["params"]) or "points").items() if len(v) >= 2}
    mine = policy_label(point["params"]) or "points"
    if mine not in lines:
        return
    where = params_text({k: v for k, v in point["params"].items() if k not in POLICY_KEYS})
    fig, ax = plt.subplots(figsize=(6.5, 4))
    red = ax.twinx()
    v = lines[mine]
    draw_line(ax, v, "mean_max_render_ms", "max device render time")
    draw_line(ax, v, "mean_min_render_ms", "min device render time", "s--")
    draw_line(red, v, "redundancy", "redundancy (Eq. 3)", "^:", "tab:green")
    ax.set_xlabel("devices")
    ax.set_ylabel("mean over the camera path (ms)")
    ax.set_xticks([d for d, _ in v])
    ax.set_ylim(bottom=0)
    red.set_ylabel("redundancy factor")
    red.set_ylim(bottom=0)
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = red.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, fontsize="small", loc="upper right")
    ax.set_title(f"Fig. 9: {mine}{', ' + where if where != 'no sweep' else ''}", fontsize="medium")
    save(fig, out_dir, "fig9.png", written)

    if len(lines) >= 2:
        fig, ax = plt.subplots(figsize=(6.5, 4))
        for label, values in lines.items():
            draw_line(ax, values, "mean_max_render_ms", label)
        ax.set_xlabel("devices")
        ax.set_ylabel("mean max device render time (ms)")
        ax.set_xticks(sorted({d for values in lines.values() for d, _ in values}))
        ax.set_ylim(bottom=0)
        ax.legend(fontsize="small")
        ax.set_title(f"Fig. 10: policies against devices{', ' + where if where != 'no sweep' else ''}",
                     fontsize="medium")
        save(fig, out_dir, "fig10.png", written)


def table1(plt, comparison, out_dir, written):
    rows = comparison.get("rows") if isinstance(comparison, dict) else None
    if not isinstance(rows, list) or not rows:
        return
    columns = sorted({r.get("devices") for r in rows if isinstance(r.get("devices"), int)}, reverse=True)
    fig, axes = plt.subplots(1, len(columns), figsize=(5.5 * len(columns), 3.8), squeeze=False)
    for ax, devices in zip(axes[0], columns):
        mine = [r for r in rows if r.get("devices") == devices]
        x = range(len(mine))
        ours = [r.get("ours_ratio") or 0 for r in mine]
        paper = [r.get("paper_ratio") or 0 for r in mine]
        ax.bar([i - 0.2 for i in x], ours, 0.4, label="brickyard")
        ax.bar([i + 0.2 for i in x], paper, 0.4, label="paper (GTX 285)")
        ax.set_xticks(list(x))
        ax.set_xticklabels([str(r.get("paper_name", r.get("variant", "?"))).replace(" & ", " &\n") for r in mine],
                           fontsize="x-small", rotation=30, ha="right")
        ax.set_ylabel("max render time / Standard's")
        ax.set_title(f"{devices} devices", fontsize="medium")
        ax.legend(fontsize="small")
    error = comparison.get("mean_relative_error_of_ratios")
    if isinstance(error, (int, float)):
        fig.suptitle(f"Table 1 beside the paper: mean relative error of the ratios {100 * error:.1f}%")
    save(fig, out_dir, "table1.png", written)


BASELINE_METRICS = [
    ("mean_frame_ms", "frame time (ms)", 1.0),
    ("mean_max_render_ms", "max device render time (ms)", 1.0),
    ("bytes_moved_per_frame", "bytes moved per frame (MB)", 1e-6),
    ("mean_scheduler_ms", "scheduler time per frame (ms)", 1.0),
]


def baselines(plt, points, out_dir, written):
    labels = {policy_label(p["params"]) for p in points}
    if len(labels) < 2 or not any(isinstance(p["params"].get("policy"), dict) or "policy.baseline" in p["params"]
                                  for p in points):
        return
    if not all(m in p["metrics"] for p in points for m, _, _ in BASELINE_METRICS):
        return
    networks = sorted({network_label(p["params"]) or "" for p in points})
    fig, axes = plt.subplots(len(BASELINE_METRICS), len(networks), figsize=(5 * len(networks), 3 * len(BASELINE_METRICS)),
                             squeeze=False, sharex=True)
    colors = {}
    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"] + ["black", "gray"]
    for label in sorted(labels, key=str):
        colors[label] = cycle[len(colors) % len(cycle)]
    for c, net in enumerate(networks):
        mine = [p for p in points if (network_label(p["params"]) or "") == net]
        lines = series(mine, lambda p: policy_label(p["params"]))
        for r, (metric, title, scale) in enumerate(BASELINE_METRICS):
            ax = axes[r][c]
            for label, values in lines.items():
                style = "o-" if label in ("standard", "no-redundancy") else "s--"
                draw_line(ax, values, metric, label, style, colors[label], scale)
            ax.set_xscale("log", base=2)
            devices = sorted({d for v in lines.values() for d, _ in v})
            ax.set_xticks(devices)
            ax.set_xticklabels([str(d) for d in devices])
            ax.set_ylabel(title, fontsize="small")
            positive = all(p["metrics"][metric] > 0 for v in lines.values() for _, p in v)
            if metric != "mean_scheduler_ms" and positive:
                ax.set_yscale("log")
            else:
                ax.set_ylim(bottom=0)
            if r == 0:
                ax.set_title(net or "policies", fontsize="medium")
            if r == len(BASELINE_METRICS) - 1:
                ax.set_xlabel("devices")
    handles, names = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, names, loc="lower center", ncol=4, fontsize="small", bbox_to_anchor=(0.5, -0.02))
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    save(fig, out_dir, "baselines.png", written)


def gantt(plt, events_path, point, out_dir, written):
    rows = read_csv(events_path, ["point", "kind", "device", "peer", "start_ms", "end_ms", "bytes"])
    frame = re.search(r"events-frame(\d+)\.csv$", events_path).group(1)
    mine = [r for r in rows if int(r["point"]) == point["index"]]
    if not mine:
        return
    devices = int(max(r["device"] for r in mine)) + 1
    fig, ax = plt.subplots(figsize=(8, 0.45 * devices + 1.5))
    colors = {"job": "tab:blue", "image": "tab:orange", "broadcast": "tab:gray", "upload": "tab:red",
              "composite": "tab:green"}
    # Jobs and compositing on the device's line; below it the messages arriving, one sub-row per kind.
    offsets = {"job": -0.35, "image": 0.02, "broadcast": 0.16, "upload": 0.16, "composite": -0.35}
    heights = {"job": 0.35, "image": 0.12, "broadcast": 0.12, "upload": 0.12, "composite": 0.35}
    seen = set()
    for r in mine:
        kind = r["kind"]
        if kind not in colors:
            fail(f"{events_path}: expected a kind of {', '.join(colors)}, got {kind}")
        d = int(r["device"])
        label = {"job": "job", "image": "sub-image arriving", "broadcast": "timing broadcast arriving",
                 "upload": "brick arriving", "composite": "compositing"}[kind] if kind not in seen else None
        seen.add(kind)
        ax.broken_barh([(r["start_ms"], max(r["end_ms"] - r["start_ms"], 1e-6))], (d + offsets[kind], heights[kind]),
                       facecolors=colors[kind], edgecolor="white", linewidth=0.3, label=label)
    ax.set_yticks(range(devices))
    ax.set_yticklabels([f"device {d}" for d in range(devices)], fontsize="small")
    ax.invert_yaxis()
    ax.set_xlabel("ms from the frame's start")
    ax.legend(fontsize="small", loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=5)
    ax.set_title(f"frame {frame}, point {point['index']} ({params_text(point['params'])})", fontsize="medium")
    save(fig, out_dir, f"gantt-frame{frame}.png", written)


def distribution(plt, point, out_dir, written):
    dist = point.get("distribution")
    if not isinstance(dist, dict):
        return
    grid, held = dist.get("grid"), dist.get("bricks_of")
    if not (isinstance(grid, list) and len(grid) == 3 and isinstance(held, list)):
        fail(f"summary.json: /points/{point['index']}/distribution: expected \"grid\" [x, y, z] and \"bricks_of\"")
    gx, gy, gz = grid
    devices = min(len(held), 16)
    slices = min(gz, 8)
    fig, axes = plt.subplots(devices, slices, figsize=(1.1 * slices + 1, 1.1 * devices + 0.6), squeeze=False)
    copies = [0] * (gx * gy * gz)
    for bricks in held:
        for b in bricks:
            copies[b] += 1
    for d in range(devices):
        mine = set(held[d])
        for z in range(slices):
            ax = axes[d][z]
            cells = [[(1.0 if (x + gx * (y + gy * z)) in mine else 0.0) for x in range(gx)] for y in range(gy)]
            ax.imshow(cells, cmap="Blues", vmin=0, vmax=1.3, origin="lower")
            ax.set_xticks([])
            ax.set_yticks([])
            if z == 0:
                ax.set_ylabel(f"d{d}: {len(mine)}", fontsize="x-small")
            if d == 0:
                ax.set_title(f"z = {z}", fontsize="x-small")
    more = []
    if len(held) > devices:
        more.append(f"first {devices} of {len(held)} devices")
    if gz > slices:
        more.append(f"first {slices} of {gz} z slices")
    fig.suptitle(f"bricks held per device (grid {gx}×{gy}×{gz}, point {point['index']}: "
                 f"{params_text(point['params'])}){'; ' + ', '.join(more) if more else ''}", fontsize="small")
    save(fig, out_dir, "distribution.png", written)


def params_text(params):
    """The point's swept values, short: its policy, its network and the rest as key=value."""
    parts = []
    for k, v in params.items():
        if k == "policy" and isinstance(v, dict):
            parts.append(str(policy_label(params)))
        elif k == "cluster.network" and isinstance(v, dict):
            parts.append(network_label(params))
        elif k == "cluster.devices":
            parts.append(f"{v} devices")
        else:
            parts.append(f"{k}={v if not isinstance(v, (dict, list)) else json.dumps(v, separators=(',', ':'))}")
    return ", ".join(parts) or "no sweep"


# ---- main -----------------------------------------------------------------------------------------------------------


def choose_point(points, wanted):
    if wanted is not None:
        for p in points:
            if p["index"] == wanted:
                return p
        fail(f"--point: expected the index of a finished point ({', '.join(str(p['index']) for p in points)}), "
             f"got {wanted}")
    # Standard (or the first policy) at 8 devices where there is one, else the first point.
    for p in points:
        if policy_label(p["params"]) in (None, "standard") and devices_of(p) in (None, 8):
            return p
    return points[0]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("results", help="a directory written by brickyard run --out")
    parser.add_argument("out", help="the directory to draw into (made if missing)")
    parser.add_argument("--point", type=int, help="the point of Fig. 7, Fig. 8, the Gantt chart and the distribution "
                                                  "(default: Standard at 8 devices, else the first)")
    args = parser.parse_args()
    if not os.path.isdir(args.results):
        fail(f"{args.results}: expected a results directory, got {'a file' if os.path.exists(args.results) else 'none'}")
    summary = read_summary(os.path.join(args.results, "summary.json"))
    read_json(os.path.join(args.results, "config.json"), False)  # malformed is an error; missing is fine
    points = summary["points"]
    if not points:
        fail(f"{os.path.join(args.results, 'summary.json')}: expected at least one finished point, got none")
    point = choose_point(points, args.point)
    plt = pyplot()
    try:
        os.makedirs(args.out, exist_ok=True)
    except OSError as e:
        fail(f"{args.out}: expected a directory to draw into, got {e}")
    written = []

    frames_path = os.path.join(args.results, "frames.csv")
    rows = read_csv(frames_path, ["point", "frame", "max_render_ms", "min_render_ms"])
    if rows is not None:
        mine = [r for r in rows if int(r["point"]) == point["index"]]
        if "camera_seed" in (mine[0] if mine else {}):
            first = mine[0]["camera_seed"]
            mine = [r for r in mine if r["camera_seed"] == first]
        if mine:
            fig7(plt, mine, point, args.out, written)
            devices = len([c for c in mine[0] if c.startswith("render_ms_d") and mine[0][c] is not None])
            if devices:
                fig8(plt, mine, devices, point, args.out, written)
    fig9_and_10(plt, points, point, args.out, written)
    if "comparison" in summary:
        table1(plt, summary["comparison"], args.out, written)
    baselines(plt, points, args.out, written)
    for events in sorted(glob.glob(os.path.join(args.results, "events-frame*.csv"))):
        gantt(plt, events, point, args.out, written)
    distribution(plt, point, args.out, written)
    for path in written:
        print(f"wrote {path}", file=sys.stderr)


if __name__ == "__main__":
    main()
