#!/usr/bin/env bash
# plot/fig8.py against `brickyard calibrate` on the committed 352^3 trace: the Python script (numpy) and the C++
# calibration compute the previous-frame prediction statistics independently and must print the same numbers.
# usage: fig8_check.sh BRICKYARD PYTHON3 SOURCE_DIR OUT_PNG   (exit 77 when numpy or matplotlib is missing)
set -uo pipefail
by="$1" py="$2" src="$3" png="$4"
trace="$src/data/trace-352.bytrace"
cpp=$("$by" calibrate --trace "$trace" 2>&1 | sed -n 's/^ *previous frame as the estimate: \(.*%\)$/\1/p')
out=$("$py" "$src/plot/fig8.py" "$trace" -o "$png" 2>&1)
rc=$?
[ $rc = 77 ] && { echo "$out"; exit 77; }
[ $rc = 0 ] || { echo "fig8.py failed (rc $rc): $out"; exit 1; }
python=$(echo "$out" | sed -n 's/^previous frame as the estimate: \(.*%\) ([0-9]* frames)$/\1/p')
[ -s "$png" ] || { echo "fig8.py wrote no $png"; exit 1; }
if [ -z "$cpp" ] || [ "$cpp" != "$python" ]; then
  echo "calibrate: '$cpp'"
  echo "fig8.py:   '$python'"
  exit 1
fi
echo "both: $cpp"
