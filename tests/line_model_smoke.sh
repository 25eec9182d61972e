#!/usr/bin/env bash
# brickyard_line_model (gpu/tools/line_model.cpp) on a small volume: every line order and both tile shapes, plain
# and tiles-sync-z, of every view are reported; on the oblique view plane tracking touches fewer slices per texture
# instruction than a start in step, and tiles-sync-z fewer than plain tiles (the README's claims at 1024); a bad
# option is one line and exit 2.
set -euo pipefail
model="$1"
out="$("$model" --volume 128 --image 128 --sample 1)"
[ "$(grep -c . <<<"$out")" = $((1 + 4 * (15 + 4))) ] || { echo "$out"; echo "FAIL: expected 4 views x 19 orders"; exit 1; }
col() { awk -v v="$1" -v o="$2" -v c="$3" '$0 ~ "^"v" " && $(NF-4) == o { print $c }' <<<"$out"; }
for line in x y; do
  sync=$(col oblique "line-$line-sync-z" 5 | head -1)
  track=$(col oblique "line-$line-track-z" 5 | head -1)
  awk -v s="$sync" -v t="$track" 'BEGIN { exit !(t > 0 && t < s) }' \
    || { echo "$out"; echo "FAIL: line-$line: tracking $track slices, sync $sync"; exit 1; }
done
for shape in 8x16 32x8; do
  plain=$(awk -v s="$shape" '$1 == "oblique" && $2 == "tiles" && $3 == s { print $6 }' <<<"$out")
  synced=$(awk -v s="$shape" '$1 == "oblique" && $2 == "tiles-sync-z" && $3 == s { print $6 }' <<<"$out")
  awk -v p="$plain" -v q="$synced" 'BEGIN { exit !(q > 0 && q < p) }' \
    || { echo "$out"; echo "FAIL: tiles $shape: tiles-sync-z $synced slices, plain $plain"; exit 1; }
done
err="$(mktemp)"
trap 'rm -f "$err"' EXIT
rc=0; "$model" --unroll 3 2>"$err" >/dev/null || rc=$?
[ "$rc" = 2 ] && [ "$(wc -l <"$err")" = 1 ] || { cat "$err"; echo "FAIL: --unroll 3 gave rc $rc"; exit 1; }
echo "line model smoke: ok"
