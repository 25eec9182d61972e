#!/usr/bin/env bash
# Counts, on this machine (nvcc, no GPU), the PTX instructions per sample in the innermost march loop of a few job
# kernels, for builds that differ by preprocessor options, so that an experiment's saving is known before it is
# timed. PTX is not what the GPU runs (ptxas still schedules, drops moves and fuses compares), so these are
# indications, not counts of SASS. Usage:
#   bash gpu/ptx-loop.sh [NAME=-DOPTION[,-DOPTION…] ...]
# default: main= fma=-DBRICKYARD_FMA lane=-DBRICKYARD_SYNC_LANE_EXIT fmalane=-DBRICKYARD_FMA,-DBRICKYARD_SYNC_LANE_EXIT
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
  # The flags of gpu/CMakeLists.txt that change the code (-fmad=false above all).
  "$nvcc" -O3 -DNDEBUG -arch=compute_90 -ptx --expt-relaxed-constexpr -fmad=false -std=c++20 -I. \
    -DBRICKYARD_HAVE_CUDA=1 "${defs[@]}" gpu/raycaster.cu -o "$tmp/$name.ptx"
  names+=("$name")
done
"${PYTHON:-python3}" - "$tmp" "${names[@]}" <<'PY'
import re, sys
from collections import Counter
top, names = sys.argv[1], sys.argv[2:]
# Kernel template arguments (gpu/raycaster.cu): line_kernel<Mode, Unroll, Sync>, job_kernel<Mode, Unroll, BX, BY,
# Morton, Sync>; Mode 0 render, 1 fetch-only; Sync 0 none, 1 synchronised, 2 tracked.
kernels = [("line-sync /1 render", "line_kernelILi0ELi1ELi1E"), ("line-sync /1 fetch", "line_kernelILi1ELi1ELi1E"),
           ("line-sync /4 render", "line_kernelILi0ELi4ELi1E"), ("line-sync /4 fetch", "line_kernelILi1ELi4ELi1E"),
           ("tiles 8x16 /1 render", "job_kernelILi0ELi1ELi8ELi16ELb0ELi0E"),
           ("tiles 8x16 /4 render", "job_kernelILi0ELi4ELi8ELi16ELb0ELi0E"),
           ("tiles-sync 8x16 /1 render", "job_kernelILi0ELi1ELi8ELi16ELb0ELi1E")]

def per_sample(ptx, key):
    """Instructions of the shortest loop (label … backward branch to it) that holds a tex.3d, over its tex count."""
    m = re.search(r"\.entry (_Z\w*" + key + r"\w*)\(", ptx)
    if not m:
        return None
    start = m.start()
    lines = [l.strip() for l in ptx[start:ptx.index("\n}\n", start)].split("\n")]
    labels = {l[:-1]: k for k, l in enumerate(lines) if re.fullmatch(r"\$L__BB\d+_\d+:", l)}
    tex = [k for k, l in enumerate(lines) if l.startswith("tex.")]
    best = None
    for k, l in enumerate(lines):
        b = re.search(r"\bbra(?:\.uni)?\s+(\$L__BB\d+_\d+);", l)
        if b and labels.get(b.group(1), k) < k:
            s = labels[b.group(1)]
            if any(s < t < k for t in tex) and (best is None or k - s < best[1] - best[0]):
                best = (s, k)
    if best is None:
        return None
    body = [l for l in lines[best[0]:best[1] + 1]
            if l and not l.startswith(("$L", "//", "{", "}", ".reg", ".pragma"))]
    return len(body), sum(1 for l in body if l.startswith("tex."))

ptx = {n: open(f"{top}/{n}.ptx").read() for n in names}
print("PTX instructions per sample in the innermost march loop (loop instructions / its texture fetches)")
print(f"{'kernel':26}" + "".join(f"{n:>12}" for n in names))
for label, key in kernels:
    cells = []
    for n in names:
        r = per_sample(ptx[n], key)
        cells.append("—" if r is None else f"{r[0] / r[1]:.1f}")
    print(f"{label:26}" + "".join(f"{c:>12}" for c in cells))
PY
