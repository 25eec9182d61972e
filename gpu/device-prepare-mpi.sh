#!/usr/bin/env bash
# Makes a folder to carry to the GPU machine, whose image has CUDA but no Open MPI, for `brickyard render` there
# (gpu/README.md, "Running it on a GPU machine"): brickyard-mpi.gz, brickyard built here for sm_90 with MPI and
# without SimGrid (libstdc++, the CUDA runtime and Boost.Program_options linked in, Open MPI's libmpi not), and
# openmpi.tgz, this machine's Open MPI with every library it loads that glibc does not provide, as a tree that
# gpu/device-render.sh unpacks and relocates there. On the device, from the checkout:
#   PREBUILT=DEST bash gpu/device-render.sh
# usage: bash gpu/device-prepare-mpi.sh DEST [BUILD_DIR]   (DEST: e.g. .gpumpi, ignored by git; BUILD_DIR: build-mpi)
set -euo pipefail
cd "$(dirname "$0")/.."
dest="${1:?usage: bash gpu/device-prepare-mpi.sh DEST [BUILD_DIR]}"
build="${2:-build-mpi}"
mkdir -p "$dest"
command -v mpicxx > /dev/null || { echo "device-prepare-mpi: no mpicxx: install libopenmpi-dev openmpi-bin" >&2; exit 2; }
cmake -S . -B "$build" -DBRICKYARD_CUDA=ON -DCMAKE_CUDA_ARCHITECTURES=90 -DBRICKYARD_SIMGRID=OFF \
  -DBRICKYARD_TESTS=OFF -DBRICKYARD_BENCH=OFF -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$build" -j2 --target brickyard > /dev/null
b="$PWD/$build"
# Linked here with only libmpi left dynamic: the carried Open MPI provides it there.
# shellcheck disable=SC2046  # mpicxx's link flags are words
c++ -O2 "$b/experiments/CMakeFiles/brickyard.dir/main.cpp.o" "$b/experiments/libbrickyard_experiments.a" \
  "$b/sim/libbrickyard_sim.a" "$b/gpu/libbrickyard_gpu.a" "$b/core/libbrickyard_core.a" \
  /usr/lib/x86_64-linux-gnu/libboost_program_options.a $(mpicxx --showme:link) \
  -static-libstdc++ -static-libgcc -L/usr/local/cuda/targets/x86_64-linux/lib -lcudart_static -lrt -lpthread -ldl \
  -o "$dest/brickyard-mpi"
gzip -f "$dest/brickyard-mpi"

# Open MPI's runtime: its packages' files plus, for every ELF file among them, the libraries ldd resolves, minus
# glibc's (the GPU machine's own glibc is newer, and what was linked against an older one runs on it).
list="$(mktemp)"; trap 'rm -f "$list"' EXIT
for p in openmpi-bin openmpi-common libopenmpi3 libpmix2; do
  dpkg -L "$p" | while read -r f; do
    case "$f" in */share/doc/*|*/share/man/*|*/lintian/*|*java*|*fort*|*usempi*|*mpifh*) continue ;; esac
    if [ -h "$f" ] || [ -f "$f" ]; then echo "$f"; fi
  done
done | sort -u > "$list"
glibc='^(libc|libm|libdl|libpthread|librt|libresolv|libutil|ld-linux-x86-64)\.so'
deps=$(while read -r f; do
  [ -h "$f" ] && continue
  head -c 4 "$f" | grep -q ELF || continue
  ldd "$f" 2>/dev/null | awk '/=> \// {print $3}'
done < "$list" | sort -u)
# On a merged-/usr system ldd names /lib/... for what lives in /usr/lib/...: one tree, under usr/.
usr=""; [ "$(readlink -f /lib)" = /usr/lib ] && usr=/usr
for l in $deps; do
  basename "$l" | grep -Eq "$glibc" && continue
  case "$l" in /usr/local/cuda*) continue ;; /lib/*) l="$usr$l" ;; esac
  echo "$l"; readlink -f "$l"
done | sort -u >> "$list"
# libstdc++ and libgcc_s: the GPU machine's own are newer.
grep -Ev '/lib(stdc\+\+|gcc_s)\.so' "$list" | sed 's|^/||' | sort -u | tar -C / -czf "$dest/openmpi.tgz" -T -
echo "Open MPI $(mpirun --version 2>/dev/null | head -1 | awk '{print $NF}'): $(du -h "$dest/openmpi.tgz" | cut -f1) packed"
du -sh "$dest"
