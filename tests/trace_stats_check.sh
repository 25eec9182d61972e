#!/usr/bin/env bash
# `brickyard trace-stats` against numpy on the committed 352^3 trace: the per-frame spread of the whole bricks' costs
# and the depth-1 split ratio, computed independently from data/read_trace.py, must agree; and on a 352^3 and a 256^3
# trace, the image size it gives for the paper's work per brick.
# usage: trace_stats_check.sh BRICKYARD PYTHON3 SOURCE_DIR   (exit 77 when numpy is missing)
set -uo pipefail
by="$1" py="$2" src="$3"
trace="$src/data/trace-352.bytrace"
json=$("$by" trace-stats --trace "$trace" --json 2>/dev/null) || { echo "trace-stats failed"; exit 1; }
BY_JSON="$json" "$py" - "$src" "$trace" <<'PY'
import json, math, os, sys
try:
    import numpy as np
except ImportError:
    print("skipped: numpy missing"); sys.exit(77)
sys.path.insert(0, os.path.join(sys.argv[1], "data"))
from read_trace import read_trace
t = read_trace(sys.argv[2])
got = json.loads(os.environ["BY_JSON"])
costs = t["costs"].astype(np.float64)                  # frames x boxes
off = t["brick_offset"]
whole = costs[:, off[:-1]]                             # the first box of each brick is the whole brick
mean = whole.mean(axis=1)
cv = np.sort(whole.std(axis=1) / mean)
def nearest_rank(v, q):
    return v[max(0, math.ceil(q * len(v)) - 1)]
box = t["boxes"]
index = {(int(b["brick"]), tuple(int(x) for x in b["level"]), tuple(int(x) for x in b["index"])): i
         for i, b in enumerate(box)}
ratios = []
for i, b in enumerate(box):
    lv, ix = [int(x) for x in b["level"]], [int(x) for x in b["index"]]
    if sum(lv) != 1: continue
    a = lv.index(1)
    if ix[a] != 0: continue
    hi = list(ix); hi[a] = 1
    parent = (int(b["brick"]), (0, 0, 0), (0, 0, 0))
    j, k = index[parent], index[(int(b["brick"]), tuple(lv), tuple(hi))]
    p = costs[:, j]
    ok = p > 0
    ratios.extend(((costs[:, i] + costs[:, k])[ok] / p[ok]).tolist())
ratios = np.sort(np.array(ratios))
checks = [("mean_frame_ms", whole.sum(axis=1).mean(), got["mean_frame_ms"]),
          ("brick_cv.median", nearest_rank(cv, 0.5), got["brick_cv"]["median"]),
          ("brick_cv.p95", nearest_rank(cv, 0.95), got["brick_cv"]["p95"]),
          ("depth-1 halves/parent median", nearest_rank(ratios, 0.5), got["split"][0]["halves_over_parent"]["median"]),
          ("depth-1 pairs", len(ratios), got["split"][0]["halves_over_parent"]["count"])]
bad = [c for c in checks if not math.isclose(c[1], c[2], rel_tol=1e-9)]
for name, numpy_value, cpp_value in checks:
    print(f"{name}: numpy {numpy_value:.9g}, trace-stats {cpp_value:.9g}")
sys.exit(1 if bad else 0)
PY
rc=$?; [ $rc = 0 ] || exit $rc

# The image-size rule, worked out again from numpy's mean whole brick: each trace is set beside the paper's bricks of
# its size (352^3: Table 1's Standard, 55.5 ms at 8 devices over 27 bricks; 256^3: the text's 73 ms over 64), at the
# gtx285 preset's assumed 0.2 ms per job, and the pixel factor k solves overhead + (brick - overhead) k = multiple x
# overhead at the default 4.06 us.
for t in trace-352 trace-256; do
  json=$("$by" trace-stats --trace "$src/data/$t.bytrace" --json 2>/dev/null) || { echo "trace-stats $t failed"; exit 1; }
  BY_JSON="$json" "$py" - "$src" "$src/data/$t.bytrace" <<'PY' || exit 1
import json, math, os, sys
import numpy as np
sys.path.insert(0, os.path.join(sys.argv[1], "data"))
from read_trace import read_trace
t = read_trace(sys.argv[2])
got = json.loads(os.environ["BY_JSON"])
size = int(t["header"]["brick_size"])
bricks = len(t["brick_offset"]) - 1
paper_ms = {352: 55.5 * 8 / 27, 256: 73.0 * 8 / 64}[size]
brick = t["costs"][:, t["brick_offset"][:-1]].astype(np.float64).mean()
ov = 4.06e-3
k = (paper_ms / 0.2 - 1) * ov / (brick - ov)
side = int(t["header"]["image"].split(",")[0]) * math.sqrt(k)
checks = [("paper brick size", size, got["paper"]["brick_size"]), ("paper brick ms", paper_ms, got["paper"]["brick_ms"]),
          ("mean brick ms", brick, got["mean_brick_ms"]), ("pixel factor", k, got["pixel_factor_for_paper_multiple"]),
          ("image side", side, got["image_side_for_paper_multiple"])]
for name, numpy_value, cpp_value in checks:
    print(f"{os.path.basename(sys.argv[2])} ({bricks} bricks) {name}: numpy {numpy_value:.9g}, trace-stats {cpp_value:.9g}")
sys.exit(0 if all(math.isclose(a, b, rel_tol=1e-9) for _, a, b in checks) else 1)
PY
done
