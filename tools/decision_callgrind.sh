#!/bin/sh
# Instructions per slice of the decision's game (host x86-64 proxy of the Cortex-M4 count):
# tools/decision_callgrind.sh [build dir]   (needs valgrind; builds decision_slice_probe)
set -eu
B=${1:-build/dev}
cmake --build "$B" --target decision_slice_probe -j2 >/dev/null
P=$(find "$B" -name decision_slice_probe -type f | head -1)
T=$(mktemp -d)
for s in 0 1 2; do
  line="situation $s:"
  k=0
  while [ $k -lt 10 ]; do
    valgrind --tool=callgrind --toggle-collect=measured_slice --callgrind-out-file="$T/cg" "$P" $k $s \
      >"$T/out" 2>/dev/null
    n=$(callgrind_annotate "$T/cg" 2>/dev/null | awk '/PROGRAM TOTALS/ {gsub(",","",$1); print $1}')
    line="$line $n"
    grep -q 'done=1' "$T/out" && break
    k=$((k + 1))
  done
  echo "$line"
done
rm -rf "$T"
