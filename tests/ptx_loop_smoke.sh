#!/usr/bin/env bash
# gpu/ptx-loop.sh, which counts PTX instructions per sample in the march loops of builds that differ by options:
# BRICKYARD_SYNC_LANE_EXIT takes instructions out of the synchronised loops only (the plain tiles' loops stay as
# they are, registers too), and a malformed build spec is one line and exit 2.
# Usage: ptx_loop_smoke.sh SOURCE_DIR NVCC PYTHON3
set -euo pipefail
src="$1"
export NVCC="$2" PYTHON="$3"
out="$(bash "$src/gpu/ptx-loop.sh" main= lane=-DBRICKYARD_SYNC_LANE_EXIT)"
fail() { echo "$out"; echo "FAIL: $1"; exit 1; }
# row TABLE KERNEL: the two builds' cells of KERNEL's row in table 1 (PTX per sample) or 2 (registers).
row() {
  awk -v t="$1" -v k="$2 " '/^registers per thread/ { n = 1 } n + 1 == t && index($0, k) == 1 { print $(NF-1), $NF }' \
    <<<"$out"
}
read -r m l <<<"$(row 1 'line-sync /1 render')" || fail "no line-sync /1 render row"
awk -v m="$m" -v l="$l" 'BEGIN { exit !(l + 0 < m + 0 && m + 0 > 0) }' ||
  fail "lane exit should shorten the synchronised render loop: main $m, lane $l"
read -r m l <<<"$(row 1 'line-sync /1 fetch')"
awk -v m="$m" -v l="$l" 'BEGIN { exit !(l + 0 < m + 0) }' || fail "lane exit should shorten the fetch-only loop: $m, $l"
read -r m l <<<"$(row 1 'tiles 8x16 /1 render')"
[ "$m" = "$l" ] && [ "$m" != "—" ] || fail "the plain tiles' loop should not change: main $m, lane $l"
read -r m l <<<"$(row 2 'tiles 8x16 /4 render')"
[[ "$m" =~ ^[0-9]+$ && "$m" = "$l" ]] || fail "the plain tiles' registers should be a number and not change: $m, $l"
rc=0
err="$(bash "$src/gpu/ptx-loop.sh" nonsense 2>&1 >/dev/null)" || rc=$?
[ "$rc" = 2 ] && [ "$(wc -l <<<"$err")" = 1 ] && grep -q "'nonsense': expected NAME=" <<<"$err" ||
  fail "a malformed spec: expected one line and exit 2, got rc=$rc: $err"
echo "ptx-loop smoke: ok"
