#!/usr/bin/env bash
# Mutation check of the test suite: applies each plausible bug of tests/mutants/mutants.tsv, one at a time, to a
# scratch copy of the tree, builds it CPU-only (ccache, -j2) and runs the core, sim and experiments test binaries.
# Reports, per mutant, how many tests failed (and the first few), or SURVIVED when the whole suite passed. Not part
# of CI: 17 mutants take tens of minutes on 2 cores.
#   tests/mutants/run.sh [SCRATCH_DIR]          (default /tmp/brickyard-mutants; JOBS=2 by default)
set -uo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
scratch="${1:-/tmp/brickyard-mutants}"
jobs="${JOBS:-2}"
# The copy's build folder lies inside it as build/ does in a checkout, so that ccache (base directory: the scratch
# folder) finds what a build of the checkout compiled: only the mutated files and what includes them recompile.
src="$scratch/tree"
build="$src/build"
mkdir -p "$src" "$build"
# The tree as git sees it (tracked and new, not ignored), copied fresh.
(cd "$root" && git ls-files -z --cached --others --exclude-standard | tar --null -T - -cf -) | tar -xf - -C "$src"
export CCACHE_BASEDIR="$scratch"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S "$src" -B "$build" -DBRICKYARD_CUDA=OFF -DBRICKYARD_BENCH=OFF -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_CXX_COMPILER_LAUNCHER=ccache >"$scratch/configure.log" 2>&1 || { cat "$scratch/configure.log"; exit 1; }
fi
targets=(brickyard brickyard_core_tests brickyard_sim_tests brickyard_experiments_tests)
suites=(core sim experiments)

# Runs the suites in order, core first, and stops after the first one that fails (a mutant is caught once one test
# fails; the slower suites are then not needed). Prints the failed tests' names, one a line.
run_suites() {
  for s in "${suites[@]}"; do
    out="$(timeout 900 "$build/tests/brickyard_${s}_tests" --gtest_brief=1 2>&1)"
    rc=$?
    failed="$(echo "$out" | sed -n 's/^\[  FAILED  \] \([A-Za-z0-9_/.]*\).*/\1/p' | grep -v '^$' | sort -u)"
    # A crash or a timeout fails the suite without a FAILED line.
    if [ "$rc" -ne 0 ] && [ -z "$failed" ]; then failed="brickyard_${s}_tests:exit-$rc"; fi
    if [ -n "$failed" ]; then
      echo "$failed"
      return
    fi
  done
}

start=$SECONDS
echo "building the unchanged tree in $build" >&2
cmake --build "$build" -j "$jobs" --target "${targets[@]}" >"$scratch/build.log" 2>&1 || { tail -20 "$scratch/build.log"; exit 1; }
baseline="$(run_suites)"
if [ -n "$baseline" ]; then
  echo "the unchanged tree fails already:" >&2
  echo "$baseline" >&2
  exit 1
fi
echo "unchanged tree: all tests pass ($((SECONDS - start)) s)" >&2

caught=0 survived=0 total=0
report="$scratch/report.txt"
: >"$report"
while IFS=$'\t' read -r name file script what; do
  [[ -z "$name" || "$name" == \#* ]] && continue
  total=$((total + 1))
  t0=$SECONDS
  cp "$root/$file" "$src/$file"
  sed -i "$script" "$src/$file"
  if cmp -s "$root/$file" "$src/$file"; then
    line="$name: DID NOT APPLY (the code changed; update tests/mutants/mutants.tsv)"
  elif ! cmake --build "$build" -j "$jobs" --target "${targets[@]}" >"$scratch/build-$name.log" 2>&1; then
    line="$name: caught by the compiler"
    caught=$((caught + 1))
  else
    failed="$(run_suites)"
    if [ -z "$failed" ]; then
      line="$name: SURVIVED ($what)"
      survived=$((survived + 1))
    else
      n=$(echo "$failed" | wc -l)
      line="$name: caught by $n tests of the first failing suite ($(echo "$failed" | head -3 | paste -sd, -)$( [ "$n" -gt 3 ] && echo ", ..."))"
      caught=$((caught + 1))
    fi
  fi
  cp "$root/$file" "$src/$file"
  echo "$line [$((SECONDS - t0)) s]" | tee -a "$report"
done <"$root/tests/mutants/mutants.tsv"
echo "$caught of $total mutants caught, $survived survived; $((SECONDS - start)) s in all (report: $report)" |
  tee -a "$report"
# The scratch build is left for the next run (ccache and make keep it quick); rm -rf "$scratch" removes it.
