#!/usr/bin/env bash
# Runs brickyard render on the GPU machine (experiments/README.md, "How far the prediction is from the measured
# run"), from the checkout, with the binaries that gpu/device-prepare-mpi.sh put into PREBUILT (default .gpumpi):
# brickyard-mpi and Open MPI (openmpi.tgz; the GPU image has none). Usage:
#   bash gpu/device-render.sh [CPU_RANKS...]     (default CPU ranks: 2 4 8 16, those that fit a core each)
# 1. the GPU path's image: experiments/render-small.json on 1 and 2 GPU ranks, frame 7 against the one-process
#    `brickyard render-frame` on the GPU (at most one 8-bit step) and on the CPU reference (reported; 16 steps fail);
# 2. experiments/render-gpu.json (256^3 uint16, 64 bricks, 512^2) on 1, 2 and 4 ranks sharing the one GPU;
# 3. experiments/render-small.json on CPU_RANKS CPU ranks, a core each.
# Steps 2 and 3 print experiments/render-validation.sh's table (FRAMES frames, REPEATS runs a rank count).
# Environment: PREBUILT=.gpumpi FRAMES=64 REPEATS=3 BUDGET=S (skip what would start after S seconds; default 540);
# BACKEND=cpu renders steps 1 and 2 on the CPU reference too (the carried Open MPI checked on a machine without GPU).
# Results come back under $OUT: render-log.txt, and render-runs.tgz (every run's summary, frames.csv and PNGs).
set -uo pipefail
cd "$(dirname "$0")/.."
top="${OUT:-/tmp/brickyard-out}"
frames="${FRAMES:-64}" repeats="${REPEATS:-3}" budget="${BUDGET:-540}" backend="${BACKEND:-gpu}"
[[ "$backend" =~ ^(gpu|cpu)$ ]] || { echo "device-render.sh: BACKEND=$backend: expected gpu or cpu" >&2; exit 2; }
for v in "$frames" "$repeats" "$budget"; do
  [[ "$v" =~ ^[1-9][0-9]*$ ]] || { echo "device-render.sh: '$v': expected a positive integer (FRAMES, REPEATS, BUDGET)" >&2; exit 2; }
done
cpu_ranks=("$@"); [ ${#cpu_ranks[@]} -gt 0 ] || cpu_ranks=(2 4 8 16)
for n in "${cpu_ranks[@]}"; do
  [[ "$n" =~ ^[1-9][0-9]*$ ]] || { echo "device-render.sh: '$n': expected a rank count" >&2; exit 2; }
done
prebuilt="${PREBUILT:-.gpumpi}"
[ -s "$prebuilt/brickyard-mpi.gz" ] && [ -s "$prebuilt/openmpi.tgz" ] ||
  { echo "device-render.sh: $prebuilt: expected brickyard-mpi.gz and openmpi.tgz (gpu/device-prepare-mpi.sh $prebuilt, carried)" >&2; exit 2; }
mkdir -p "$top/runs"
exec > >(tee -a "$top/render-log.txt") 2>&1
t0=$(date +%s)
echo "== $(date -u +%FT%TZ) $(hostname), $(nproc) cores"
nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader || true

root="${OMPI_ROOT:-/tmp/brickyard-ompi}"
by="$root/bin/brickyard-mpi"
rm -rf "$root" && mkdir -p "$root/bin" && tar -xzf "$prebuilt/openmpi.tgz" -C "$root" && zcat "$prebuilt/brickyard-mpi.gz" > "$by" &&
  chmod +x "$by" || { echo "device-render.sh: $prebuilt: could not unpack into $root" >&2; exit 2; }
lib="$root/usr/lib/x86_64-linux-gnu"
# Open MPI and PMIx found where they were unpacked, not where Debian installed them.
export OPAL_PREFIX="$root/usr" OPAL_SYSCONFDIR="$root/etc/openmpi" PMIX_PREFIX="$lib/pmix2"
export PMIX_PKGLIBDIR="$lib/pmix2/lib/pmix" PMIX_PKGDATADIR="$lib/pmix2/share/pmix"
export OPAL_LIBDIR="$lib" OPAL_PKGLIBDIR="$lib/openmpi/lib/openmpi3" OPAL_PKGDATADIR="$root/usr/share/openmpi"
export PATH="$root/usr/bin:$PATH" LD_LIBRARY_PATH="$lib:$lib/pmix2/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self,vader,tcp OMPI_MCA_pml=ob1
# One node: no ssh needed (the GPU image may have none).
export OMPI_MCA_plm=isolated
export MPIRUN="$root/usr/bin/orterun"  # Debian's mpirun is a link through /etc/alternatives
"$MPIRUN" --version 2>&1 | head -1
left() { echo $(( budget - ($(date +%s) - t0) )); }
py=/usr/bin/python3; [ -x "$py" ] || py=python3
status=0

# 1. The GPU path's image against the one-process renders of the same frame, on the GPU and on the CPU reference.
refs=("$backend"); [ "$backend" = cpu ] || refs+=(cpu)
for b in "${refs[@]}"; do
  "$by" render-frame --volume 96 --voxel-type float32 --source shells --volume-seed 1 --brick-size 32 --image 96 \
    --fov 30 --step 1 --tf ct --ert 1 --backend "$b" --seed 1 --candidates 5 --max-distance 1 --max-step 0.03 \
    --frame 7 --out "$top/runs/ref-$b.png" 2> "$top/runs/ref-$b.err" || { echo "render-frame --backend $b failed:"; head -2 "$top/runs/ref-$b.err"; status=1; }
done
for n in 1 2; do
  # 5 MiB devices: one holds all 27 bricks.
  "$MPIRUN" -np "$n" "$by" render experiments/render-small.json --set cluster.devices="$n" --set cluster.memory_mib=5 \
    --set render.backend="$backend" \
    --out "$top/runs/small-$n" --force --json > "$top/runs/small-$n.json" 2> "$top/runs/small-$n.err" ||
    { echo "${backend^^} render on $n ranks failed:"; head -3 "$top/runs/small-$n.err"; status=1; continue; }
  png="$top/runs/small-$n/frame-00007.png"
  "$py" - "$png" "$top/runs" "$top/runs/small-$n.json" "$n" "$backend" "${refs[@]}" <<'PY' || status=1
import json, os, sys
sys.path.insert(0, "gpu")
from png_diff import PngError, compare  # gpu/png_diff.py
png, runs, summary, n, backend, refs = *sys.argv[1:6], sys.argv[6:]
ran_on = json.load(open(summary))["points"][0]["render"]["backend"]  # "cpu", or "gpu: NAME (GPU i of n)"
ok = ran_on.split(":")[0] == backend
print(f"{backend.upper()} render, {n} rank(s): ran on {ran_on}")
# Against the one-process render on the same backend: the same samples, so at most one 8-bit step (as the CPU
# test asks); on the GPU against the CPU reference too: the texture unit's 8-bit interpolation weights, reported,
# and a gross mismatch fails.
for ref in refs:
    bound = 1 if ref == backend else 16
    path = os.path.join(runs, f"ref-{ref}.png")
    if not os.path.exists(path):
        continue
    try:
        d = compare(png, path)
    except PngError as e:
        print(f"{backend.upper()} render, {n} rank(s): {e}")
        ok = False
        continue
    good = d["largest"] <= bound and d["a_sum"] > 1000
    ok = ok and good
    print(f"{backend.upper()} render, {n} rank(s): frame 7 against render-frame --backend {ref}: largest difference "
          f"{d['largest']} of 255 (bound {bound}), mean {d['mean']:.3f} ({'ok' if good else 'WRONG'})")
sys.exit(0 if ok else 1)
PY
done

# 2. and 3. Measured against predicted.
validate() {  # NAME TITLE ARGS...
  local name="$1" title="$2"; shift 2
  echo "== $title ($(left) s left)"
  BRICKYARD_VALIDATION_DIR="$top/runs/$name" \
    bash experiments/render-validation.sh --brickyard "$by" --frames "$frames" --repeats "$repeats" "$@" || status=1
}
gpu_ranks=(1 2 4)
title="GPU ranks sharing the one GPU, render-gpu.json"; [ "$backend" = cpu ] && title="CPU ranks, render-gpu.json"
[ "$(left)" -gt 60 ] && validate gpu "$title" --file experiments/render-gpu.json \
  --set render.backend="$backend" "${gpu_ranks[@]}"
cores=$(nproc)
fit=(); for n in "${cpu_ranks[@]}"; do [ "$n" -le "$cores" ] && fit+=("$n"); done
[ ${#fit[@]} -lt ${#cpu_ranks[@]} ] && echo "CPU ranks above the machine's $cores cores skipped"
[ ${#fit[@]} -gt 0 ] && [ "$(left)" -gt 30 ] && validate cpu "CPU ranks, a core each, render-small.json" --set render.backend=cpu "${fit[@]}"
[ "$(left)" -le 30 ] && echo "budget spent: later steps skipped"

tar -czf "$top/render-runs.tgz" -C "$top" runs && rm -rf "$top/runs"
echo "== done in $(( $(date +%s) - t0 )) s, status $status"
exit "$status"
