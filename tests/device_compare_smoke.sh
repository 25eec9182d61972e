#!/usr/bin/env bash
# gpu/device-compare.sh, which runs on the GPU machine, with stand-ins for three builds' binaries: a build whose GPU
# tests pass is timed in every round and its --quick rows make the table, in argument order round by round; a build
# whose tests fail is not timed; the logs come back as one file; a budget too small for a step skips it; a folder that
# does not exist, or a budget that is not whole seconds, is one line and exit 2.
# Usage: device_compare_smoke.sh SOURCE_DIR PYTHON3
set -euo pipefail
src="$1"
export PYTHON="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
stub() {  # folder, test exit code, render G samples/s of the one quick row
  mkdir -p "$tmp/$1"
  printf '#!/bin/sh\necho "[  PASSED  ] 1 test."\nexit %s\n' "$2" > "$tmp/$1/brickyard_gpu_tests"
  printf '#!/bin/sh\necho "reference (fastest sweep) 382.0 G samples/s" >&2\n[ "$1" = --quick ] || exit 3\n' \
    > "$tmp/$1/brickyard_gpu_speed"
  printf 'echo '"'"'{"sweep_gsps":382.0,"quick":[{"shape":"8x16","order":"line-y-sync-z","unroll":1,"render_gsps":%s,"fetch_gsps":327.0}]}'"'"'\n' \
    "$3" >> "$tmp/$1/brickyard_gpu_speed"
  chmod +x "$tmp/$1"/*
  gzip "$tmp/$1/brickyard_gpu_speed"  # as gpu/pack-compare.sh packs them
}
stub good 0 319.5
stub bad 1 111.1
stub fast 0 330.0
out="$(OUT="$tmp/out" bash "$src/gpu/device-compare.sh" "$tmp/good" "$tmp/bad" "$tmp/fast" 2 2>/dev/null)" || true
fail() { echo "$out"; echo "FAIL: $1"; exit 1; }
grep -q "bad: not timed" <<<"$out" || fail "the failing build was timed"
[ "$(grep -c '^good round' <<<"$out")" = 2 ] || fail "expected 2 rounds of the passing build"
[ "$(grep -c '^fast round' <<<"$out")" = 2 ] || fail "expected 2 rounds of the third build"
grep -q "bad round" <<<"$out" && fail "the failing build ran a round"
row="$(grep '^8x16 *line-y-sync-z' <<<"$out")" || fail "no table row"
[ "$(grep -o '319.5 (327.0)' <<<"$row" | wc -l)" = 2 ] || fail "expected the row's rate in 2 columns: $row"
[[ "$row" =~ 319\.5.*330\.0.*319\.5.*330\.0 ]] || fail "expected columns good/1 fast/1 good/2 fast/2: $row"
grep -q 111.1 <<<"$out" && fail "the failing build's rate reached the table"
grep -q "^fast: best 8x16 line-y-sync-z/1 330.0 G samples/s = 86.4% of round 1's sweep" <<<"$out" ||
  fail "no best line for the third build (330/382 = 86.4%)"
[ "$(ls "$tmp/out")" = compare-logs.tgz ] || fail "expected only compare-logs.tgz in OUT, got: $(ls "$tmp/out")"
# (listed first: grep -q on tar's pipe could end tar with SIGPIPE, which pipefail would count as a failure)
listing="$(tar -tzf "$tmp/out/compare-logs.tgz")"
grep -q 'quick-fast-2.json' <<<"$listing" || fail "compare-logs.tgz lacks quick-fast-2.json: $listing"
# A budget under 20 s leaves no step its time: nothing is tested or timed, and it says so.
out="$(COMPARE_BUDGET_S=10 OUT="$tmp/out2" bash "$src/gpu/device-compare.sh" "$tmp/good" 2>/dev/null)" && rc=0 || rc=$?
[ "$rc" = 1 ] && grep -q "good: gpu tests skipped (COMPARE_BUDGET_S spent), not timed" <<<"$out" ||
  fail "a 10 s budget: expected the tests skipped and exit 1, got rc=$rc"
usage_error() {  # WANT, then the environment and arguments of a run that must print one line with WANT and exit 2
  local want="$1" rc=0 err
  shift
  err="$(env "$@" 2>&1 >/dev/null)" || rc=$?
  [ "$rc" = 2 ] && [ "$(wc -l <<<"$err")" = 1 ] && grep -qF "$want" <<<"$err" ||
    fail "expected one line with \"$want\" and exit 2, got rc=$rc: $err"
}
usage_error "'$tmp/missing' is not a folder" bash "$src/gpu/device-compare.sh" "$tmp/good" "$tmp/missing"
usage_error "COMPARE_BUDGET_S='ten': expected whole seconds" COMPARE_BUDGET_S=ten OUT="$tmp/out3" \
  bash "$src/gpu/device-compare.sh" "$tmp/good"
echo "device-compare smoke: ok"
