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
[ ${#bins[@]} = 0 ] && bins=(.prebuilt/brickyard_gpu_speed)
ncu=$(command -v ncu || ls /usr/local/cuda/bin/ncu /opt/nvidia/nsight-compute/*/ncu 2>/dev/null | head -1)
[ -n "$ncu" ] || { echo "no ncu on this machine"; exit 0; }
# The first launch of each: the sweep with z at voxel centres, and the render of the oblique whole-volume view.
kernels=("sweep_kernel" "job_kernel<0, 4, 8, 16, false>" "job_kernel<0, 1, 32, 8, false>")
for b in "${bins[@]}"; do
  for k in "${kernels[@]}"; do
    name="ncu-$(basename "$b")-$(echo "$k" | tr -c 'a-z0-9\n' '_' | sed 's/_*$//')"
    "$ncu" --clock-control none --kernel-name-base demangled -k "regex:$k" -c 1 \
      --section SpeedOfLight --section MemoryWorkloadAnalysis --section MemoryWorkloadAnalysis_Tables \
      --section Occupancy --section WarpStateStats --section SchedulerStats --section LaunchStats \
      --csv --page raw "$b" --repeats 1 > "$top/prof/$name.csv" 2> "$top/prof/$name.err" \
      || { echo "ncu failed on $k:"; tail -5 "$top/prof/$name.err"; }
  done
done
python3 - "$top/prof" <<'PY'
import csv, glob, os, sys
keys = ["gpu__time_duration.sum", "launch__registers_per_thread", "sm__warps_active.avg.pct_of_peak_sustained_active",
        "sm__throughput.avg.pct_of_peak_sustained_elapsed", "l1tex__throughput.avg.pct_of_peak_sustained_active",
        "lts__throughput.avg.pct_of_peak_sustained_elapsed", "dram__throughput.avg.pct_of_peak_sustained_elapsed",
        "l1tex__t_sector_hit_rate.pct", "lts__t_sector_hit_rate.pct", "smsp__issue_active.avg.pct_of_peak_sustained_active"]
for f in sorted(glob.glob(os.path.join(sys.argv[1], "ncu-*.csv"))):
    rows = [r for r in csv.reader(open(f)) if r]
    head = next((i for i, r in enumerate(rows) if "Kernel Name" in r), None)
    if head is None or head + 2 >= len(rows):
        print(os.path.basename(f), ": no data"); continue
    names, units, vals = rows[head], rows[head + 1], rows[head + 2]
    m = dict(zip(names, zip(vals, units)))
    print("==", os.path.basename(f)[4:-4])
    for k in keys:
        if k in m: print(f"  {k:58s} {m[k][0]:>14s} {m[k][1]}")
    stalls = sorted(((float(v[0].replace(',', '')), n) for n, v in m.items()
                     if "issue_stalled" in n and n.endswith(".ratio") and v[0].replace(',', '').replace('.', '').isdigit()),
                    reverse=True)[:6]
    for v, n in stalls: print(f"  {n:58s} {v:14.1f}")
PY
tar -czf "$top/profile.tgz" -C "$top" prof && rm -rf "$top/prof"
