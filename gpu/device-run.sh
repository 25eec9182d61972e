#!/usr/bin/env bash
# Runs on the GPU machine (see data/README.md): builds with CUDA for Hopper, runs the GPU tests, the speed benchmark
# and trace captures, and copies results into $OUT. Usage:
#   bash gpu/device-run.sh [FRAMES] [LIMIT352] [LIMIT256]
# builds, runs the GPU tests and the speed benchmark, then captures the traces of 352^3 and 256^3 bricks along the
# first FRAMES frames (default 5000) of the camera path, each stopping after LIMIT seconds (default 150 and 200)
# with the frames done, so that everything fits one 10-minute call. Environment:
#   BRICKS="352 256"   the brick sizes to capture (e.g. BRICKS=256 for a second call; BRICKS= for none)
#   SPEED=0            skip the GPU tests and the speed benchmark
#   IMAGE=1024         the image size of the captures (N: N x N); a trace of another size is named trace-B-N.bytrace
#   RAY_ORDER=tiles    the ray order that captures (brickyard trace --ray-order). Default: with SPEED=1 the order
#                      that renders the bricked frame with early ray termination fastest in the benchmark
#                      (speed.json's bricked_ert_orders, at that order's fastest unroll unless UNROLL is given); with
#                      SPEED=0 an earlier call's choice on the same warm machine, else tiles-sync-z
#   BUDGET=S           end the whole script within about S seconds of its start: each capture stops early enough
#                      (its LIMIT at most), whatever the tests and the benchmark took
#   DEVICE_RUN_STATE=/tmp  where the kernel choice and joined resume files are kept between calls
#   RESUME=DIR         continue the captures whose first frames DIR holds (DIR/trace-B[-N].bytrace, as an earlier
#                      call brought back; parts .part00, .part01, ... are joined first) with brickyard trace --resume,
#                      or the capture an earlier call on the same warm machine kept in DEVICE_RUN_STATE where that
#                      holds more frames (DIR may then be empty)
#   SHAPE=8x16 UNROLL=4  the kernel that captures. Default: with SPEED=1 the benchmark's fastest on the bricked frame
#                      with early ray termination; with SPEED=0 the one an earlier call's benchmark on the same (warm)
#                      machine chose, else 8x16 and 8
set -uo pipefail
bricks="${BRICKS-352 256}"
run_speed="${SPEED:-1}"
image="${IMAGE:-1024}"
ray_order="${RAY_ORDER:-}"
resume="${RESUME:-}"

for v in "${BUDGET:-0}" "${1:-0}" "${2:-0}" "${3:-0}"; do
  [[ "$v" =~ ^[0-9]+$ ]] || { echo "device-run.sh: '$v': expected whole seconds or frames (BUDGET, FRAMES, LIMIT352, LIMIT256)" >&2; exit 2; }
done
frames="${1:-5000}"
limit352="${2:-150}"
limit256="${3:-200}"
top="${OUT:-/tmp/brickyard-out}"
state="${DEVICE_RUN_STATE:-/tmp}"  # what a later call on the same warm machine reads (the kernel chosen)
out="$top/aux"  # logs, packed into logs.tgz at the end (at most 8 files come back)
mkdir -p "$out"
log="$top/log.txt"
exec > >(tee -a "$log") 2>&1
echo "== $(date -u +%FT%TZ) $(hostname) frames=$frames"
nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.max.sm --format=csv,noheader || true
nvcc --version | tail -1
t0=$(date +%s)
tests=./build-gpu/tests/brickyard_gpu_tests speed=./build-gpu/brickyard_gpu_speed by=./build-gpu/brickyard
# Carried binaries may come gzipped (the copy to the GPU machine is limited to 64 MiB with the checkout).
for f in .prebuilt/*.gz; do [ -e "$f" ] && gunzip -f "$f" && chmod +x "${f%.gz}"; done
if [ -x .prebuilt/brickyard ]; then
  # Binaries built on a development machine with nvcc for sm_90 and linked statically (CUDA runtime, libstdc++,
  # Boost.Program_options): no build here.
  tests=.prebuilt/brickyard_gpu_tests speed=.prebuilt/brickyard_gpu_speed by=.prebuilt/brickyard
  echo "using the carried prebuilt binaries"
else
extra=()
# The GPU image has Boost's headers but not the compiled Boost.Program_options. When the caller carried its sources
# (.boost-po-src, from Debian's boost source package), build it and point CMake at a small package config for it.
if [ ! -e /usr/lib/x86_64-linux-gnu/libboost_program_options.so ] && [ -d .boost-po-src ]; then
  shim="$PWD/build-gpu/boost-po"
  mkdir -p "$shim/obj"
  for f in .boost-po-src/*.cpp; do
    g++ -O2 -std=c++17 -fPIC -DBOOST_ALL_NO_LIB -c "$f" -o "$shim/obj/$(basename "$f" .cpp).o" &
  done
  wait
  ar rcs "$shim/libboost_program_options.a" "$shim"/obj/*.o
  ver=$(sed -n 's/#define BOOST_LIB_VERSION "\(.*\)"/\1/p' /usr/include/boost/version.hpp | tr _ .)
  [ "$(echo "$ver" | tr -cd . | wc -c)" = 1 ] && ver="$ver.0"
  cat > "$shim/boost_program_options-config.cmake" <<CMAKE
if(NOT TARGET Boost::program_options)
  add_library(Boost::program_options STATIC IMPORTED)
  set_target_properties(Boost::program_options PROPERTIES IMPORTED_LOCATION "$shim/libboost_program_options.a")
endif()
CMAKE
  cat > "$shim/boost_program_options-config-version.cmake" <<CMAKE
set(PACKAGE_VERSION "$ver")
set(PACKAGE_VERSION_EXACT TRUE)
set(PACKAGE_VERSION_COMPATIBLE TRUE)
CMAKE
  extra+=("-Dboost_program_options_DIR=$shim")
  echo "built Boost.Program_options $ver from the carried sources"
fi
cmake -S . -B build-gpu -DCMAKE_CUDA_ARCHITECTURES=90 -DBRICKYARD_BENCH=OFF -DCMAKE_BUILD_TYPE=Release "${extra[@]}" \
  > "$out/cmake.txt" 2>&1 || { tail -30 "$out/cmake.txt"; exit 1; }
# Only what this script runs: the other suites are CI's.
cmake --build build-gpu -j16 --target brickyard_gpu_tests brickyard_gpu_speed brickyard_experiments > "$out/build.txt" 2>&1 \
  || { grep -E "error|Error" "$out/build.txt" | head -30; }
cmake --build build-gpu -j16 --target brickyard >> "$out/build.txt" 2>&1 || echo "brickyard did not link (see build.txt)"
echo "build: $(( $(date +%s) - t0 )) s"
fi

shape="${SHAPE:-8x16}" unroll="${UNROLL:-8}"
if [ "$run_speed" = 1 ]; then
  "$tests" > "$out/gpu_tests.txt" 2>&1; echo "gpu tests rc=$?"
  grep -E "^\[  (PASSED|FAILED|SKIPPED) |GPU vs CPU|composited frame|Failure" "$out/gpu_tests.txt" | head -20
  "$speed" > "$top/speed.json" 2> "$out/speed.txt"; cat "$out/speed.txt"
  # The kernel that renders the bricked frame with early ray termination fastest: what a trace times.
  if [ -z "${SHAPE:-}" ]; then
    [ -z "${UNROLL:-}" ] &&
      unroll=$(python3 -c "import json;print(json.load(open('$top/speed.json'))['trace_unroll'])" 2>/dev/null || echo 8)
    shape=$(python3 -c "import json;print(json.load(open('$top/speed.json'))['trace_shape'])" 2>/dev/null || echo 8x16)
  fi
  # The ray order (and, unless UNROLL is given, its unroll) that renders that frame fastest.
  if [ -z "$ray_order" ]; then
    read -r ray_order best_unroll < <(python3 -c "
import json; o = min(json.load(open('$top/speed.json'))['bricked_ert_orders'], key=lambda e: e['ms'])
print(o['order'], o['unroll'])" 2>/dev/null || echo "tiles $unroll")
    # The benchmark measured the orders at its trace shape: their unroll applies to that shape only.
    bench_shape=$(python3 -c "import json;print(json.load(open('$top/speed.json'))['trace_shape'])" 2>/dev/null || true)
    [ -z "${UNROLL:-}" ] && [ "$shape" = "$bench_shape" ] && unroll=$best_unroll
  fi
  # Kept on the machine for a second call (SPEED=0) while it stays warm: both traces then use the same kernel.
  echo "$shape $unroll $ray_order" > "$state/brickyard-kernel"
elif [ -s "$state/brickyard-kernel" ]; then
  read -r s u o < "$state/brickyard-kernel"
  [ -z "${SHAPE:-}" ] && shape=$s
  [ -z "${UNROLL:-}" ] && unroll=$u
  [ -z "$ray_order" ] && ray_order=$o
fi
ray_order="${ray_order:-tiles-sync-z}"
echo "capturing with kernel shape $shape, unroll $unroll, ray order $ray_order, image $image"

if [ ! -x "$by" ]; then
  # The full executable needs every branch's code; the GPU commands alone link from the libraries.
  echo "brickyard did not link: building a driver for trace, render-frame, calibrate, trace-stats, trace-encode only"
  cat > build-gpu/gpu_driver.cpp <<'CPP'
#include <iostream>
#include <string>
#include "experiments/commands.hpp"
int main(int argc, char** argv) {
  if (argc < 2) return 2;
  const std::string c = argv[1];
  try {
    if (c == "trace") return brickyard::cmd_trace(argc - 1, argv + 1);
    if (c == "render-frame") return brickyard::cmd_render_frame(argc - 1, argv + 1);
    if (c == "calibrate") return brickyard::cmd_calibrate(argc - 1, argv + 1);
    if (c == "trace-stats") return brickyard::cmd_trace_stats(argc - 1, argv + 1);
    if (c == "trace-encode") return brickyard::cmd_trace_encode(argc - 1, argv + 1);
  } catch (const brickyard::InputError& e) { std::cerr << e.what() << "\n"; return 2; }
  catch (const std::exception& e) { std::cerr << "brickyard: " << e.what() << "\n"; return 1; }
  return 2;
}
CPP
  nvcc -std=c++20 -O2 -I. build-gpu/gpu_driver.cpp build-gpu/experiments/libbrickyard_experiments.a \
    build-gpu/gpu/libbrickyard_gpu.a build-gpu/core/libbrickyard_core.a -lboost_program_options \
    -o build-gpu/brickyard || { echo "no brickyard executable: no traces"; exit 1; }
fi
for bs in $bricks; do
  t1=$(date +%s)
  limit=$limit352; [ "$bs" = 256 ] && limit=$limit256
  if [ -n "${BUDGET:-}" ]; then
    left=$(( BUDGET - ($(date +%s) - t0) - 30 ))  # 30 s for the PNG and packing
    [ "$left" -lt 10 ] && left=10
    { [ "$limit" = 0 ] || [ "$left" -lt "$limit" ]; } && limit=$left
  fi
  name="trace-$bs"; [ "$image" = 1024 ] || name="trace-$bs-$image"
  from=()
  rm -f "$state/$name.resume.bytrace"  # none left by a call cut off earlier
  if [ -n "$resume" ]; then
    [ -e "$resume/$name.bytrace.part00" ] && cat "$resume/$name.bytrace".part* > "$state/$name.resume.bytrace"
    [ -e "$resume/$name.bytrace" ] && cp "$resume/$name.bytrace" "$state/$name.resume.bytrace"
    # An earlier call on this (warm) machine kept its capture: resume from whichever holds more frames (the larger),
    # so that calls in a row need not carry the frames back.
    kept="$state/$name.kept.bytrace"
    if [ -s "$kept" ] && [ "$(stat -c %s "$kept")" -gt "$(stat -c %s "$state/$name.resume.bytrace" 2>/dev/null || echo 0)" ]; then
      cp "$kept" "$state/$name.resume.bytrace"
      echo "resuming $name from the capture an earlier call kept on this machine"
    fi
    if [ -e "$state/$name.resume.bytrace" ]; then
      from=(--resume "$state/$name.resume.bytrace")
      echo "resuming $name from $(stat -c %s "$state/$name.resume.bytrace") bytes"
    fi
  fi
  "$by" trace --volume 1024 --voxel-type uint16 --source shells --brick-size "$bs" --image "$image" \
    --frames "$frames" --max-depth 3 --unroll "$unroll" --kernel-shape "$shape" --ray-order "$ray_order" \
    --time-limit "$limit" "${from[@]}" --out "$top/$name.bytrace" --force --backend gpu 2> "$out/$name.txt"
  rm -f "$state/$name.resume.bytrace"
  [ -s "$top/$name.bytrace" ] && cp "$top/$name.bytrace" "$state/$name.kept.bytrace"
  tail -2 "$out/$name.txt"
  echo "trace $bs: $(( $(date +%s) - t1 )) s"
  # The regime the trace measured (brick cost against the per-job overhead, spread, split children), with this
  # machine's overhead when the benchmark measured it.
  over=$(python3 -c "import json;print(json.load(open('$top/speed.json'))['launch_overhead_us'])" 2>/dev/null || true)
  "$by" trace-stats --trace "$top/$name.bytrace" ${over:+--overhead-us "$over"} 2>&1 | tail -12
done
"$by" render-frame --brick-size 352 --frame 0 --unroll "$unroll" --kernel-shape "$shape" --out "$top/frame0.png" 2>&1 | tail -1
# The files that come back: at most 16 MB each, so a large trace travels in parts (cat them together here).
for f in "$top"/trace-*.bytrace; do
  [ -e "$f" ] || continue  # none captured (BRICKS=)
  if [ "$(stat -c %s "$f")" -gt 15000000 ]; then split -b 15000000 -d "$f" "$f.part"; rm "$f"; fi
done
echo "== done in $(( $(date +%s) - t0 )) s"; ls -la "$top"
tar -czf "$top/logs.tgz" -C "$top" aux && rm -rf "$out"
