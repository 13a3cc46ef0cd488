#!/usr/bin/env bash
# make traffic: the default traffic study (docs/traffic.md, "The default study") into BUILD/traffic/;
# make traffic-roads: the same on the curve and the motorway (ROAD=curve|motorway3, "Roads") into
# BUILD/traffic-ROAD/.
#
#   [ROAD=NAME] tools/traffic.sh BUILD_DIR [SEEDS] [JOBS] [full]     (defaults: build, 1-20, nproc)
#
# Cells: per density light/medium/dense, hlad HLM-A and HLM-B and SUMO's LC2013 driver in LC2013
# traffic, SUMO's SL2015 driver in SL2015 (sublane) traffic; with `full` also hlad HLM-A and
# HLM-B in SL2015 traffic (the sublane model costs 3-5x, so not in the default). Each cell over
# SEEDS with JOBS episodes in parallel (BUILD/traffic/cells/<cell>/), then one merge:
# BUILD/traffic/summary.csv, lane_changes.csv, table.md (printed) and plots/.
set -euo pipefail
BUILD=$(cd "${1:-build}" && pwd)
SEEDS=${2:-1-20}
JOBS=${3:-$(nproc 2>/dev/null || echo 2)}
FULL=${4:-}
ROAD=${ROAD:-straight}
SIM=$BUILD/bin/hlad-sim
OUT=$BUILD/traffic
[ "$ROAD" = straight ] || OUT=$BUILD/traffic-$ROAD
[ -x "$SIM" ] || { echo "traffic: $SIM missing (make build)" >&2; exit 1; }
rm -rf "$OUT"
mkdir -p "$OUT/cells"
start=$(date +%s.%N)
dirs=()
run_cell() {  # NAME ARGS...
  local name=$1
  shift
  "$SIM" traffic "$@" --road "$ROAD" --seeds "$SEEDS" --jobs "$JOBS" --out "$OUT/cells/$name" > "$OUT/cells/$name.txt" 2> "$OUT/cells/$name.err" || {
    echo "traffic: FAILED: hlad-sim traffic $* --seeds $SEEDS" >&2
    cat "$OUT/cells/$name.err" >&2
    exit 1
  }
  tail -n 1 "$OUT/cells/$name.err" >&2
  dirs+=("$OUT/cells/$name")
}
for density in light medium dense; do
  run_cell "hlad_HLM-A_${density}_lc2013" --model HLM-A --driver hlad --density "$density"
  run_cell "hlad_HLM-B_${density}_lc2013" --model HLM-B --driver hlad --density "$density"
  run_cell "lc2013_${density}_lc2013" --driver lc2013 --density "$density"
  run_cell "sl2015_${density}_sl2015" --driver sl2015 --density "$density"
  if [ "$FULL" = full ]; then
    run_cell "hlad_HLM-A_${density}_sl2015" --model HLM-A --driver hlad --density "$density" --lc-model sl2015
    run_cell "hlad_HLM-B_${density}_sl2015" --model HLM-B --driver hlad --density "$density" --lc-model sl2015
  fi
done
"$SIM" traffic --merge "${dirs[@]}" --out "$OUT"
wall=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN{printf "%.0f", b - a}')
echo "traffic: the $ROAD road's study in ${wall} s wall on $JOBS jobs; table $OUT/table.md, plots $OUT/plots/"
