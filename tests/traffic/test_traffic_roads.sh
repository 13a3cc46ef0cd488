#!/usr/bin/env bash
# hlad-sim traffic on the curve and the three-lane motorway (docs/traffic.md, "Roads"): each road
# with hlad's ECU for both models, a few seeds of a short episode in medium traffic: no
# collision, the host on the road and on its lane centre on the curve between lane changes
# (lateral error in the road frame), lane changes (on the motorway to the left and to the right);
# and the refusals: an unknown --road, a net that is not the road asked for.
#
#   test_traffic_roads.sh HLAD_SIM TMP_DIR SUMO_DATA_DIR ROAD_SOURCE_DIR
set -u
SIM=$1 TMP=$2 DATA=$3 SRC=$4
rm -rf "$TMP" && mkdir -p "$TMP"
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
# shellcheck source=tests/traffic/expect.sh
. "$(dirname "$0")/expect.sh"

# Refusals: no summary, one message.
expect 2 "--road must be straight, curve or motorway3 (got 'autobahn')" -- "$SIM" traffic --model HLM-A --density light --road autobahn --out "$TMP/u"
expect 2 "--duration must be at most 136 s on --road motorway3" -- "$SIM" traffic --model HLM-A --density light --road motorway3 --duration 140 --out "$TMP/u"
expect 1 "The edge 'c1' within the route 'road' is not known" -- "$SIM" traffic --model HLM-A --density light --duration 5 --warmup 5 --road curve --net "$DATA/road.net.xml" --seeds 1-1 --out "$TMP/e"
# The curve with its third node 0.5 m off: every edge is there, its lanes are not on the road.
sed 's/374\.241,287\.316/374.741,287.316/; s/x="374\.241"/x="374.741"/' "$SRC/curve.edg.xml" > "$TMP/bent.edg.xml"
sed 's/x="374\.241"/x="374.741"/' "$SRC/curve.nod.xml" > "$TMP/bent.nod.xml"
netconvert --node-files "$TMP/bent.nod.xml" --edge-files "$TMP/bent.edg.xml" --offset.disable-normalization true \
  -o "$TMP/bent.net.xml" > /dev/null 2>&1 || bad "netconvert of the bent curve"
expect 1 "not the curve road (lane 0 point" -- "$SIM" traffic --model HLM-A --density light --duration 5 --warmup 5 --road curve --net "$TMP/bent.net.xml" --seeds 1-1 --out "$TMP/e"
expect 1 "not the motorway3 road (2 lanes, the ECU's road has 3)" -- "$SIM" traffic --model HLM-A --density light --duration 5 --warmup 5 --road motorway3 --net "$DATA/road.net.xml" --seeds 1-1 --out "$TMP/e"
expect 1 "not the default road (3 lanes, the ECU's road has 2)" -- "$SIM" traffic --model HLM-A --density light --duration 5 --warmup 5 --net "$DATA/motorway3.net.xml" --seeds 1-1 --out "$TMP/e"
expect 1 "not the default road (road_0 is not the straight line" -- "$SIM" traffic --model HLM-A --density light --duration 5 --warmup 5 --net "$DATA/curve.net.xml" --seeds 1-1 --out "$TMP/e"
[ ! -e "$TMP/e/summary.csv" ] && [ ! -e "$TMP/u/summary.csv" ] && say "ok: no summary after a refusal" || bad "a summary after a refusal"

# columns of summary.csv: 6 collisions, 10 lane_changes, 20 mode_max
# columns of trajectory.csv: 2 host_x, 3 host_y, 6 host_lane, 7 host_mode, 9 host_lc_state
check_road() {  # check_road NAME LANES DIR
  local name=$1 lanes=$2 dir=$3
  awk -F, -v n="$name" 'NR > 1 && ($6 != 0 || $20 != 1) {print "FAIL: " n " seed " $1 ": collisions " $6 ", mode_max " $20; bad = 1}
    END {exit bad}' "$dir/summary.csv" && say "ok: $name: no collision, the ECU active throughout" || fail=1
  local changes
  changes=$(awk -F, 'NR > 1 {s += $10} END {print s + 0}' "$dir/summary.csv")
  [ "$changes" -gt 0 ] && say "ok: $name: $changes lane changes" || bad "$name: no lane change"
  for t in "$dir"/*/trajectory.csv; do
    # On the road: the host's centre within the outer lanes' centres +- 1 m (the road's edges
    # are 2 m beyond them). Lane keeping (the ECU active, no lane change for 3 s, the curves'
    # entries and exits included): within 0.2 m of its lane centre.
    awk -F, -v lanes="$lanes" -v f="$t" 'NR > 1 {
        if ($3 < -4.0 || $3 > -3.0 + 4.0 * (lanes - 1) + 1.0) {print "FAIL: " f " t=" $1 ": off the road, y = " $3; bad = 1; exit}
        if ($7 != 1 || $9 != 0) since = $1
        if ($1 - since >= 3.0) {e = $3 - (-3.0 + 4.0 * $6); if (e < 0) e = -e; if (e > m) {m = e; at = $1; s = $2}}
      } END {if (!bad) printf "ok: %s: on the road, lane-keeping error max %.3f m (t = %s s, %s m along)\n", f, m, at, s
        if (m > 0.2) {print "FAIL: lane keeping"; bad = 1}; exit bad}' "$t" ||
      fail=1
  done
}

for model in HLM-A HLM-B; do
  expect 0 "hlad $model" -- "$SIM" traffic --model "$model" --density medium --road curve --duration 60 --seeds 1-2 --jobs 2 --no-plots --out "$TMP/curve_$model"
  check_road curve 2 "$TMP/curve_$model"
  expect 0 "hlad $model" -- "$SIM" traffic --model "$model" --density medium --road motorway3 --duration 60 --seeds 1-2 --jobs 2 --no-plots --out "$TMP/motorway3_$model"
  check_road motorway3 3 "$TMP/motorway3_$model"
done
# On three lanes the host changes both ways: to the left (to_lane > from_lane) and back right.
left=$(cat "$TMP"/motorway3_*/lane_changes.csv | awk -F, '$6 ~ /^[0-9]+$/ && $7 > $6' | wc -l)
right=$(cat "$TMP"/motorway3_*/lane_changes.csv | awk -F, '$6 ~ /^[0-9]+$/ && $7 < $6' | wc -l)
[ "$left" -gt 0 ] && [ "$right" -gt 0 ] && say "ok: motorway3: $left changes left, $right right" ||
  bad "motorway3: $left changes left, $right right (want both)"
exit $fail
