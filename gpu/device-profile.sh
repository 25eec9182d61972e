#!/usr/bin/env bash
# Runs on the GPU machine after gpu/device-prepare.sh (see data/README.md): profiles, with Nsight Compute, the pure
# sweep and the job kernels of the speed benchmark's whole-volume view, and prints a few of the counters that say
# what limits them. Usage, from the prepared folder:
#   bash gpu/device-profile.sh [SPEED_BINARY ...]
# The raw counters of each kernel go to ncu-*.csv in $OUT/profile.tgz.
set -uo pipefail
top="${OUT:-/tmp/brickyard-out}"
mkdir -p "$top/prof"
bins=("$@")
# device-prepare.sh gzips the binaries; device-run.sh unpacks them, and so does this when run alone.
[ -e .prebuilt/brickyard_gpu_speed.gz ] && gunzip -f .prebuilt/brickyard_gpu_speed.gz && chmod +x .prebuilt/brickyard_gpu_speed
[ ${#bins[@]} = 0 ] && bins=(.prebuilt/brickyard_gpu_speed)
ncu=$(command -v ncu || ls /usr/local/cuda/bin/ncu /opt/nvidia/nsight-compute/*/ncu 2>/dev/null | head -1)
[ -n "$ncu" ] || { echo "no ncu on this machine"; exit 0; }
# label, kernel-name regex, launches of it to skip (with --repeats 1: one counting launch, then per kernel shape and
# unroll a warm-up and a timed launch in fetch-only mode, then the same rendering; 8x16 is the first shape, 32x8 the
# eighth), so: the sweep with z at voxel centres, and the renders of the oblique whole-volume view by 8x16/4 and
# 32x8/1; after those 145 launches come the other views, each a counting launch and per shape a warm-up and a timed
# render at the best unroll: the views along x and along the diagonal by 32x8.
# (ncu names the anonymous namespace's templates its own way, so the job kernels are found by count.)
kernels=("sweep|sweep_kernel|0" "8x16-u4|job_kernel|11" "32x8-u1|job_kernel|115" "x-32x8|job_kernel|179"
         "diag-32x8|job_kernel|198")
# PROFILE_KERNELS="label|regex|skip ..." replaces that list, e.g. the line orders of the benchmark's "orders" section
# (the first launches of line_kernel):
# per order (line-x, line-x-sync-y, line-x-sync-z, line-y, …, line-z-sync-y, auto, then line-x-track-y,
# line-x-track-z, line-y-track-x, …, line-z-track-y, auto-track) and unroll (1, 2, 4) on the oblique view a warm-up
# and a timed render, then the same fetch-only, so order q (from 0) at unroll 1 is line_kernel launch 12·q
# (line-y-sync-z: q = 5; line-x-track-z: 11; line-y-track-z: 13).
# With PROFILE_NAME_BASE=demangled the regex sees template arguments, e.g. the synchronised tiles of the
# benchmark's "tiles_sync" section, whose last argument is 1 (render, unroll 1, 8x16 tiles; skip its warm-up):
#   PROFILE_NAME_BASE=demangled PROFILE_KERNELS="ts-8x16|job_kernel<0,.1,.8,.16,.false,.1>|1"
# (entries are split at spaces, so a . stands for each space of the name)
# PROFILE_ARGS: more arguments for the benchmark, e.g. --quick (its launches: the sweeps, a counting launch, then
# per order and unroll a warm-up and a timed render, then the same fetch-only; find those kernels by name).
[ -n "${PROFILE_KERNELS:-}" ] && read -r -a kernels <<< "$PROFILE_KERNELS"
read -r -a extra_args <<< "${PROFILE_ARGS:-}"
base=()
[ -n "${PROFILE_NAME_BASE:-}" ] && base=(--kernel-name-base "$PROFILE_NAME_BASE")
# Lanes at work (the python below prints them); should a driver's ncu not know these metrics, the kernel is profiled
# again without them.
lanes=(--metrics smsp__inst_executed.sum,smsp__thread_inst_executed.sum,smsp__thread_inst_executed_pred_on.sum)
for b in "${bins[@]}"; do
  for entry in "${kernels[@]}"; do
    IFS='|' read -r label k skip <<< "$entry"
    # The folder too, so that two builds' binaries of one name keep their own files.
    name="ncu-$(basename "$(dirname "$b")")_$(basename "$b")-$label"
    for try in 1 2; do
      more=()
      [ $try = 1 ] && more=("${lanes[@]}")
      "$ncu" --clock-control none "${base[@]}" -k "regex:$k" -s "$skip" -c 1 \
        --section SpeedOfLight --section MemoryWorkloadAnalysis --section MemoryWorkloadAnalysis_Tables \
        --section Occupancy --section WarpStateStats --section SchedulerStats --section LaunchStats "${more[@]}" \
        --csv --page raw --log-file "$top/prof/$name.log" \
        "$b" --repeats 1 "${extra_args[@]}" > "$top/prof/$name.out" 2> "$top/prof/$name.err" && break
      echo "ncu failed on $label (try $try):"; tail -5 "$top/prof/$name.err"
    done
    grep -a '^"' "$top/prof/$name.log" > "$top/prof/$name.csv" 2>/dev/null
  done
done
python3 - "$top/prof" <<'PY'
import csv, glob, os, sys
keys = ["gpu__time_duration.sum", "launch__registers_per_thread", "sm__warps_active.avg.pct_of_peak_sustained_active",
        "sm__throughput.avg.pct_of_peak_sustained_elapsed", "l1tex__throughput.avg.pct_of_peak_sustained_active",
        "lts__throughput.avg.pct_of_peak_sustained_elapsed", "dram__throughput.avg.pct_of_peak_sustained_elapsed",
        "l1tex__t_sector_hit_rate.pct", "lts__t_sector_hit_rate.pct", "smsp__issue_active.avg.pct_of_peak_sustained_active",
        "l1tex__data_pipe_tex_wavefronts.avg.pct_of_peak_sustained_elapsed",
        "l1tex__f_wavefronts.avg.pct_of_peak_sustained_elapsed", "smsp__inst_executed_op_texture.sum"]
for f in sorted(glob.glob(os.path.join(sys.argv[1], "ncu-*.csv"))):
    rows = [r for r in csv.reader(open(f)) if r]
    head = next((i for i, r in enumerate(rows) if "Kernel Name" in r), None)
    if head is None or head + 2 >= len(rows):
        print(os.path.basename(f), ": no data"); continue
    names, units, vals = rows[head], rows[head + 1], rows[head + 2]
    m = dict(zip(names, zip(vals, units)))
    # The block size says which kernel shape was caught (8x16: 128 threads, 32x8: 256).
    print("==", os.path.basename(f)[4:-4], m.get("Kernel Name", ("?",))[0][:90],
          "block", m.get("Block Size", ("?",))[0], "grid", m.get("Grid Size", ("?",))[0])
    for k in keys:
        if k in m: print(f"  {k:58s} {m[k][0]:>14s} {m[k][1]}")
    # Per warp-wide texture instruction: data-stage wavefronts (the sweep needs about 16, one per quad and bilinear
    # half) and sectors looked up.
    def num(k):
        return float(m[k][0].replace(',', '')) if k in m else float('nan')
    inst = num("smsp__inst_executed_op_texture.sum")
    if inst > 0:
        print(f"  per texture instruction: {num('l1tex__t_output_wavefronts_pipe_tex_mem_texture.sum') / inst:.2f} "
              f"wavefronts, {num('l1tex__t_sectors_pipe_tex_mem_texture.sum') / inst:.1f} sectors, "
              f"{num('l1tex__t_sectors_pipe_tex_mem_texture_lookup_miss.sum') / inst:.2f} missed")
    # Lanes at work: threads per warp instruction, active and not predicated off (32 at most). Idle lanes (rays
    # already done, or waiting for their plane) make each texture instruction do less for the same wavefronts.
    warp_inst = num("smsp__inst_executed.sum")
    if warp_inst > 0:
        print(f"  threads per instruction: {num('smsp__thread_inst_executed.sum') / warp_inst:.2f} active, "
              f"{num('smsp__thread_inst_executed_pred_on.sum') / warp_inst:.2f} not predicated off")
    # The texture pipe's traffic: requests, sectors and wavefronts (how many passes the texture stage needs).
    for n in sorted(m):
        if ("pipe_tex" in n or n.startswith("l1tex__f_") or "texin" in n) and n.endswith(".sum"):
            print(f"  {n:58s} {m[n][0]:>14s} {m[n][1]}")
    stalls = sorted(((float(v[0].replace(',', '')), n) for n, v in m.items()
                     if "issue_stalled" in n and n.endswith(".ratio") and v[0].replace(',', '').replace('.', '').isdigit()),
                    reverse=True)[:6]
    for v, n in stalls: print(f"  {n:58s} {v:14.1f}")
PY
tar -czf "$top/profile.tgz" -C "$top" prof && rm -rf "$top/prof"
