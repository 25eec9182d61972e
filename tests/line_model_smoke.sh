#!/usr/bin/env bash
# brickyard_line_model (gpu/tools/line_model.cpp) on a small volume: every line order of every view is reported,
# plane tracking touches fewer slices per texture instruction than a start in step on the oblique view (the README's
# claim at 1024), and a bad option is one line and exit 2.
set -euo pipefail
model="$1"
out="$("$model" --volume 128 --image 128 --sample 1)"
[ "$(grep -c . <<<"$out")" = $((1 + 4 * 15)) ] || { echo "$out"; echo "FAIL: expected 4 views x 15 orders"; exit 1; }
col() { awk -v v="$1" -v o="$2" -v c="$3" '$0 ~ "^"v" " && $(NF-4) == o { print $c }' <<<"$out"; }
for line in x y; do
  sync=$(col oblique "line-$line-sync-z" 5 | head -1)
  track=$(col oblique "line-$line-track-z" 5 | head -1)
  awk -v s="$sync" -v t="$track" 'BEGIN { exit !(t > 0 && t < s) }' \
    || { echo "$out"; echo "FAIL: line-$line: tracking $track slices, sync $sync"; exit 1; }
done
err="$(mktemp)"
trap 'rm -f "$err"' EXIT
rc=0; "$model" --unroll 3 2>"$err" >/dev/null || rc=$?
[ "$rc" = 2 ] && [ "$(wc -l <"$err")" = 1 ] || { cat "$err"; echo "FAIL: --unroll 3 gave rc $rc"; exit 1; }
echo "line model smoke: ok"
