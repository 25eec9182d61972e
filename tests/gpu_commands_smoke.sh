#!/usr/bin/env bash
# The GPU half's commands end to end on the CPU reference raycaster (what CI can run): capture a tiny trace, fit the
# cost model to it, replay it through the simulator, and render a frame to PNG.
set -euo pipefail
by="$1"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
cd "$dir"
scene=(--volume 64 --brick-size 32 --image 48 --min-edge 2)
"$by" trace --backend cpu "${scene[@]}" --frames 12 --out t.bytrace 2>trace.log
grep -q "12 frames x 216 boxes (8 bricks, K = 3)" trace.log || { cat trace.log; echo "FAIL: trace summary"; exit 1; }

"$by" calibrate --trace t.bytrace --frames 6 --heldout 6 --subsample 1 --json >cal.json 2>cal.log
/usr/bin/python3 - <<'PY'
import json, math
c = json.load(open("cal.json"))
for k in ("alpha_ms_per_sample", "beta_ms_per_ray", "gamma_ms_per_job"):
    v = c["relative"][k]
    assert math.isfinite(v) and v >= 0, (k, v)
assert c["relative_fit_error"]["pairs"] == 6 * 216, c["relative_fit_error"]
best = "absolute" if c["absolute_heldout_error"]["median"] < c["relative_heldout_error"]["median"] else "relative"
assert c["recommended"]["fit"] == best, c["recommended"]
assert all(c["recommended"][k] == c[best][k] for k in ("alpha_ms_per_sample", "beta_ms_per_ray", "gamma_ms_per_job"))
PY

cat >e.json <<'JSON'
{"name": "tiny-trace", "scene": {"volume": 64, "brick_size": 32, "image": [48, 48]},
 "cluster": {"devices": 4, "memory_mib": 1, "reserve_mib": 0}, "camera": {"frames": 12},
 "costs": {"source": "trace", "trace": "t.bytrace"}, "policy": {"r_ms": 0, "min_edge": 2}}
JSON
"$by" run e.json --json >run.json 2>run.log
/usr/bin/python3 - <<'PY'
import json, math
s = json.load(open("run.json"))
m = s["points"][0]["metrics"]
assert m["frames"] == 12 and math.isfinite(m["mean_max_render_ms"]) and m["mean_max_render_ms"] > 0, m
assert m["mean_min_render_ms"] <= m["mean_max_render_ms"], m
PY
# A scene the trace was not captured for is refused with the field named.
if "$by" run e.json --set scene.brick_size=16 --json >bad.json 2>bad.log; then echo "FAIL: mismatched trace accepted"; exit 1; fi
[ ! -s bad.json ] || { echo "FAIL: stdout not empty on bad input"; exit 1; }

"$by" render-frame --backend cpu --volume 64 --brick-size 32 --image 64 --frame 0 --out f.png 2>render.log
[ "$(head -c 8 f.png | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ] || { echo "FAIL: not a PNG"; exit 1; }
# A kernel shape that is not compiled: one line naming the option, exit 2.
rc=0; "$by" render-frame --backend cpu --volume 64 --brick-size 32 --kernel-shape 7x7 --out g.png 2>shape.log || rc=$?
[ "$rc" = 2 ] && [ "$(wc -l <shape.log)" = 1 ] && grep -q "^--kernel-shape: expected one of 8x16, .*, got '7x7'$" shape.log \
  || { cat shape.log; echo "FAIL: bad --kernel-shape (rc $rc)"; exit 1; }
rc=0; "$by" render-frame --backend cpu --volume 64 --brick-size 32 --ray-order line-w --out g.png 2>order.log || rc=$?
[ "$rc" = 2 ] && [ "$(wc -l <order.log)" = 1 ] && grep -q "^--ray-order: expected tiles, tiles-sync-B, auto, auto-track, line-A, .*line-A-track-B .*, got 'line-w'$" order.log \
  && [ ! -e g.png ] || { cat order.log; echo "FAIL: bad --ray-order (rc $rc)"; exit 1; }
[ ! -e g.png ] || { echo "FAIL: a PNG was written for bad input"; exit 1; }
echo "gpu commands on the CPU backend: ok"
