#!/usr/bin/env bash
# make hil: the two-process run over vcan compared with the embedded default.
#
#   tools/hil.sh [BUILD_DIR]        (default build; binaries in BUILD_DIR/bin, results in BUILD_DIR/hil)
#
# For one case of each set (and the interaction set's tightest case), runs
#   1. the embedded default: hlad-sim run ... (the ECU cycle in-process on the loopback bus);
#   2. HIL: hlad-sim run ... --can vcan0, which drives build/bin/hlad-ecu --can vcan0 --sync as a
#      separate process over SocketCAN, lock-stepped by SIM_Sync. Where the host kernel has no CAN,
#      all HIL runs share one boot of Debian's kernel under QEMU (tools/vcan/run-in-vcan.sh);
#   3. compares: TS (LCSS, Eq. 40-41, eps 0.5 m, 10 Hz) >= 0.99 and the same decision times within
#      one 10 ms cycle.
# Exit 0 when every case agrees. Inside the harness this script is re-entered with --guest.
set -euo pipefail
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(cd "$HERE/.." && pwd)

CASES=(
  "constant-speed 5 HLM-B 0"
  "interaction 3 HLM-A 1"
  "interaction 2 HLM-B 2"
)
TS_MIN=0.99
CYCLE_S=0.01

run_case() {  # BIN OUTDIR set case model competitor [--can IFACE]
  local bin=$1 out=$2 set=$3 c=$4 model=$5 comp=$6
  shift 6
  local args=(run --scenario "$set" --case "$c" --model "$model" --out "$out")
  [ "$comp" != 0 ] && args+=(--competitor "$comp")
  "$bin/hlad-sim" "${args[@]}" "$@" > "$out.txt" 2> "$out.err" || {
    echo "hil: FAILED: hlad-sim ${args[*]} $*" >&2
    cat "$out.err" >&2
    return 1
  }
}

name_of() { set -- $1; echo "${1}_case${2}_${3}$([ "$4" != 0 ] && echo "_c$4")"; }

if [ "${1:-}" = "--guest" ]; then  # inside the vcan environment: the HIL runs only
  bin=$2 out=$3
  for c in "${CASES[@]}"; do
    n=$(name_of "$c")
    mkdir -p "$out/hil"
    set -- $c
    run_case "$bin" "$out/hil/$n" "$1" "$2" "$3" "$4" --can vcan0
    tail -n 1 "$out/hil/$n.err" >&2
  done
  exit 0
fi

BUILD=$(cd "${1:-$ROOT/build}" && pwd)
BIN=$BUILD/bin OUT=$BUILD/hil
for exe in hlad-sim hlad-ecu; do
  [ -x "$BIN/$exe" ] || { echo "hil: $BIN/$exe missing (make build)" >&2; exit 1; }
done
rm -rf "$OUT"
mkdir -p "$OUT/embedded"
for c in "${CASES[@]}"; do
  n=$(name_of "$c")
  set -- $c
  run_case "$BIN" "$OUT/embedded/$n" "$1" "$2" "$3" "$4"
done
start=$(date +%s.%N)
"$ROOT/tools/vcan/run-in-vcan.sh" --timeout 600 --rw "$BUILD" -- "$HERE/hil.sh" --guest "$BIN" "$OUT"
hil_wall=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN{printf "%.1f", b - a}')

decisions() { sed -n 's/.*"decision_times_s": \[\(.*\)\].*/\1/p' "$1" | tr -d ' '; }
fail=0
printf '%-28s %-8s %-22s %-22s %s\n' case TS "decisions embedded" "decisions HIL" verdict
for c in "${CASES[@]}"; do
  n=$(name_of "$c")
  e=$OUT/embedded/$n h=$OUT/hil/$n
  ts=$("$BIN/hlad-sim" ts "$e/trajectory.csv" "$h/trajectory.csv" | awk '{print $2}')
  de=$(decisions "$e/metrics.json") dh=$(decisions "$h/metrics.json")
  # Same number of decision changes, each within one cycle.
  same=$(awk -v a="$de" -v b="$dh" -v tol="$CYCLE_S" 'BEGIN{
    na = split(a, x, ","); nb = split(b, y, ",");
    if (na != nb) { print "no"; exit }
    for (i = 1; i <= na; i++) { d = x[i] - y[i]; if (d < 0) d = -d; if (d > tol + 1e-9) { print "no"; exit } }
    print "yes" }')
  ok=$(awk -v t="$ts" -v m="$TS_MIN" 'BEGIN{print (t >= m) ? "yes" : "no"}')
  identical=$(cmp -s "$e/trajectory.csv" "$h/trajectory.csv" && echo ", trajectory identical" || true)
  verdict=FAIL
  [ "$ok" = yes ] && [ "$same" = yes ] && verdict="ok$identical"
  [ "$verdict" = FAIL ] && fail=1
  printf '%-28s %-8s %-22s %-22s %s\n' "$n" "$ts" "[${de}]" "[${dh}]" "$verdict"
done
echo "hil: HIL wall time (harness + all runs) ${hil_wall} s; $(cat "${HLAD_VCAN_CACHE:-$ROOT/build/vcan}/last-run.txt" 2>/dev/null || true)"
if [ $fail -ne 0 ]; then
  echo "hil: FAILED (TS >= $TS_MIN and decision times within one cycle required)" >&2
  exit 1
fi
echo "hil: passed"
