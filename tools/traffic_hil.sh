#!/usr/bin/env bash
# The traffic episode's HIL variant (docs/traffic.md, "HIL"): hlad-sim traffic --can vcan0 drives
# build/bin/hlad-ecu --can vcan0 --sync as a separate process over SocketCAN in SUMO's traffic,
# compared with the embedded default on the same seed.
#
#   tools/traffic_hil.sh [BUILD_DIR]     (results in BUILD_DIR/traffic-hil)
#
# Where this kernel has no CAN the HIL episode runs in Debian's kernel under QEMU
# (tools/vcan/run-in-vcan.sh). Passes when the HIL episode's summary row equals the embedded one
# and TS (LCSS, Eq. 39-40, eps 0.5 m, 10 Hz) of the two host paths is at least 0.99. Inside the
# harness this script is re-entered with --guest.
set -euo pipefail
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(cd "$HERE/.." && pwd)
EPISODE=(--model HLM-B --driver hlad --density light --seeds 1-1 --duration 10 --warmup 20 --no-plots)
TS_MIN=0.99

if [ "${1:-}" = "--guest" ]; then  # inside the vcan environment: the HIL episode only
  bin=$2 out=$3
  "$bin/hlad-sim" traffic "${EPISODE[@]}" --can vcan0 --out "$out/hil" > "$out/hil.txt" 2> "$out/hil.err" || {
    echo "traffic-hil: FAILED: hlad-sim traffic ${EPISODE[*]} --can vcan0" >&2
    cat "$out/hil.err" >&2
    exit 1
  }
  exit 0
fi

BUILD=$(cd "${1:-$ROOT/build}" && pwd)
BIN=$BUILD/bin OUT=$BUILD/traffic-hil
for exe in hlad-sim hlad-ecu; do
  [ -x "$BIN/$exe" ] || { echo "traffic-hil: $BIN/$exe missing (make build)" >&2; exit 1; }
done
rm -rf "$OUT" && mkdir -p "$OUT"
"$BIN/hlad-sim" traffic "${EPISODE[@]}" --out "$OUT/embedded" > "$OUT/embedded.txt" 2> "$OUT/embedded.err" || {
  cat "$OUT/embedded.err" >&2
  exit 1
}
start=$(date +%s.%N)
"$ROOT/tools/vcan/run-in-vcan.sh" --timeout 600 --rw "$BUILD" -- "$HERE/traffic_hil.sh" --guest "$BIN" "$OUT"
wall=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN{printf "%.1f", b - a}')
for side in embedded hil; do cut -d, -f1-3 "$OUT/$side/1/trajectory.csv" > "$OUT/$side.xy.csv"; done
ts=$("$BIN/hlad-sim" ts "$OUT/embedded.xy.csv" "$OUT/hil.xy.csv" | awk '{print $2}')
row_e=$(sed -n 2p "$OUT/embedded/summary.csv") row_h=$(sed -n 2p "$OUT/hil/summary.csv")
transport=$(sed -n 's/.*"transport": "\(.*\)",/\1/p' "$OUT/hil/1/metrics.json")
same_traj=$(cmp -s "$OUT/embedded/1/trajectory.csv" "$OUT/hil/1/trajectory.csv" && echo ", trajectory identical" || true)
echo "traffic-hil: embedded: $row_e"
echo "traffic-hil: HIL ($transport): $row_h"
echo "traffic-hil: TS $ts$same_traj; HIL wall time (harness + episode) ${wall} s"
if [ "$row_e" != "$row_h" ] || ! awk -v t="$ts" -v m="$TS_MIN" 'BEGIN{exit !(t >= m)}'; then
  echo "traffic-hil: FAILED (the same summary row and TS >= $TS_MIN required)" >&2
  exit 1
fi
echo "traffic-hil: passed"
