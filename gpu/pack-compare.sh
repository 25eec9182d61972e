#!/usr/bin/env bash
# Packs builds for gpu/device-compare.sh: for each NAME=BUILD_DIR, the static sm_90 binaries of that CMake build
# (gpu/device-prepare.sh links them) gzipped into .gpucall/NAME (ignored by git; about 5 MB a build, so that the
# checkout and the carry fit the GPU machine's 64 MiB). Extra CMake options for a build go after a second =,
# e.g. pairs=build-cuda-pairs=-DBRICKYARD_TF_PAIRS=ON (they stay in that build's cache). Usage:
#   bash gpu/pack-compare.sh main=build-cuda pairs=build-cuda-pairs=-DBRICKYARD_TF_PAIRS=ON
# then on the GPU machine: run(command="bash gpu/device-compare.sh .gpucall/main .gpucall/pairs 2",
# carry=[".gpucall"]).
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 1 ] || { echo "usage: bash gpu/pack-compare.sh NAME=BUILD_DIR[=CMAKE_OPTIONS] ..." >&2; exit 2; }
for spec in "$@"; do
  name="${spec%%=*}" rest="${spec#*=}"
  build="${rest%%=*}" opts=""
  [ "$rest" != "$build" ] && opts="${rest#*=}"
  if [ "$name" = "$spec" ] || [ -z "$name" ] || [ -z "$build" ] || [[ "$name" == */* ]]; then
    echo "pack-compare: '$spec': expected NAME=BUILD_DIR[=CMAKE_OPTIONS], NAME without /" >&2
    exit 2
  fi
  # shellcheck disable=SC2086  # the options are words
  [ -n "$opts" ] && cmake -S . -B "$build" -DBRICKYARD_CUDA=ON -DCMAKE_CUDA_ARCHITECTURES=90 $opts > /dev/null
  tmp=".gpuwt-pack-$name"
  bash gpu/device-prepare.sh "$PWD/$tmp" "$build" > /dev/null
  mkdir -p ".gpucall/$name"
  for b in brickyard_gpu_speed brickyard_gpu_tests; do cp "$tmp/.prebuilt/$b.gz" ".gpucall/$name/$b.gz"; done
  rm -rf "$tmp"
  echo "$name: $build ($(git rev-parse --short HEAD)$(git diff --quiet HEAD -- . ':!*.md' || echo ", with changes")) $(du -sh ".gpucall/$name" | cut -f1)"
done
du -sh .gpucall
