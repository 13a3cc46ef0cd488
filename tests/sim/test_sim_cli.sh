#!/usr/bin/env bash
# hlad-sim's command line: usage errors exit 2 and name the bad flag or file; a run writes the
# three files with the fixed header; ts of a file with itself is 1.
set -u
SIM=$1 TMP=$2
rm -rf "$TMP" && mkdir -p "$TMP"
fail=0
expect() {  # expect RC PATTERN -- CMD...
  local rc=$1 pat=$2
  shift 3
  out=$("$@" 2>&1)
  got=$?
  if [ "$got" != "$rc" ] || ! grep -q -- "$pat" <<< "$out"; then
    echo "FAIL: $* -> rc $got (want $rc), output: $out"
    fail=1
  else
    echo "ok: $* -> rc $got, '$pat'"
  fi
}
expect 2 "--scenario must be" -- "$SIM" run --scenario nope --case 1 --model HLM-A --out "$TMP/x"
expect 2 "--case must be 1..9" -- "$SIM" run --scenario constant-speed --case 10 --model HLM-A --out "$TMP/x"
expect 2 "--competitor 1|2|3 is required" -- "$SIM" run --scenario interaction --case 1 --model HLM-A --out "$TMP/x"
expect 2 "--model must be" -- "$SIM" run --scenario constant-speed --case 1 --model HLM-C --out "$TMP/x"
expect 2 "--lanes must be 1..8" -- "$SIM" run --scenario lanes --case 1 --model HLM-A --lanes 9 --out "$TMP/x"
expect 2 "--lanes must be 3..8 for three-lane" -- "$SIM" run --scenario three-lane --case 1 --model HLM-A --lanes 2 --out "$TMP/x"
expect 2 "--lane-width must be in \[2.5, 5\] m" -- "$SIM" run --scenario lanes --case 1 --model HLM-A --lane-width 5.5 --out "$TMP/x"
expect 2 "--lane-width must be in" -- "$SIM" run --scenario lanes --case 1 --model HLM-A --lane-width nan --out "$TMP/x"
expect 2 "apply to the real-road scenes only" -- "$SIM" run --scenario constant-speed --case 1 --model HLM-A --lanes 3 --out "$TMP/x"
expect 2 "--case must be 1..4 for curve" -- "$SIM" run --scenario curve --case 5 --model HLM-A --out "$TMP/x"
expect 2 "--out is required" -- "$SIM" run --scenario constant-speed --case 1 --model HLM-A
expect 2 "unknown argument '--frobnicate'" -- "$SIM" run --frobnicate
expect 2 "--case needs a value" -- "$SIM" run --scenario constant-speed --case
expect 2 "--out DIR is required" -- "$SIM" tables
expect 2 "usage: hlad-sim ts" -- "$SIM" ts only-one.csv
expect 1 "$TMP/missing.csv: cannot open" -- "$SIM" ts "$TMP/missing.csv" "$TMP/missing.csv"
expect 1 "--can nosuchcan0" -- "$SIM" run --scenario constant-speed --case 1 --model HLM-A --can nosuchcan0 --out "$TMP/h"
expect 0 "TTL" -- "$SIM" run --scenario constant-speed --case 1 --model HLM-A --out "$TMP/run"
for f in trajectory.csv metrics.json can.log; do
  [ -s "$TMP/run/$f" ] || { echo "FAIL: $TMP/run/$f missing"; fail=1; }
done
want='t,host_x,host_y,host_vx,host_yaw,host_delta_f,host_ax_cmd,host_kappa,host_mode,host_decision,v2_x,v2_y,v2_vx,v2_yaw,v3_x,v3_y,v3_vx,v3_yaw'
head -n 1 "$TMP/run/trajectory.csv" | grep -q "^$want" || { echo "FAIL: trajectory.csv header"; fail=1; }
[ "$(wc -l < "$TMP/run/trajectory.csv")" = 1502 ] || { echo "FAIL: not 1501 rows at 100 Hz"; fail=1; }
grep -Eq '^\([0-9]+\.[0-9]{6}\) sim0 [0-9A-F]{3}#([0-9A-F]{2}){8}$' "$TMP/run/can.log" ||
  { echo "FAIL: can.log not in candump -l format"; fail=1; }
expect 0 "TS 1.0000" -- "$SIM" ts "$TMP/run/trajectory.csv" "$TMP/run/trajectory.csv"
exit $fail
