#!/usr/bin/env bash
# brickyard render under mpirun on experiments/render-small.json: 2 and 3 ranks render, predict and agree with the
# one-process render-frame image; a rank that fails, dies or computes another schedule ends the run naming it, with the
# finished frames kept; a rank whose bricks do not fit its memory, or a rank count other than cluster.devices, is
# refused with one line.
set -uo pipefail
mpiexec="$1" by="$2" exp="$3" python="$4"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; for f in "$dir"/err*; do echo "== $f"; cat "$f"; done; exit 1; }
run() { timeout 120 "$mpiexec" -n "$1" --oversubscribe "$by" render "${@:2}"; }

# The same frame rendered by one process with the existing render-frame path (whole bricks, no MPI).
"$by" render-frame --volume 96 --voxel-type float32 --source shells --volume-seed 1 --brick-size 32 --image 96 \
  --fov 30 --step 1 --tf ct --ert 1 --backend cpu --seed 1 --candidates 5 --max-distance 1 --max-step 0.03 \
  --frame 7 --out "$dir/ref.png" 2>"$dir/err.ref" || fail "render-frame failed"

for n in 2 3; do
  out="$dir/r$n"
  run "$n" "$exp" --set cluster.devices=$n --out "$out" --json >"$dir/out$n" 2>"$dir/err$n"
  rc=$?
  [ "$rc" = 0 ] || fail "$n ranks: exit code $rc"
  [ "$(wc -l <"$dir/out$n")" = 1 ] || fail "$n ranks: expected one JSON line on stdout"
  "$python" - "$dir/out$n" "$out" "$dir/ref.png" "$n" "$exp" <<'PY' || fail "$n ranks: summary, frames.csv or image wrong"
import json, os, sys
summary, out, ref, n, exp = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]), sys.argv[5]
p = json.load(open(summary))["points"][0]
m, r = p["metrics"], p["render"]
assert m["frames"] == 8 and r["ranks"] == n, (m, r)
for k in ("mean_frame_ms", "mean_max_render_ms", "predicted_mean_frame_ms", "predicted_mean_max_render_ms"):
    assert m[k] > 0, k
assert r["replay_schedules_match"] is True, r
# The replay of the measured times gives the measured per-device render times, so the same max render time.
assert abs(m["predicted_mean_max_render_ms"] - m["mean_max_render_ms"]) <= 1e-3 * m["mean_max_render_ms"], m
rows = open(out + "/frames.csv").read().splitlines()
assert len(rows) == 9 and rows[0].startswith("frame,frame_ms,predicted_frame_ms"), rows[:2]
assert all(row.split(",")[2] != "" for row in rows[1:]), "predicted column empty"
sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(exp))), "gpu"))
from png_diff import compare  # gpu/png_diff.py
d = compare(out + "/frame-00007.png", ref)
assert (d["width"], d["height"]) == (96, 96), d
worst = d["largest"]
# The linear images agree within 1e-5 (tests/experiments/render_test.cpp); 8-bit sRGB rounding can turn that into
# one step of 255 where a value lies on a rounding boundary.
assert worst <= 1, worst
assert d["a_sum"] > 1000, "the frame shows the volume"
PY
done

# A rank that errors: its rank and cause named, the job ends, frames 0-2 kept.
run 3 "$exp" --set cluster.devices=3 --out "$dir/f1" --inject-fault 1:3:error >"$dir/out.f1" 2>"$dir/err.f1"
rc=$?
[ "$rc" != 0 ] && [ "$rc" != 124 ] || fail "failing rank: exit code $rc"
grep -q "brickyard render: rank 1 (device 1): frame 3: injected fault" "$dir/err.f1" || fail "failing rank not named"
[ "$(wc -l <"$dir/f1/frames.csv")" = 4 ] || fail "failing rank: expected the header and frames 0-2 in frames.csv"
[ -s "$dir/f1/frame-00000.png" ] || fail "failing rank: frame 0's PNG not kept"

# A rank that dies (SIGKILL): Open MPI names it; frames 0-1 kept.
run 3 "$exp" --set cluster.devices=3 --out "$dir/f2" --inject-fault 2:2:kill >"$dir/out.f2" 2>"$dir/err.f2"
rc=$?
[ "$rc" != 0 ] && [ "$rc" != 124 ] || fail "dying rank: exit code $rc"
grep -qi "rank 2" "$dir/err.f2" || fail "dying rank not named"
[ "$(wc -l <"$dir/f2/frames.csv")" = 3 ] || fail "dying rank: expected the header and frames 0-1 in frames.csv"

# A rank that plans another schedule (other estimates): the hash check names it and the frame, the job ends with a
# non-zero code, frames 0-2 kept.
run 3 "$exp" --set cluster.devices=3 --out "$dir/f3" --inject-fault 2:3:hash >"$dir/out.f3" 2>"$dir/err.f3"
rc=$?
[ "$rc" != 0 ] && [ "$rc" != 124 ] || fail "other schedule: exit code $rc"
grep -Eq "brickyard render: rank [0-2] \(device [0-2]\): frame 3: rank 2 \(hash [0-9a-f]{16}\) computed another \
schedule than ranks 0, 1 \(hash [0-9a-f]{16}\)" "$dir/err.f3" || fail "other schedule: rank 2 and frame 3 not named"
[ "$(wc -l <"$dir/f3/frames.csv")" = 4 ] || fail "other schedule: expected the header and frames 0-2 in frames.csv"

# Bricks that do not fit a rank's memory: one line from brickyard, exit 2, nothing rendered.
sed 's/"threads": 1,/"threads": 1, "memory_mib": 1,/' "$exp" >"$dir/small-memory.json"
run 2 "$dir/small-memory.json" --out "$dir/m" >"$dir/out.m" 2>"$dir/err.m"
rc=$?
[ "$rc" = 2 ] || fail "memory: exit code $rc, expected 2"
[ "$(grep -c "small-memory.json: /render/memory_mib: expected room for the .* bricks of rank" "$dir/err.m")" = 1 ] \
  || fail "memory: expected exactly one refusal line"
[ ! -e "$dir/m/frames.csv" ] || fail "memory: a frame was rendered"

# A rank count that is not cluster.devices.
run 2 "$exp" --set cluster.devices=3 >"$dir/out.d" 2>"$dir/err.d"
rc=$?
[ "$rc" = 2 ] || fail "devices: exit code $rc, expected 2"
[ "$(grep -c "/cluster/devices: expected 2 (the ranks mpirun started" "$dir/err.d")" = 1 ] || fail "devices: one line"
echo "render: 2 and 3 ranks predicted and equal to render-frame; failure, death, another schedule and memory refusal handled"
