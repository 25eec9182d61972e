#!/usr/bin/env bash
# Counts, on this machine (nvcc, no GPU), the PTX instructions per sample in the march loop where a ray takes most
# of its samples (the unrolled run of march() where a kernel has one, else the synchronised steps; -lineinfo tells
# them apart), for a few job kernels and builds that differ by preprocessor options, so that an experiment's saving
# is known before it is timed. PTX is not what the GPU runs (ptxas still schedules, drops moves and fuses
# compares), so these are indications, not counts of SASS. Beside them, each kernel's registers from ptxas. Usage:
#   bash gpu/ptx-loop.sh [NAME=-DOPTION[,-DOPTION…] ...]
# default: main= fma=-DBRICKYARD_FMA lane=-DBRICKYARD_SYNC_LANE_EXIT fmalane=-DBRICKYARD_FMA,-DBRICKYARD_SYNC_LANE_EXIT
# (nvcc sees only the options named here: main= is the vote, while the CMake build has BRICKYARD_SYNC_LANE_EXIT on
# by default since 2026-12-19, so its kernels are those of lane=.)
# NVCC: the nvcc to compile with (default nvcc on PATH); PYTHON: the python3 to count with (default python3).
set -euo pipefail
cd "$(dirname "$0")/.."
nvcc="${NVCC:-nvcc}"
command -v "$nvcc" >/dev/null || { echo "ptx-loop: no nvcc ('$nvcc'; set NVCC)" >&2; exit 2; }
specs=("$@")
[ ${#specs[@]} = 0 ] && specs=(main= fma=-DBRICKYARD_FMA lane=-DBRICKYARD_SYNC_LANE_EXIT
                               fmalane=-DBRICKYARD_FMA,-DBRICKYARD_SYNC_LANE_EXIT)
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
names=()
for spec in "${specs[@]}"; do
  name="${spec%%=*}"
  if [ "$name" = "$spec" ] || [ -z "$name" ]; then
    echo "ptx-loop: '$spec': expected NAME=[-DOPTION,…]" >&2
    exit 2
  fi
  IFS=',' read -r -a defs <<< "${spec#*=}"
  # gpu/CMakeLists.txt's flags (-fmad=false above all; -lineinfo tells the loops apart, below): the PTX to count,
  # and beside it ptxas's report of each kernel's registers (sm_90).
  flags=(-O3 -DNDEBUG --expt-relaxed-constexpr -fmad=false -lineinfo -std=c++20 -I. -DBRICKYARD_HAVE_CUDA=1 "${defs[@]}")
  "$nvcc" "${flags[@]}" -arch=compute_90 -ptx gpu/raycaster.cu -o "$tmp/$name.ptx" &
  "$nvcc" "${flags[@]}" -arch=sm_90 -cubin -Xptxas -v gpu/raycaster.cu -o "$tmp/$name.cubin" 2> "$tmp/$name.ptxas" &
  wait -n && wait -n || { echo "ptx-loop: nvcc failed for '$spec'" >&2; cat "$tmp/$name.ptxas" >&2; exit 1; }
  names+=("$name")
done
"${PYTHON:-python3}" - "$tmp" "${names[@]}" <<'PY'
import re, sys
top, names = sys.argv[1], sys.argv[2:]
# Kernel template arguments (gpu/raycaster.cu): line_kernel<Mode, Unroll, Sync>, job_kernel<Mode, Unroll, BX, BY,
# Morton, Sync>; Mode 0 render, 1 fetch-only; Sync 0 none, 1 synchronised, 2 tracked.
kernels = [("line-sync /1 render", "line_kernelILi0ELi1ELi1E"), ("line-sync /1 fetch", "line_kernelILi1ELi1ELi1E"),
           ("line-sync /4 render", "line_kernelILi0ELi4ELi1E"), ("line-sync /4 fetch", "line_kernelILi1ELi4ELi1E"),
           ("tiles 8x16 /1 render", "job_kernelILi0ELi1ELi8ELi16ELb0ELi0E"),
           ("tiles 8x16 /4 render", "job_kernelILi0ELi4ELi8ELi16ELb0ELi0E"),
           ("tiles-sync 8x16 /1 render", "job_kernelILi0ELi1ELi8ELi16ELb0ELi1E")]

# Which source loop a texture fetch comes from: the line of its fetch() call in gpu/raycaster.cu, found in the
# .loc directives (-lineinfo) before it. "run": the unrolled loops of march() and march_fetch_only(), where a ray
# takes most of its samples; "slots": march_slots(), the synchronised and tracked orders' steps; "tail": the
# samples after the last whole unroll.
src = open("gpu/raycaster.cu").read().split("\n")
sites = {}
for no, line in enumerate(src, 1):
    if "fetch(p, d, k" in line:
        sites[no] = "slots" if "i >= lo" in line else ("run" if "k + i" in line else "tail")

def site_of(lines, t, file_no):
    for l in reversed(lines[max(0, t - 80):t]):
        if l.startswith(".loc"):
            for f, no in re.findall(r"(?:\.loc|inlined_at)\s+(\d+)\s+(\d+)", l):
                if f == file_no and int(no) in sites:
                    return sites[int(no)]
    return None

def per_sample(ptx, key):
    """Instructions per texture fetch of the innermost loop (label … backward branch to it) a ray spends most of
    its samples in: the unrolled run of march() where the kernel has one, else the synchronised steps."""
    m = re.search(r"\.entry (_Z\w*" + key + r"\w*)\(", ptx)
    f = re.search(r'\.file\s+(\d+)\s+"[^"]*gpu/raycaster\.cu"', ptx)
    if not m or not f:
        return None
    start = m.start()
    lines = [l.strip() for l in ptx[start:ptx.index("\n}\n", start)].split("\n")]
    labels = {l[:-1]: k for k, l in enumerate(lines) if re.fullmatch(r"\$L__BB\d+_\d+:", l)}
    loops = []
    for k, l in enumerate(lines):
        b = re.search(r"\bbra(?:\.uni)?\s+(\$L__BB\d+_\d+);", l)
        if b and labels.get(b.group(1), k) < k:
            loops.append((labels[b.group(1)], k))
    best = {}
    for s, e in loops:
        if any(s < s2 and e2 < e for s2, e2 in loops):
            continue  # not innermost
        tex = [t for t in range(s, e) if lines[t].startswith("tex.")]
        kinds = {site_of(lines, t, f.group(1)) for t in tex}
        if len(kinds) != 1 or None in kinds:
            continue
        body = [l for l in lines[s:e + 1] if l and not l.startswith(("$L", "//", "{", "}", ".reg", ".pragma", ".loc"))]
        kind = kinds.pop()
        r = (len(body), len(tex))
        if kind not in best or r[1] > best[kind][1]:
            best[kind] = r
    return best.get("run") or best.get("slots")

def registers(report, key):
    lines = report.split("\n")
    for i, l in enumerate(lines):
        if "Compiling entry function" in l and re.search(r"_Z\w*" + key + r"\w*'", l):
            for l2 in lines[i + 1:i + 6]:
                r = re.search(r"Used (\d+) registers", l2)
                if r:
                    return int(r.group(1))
    return None

ptx = {n: open(f"{top}/{n}.ptx").read() for n in names}
ptxas = {n: open(f"{top}/{n}.ptxas").read() for n in names}
print("PTX instructions per sample in the loop a ray takes most samples in (its instructions / its texture fetches)")
print(f"{'kernel':26}" + "".join(f"{n:>12}" for n in names))
for label, key in kernels:
    cells = []
    for n in names:
        r = per_sample(ptx[n], key)
        cells.append("—" if r is None else f"{r[0] / r[1]:.1f}")
    print(f"{label:26}" + "".join(f"{c:>12}" for c in cells))
print("registers per thread (ptxas, sm_90)")
for label, key in kernels:
    cells = [registers(ptxas[n], key) for n in names]
    print(f"{label:26}" + "".join(f"{'—' if c is None else c:>12}" for c in cells))
PY
