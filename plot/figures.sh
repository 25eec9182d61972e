#!/bin/bash
# Regenerates the pictures of the README in plot/figures/ from the full shipped experiments (5000 frames each; about
# a minute on a 2-core machine) with Debian's /usr/bin/python3 and python3-matplotlib:
#
#   bash plot/figures.sh [BUILD_DIR]      # BUILD_DIR: where build/brickyard is (default: build)
#
# table1.png, table1-trace-2704.png, fig9.png, fig10.png, fig9-trace.png, fig9-trace-256.png and fig8-trace.png by
# the per-figure scripts;
# baselines.png, fig7.png, gantt-frame100.png, gantt-lpt-frame100.png and distribution.png by plot/all.py.
# frame0.png is a GPU rendering (README: render-frame) and is not redone here.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
build=${1:-$root/build}
brickyard=$build/brickyard
python=/usr/bin/python3
figures=$here/figures
[ -x "$brickyard" ] || { echo "plot/figures.sh: expected the brickyard binary at $brickyard, got none (build it first)" >&2; exit 2; }
[ -x "$python" ] || { echo "plot/figures.sh: expected $python (Debian's python3 with python3-matplotlib), got none" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$figures"

run() {  # run NAME EXTRA...: the shipped experiment NAME.json into $work/NAME
  local name=$1
  shift
  "$brickyard" run "$root/experiments/$name.json" --out "$work/$name" "$@" 2>"$work/$name.log" ||
    { cat "$work/$name.log" >&2; exit 1; }
}

run table1
run table1-trace-2704
run scaling
run variants
run scaling-trace
run scaling-trace-256
run baselines --trace-frame 100

"$python" "$here/table1.py" "$work/table1/summary.json" -o "$figures/table1.png"
"$python" "$here/table1.py" "$work/table1-trace-2704/summary.json" -o "$figures/table1-trace-2704.png"
"$python" "$here/fig9.py" "$work/scaling/summary.json" -o "$figures/fig9.png"
"$python" "$here/fig10.py" "$work/variants/summary.json" -o "$figures/fig10.png"
"$python" "$here/fig9.py" "$work/scaling-trace/summary.json" -o "$figures/fig9-trace.png"
"$python" "$here/fig9.py" "$work/scaling-trace-256/summary.json" -o "$figures/fig9-trace-256.png"
"$python" "$here/fig8.py" "$root/data/trace-352.bytrace" -o "$figures/fig8-trace.png"

# baselines.json: Standard on 8 devices and 10 Gb/s is point 1, lpt there point 49 (policy slowest, then network,
# then devices).
"$python" "$here/all.py" "$work/baselines" "$work/all" --point 1
for f in baselines.png fig7.png gantt-frame100.png distribution.png; do cp "$work/all/$f" "$figures/$f"; done
"$python" "$here/all.py" "$work/baselines" "$work/lpt" --point 49
cp "$work/lpt/gantt-frame100.png" "$figures/gantt-lpt-frame100.png"
ls -l "$figures" >&2
