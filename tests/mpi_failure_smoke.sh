#!/usr/bin/env bash
# Under mpirun, bad input that only a running point finds (here a cost so large it overflows the simulated clock, on
# the point rank 1 runs) ends the whole job with exit code 2 and the error's line, instead of leaving rank 0 waiting
# for rank 1's results forever.
set -uo pipefail
mpiexec="$1" by="$2"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
cat >"$dir/e.json" <<'JSON'
{"scene": {"volume": 256, "voxel_bytes": 1, "brick_size": 128, "image": [64, 64]},
 "cluster": {"devices": 2, "memory_mib": 1024}, "camera": {"frames": 3}, "costs": {"model": "gtx285"},
 "sweep": {"costs.alpha": [1e-6, 1e12]}}
JSON
timeout 120 "$mpiexec" -n 2 --oversubscribe "$by" run "$dir/e.json" --threads 1 --json >"$dir/out" 2>"$dir/err"
rc=$?
if [ "$rc" = 124 ]; then echo "FAIL: mpirun still running after 120 s (a rank waits for the failed one)"; exit 1; fi
[ "$rc" = 2 ] || { cat "$dir/err"; echo "FAIL: exit code $rc, expected 2"; exit 1; }
grep -q "simulated time: a duration of .* does not fit the simulated clock" "$dir/err" \
  || { cat "$dir/err"; echo "FAIL: the error line is missing"; exit 1; }
[ ! -s "$dir/out" ] || { echo "FAIL: stdout not empty"; exit 1; }
echo "mpi failure: exit 2 with the error"
