#!/usr/bin/env bash
# Prepares a folder to carry to the GPU machine (see data/README.md): this tree's sources plus static binaries
# built here for sm_90 (CUDA runtime, libstdc++, GoogleTest and Boost.Program_options linked in), because the GPU
# image lacks the compiled Boost.Program_options and a build there costs device time. The binaries are gzipped
# (device-run.sh unpacks them there). Then, on the device:
#   cd DEST && bash gpu/device-run.sh [FRAMES] [LIMIT352] [LIMIT256]
# usage: bash gpu/device-prepare.sh DEST [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
dest="$1"
build="${2:-build}"
cmake -S . -B "$build" -DBRICKYARD_CUDA=ON -DCMAKE_CUDA_ARCHITECTURES=90 > /dev/null
cmake --build "$build" -j2 --target brickyard_gpu_tests brickyard_gpu_speed brickyard_experiments > /dev/null
rm -rf "$dest"
mkdir -p "$dest/.prebuilt"
# The sources only: what git tracks or would track (no build folders, no other carried folders such as .gpumpi),
# without the traces (the captures write their own).
if git rev-parse --is-inside-work-tree > /dev/null 2>&1; then
  git ls-files -z --cached --others --exclude-standard | grep -zv '\.bytrace' | tar --null -T - -cf - | tar -xf - -C "$dest"
else
  tar --exclude='./build*' --exclude=./.git --exclude='./.gpu*' --exclude=./.wt --exclude='*.bytrace*' -cf - . | tar -xf - -C "$dest"
fi
static=(-static-libstdc++ -static-libgcc -L/usr/local/cuda/targets/x86_64-linux/lib -lcudart_static -lrt -lpthread -ldl)
b="$PWD/$build"
c++ -O3 "$b"/tests/CMakeFiles/brickyard_gpu_tests.dir/gpu/*.o "$b/gpu/libbrickyard_gpu.a" \
  /usr/lib/x86_64-linux-gnu/libgtest.a /usr/lib/x86_64-linux-gnu/libgtest_main.a "$b/core/libbrickyard_core.a" \
  "${static[@]}" -o "$dest/.prebuilt/brickyard_gpu_tests"
c++ -O3 "$b/gpu/CMakeFiles/brickyard_gpu_speed.dir/tools/gpu_speed.cpp.o" "$b/gpu/libbrickyard_gpu.a" \
  "$b/core/libbrickyard_core.a" "${static[@]}" -o "$dest/.prebuilt/brickyard_gpu_speed"
# The GPU subcommands only (the full executable would also need MPI there).
cat > "$b/gpu_commands_main.cpp" <<'CPP'
#include <iostream>
#include <string>
#include "experiments/commands.hpp"
int main(int argc, char** argv) {
  const std::string c = argc > 1 ? argv[1] : "";
  try {
    if (c == "trace") return brickyard::cmd_trace(argc - 1, argv + 1);
    if (c == "render-frame") return brickyard::cmd_render_frame(argc - 1, argv + 1);
    if (c == "calibrate") return brickyard::cmd_calibrate(argc - 1, argv + 1);
    if (c == "trace-stats") return brickyard::cmd_trace_stats(argc - 1, argv + 1);
    if (c == "trace-encode") return brickyard::cmd_trace_encode(argc - 1, argv + 1);
    std::cerr << "usage: brickyard trace|render-frame|calibrate|trace-stats|trace-encode ...\n";
  } catch (const brickyard::InputError& e) {
    std::cerr << e.what() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "brickyard: " << e.what() << "\n";
    return 1;
  }
  return 2;
}
CPP
c++ -std=c++20 -O2 -I. -c "$b/gpu_commands_main.cpp" -o "$b/gpu_commands_main.o"
c++ -O2 "$b/gpu_commands_main.o" "$b/experiments/libbrickyard_experiments.a" "$b/sim/libbrickyard_sim.a" \
  "$b/gpu/libbrickyard_gpu.a" "$b/core/libbrickyard_core.a" /usr/lib/x86_64-linux-gnu/libboost_program_options.a \
  "${static[@]}" -o "$dest/.prebuilt/brickyard"
# gzipped: with the checkout, what travels to the GPU machine must stay under 64 MiB (device-run.sh unpacks them).
gzip -f "$dest"/.prebuilt/brickyard "$dest"/.prebuilt/brickyard_gpu_tests "$dest"/.prebuilt/brickyard_gpu_speed
du -sh "$dest"
