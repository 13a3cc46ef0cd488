#!/usr/bin/env bash
# hlad-sim traffic's command line (docs/traffic.md, "Tests"): usage errors exit 2, run errors 1,
# each with one message naming the cause and no summary.csv; the same seed gives identical
# files (any --jobs); in-process and TraCI to a sumo server started here give identical files;
# two shards run through GNU parallel and merged give the one run's summary; faults reach the
# ECU in traffic; SUMO missing is named. Episodes of 10 s after 20 s of warm-up.
#
#   test_traffic_cli.sh HLAD_SIM TMP_DIR SUMO_DATA_DIR
set -u
SIM=$1 TMP=$2 DATA=$3
rm -rf "$TMP" && mkdir -p "$TMP"
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
SHORT=(--duration 10 --warmup 20 --density light)
# shellcheck source=tests/traffic/expect.sh
. "$(dirname "$0")/expect.sh"
no_summary() {  # no_summary DIR: a failed run leaves no summary.csv that looks complete
  [ ! -e "$1/summary.csv" ] && say "ok: no $1/summary.csv" || bad "$1/summary.csv exists after a failure"
}

# Usage errors.
expect 2 "unknown argument '--frobnicate'" -- "$SIM" traffic --frobnicate
expect 2 "--density must be light, medium or dense (got 'rush')" -- "$SIM" traffic --model HLM-A --density rush --out "$TMP/u"
expect 2 "--driver must be hlad, lc2013 or sl2015 (got 'krauss')" -- "$SIM" traffic --driver krauss --density light --out "$TMP/u"
expect 2 "--model HLM-A|HLM-B is required" -- "$SIM" traffic --density light --out "$TMP/u"
expect 2 "--driver lc2013 needs --lc-model lc2013" -- "$SIM" traffic --driver lc2013 --lc-model sl2015 --density light --out "$TMP/u"
expect 2 "--seeds must be A-B" -- "$SIM" traffic --model HLM-A --density light --seeds 5-2 --out "$TMP/u"
expect 2 "--traci must be HOST:PORT" -- "$SIM" traffic --model HLM-A --density light --traci localhost --out "$TMP/u"
expect 2 "--jobs applies to in-process runs" -- "$SIM" traffic --model HLM-A --density light --jobs 2 --traci 127.0.0.1:1 --out "$TMP/u"
expect 2 "--duration must be in (0," -- "$SIM" traffic --model HLM-A --density light --duration 9999 --out "$TMP/u"
expect 2 "--out DIR is required" -- "$SIM" traffic --model HLM-A --density light
no_summary "$TMP/u"

# A run, then run errors into the same folder: the old summary must not survive a failure.
expect 0 "hlad HLM-A" -- "$SIM" traffic --model HLM-A "${SHORT[@]}" --seeds 1-2 --jobs 2 --out "$TMP/a"
for f in summary.csv lane_changes.csv table.md plots/min_ttc.png 1/trajectory.csv 1/metrics.json 1/can.log; do
  [ -s "$TMP/a/$f" ] || bad "$TMP/a/$f missing"
done
head -n 1 "$TMP/a/summary.csv" | grep -q '^seed,driver,model,density,lc_model,collisions,min_gap_m,min_ttc_s,ttc_below_1p5_s,lane_changes,aborts,lc_duration_mean_s,peak_ay_mps2,mean_speed_mps,stuck_s,max_imposed_decel_mps2' ||
  bad "summary.csv header"
[ "$(wc -l < "$TMP/a/summary.csv")" = 3 ] || bad "summary.csv: not two episodes"
grep -Eq '^\([0-9]+\.[0-9]{6}\) sim0 [0-9A-F]{3}#([0-9A-F]{2}){8}$' "$TMP/a/1/can.log" || bad "can.log not in candump -l format"
cp -r "$TMP/a" "$TMP/e"
expect 1 "--net $TMP/missing.net.xml: cannot read" -- "$SIM" traffic --model HLM-A "${SHORT[@]}" --seeds 1-1 --net "$TMP/missing.net.xml" --out "$TMP/e"
no_summary "$TMP/e"
printf '<net><broken\n' > "$TMP/broken.net.xml"
expect 1 "In file '$TMP/broken.net.xml'" -- "$SIM" traffic --model HLM-A "${SHORT[@]}" --seeds 1-1 --net "$TMP/broken.net.xml" --out "$TMP/e"
no_summary "$TMP/e"
cat > "$TMP/one.nod.xml" <<'EOF'
<nodes><node id="a" x="-300" y="3"/><node id="b" x="2700" y="3"/></nodes>
EOF
cat > "$TMP/one.edg.xml" <<'EOF'
<edges><edge id="road" from="a" to="b" numLanes="1" speed="16.67" width="4.0"/></edges>
EOF
netconvert --node-files "$TMP/one.nod.xml" --edge-files "$TMP/one.edg.xml" --offset.disable-normalization true \
  -o "$TMP/one.net.xml" > /dev/null 2>&1
expect 1 "not the default road (1 lanes" -- "$SIM" traffic --model HLM-A "${SHORT[@]}" --seeds 1-1 --net "$TMP/one.net.xml" --out "$TMP/e"
cat > "$TMP/bad.rou.xml" <<'EOF'
<routes><flow id="f" route="nope" begin="0" end="100" vehsPerHour="600"/></routes>
EOF
expect 1 "The route 'nope' for flow 'f' is not known" -- "$SIM" traffic --model HLM-A --duration 10 --warmup 20 --demand "$TMP/bad.rou.xml" --seeds 1-1 --out "$TMP/e"
no_summary "$TMP/e"
expect 1 "--demand $TMP/none.rou.xml: cannot read" -- "$SIM" traffic --model HLM-A --duration 10 --demand "$TMP/none.rou.xml" --out "$TMP/e"
port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
expect 1 "--traci 127.0.0.1:$port: no SUMO server answers there" -- "$SIM" traffic --model HLM-A "${SHORT[@]}" --seeds 1-1 --traci "127.0.0.1:$port" --out "$TMP/e"
no_summary "$TMP/e"

# SUMO missing: its library hidden in a private mount namespace (needs root; skipped otherwise).
lib=$(ldconfig -p | awk '/libsumocpp.so / {print $NF; exit}')
if [ -n "$lib" ] && unshare -m true 2> /dev/null; then
  expect 1 "SUMO is not installed" -- unshare -m sh -c "mount --bind /dev/null '$lib' && exec '$SIM' traffic --model HLM-A ${SHORT[*]} --seeds 1-1 --out '$TMP/e'"
  no_summary "$TMP/e"
else
  say "skip: SUMO missing (needs root for a private mount namespace)"
fi

# The same seeds again, one job: identical files (timing.csv is the wall clock; no plots this time).
expect 0 "hlad HLM-A" -- "$SIM" traffic --model HLM-A "${SHORT[@]}" --seeds 1-2 --jobs 1 --no-plots --out "$TMP/b"
diff -r -x timing.csv -x plots "$TMP/a" "$TMP/b" > "$TMP/determinism.diff" && say "ok: the same seeds give identical files" ||
  bad "the same seeds differ: $(head -n 5 "$TMP/determinism.diff")"

# The same seed through TraCI to a sumo server on a free port: identical files.
port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
sumo -c "$DATA/road.sumocfg" --remote-port "$port" > "$TMP/sumo-server.log" 2>&1 &
server=$!
# sumo's start-up takes seconds on a loaded machine: wait up to 60 s for it to listen.
for _ in $(seq 600); do
  grep -q ":$(printf '%04X' "$port") .* 0A " /proc/net/tcp 2> /dev/null && break  # LISTEN, without connecting
  kill -0 "$server" 2> /dev/null || break
  sleep 0.1
done
expect 0 "hlad HLM-A" -- "$SIM" traffic --model HLM-A "${SHORT[@]}" --seeds 1-1 --traci "127.0.0.1:$port" --no-plots --out "$TMP/t"
for f in trajectory.csv metrics.json can.log episode.csv; do
  cmp -s "$TMP/a/1/$f" "$TMP/t/1/$f" && say "ok: TraCI = in-process: $f" || bad "TraCI and in-process differ in $f"
done
# A server still waiting for its client (a failed run) ignores SIGTERM inside accept(): SIGKILL
# after 5 s, so a failure is reported instead of a hang.
kill "$server" 2> /dev/null
for _ in $(seq 50); do
  kill -0 "$server" 2> /dev/null || break
  sleep 0.1
done
kill -9 "$server" 2> /dev/null
wait "$server" 2> /dev/null

# Two shards through GNU parallel, merged: the one run's summary.
parallel --will-cite "$SIM" traffic --model HLM-A "${SHORT[@]}" --seeds {}-{} --no-plots --out "$TMP/shard{}" '>' /dev/null '2>&1' ::: 1 2 ||
  bad "parallel shards failed"
expect 0 "hlad HLM-A" -- "$SIM" traffic --merge "$TMP/shard1" "$TMP/shard2" --no-plots --out "$TMP/m"
for f in summary.csv lane_changes.csv table.md; do
  cmp -s "$TMP/a/$f" "$TMP/m/$f" && say "ok: merged shards = one run: $f" || bad "merged shards differ from one run in $f"
done
expect 1 "is in another shard too" -- "$SIM" traffic --merge "$TMP/shard1" "$TMP/shard1" --out "$TMP/m2"
expect 1 "no complete summary.csv" -- "$SIM" traffic --merge "$TMP/e" --out "$TMP/m3"

# SUMO's own driver, and a fault on the bus path in traffic (the ECU leaves active).
expect 0 "SUMO sl2015" -- "$SIM" traffic --driver sl2015 "${SHORT[@]}" --seeds 1-1 --no-plots --out "$TMP/p"
awk -F, 'NR == 2 && ($2 != "sl2015" || $3 != "" || $5 != "sl2015" || $19 != "") {exit 1}' "$TMP/p/summary.csv" ||
  bad "SUMO driver row: $(sed -n 2p "$TMP/p/summary.csv")"
expect 0 "hlad HLM-B" -- "$SIM" traffic --model HLM-B "${SHORT[@]}" --seeds 1-1 --fault drop:VEH_EgoMotion@3+1 --no-plots --out "$TMP/f"
awk -F, 'NR == 2 && ($19 < 1 || $20 != 3) {exit 1}' "$TMP/f/summary.csv" &&
  say "ok: the dropped ego motion takes the ECU to fault in traffic" ||
  bad "fault in traffic: $(sed -n 2p "$TMP/f/summary.csv")"
exit $fail
