#!/usr/bin/env bash
# gpu/device-run.sh, which runs on the GPU machine, with stand-ins for the prebuilt binaries (gzipped, as
# gpu/device-prepare.sh packs them): without RAY_ORDER the capture takes the order and unroll that rendered the
# benchmark's bricked frame fastest; BUDGET caps a capture's --time-limit by what is left of the call; RESUME joins a
# trace's parts and passes them to --resume (or the capture an earlier call on the warm machine kept, where larger);
# a second call with SPEED=0 reuses the first call's kernel and order;
# every capture is described by trace-stats.
# Usage: device_run_smoke.sh SOURCE_DIR PYTHON3
set -euo pipefail
src="$1"
py="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
export DEVICE_RUN_STATE="$tmp/state"
mkdir -p "$DEVICE_RUN_STATE"
mkdir -p "$tmp/work/gpu" "$tmp/work/.prebuilt" "$tmp/bin"
cp "$src/gpu/device-run.sh" "$tmp/work/gpu/"
# python3 for the script's JSON reading: the one the build found.
ln -s "$py" "$tmp/bin/python3"
printf '#!/bin/sh\necho "[  PASSED  ] 1 test."\n' > "$tmp/work/.prebuilt/brickyard_gpu_tests"
cat > "$tmp/work/.prebuilt/brickyard_gpu_speed" <<'SH'
#!/bin/sh
echo '{"trace_shape":"16x8","trace_unroll":4,"bricked_ert_orders":[{"order":"tiles","unroll":4,"ms":4.10},{"order":"tiles-sync-z","unroll":8,"ms":3.70},{"order":"line-x","unroll":2,"ms":5.0}]}'
SH
# brickyard: logs its arguments, keeps what it was given to resume from, and a trace writes its --out.
cat > "$tmp/work/.prebuilt/brickyard" <<SH
#!/bin/sh
echo "\$*" >> "$tmp/calls.log"
out=""; prev=""
for a in "\$@"; do
  [ "\$prev" = --out ] && out="\$a"
  [ "\$prev" = --resume ] && cat "\$a" > "$tmp/resumed"
  prev="\$a"
done
[ -n "\$out" ] && echo captured > "\$out"
exit 0
SH
chmod +x "$tmp/work/.prebuilt"/*
gzip "$tmp/work/.prebuilt"/*
fail() { echo "FAIL: $1"; cat "$tmp/calls.log" 2>/dev/null; exit 1; }
run() { (cd "$tmp/work" && env PATH="$tmp/bin:$PATH" OUT="$tmp/out" "$@" bash gpu/device-run.sh 40 0 0 > "$tmp/log" 2>&1); }
rm -rf "$tmp/out"; mkdir -p "$tmp/out"
run IMAGE=2048 BRICKS=352 BUDGET=100 || fail "first call failed: $(cat "$tmp/log")"
trace="$(grep '^trace ' "$tmp/calls.log")" || fail "no trace call"
[[ "$trace" == *"--ray-order tiles-sync-z"* ]] || fail "expected the fastest order tiles-sync-z: $trace"
[[ "$trace" == *"--unroll 8 "* && "$trace" == *"--kernel-shape 16x8 "* ]] || fail "expected unroll 8, shape 16x8: $trace"
[[ "$trace" == *"--image 2048 "* && "$trace" == *"--out $tmp/out/trace-352-2048.bytrace"* ]] || fail "image: $trace"
limit="$(sed -n 's/.*--time-limit \([0-9]*\).*/\1/p' <<<"$trace")"
[ "$limit" -gt 0 ] && [ "$limit" -le 70 ] || fail "BUDGET=100 must cap the limit at 100 - 30 s or less, got $limit"
[[ "$trace" == *"--resume"* ]] && fail "no RESUME given, yet --resume: $trace"
grep -q "^trace-stats --trace $tmp/out/trace-352-2048.bytrace" "$tmp/calls.log" || fail "no trace-stats of the capture"
# A second call, resuming from parts as a call brings back a large trace, with SPEED=0 on the same machine.
mkdir -p "$tmp/work/resume"
printf 'ab' > "$tmp/work/resume/trace-352-2048.bytrace.part00"
printf 'cd' > "$tmp/work/resume/trace-352-2048.bytrace.part01"
rm "$DEVICE_RUN_STATE/trace-352-2048.kept.bytrace" || fail "the first call kept no copy of its capture"  # only the parts
: > "$tmp/calls.log"
rm -rf "$tmp/out"; mkdir -p "$tmp/out"
run SPEED=0 IMAGE=2048 BRICKS=352 RESUME=resume || fail "second call failed: $(cat "$tmp/log")"
trace="$(grep '^trace ' "$tmp/calls.log")" || fail "no trace call in the second run"
[[ "$trace" == *"--ray-order tiles-sync-z"* && "$trace" == *"--unroll 8 "* ]] || fail "SPEED=0 lost the order: $trace"
[[ "$trace" == *"--resume $DEVICE_RUN_STATE/trace-352-2048.resume.bytrace"* ]] || fail "expected --resume of the joined parts: $trace"
[ "$(cat "$tmp/resumed" 2>/dev/null)" = abcd ] || fail "the parts were not joined in order before the capture"
# A third call on the same (warm) machine with nothing carried: it resumes from the capture the second call kept.
mkdir -p "$tmp/work/empty"; : > "$tmp/calls.log"; rm -f "$tmp/resumed"
rm -rf "$tmp/out"; mkdir -p "$tmp/out"
run SPEED=0 IMAGE=2048 BRICKS=352 RESUME=empty || fail "warm call without frames carried failed: $(cat "$tmp/log")"
[[ "$(grep '^trace ' "$tmp/calls.log")" == *"--resume $DEVICE_RUN_STATE/trace-352-2048.resume.bytrace"* ]] ||
  fail "expected --resume of the kept capture: $(cat "$tmp/calls.log")"
[ "$(cat "$tmp/resumed" 2>/dev/null)" = captured ] || fail "did not resume from the capture the last call kept"
grep -q 'resuming trace-352-2048 from the capture an earlier call kept on this machine' "$tmp/log" || fail "not said"
# Carried frames that outnumber the kept ones win.
printf 'a much longer capture' > "$tmp/work/resume/trace-352-2048.bytrace"; rm "$tmp/work/resume/"*.part*
: > "$tmp/calls.log"; rm -f "$tmp/resumed"
run SPEED=0 IMAGE=2048 BRICKS=352 RESUME=resume || fail "call with more frames carried failed"
[ "$(cat "$tmp/resumed" 2>/dev/null)" = "a much longer capture" ] || fail "did not resume from the larger carried file"
rm -f "$DEVICE_RUN_STATE"/*.kept.bytrace  # a fresh machine from here on
# RAY_ORDER and UNROLL given: taken as they are.
: > "$tmp/calls.log"; rm -f "$DEVICE_RUN_STATE/brickyard-kernel"
run RAY_ORDER=tiles UNROLL=2 BRICKS=256 || fail "third call failed"
trace="$(grep '^trace ' "$tmp/calls.log")"
[[ "$trace" == *"--ray-order tiles "* && "$trace" == *"--unroll 2 "* && "$trace" == *"--brick-size 256 "* ]] ||
  fail "RAY_ORDER=tiles UNROLL=2: $trace"
# A SHAPE other than the benchmark's: the fastest order, but not the unroll measured at the benchmark's shape.
: > "$tmp/calls.log"; rm -f "$DEVICE_RUN_STATE/brickyard-kernel"
run SHAPE=8x16 BRICKS=352 || fail "fourth call failed"
trace="$(grep '^trace ' "$tmp/calls.log")"
[[ "$trace" == *"--ray-order tiles-sync-z"* && "$trace" == *"--unroll 8 "* && "$trace" == *"--kernel-shape 8x16 "* ]] ||
  fail "SHAPE=8x16: expected tiles-sync-z at the default unroll 8: $trace"
# A resume file a cut-off call left behind is not resumed from when RESUME does not name that trace.
rm -f "$DEVICE_RUN_STATE"/*.kept.bytrace
echo stale > "$DEVICE_RUN_STATE/trace-352.resume.bytrace"
: > "$tmp/calls.log"
run SPEED=0 BRICKS=352 RESUME=resume || fail "fifth call failed"
[[ "$(grep '^trace ' "$tmp/calls.log")" == *"--resume"* ]] && fail "resumed from a stale file"
# Not whole seconds: one line, exit 2.
err="$(cd "$tmp/work" && BUDGET=ten OUT="$tmp/out" bash gpu/device-run.sh 2>&1 >/dev/null)" && rc=0 || rc=$?
[ "$rc" = 2 ] && [ "$(wc -l <<<"$err")" = 1 ] || fail "BUDGET=ten: expected one line and exit 2, got $rc: $err"
echo "device-run smoke: ok"
