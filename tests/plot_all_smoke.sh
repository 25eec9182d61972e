#!/bin/bash
# plot/all.py on real results and on a hand-made summary, its errors, and `brickyard run --plot`.
#   plot_all_smoke.sh BRICKYARD PYTHON3 SOURCE_DIR RESULTS_DIR TABLE1_DIR WORK_DIR
# RESULTS_DIR: the baselines smoke test's --out (written with --trace-frame 2); TABLE1_DIR the table1 smoke test's. tests/plot_seeds/ is a summary in the
# form of results that carry several camera seeds (camera_seeds, metrics_ci95, per_seed; a camera_seed column).
set -uo pipefail
brickyard=$1 python=$2 src=$3 results=$4 table1=$5 work=$6
"$python" -c "import matplotlib" 2>/dev/null || { echo "skipped: matplotlib is not importable"; exit 77; }
rm -rf "$work"
mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$python" "$src/plot/all.py" "$results" "$work/baselines" || fail "all.py on $results"
for f in fig7.png fig8.png fig9.png fig10.png baselines.png gantt-frame2.png distribution.png; do
  [ -s "$work/baselines/$f" ] || fail "all.py drew no $f from the baselines results"
done

"$python" "$src/plot/all.py" "$table1" "$work/table1" || fail "all.py on $table1"
[ -s "$work/table1/table1.png" ] || fail "all.py drew no table1.png from the Table 1 results"

"$python" "$src/plot/all.py" "$src/tests/plot_seeds" "$work/seeds" || fail "all.py on tests/plot_seeds"
for f in fig7.png fig9.png fig10.png; do [ -s "$work/seeds/$f" ] || fail "no $f from tests/plot_seeds"; done
[ ! -e "$work/seeds/table1.png" ] || fail "table1.png without a comparison"

# A missing or malformed file: one line on stderr, exit code 2.
mkdir -p "$work/bad"
"$python" "$src/plot/all.py" "$work/bad" "$work/bad-out" 2>"$work/err"; rc=$?
[ "$rc" = 2 ] && [ "$(wc -l <"$work/err")" = 1 ] && grep -q "summary.json: expected a file" "$work/err" ||
  fail "a missing summary: rc $rc, $(cat "$work/err")"
echo '{"points": [' >"$work/bad/summary.json"
"$python" "$src/plot/all.py" "$work/bad" "$work/bad-out" 2>"$work/err"; rc=$?
[ "$rc" = 2 ] && [ "$(wc -l <"$work/err")" = 1 ] && grep -q "expected JSON" "$work/err" ||
  fail "a malformed summary: rc $rc, $(cat "$work/err")"
cp "$src/tests/plot_seeds/summary.json" "$work/bad/summary.json"
printf 'point,frame\n0,1\n' >"$work/bad/frames.csv"
"$python" "$src/plot/all.py" "$work/bad" "$work/bad-out" 2>"$work/err"; rc=$?
[ "$rc" = 2 ] && grep -q "expected the columns max_render_ms, min_render_ms" "$work/err" ||
  fail "frames.csv without its columns: rc $rc, $(cat "$work/err")"

# brickyard run --plot draws into DIR/plots; without --out it is refused.
"$brickyard" run "$src/experiments/scaling.json" --frames 3 --set cluster.devices=3,4 --out "$work/run" --plot \
  2>"$work/run.log" || fail "run --plot: $(cat "$work/run.log")"
[ -s "$work/run/plots/fig9.png" ] || fail "run --plot drew no fig9.png: $(cat "$work/run.log")"
"$brickyard" run "$src/experiments/scaling.json" --frames 3 --plot 2>"$work/err"; rc=$?
[ "$rc" = 2 ] && grep -q "^--plot: expected --out DIR" "$work/err" || fail "--plot without --out: rc $rc"
echo "ok: plot/all.py"
