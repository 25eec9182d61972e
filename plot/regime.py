#!/usr/bin/python3
"""Where Table 1's findings hold, from summaries of experiments/regime.json (or any Table 1 experiment that sweeps
other keys): a summary whose regimes vary two keys (camera.max_distance x scene.fov_deg) gives a map of the findings
held and of the ratio error; one that varies one key gives one curve per finding over it (our statistic with its
95% interval over camera seeds, the finding's bound and the paper's value) and the ratio error. Images go to -o
(a directory; default: next to each summary), never into the repository."""

import argparse
import os

import summary as s


def groups_of(path):
    data = s.load(path)
    comparison = data.get("comparison")
    if not comparison:
        s.fail(f"{path}: expected a Table 1 comparison (an experiment with \"compare\": \"table1\")")
    groups = comparison.get("groups")
    if groups is None:
        s.fail(f"{path}: expected several regimes (a sweep of keys besides the variant and the device count)")
    keys = [k for k in groups[0]["params"] if len({repr(g["params"][k]) for g in groups}) > 1]
    return groups, keys


def number(v):
    return float("nan") if v is None else v


def draw_map(plt, groups, keys, output):
    xk, yk = keys
    xs = sorted({g["params"][xk] for g in groups})
    ys = sorted({g["params"][yk] for g in groups})
    import numpy as np

    held = np.full((len(ys), len(xs)), np.nan)
    error = np.full((len(ys), len(xs)), np.nan)
    labels = [["" for _ in xs] for _ in ys]
    for g in groups:
        i, j = ys.index(g["params"][yk]), xs.index(g["params"][xk])
        held[i, j] = g["findings_held"]
        e = g["ratio_error_over_seeds"]
        error[i, j] = 100 * number(e["mean"])
        seeds = ",".join(str(f["seeds_holding"]) for f in g["findings"])
        ci = e.get("ci95")
        labels[i][j] = f"{g['findings_held']}/5\n{error[i, j]:.0f}" + (f"±{100 * ci:.0f}%" if ci is not None else "%")
        labels[i][j] += f"\n[{seeds}]"
    fig, axes = plt.subplots(1, 2, figsize=(13, 5))
    for ax, values, title, cmap in ((axes[0], held, "findings held on the seed mean (of 5)", "viridis"),
                                    (axes[1], error, "mean ratio error over seeds (%)", "magma_r")):
        im = ax.imshow(values, origin="lower", aspect="auto", cmap=cmap)
        fig.colorbar(im, ax=ax)
        ax.set_xticks(range(len(xs)))
        ax.set_xticklabels([str(x) for x in xs])
        ax.set_yticks(range(len(ys)))
        ax.set_yticklabels([str(y) for y in ys])
        ax.set_xlabel(xk)
        ax.set_ylabel(yk)
        ax.set_title(title)
        for i in range(len(ys)):
            for j in range(len(xs)):
                ax.text(j, i, labels[i][j], ha="center", va="center", fontsize=6, color="white")
    seeds = groups[0]["camera_seeds"]
    fig.suptitle(f"Table 1 findings over {xk} x {yk} ({seeds} camera seeds per point; "
                 "[n,...]: seeds holding each finding)")
    s.save(fig, output)


def draw_curves(plt, groups, key, output):
    groups = sorted(groups, key=lambda g: g["params"][key])
    xs = [g["params"][key] for g in groups]
    findings = groups[0]["findings"]
    fig, axes = plt.subplots(2, 3, figsize=(14, 7))
    for n, f0 in enumerate(findings):
        ax = axes.flat[n]
        ours = [number(g["findings"][n]["ours"]) for g in groups]
        ci = [number(g["findings"][n]["ours_ci95"]) for g in groups]
        ax.errorbar(xs, ours, yerr=[0 if c != c else c for c in ci], marker="o", capsize=3, label="ours (95% CI)")
        ax.axhline(f0["bound"], color="red", linestyle="--", linewidth=0.8, label="bound")
        ax.axhline(f0["paper"], color="gray", linestyle=":", linewidth=0.8, label="paper")
        for x, g in zip(xs, groups):
            f = g["findings"][n]
            ax.annotate(f"{f['seeds_holding']}/{f['seeds']}", (x, number(f["ours"])), fontsize=7,
                        textcoords="offset points", xytext=(3, 5))
        ax.set_title(f0["name"], fontsize=9)
        ax.set_xlabel(key)
        ax.legend(fontsize=7)
    ax = axes.flat[5]
    e = [100 * number(g["ratio_error_over_seeds"]["mean"]) for g in groups]
    ci = [100 * number(g["ratio_error_over_seeds"].get("ci95")) for g in groups]
    ax.errorbar(xs, e, yerr=[0 if c != c else c for c in ci], marker="o", capsize=3)
    ax.set_title("mean ratio error (%)", fontsize=9)
    ax.set_xlabel(key)
    fig.suptitle(f"Table 1 findings over {key} (n/N: camera seeds holding the finding)")
    fig.tight_layout()
    s.save(fig, output)


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("summaries", nargs="+", help="summary.json files written by brickyard run --out DIR")
    parser.add_argument("-o", "--output", help="directory for the images (default: next to each summary)")
    args = parser.parse_args()
    plt = s.pyplot()
    if args.output:
        os.makedirs(args.output, exist_ok=True)
    for path in args.summaries:
        groups, keys = groups_of(path)
        folder = args.output or os.path.dirname(os.path.abspath(path))
        if len(keys) == 2:
            draw_map(plt, groups, keys, os.path.join(folder, "regime-map.png"))
        elif len(keys) == 1:
            draw_curves(plt, groups, keys[0], os.path.join(folder, f"regime-{keys[0]}.png"))
        else:
            s.fail(f"{path}: expected regimes that vary one or two keys, got {keys}")


if __name__ == "__main__":
    main()
