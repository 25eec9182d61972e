#!/usr/bin/env bash
# gpu/device-render.sh, which runs brickyard render on the GPU machine with a carried Open MPI, here with this build's
# brickyard and a stand-in for the carried Open MPI (its orterun starts this machine's mpiexec): the CPU ranks' table
# comes out for the rank counts that fit the cores and says which it skipped; without a GPU the GPU steps fail
# with brickyard's line and the exit status says so; the log and every run's files come back under $OUT; with
# BACKEND=cpu every step runs, image check included.
# Usage: device_render_smoke.sh SOURCE_DIR MPIEXEC BRICKYARD
set -uo pipefail
src="$1" mpiexec="$2" by="$3"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $1"; cat "$tmp/log"; exit 1; }
mkdir -p "$tmp/work/gpu" "$tmp/work/experiments" "$tmp/work/.gpumpi" "$tmp/ompi/usr/bin"
cp "$src/gpu/device-render.sh" "$src/gpu/png_diff.py" "$tmp/work/gpu/"
cp "$src/experiments/render-validation.sh" "$src/experiments/render-small.json" "$src/experiments/render-gpu.json" \
  "$tmp/work/experiments/"
# render-gpu.json at an eighth of its voxels and a sixteenth of its pixels (64 bricks still): seconds on the CPU here.
sed -i 's/"volume": 256, "voxel_bytes": 2, "brick_size": 64, "image": \[512, 512\]/"volume": 128, "voxel_bytes": 2, "brick_size": 32, "image": [128, 128]/' \
  "$tmp/work/experiments/render-gpu.json"
grep -q '"volume": 128, .*"image": \[128, 128\]' "$tmp/work/experiments/render-gpu.json" ||
  { echo "FAIL: render-gpu.json's scene not as this test expects"; exit 1; }
gzip -c "$by" > "$tmp/work/.gpumpi/brickyard-mpi.gz"
# The stand-in orterun drops the carried tree's relocation variables, which would mislead this machine's Open MPI.
cat > "$tmp/ompi/usr/bin/orterun" <<SH
#!/bin/sh
unset OPAL_PREFIX OPAL_SYSCONFDIR OPAL_LIBDIR OPAL_PKGLIBDIR OPAL_PKGDATADIR PMIX_PREFIX PMIX_PKGLIBDIR PMIX_PKGDATADIR
exec "$mpiexec" "\$@"
SH
chmod +x "$tmp/ompi/usr/bin/orterun"
tar -czf "$tmp/work/.gpumpi/openmpi.tgz" -C "$tmp/ompi" usr
too_many=$(( $(nproc) + 1 ))
(cd "$tmp/work" && OUT="$tmp/out" OMPI_ROOT="$tmp/root" FRAMES=8 REPEATS=1 bash gpu/device-render.sh 2 "$too_many" \
  > "$tmp/log" 2>&1)
rc=$?
grep -Eq '^\| 2 \| 8 \| [0-9.]+ ms \| [0-9.]+ ms \| [-+][0-9.]+% .*\| yes \|$' "$tmp/log" || fail "no CPU row for 2 ranks"
grep -q "CPU ranks above the machine's $(nproc) cores skipped" "$tmp/log" || fail "$too_many ranks not said to be skipped"
if grep -q 'expected a GPU on rank 0' "$tmp/log"; then
  [ "$rc" = 1 ] || fail "GPU steps failed but exit status $rc"
else
  grep -q 'GPU render, 1 rank(s): frame 7 against render-frame --backend gpu: .*(ok)' "$tmp/log" ||
    fail "neither a GPU image check nor brickyard's no-GPU line"
fi
[ -s "$tmp/out/render-log.txt" ] || fail "no render-log.txt under \$OUT"
listing="$(tar -tzf "$tmp/out/render-runs.tgz")" || fail "render-runs.tgz unreadable"
grep -qx 'runs/cpu/r2-1/frames.csv' <<<"$listing" || fail "render-runs.tgz lacks the 2-rank run: $listing"
[ ! -e "$tmp/out/runs" ] || fail "runs/ left beside its archive"
# BACKEND=cpu: every step on the CPU reference, so the image check and both tables run here too.
(cd "$tmp/work" && OUT="$tmp/out3" OMPI_ROOT="$tmp/root" FRAMES=8 REPEATS=1 BACKEND=cpu bash gpu/device-render.sh 2 \
  > "$tmp/log" 2>&1) || fail "BACKEND=cpu: exit status $?"
for n in 1 2; do
  grep -Eq "^CPU render, $n rank\(s\): frame 7 against render-frame --backend cpu: largest difference [01] of 255 .*\(ok\)$" \
    "$tmp/log" || fail "BACKEND=cpu: no image check for $n ranks"
done
rows="$(grep -c '^| [0-9]' "$tmp/log")"
[ "$rows" = 4 ] || fail "BACKEND=cpu: expected 4 table rows (render-gpu.json on 1, 2, 4 ranks; render-small.json on 2), got $rows"
# A wrong argument or no carried binaries: one line, exit 2, nothing run.
err="$(cd "$tmp/work" && OUT="$tmp/out2" bash gpu/device-render.sh two 2>&1)"; rc=$?
[ "$rc" = 2 ] && [ "$(wc -l <<<"$err")" = 1 ] || { echo "FAIL: rank 'two': expected one line and exit 2, got $rc: $err"; exit 1; }
err="$(cd "$tmp/work" && OUT="$tmp/out2" PREBUILT=nowhere bash gpu/device-render.sh 2>&1)"; rc=$?
[ "$rc" = 2 ] && [ "$(wc -l <<<"$err")" = 1 ] && grep -q 'gpu/device-prepare-mpi.sh nowhere' <<<"$err" ||
  { echo "FAIL: PREBUILT=nowhere: expected one line naming the fix and exit 2, got $rc: $err"; exit 1; }
[ ! -e "$tmp/out2" ] || { echo "FAIL: a refused call wrote under \$OUT"; exit 1; }
# gpu/png_diff.py, the image check: one JSON line for two frames of one size; one line and exit 2 for a file that is
# not such a PNG or frames of different sizes.
"$by" render-frame --volume 32 --brick-size 16 --image 40 --backend cpu --out "$tmp/a.png" 2>/dev/null &&
  "$by" render-frame --volume 32 --brick-size 16 --image 48 --backend cpu --out "$tmp/b.png" 2>/dev/null ||
  { echo "FAIL: render-frame for png_diff"; exit 1; }
d="$(python3 "$src/gpu/png_diff.py" "$tmp/a.png" "$tmp/a.png")" &&
  grep -Eq '^\{"width": 40, "height": 40, "largest": 0, "mean": 0.0, "a_sum": [1-9][0-9]*\}$' <<<"$d" ||
  { echo "FAIL: png_diff of a frame with itself: $d"; exit 1; }
echo "not a png" > "$tmp/x.png"
for pair in "$tmp/x.png $tmp/a.png" "$tmp/a.png $tmp/b.png" "$tmp/a.png $tmp/none.png"; do
  # shellcheck disable=SC2086  # the words are the arguments
  err="$(python3 "$src/gpu/png_diff.py" $pair 2>&1)"; rc=$?
  [ "$rc" = 2 ] && [ "$(wc -l <<<"$err")" = 1 ] && grep -q '^png_diff: ' <<<"$err" ||
    { echo "FAIL: png_diff $pair: expected one line and exit 2, got $rc: $err"; exit 1; }
done
echo "device-render smoke: ok"
