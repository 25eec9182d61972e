#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (build-fuzz/, CPU only, AddressSanitizer and UndefinedBehaviorSanitizer)
# and runs each for SECONDS (default 60) on its committed corpus, tests/fuzz/corpus/TARGET/, which then gains the
# smallest of the inputs that reach new code (within 24 KiB a target). A crash is left as
# build-fuzz/fuzz/TARGET-crash-*; the script says so and exits 1.
#   tests/fuzz/run.sh [SECONDS] [TARGET...]      targets: experiment jobs trace volume (default: all)
# Needs clang and libclang-rt-14-dev (Debian 12: apt-get install clang libclang-rt-14-dev).
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds="${1:-60}"
shift || true
targets=("$@")
((${#targets[@]})) || targets=(experiment jobs trace volume)
build=build-fuzz
if [ ! -f "$build/CMakeCache.txt" ]; then
  launcher=()
  command -v ccache >/dev/null 2>&1 && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  cmake -S . -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DBRICKYARD_CUDA=OFF -DBRICKYARD_FUZZ=ON \
    -DBRICKYARD_TESTS=OFF -DBRICKYARD_BENCH=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo "${launcher[@]}" >/dev/null
fi
names=()
for t in "${targets[@]}"; do names+=("fuzz_$t"); done
cmake --build "$build" -j "${JOBS:-2}" --target "${names[@]}" -- --no-print-directory >/dev/null
status=0
for t in "${targets[@]}"; do
  corpus="tests/fuzz/corpus/$t"
  fresh="$build/fuzz/new-$t"
  mkdir -p "$corpus" "$fresh"
  rm -f "$fresh"/*
  log="$build/fuzz/$t.log"
  start=$SECONDS
  # New inputs go to $fresh; the committed corpus is only read. -rss_limit_mb and -timeout make memory blow-ups and
  # hangs findings too.
  if ! "$build/fuzz/fuzz_$t" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 -max_len=4096 \
      -artifact_prefix="$build/fuzz/$t-" -print_final_stats=1 "$fresh" "$corpus" >"$log" 2>&1; then
    echo "$t: FOUND A CRASH after $((SECONDS - start)) s (see $log and $build/fuzz/$t-*)" >&2
    grep -E "^(==|SUMMARY|internal error)|runtime error" "$log" | head -5 >&2 || true
    status=1
    continue
  fi
  # The corpus keeps its named seeds and gains, smallest first, the inputs of a minimal set reaching every edge
  # reached (libFuzzer's merge without hit counts) while the corpus stays within ${CORPUS_KB:-24} KiB.
  merged="$build/fuzz/merged-$t"
  rm -rf "$merged" && mkdir -p "$merged"
  "$build/fuzz/fuzz_$t" -merge=1 -use_counters=0 "$merged" "$corpus" "$fresh" >>"$log" 2>&1
  find "$corpus" -type f -regextype posix-extended -regex '.*/[0-9a-f]{40}' -delete
  for f in $(ls -Sr "$merged"); do
    [ -e "$corpus/$f" ] && continue
    used=$(find "$corpus" -type f -printf '%s\n' | awk '{ s += $1 } END { print s + 0 }')
    [ $((used + $(stat -c %s "$merged/$f"))) -le $((${CORPUS_KB:-24} * 1024)) ] || break
    cp "$merged/$f" "$corpus/"
  done
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  cov=$(grep -oE 'cov: [0-9]+' "$log" | tail -1)
  echo "$t: $((SECONDS - start)) s, ${runs:-?} runs, $cov, corpus $(ls "$corpus" | wc -l) files ($(find "$corpus" -type f -printf '%s\n' | awk '{ s += $1 } END { print int(s / 1024) }') KiB), no crash" >&2
done
exit $status
