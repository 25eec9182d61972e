#!/usr/bin/env bash
# Runs on the GPU machine: compares builds of the raycaster in one call. Each folder holds the static binaries
# brickyard_gpu_tests and brickyard_gpu_speed (gzipped or not) that gpu/device-prepare.sh puts in DEST/.prebuilt.
# Every build's test suite runs first (a build whose tests fail is not timed), then the speed benchmarks in --quick
# mode, alternating A, B, …, A, B, …, so that a drift of the card's clocks shows as a difference between the runs of
# one build. Prints each build's test summary and a table of render G samples/s per order and unroll on the oblique
# view, with the seconds each step took; logs and JSON go to $OUT/compare-logs.tgz, one file, since a call brings
# back at most 8 (PYTHON: the python3 to print it with). COMPARE_BUDGET_S, if set, is the seconds the whole script
# may take: each step's own limit is cut to what is left, and a step that would get under 20 s is skipped, so the
# table of what did run is still printed inside the call's limit. Usage:
#   [COMPARE_BUDGET_S=S] bash gpu/device-compare.sh DIR... [ROUNDS]
# (ROUNDS, default 2, is a last argument that is a number), with the folders made here by gpu/pack-compare.sh (e.g.
# main=build-cuda pairs=build-cuda-pairs=-DBRICKYARD_TF_PAIRS=ON) and carried as .gpucall.
set -uo pipefail
dirs=("$@") rounds=2
if [ ${#dirs[@]} -ge 2 ] && [[ "${dirs[-1]}" =~ ^[0-9]+$ ]]; then
  rounds="${dirs[-1]}"
  unset 'dirs[-1]'
fi
if [ ${#dirs[@]} -lt 1 ] || [ "$rounds" -lt 1 ]; then
  echo "usage: bash gpu/device-compare.sh DIR... [ROUNDS ≥ 1]" >&2
  exit 2
fi
for d in "${dirs[@]}"; do
  [ -d "$d" ] || { echo "device-compare: '$d' is not a folder (make it with gpu/pack-compare.sh)" >&2; exit 2; }
done
budget="${COMPARE_BUDGET_S:-}"
if [ -n "$budget" ] && ! [[ "$budget" =~ ^[0-9]+$ ]]; then
  echo "device-compare: COMPARE_BUDGET_S='$budget': expected whole seconds" >&2
  exit 2
fi
out="${OUT:-/tmp/brickyard-out}"
top="$out/compare-logs"
mkdir -p "$top"
trap 'tar -czf "$out/compare-logs.tgz" -C "$top" . && rm -rf "$top"' EXIT
# limit STEP_LIMIT: prints the seconds a step may take (its own limit, or less where the budget ends sooner; 0: skip).
limit() {
  local l="$1"
  if [ -n "$budget" ]; then
    local left=$((budget - SECONDS))
    ((left < l)) && l=$left
    ((l < 20)) && l=0
  fi
  echo "$l"
}
for d in "${dirs[@]}"; do
  for f in "$d"/*.gz; do [ -e "$f" ] && gunzip -f "$f"; done
  chmod +x "$d"/brickyard_gpu_* 2>/dev/null
done
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader
date -u +%FT%TZ
timed=()
for d in "${dirs[@]}"; do
  n=$(basename "$d")
  l=$(limit 240)
  if [ "$l" = 0 ]; then echo "$n: gpu tests skipped (COMPARE_BUDGET_S spent), not timed"; continue; fi
  t0=$SECONDS
  timeout "$l" "$d/brickyard_gpu_tests" > "$top/tests-$n.txt" 2>&1
  rc=$?
  echo "$n: gpu tests rc=$rc in $((SECONDS - t0)) s $(grep -aE '^\[  (PASSED|FAILED) ' "$top/tests-$n.txt" | tr '\n' ' ')"
  grep -aE "^\[  FAILED  \] [A-Z]" "$top/tests-$n.txt" | head -5
  if [ "$rc" = 0 ]; then timed+=("$d"); else echo "$n: not timed (its GPU tests failed)"; fi
done
[ ${#timed[@]} -gt 0 ] || exit 1
for r in $(seq 1 "$rounds"); do
  for d in "${timed[@]}"; do
    n=$(basename "$d")
    l=$(limit 120)
    if [ "$l" = 0 ]; then echo "$n round $r: skipped (COMPARE_BUDGET_S spent)"; continue; fi
    t0=$SECONDS
    timeout "$l" "$d/brickyard_gpu_speed" --quick > "$top/quick-$n-$r.json" 2> "$top/quick-$n-$r.txt"
    echo "$n round $r: rc=$? in $((SECONDS - t0)) s $(grep -a 'reference' "$top/quick-$n-$r.txt")"
  done
done
"${PYTHON:-python3}" - "$top" "$rounds" "${dirs[@]}" <<'PY'
import json, os, sys
top, rounds, names = sys.argv[1], int(sys.argv[2]), [os.path.basename(d) for d in sys.argv[3:]]
runs = {}
for n in names:  # a build not timed has no file
    for r in range(1, rounds + 1):
        try:
            runs[(n, r)] = json.load(open(f"{top}/quick-{n}-{r}.json"))
        except (OSError, ValueError):
            pass
if not runs:
    sys.exit("no quick run finished")
cols = sorted(runs, key=lambda c: (c[1], names.index(c[0])))  # round by round, builds in argument order
print("render G samples/s, oblique view (fetch-only in parentheses); sweep:",
      "  ".join(f"{n}/{r} {runs[(n, r)]['sweep_gsps']:.1f}" for n, r in cols))
print(f"{'shape':8} {'order':14} {'unroll':>6} " + " ".join(f"{n + '/' + str(r):>16}" for n, r in cols))
for i, row in enumerate(runs[cols[0]]["quick"]):
    cells = []
    for c in cols:
        q = runs[c]["quick"][i]
        cells.append(f"{q['render_gsps']:7.1f} ({q['fetch_gsps']:5.1f})")
    print(f"{row['shape']:8} {row['order']:14} {row['unroll']:>6} " + " ".join(f"{x:>16}" for x in cells))
for n in names:  # each build's fastest row over its rounds, against the sweep of the same run
    best = max(((q["render_gsps"] / runs[c]["sweep_gsps"], q, c) for c in cols if c[0] == n for q in runs[c]["quick"]),
               key=lambda b: b[0], default=None)
    if best:
        f, q, c = best
        print(f"{n}: best {q['shape']} {q['order']}/{q['unroll']} {q['render_gsps']:.1f} G samples/s = "
              f"{100 * f:.1f}% of round {c[1]}'s sweep")
PY
