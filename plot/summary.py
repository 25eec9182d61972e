"""Reading brickyard result files for the plot scripts: summary.json only, never the simulator's internals."""

import argparse
import json
import os
import sys

SKIP = 77  # ctest's skip code (SKIP_RETURN_CODE)


def pyplot():
    """matplotlib.pyplot with the Agg backend, or exit 77 with the reason when matplotlib is missing."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        print(f"skipped: matplotlib is not importable ({e}); install python3-matplotlib", file=sys.stderr)
        sys.exit(SKIP)
    return plt


def arguments(description, default_name):
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("summary", help="summary.json written by brickyard run --out DIR (or its --json output)")
    parser.add_argument("-o", "--output", help=f"image to write (default: {default_name} next to the summary)")
    args = parser.parse_args()
    if args.output is None:
        args.output = os.path.join(os.path.dirname(os.path.abspath(args.summary)), default_name)
    return args


def load(path):
    try:
        with open(path, encoding="utf-8") as f:
            summary = json.load(f)
    except (OSError, ValueError) as e:
        fail(f"{path}: expected a brickyard summary.json, got {e}")
    if not isinstance(summary, dict) or not isinstance(summary.get("points"), list):
        fail(f"{path}: expected a brickyard summary (an object with \"points\")")
    return summary


def fail(message):
    print(message, file=sys.stderr)
    sys.exit(2)


def param(point, key, path):
    """A swept key's value at a point; the plot needs the key to be swept."""
    params = point.get("params", {}) if isinstance(point, dict) else None
    if not isinstance(params, dict):
        fail(f"{path}: expected every point to have \"params\", got {json.dumps(point)[:80]}")
    if key not in params:
        fail(f"{path}: expected every point to sweep {key}, got params {json.dumps(params)}")
    return params[key]


def metric(point, name, path):
    """A point's metric as a number: one line and exit 2 when the summary lacks it."""
    metrics = point.get("metrics") if isinstance(point, dict) else None
    if not isinstance(metrics, dict):
        fail(f"{path}: expected every point to have \"metrics\", got {json.dumps(point)[:80]}")
    value = metrics.get(name)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        known = ", ".join(k for k, v in metrics.items() if isinstance(v, (int, float)) and not isinstance(v, bool))
        fail(f"{path}: expected metric {name} (one of {known}), got {json.dumps(value)}")
    return value


def label(value):
    """A swept value as a legend or tick shows it: strings bare, anything else as compact JSON."""
    return value if isinstance(value, str) else json.dumps(value, separators=(",", ":"))


def sort_key(value):
    """Orders swept values: numbers by value before anything else, the rest by their JSON text (never compares a
    number with a dict)."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return (0, value, "")
    return (1, 0, json.dumps(value, sort_keys=True))


def others(point, keys):
    """The point's swept values other than `keys`, as a hashable label ("" when there are none)."""
    rest = {k: v for k, v in point.get("params", {}).items() if k not in keys}
    return ", ".join(f"{k}={label(v)}" for k, v in rest.items())


def save(fig, path):
    fig.savefig(path, dpi=120, bbox_inches="tight")
    print(f"wrote {path}", file=sys.stderr)
