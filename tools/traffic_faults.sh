#!/usr/bin/env bash
# make traffic-faults: the fault matrix's kinds in SUMO traffic (docs/model.md, "Minimal-risk
# manoeuvres"): every fault kind at 10 s after the host's entry, lasting 5 and 30 s, hlad HLM-A and
# HLM-B, medium density, SEEDS (default 1-2), 60 s episodes, into BUILD/traffic_faults/.
#
#   tools/traffic_faults.sh BUILD_DIR [SEEDS] [JOBS]
#
# Prints one line per cell (fault, model, episodes, collisions, min gap, highest mode) and the
# totals; exit 1 when an episode collides or fails to run.
set -euo pipefail
BUILD=$(cd "${1:-build}" && pwd)
SEEDS=${2:-1-2}
JOBS=${3:-$(nproc 2>/dev/null || echo 2)}
SIM=$BUILD/bin/hlad-sim
OUT=$BUILD/traffic_faults
[ -x "$SIM" ] || { echo "traffic-faults: $SIM missing (make build)" >&2; exit 1; }
rm -rf "$OUT"
mkdir -p "$OUT"
start=$(date +%s.%N)
cells=0 episodes=0 collided=0
for d in 5 30; do
  for spec in "drop:VEH_EgoMotion@10+$d" "corrupt:VEH_EgoPose@10+$d,share=1" "freeze:VEH_SteerStatus@10+$d" \
              "range:VEH_ObjMotion_0@10+$d" "delay:VEH_LaneInfo@10+$d,by=0.6" "flood@10+$d" \
              "spoof:ECU_SteeringCmd@10+$d" "actuator@10+$d" "reset@10"; do
    [ "$d" = 30 ] && [ "${spec%%@*}" = reset ] && continue  # a reset has no duration
    for model in HLM-A HLM-B; do
      name="${spec%%[:@]*}_${d}s_${model}"
      "$SIM" traffic --model "$model" --driver hlad --density medium --seeds "$SEEDS" --jobs "$JOBS" \
        --duration 60 --no-plots --fault "$spec" --out "$OUT/$name" > "$OUT/$name.txt" 2> "$OUT/$name.err" || {
        echo "traffic-faults: FAILED: $spec $model" >&2
        cat "$OUT/$name.err" >&2
        exit 1
      }
      # summary.csv: collisions (6th), min_gap_m (7th), mode_max (20th)
      line=$(awk -F, -v s="$spec" -v m="$model" 'NR > 1 { n++; c += $6; if (g == "" || $7 < g) g = $7; if ($20 > mm) mm = $20 }
        END { printf "%-40s %-6s episodes %d collisions %d min_gap_m %.2f mode_max %d\n", s, m, n, c, g, mm }' \
        "$OUT/$name/summary.csv")
      echo "$line"
      cells=$((cells + 1))
      episodes=$((episodes + $(awk 'NR > 1' "$OUT/$name/summary.csv" | wc -l)))
      collided=$((collided + $(awk -F, 'NR > 1 && $6 > 0' "$OUT/$name/summary.csv" | wc -l)))
    done
  done
done
wall=$(echo "$(date +%s.%N) - $start" | bc)
echo "traffic-faults: $cells cells, $episodes episodes, $collided with a collision, ${wall%.*} s wall"
[ "$collided" -eq 0 ]
