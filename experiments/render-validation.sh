#!/usr/bin/env bash
# How far brickyard render's prediction is from the measured run: runs `mpirun -np N brickyard render FILE` REPEATS
# times for each rank count and prints one markdown table row per rank count (the table of experiments/README.md,
# "How far the prediction is from the measured run"). Usage:
#   bash experiments/render-validation.sh [--frames F] [--repeats R] [--file FILE] [--brickyard BIN]
#                                         [--set KEY=VALUE ...] [RANKS...]
# --set is passed to every brickyard render (e.g. --set render.backend=cpu). Defaults: 64 frames (render-small.json
# writes frame 7 as PNG: at least 8), 3 repeats, experiments/render-small.json, build/brickyard, ranks 2 3 4. Results
# stay in a temporary folder unless BRICKYARD_VALIDATION_DIR names one. Needs Open MPI's mpirun (MPIRUN names
# another; as root: OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1) and Debian's /usr/bin/python3.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
frames=64 repeats=3 file="$here/render-small.json" by="$here/../build/brickyard" ranks=() sets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --frames|--repeats|--file|--brickyard|--set)
      [ $# -ge 2 ] || { echo "render-validation: $1: expected a value after it" >&2; exit 2; } ;;
  esac
  case "$1" in
    --frames) frames="$2"; shift 2 ;;
    --repeats) repeats="$2"; shift 2 ;;
    --file) file="$2"; shift 2 ;;
    --brickyard) by="$2"; shift 2 ;;
    --set) sets+=(--set "$2"); shift 2 ;;
    -h|--help) sed -n 2,10p "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) [[ "$1" =~ ^[1-9][0-9]*$ ]] || { echo "render-validation: '$1': expected a rank count, --frames, --repeats, --file, --brickyard or --set" >&2; exit 2; }
       ranks+=("$1"); shift ;;
  esac
done
[[ "$frames" =~ ^[1-9][0-9]*$ && "$repeats" =~ ^[1-9][0-9]*$ ]] ||
  { echo "render-validation: --frames $frames --repeats $repeats: expected positive integers" >&2; exit 2; }
[ -r "$file" ] || { echo "render-validation: --file $file: expected a readable experiment file" >&2; exit 2; }
[ -x "$by" ] || { echo "render-validation: $by: no brickyard executable (build first, or --brickyard BIN)" >&2; exit 2; }
[ ${#ranks[@]} -gt 0 ] || ranks=(2 3 4)
py=/usr/bin/python3
[ -x "$py" ] || py=python3
dir="${BRICKYARD_VALIDATION_DIR:-}"
if [ -z "$dir" ]; then dir="$(mktemp -d)"; trap 'rm -rf "$dir"' EXIT; fi
mkdir -p "$dir"
for n in "${ranks[@]}"; do
  for rep in $(seq "$repeats"); do
    echo "render-validation: $n ranks, run $rep of $repeats" >&2
    "${MPIRUN:-mpirun}" -np "$n" --oversubscribe "$by" render "$file" --set cluster.devices="$n" --frames "$frames" \
      "${sets[@]}" --out "$dir/r$n-$rep" --force --json > "$dir/r$n-$rep.json" 2> "$dir/r$n-$rep.err" ||
      { echo "render-validation: $n ranks, run $rep failed:" >&2; head -1 "$dir/r$n-$rep.err" >&2; exit 1; }
  done
done
"$py" - "$dir" "$repeats" "${ranks[@]}" <<'PY'
import csv, json, statistics as st, sys
d, repeats, ranks = sys.argv[1], int(sys.argv[2]), [int(n) for n in sys.argv[3:]]
print("| ranks | frames | mean frame, measured | predicted | error of the mean (runs) | mean \\|error\\| per frame "
      "| largest per frame | wait at the frame's start (`schedule_ms`) | replay schedules match |")
print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
for n in ranks:
    meas, pred, runs, errs, wait, match = [], [], [], [], [], True
    for rep in range(1, repeats + 1):
        p = json.load(open(f"{d}/r{n}-{rep}.json"))["points"][0]
        m = p["metrics"]
        meas.append(m["mean_frame_ms"]); pred.append(m["predicted_mean_frame_ms"])
        runs.append(100 * m["mean_frame_error"])
        match = match and p["render"]["replay_schedules_match"]
        for row in csv.DictReader(open(f"{d}/r{n}-{rep}/frames.csv")):
            errs.append(abs(float(row["frame_error"]))); wait.append(float(row["schedule_ms"]))
    M, P = st.mean(meas), st.mean(pred)
    print(f"| {n} | {len(errs)} | {M:.1f} ms | {P:.1f} ms | {100 * (P - M) / M:+.1f}% "
          f"({', '.join(f'{r:+.1f}%' for r in runs)}) | {100 * st.mean(errs):.1f}% | {100 * max(errs):.1f}% "
          f"| {st.mean(wait):.2f} ms | {'yes' if match else 'no'} |")
PY
