#!/usr/bin/env bash
# `brickyard trace-stats` against numpy on the committed 352^3 trace: the per-frame spread of the whole bricks' costs
# and the depth-1 split ratio, computed independently from data/read_trace.py, must agree.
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
