#!/usr/bin/env bash
# Every plot script, given a missing file, a file that is not JSON, and a summary whose point lacks what it plots,
# exits 2 with exactly one line on stderr (and writes no image).
# usage: plot_errors_smoke.sh PYTHON3 SOURCE_DIR   (exit 77 when matplotlib is missing)
set -uo pipefail
py="$1" src="$2"
"$py" -c "import matplotlib" 2>/dev/null || { echo "skipped: matplotlib is not importable"; exit 77; }
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
printf 'not json' > "$dir/garbage.json"
printf '{"points": [{"params": {"cluster.devices": 2}, "metrics": {}}]}' > "$dir/nometric.json"
printf '{"points": [1]}' > "$dir/badpoint.json"
failed=0
check() {  # NAME ARGS...
  local name="$1"; shift
  local err rc lines
  err=$(cd "$dir" && "$py" "$@" 2>&1 >/dev/null)
  rc=$?
  lines=$(printf '%s\n' "$err" | wc -l)
  if [ "$rc" != 2 ] || [ "$lines" != 1 ]; then
    echo "FAIL $name: rc $rc, $lines lines: $err"
    failed=1
  fi
}
for script in fig9 fig10 table1; do
  for f in missing.json garbage.json nometric.json badpoint.json; do
    check "$script $f" "$src/plot/$script.py" "$dir/$f" -o "$dir/out.png"
  done
done
for f in missing.json garbage.json nometric.json badpoint.json; do
  check "sweep $f" "$src/plot/sweep.py" "$dir/$f" --x cluster.devices -o "$dir/out.png"
done
check "sweep unknown key" "$src/plot/sweep.py" "$dir/nometric.json" --x scene.brick_size -o "$dir/out.png"
check "fig8 missing" "$src/plot/fig8.py" "$dir/missing.bytrace" -o "$dir/out.png"
check "fig8 garbage" "$src/plot/fig8.py" "$dir/garbage.json" -o "$dir/out.png"
[ -e "$dir/out.png" ] && { echo "FAIL: an image was written"; failed=1; }
[ $failed = 0 ] && echo "ok: every script fails with one line"
exit $failed
