#!/usr/bin/env bash
# experiments/render-validation.sh on 2 ranks and 8 frames: one table row per rank count, with the frames it ran and
# the replay's schedules matching; --set reaches every render; a wrong argument is one line and exit 2.
# Usage: render_validation_smoke.sh SOURCE_DIR MPIEXEC BRICKYARD
set -uo pipefail
src="$1" by="$3"
export MPIRUN="$2"
out="$(bash "$src/experiments/render-validation.sh" --frames 8 --repeats 1 --brickyard "$by" --set render.backend=cpu 2 \
  2>/dev/null)" ||
  { echo "FAIL: the validation run failed"; exit 1; }
rows="$(grep -c '^| [0-9]' <<<"$out")"
[ "$rows" = 1 ] || { echo "FAIL: expected one row, got $rows: $out"; exit 1; }
grep -Eq '^\| 2 \| 8 \| [0-9.]+ ms \| [0-9.]+ ms \| [-+][0-9.]+% .*\| yes \|$' <<<"$out" ||
  { echo "FAIL: row for 2 ranks, 8 frames, schedules matching: $out"; exit 1; }
# A --set that brickyard refuses (a PNG frame beyond the 8 run) fails the validation with brickyard's line.
err="$(bash "$src/experiments/render-validation.sh" --frames 8 --repeats 1 --brickyard "$by" --set 'render.png_frames=[9]' 2 \
  2>&1 >/dev/null)"; rc=$?
[ "$rc" = 1 ] && grep -q 'png_frames.*expected a frame below camera.frames (8), got 9' <<<"$err" ||
  { echo "FAIL: --set render.png_frames=[9]: expected exit 1 naming the frame, got $rc: $err"; exit 1; }
err="$(bash "$src/experiments/render-validation.sh" --repeats two 2 2>&1 >/dev/null)"; rc=$?
[ "$rc" = 2 ] && [ "$(wc -l <<<"$err")" = 1 ] || { echo "FAIL: --repeats two: expected one line and exit 2, got $rc: $err"; exit 1; }
for args in "--frames" "--file /nonexistent.json 2" "2 --set"; do
  # shellcheck disable=SC2086  # the words are the arguments
  err="$(bash "$src/experiments/render-validation.sh" $args 2>&1 >/dev/null)"; rc=$?
  [ "$rc" = 2 ] && [ "$(wc -l <<<"$err")" = 1 ] || { echo "FAIL: $args: expected one line and exit 2, got $rc: $err"; exit 1; }
done
echo "render-validation smoke: ok"
