#!/usr/bin/env python3
"""What accuracy costs in time, from a run of experiments/fidelity.json ("compare": "fidelity"): per cost rung, the
error against the trace (mean |relative error| of the mean max-render time over the rung's points, and the median
per-job error) against the simulation's wall time (all of the rung's points, precomputation included), both on log
scales. Reads the results directory (or its summary.json) only."""

import argparse
import os
import sys

import summary as s


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("results", help="the directory brickyard run --out wrote (or its summary.json)")
    parser.add_argument("-o", "--output", help="image to write (default: pareto.png in the results directory)")
    args = parser.parse_args()
    path = os.path.join(args.results, "summary.json") if os.path.isdir(args.results) else args.results
    if args.output is None:
        args.output = os.path.join(os.path.dirname(os.path.abspath(path)), "pareto.png")
    data = s.load(path)
    rungs = [r for r in data.get("fidelity", {}).get("rungs", []) if r.get("rung") != "trace"]
    if not rungs:
        s.fail(f"{path}: expected a summary of a \"compare\": \"fidelity\" run with at least one rung besides the trace")
    plt = s.pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    floor = 1e-4  # a rung with no error at all would fall off a log scale
    wall = [max(r["sim_wall_s"], 1e-4) for r in rungs]
    mean_error = [max(r["mean_abs_error_vs_reference"], floor) * 100 for r in rungs]
    ax.plot(wall, mean_error, "o", label="mean max-render time: |error| vs trace")
    if all("job_error_median" in r for r in rungs):
        ax.plot(wall, [max(r["job_error_median"], floor) * 100 for r in rungs], "s", mfc="none",
                label="per job: median error vs trace")
    for x, y, r in zip(wall, mean_error, rungs):
        ax.annotate(r["rung"].replace(" cell ", "\ncell "), (x, y), textcoords="offset points", xytext=(5, 4),
                    fontsize=7)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("simulation wall time of the rung's points (s, log)")
    ax.set_ylabel("error against the trace (%, log)")
    ax.axhline(5, color="grey", lw=0.6, ls=":")
    ax.legend(loc="best", fontsize=8)
    ax.set_title(f"{data.get('experiment', '')}: what accuracy costs in time")
    s.save(fig, args.output)
    return 0


if __name__ == "__main__":
    sys.exit(main())
