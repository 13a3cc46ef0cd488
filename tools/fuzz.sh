#!/usr/bin/env bash
# make fuzz / make fuzz-short: every libFuzzer target for SECONDS each, from its checked-in seed
# corpus (tests/fuzz/corpus/<t>/; dbc: BUILD/fuzz-seeds/dbc/, made by the build; read only) into
# a work corpus under BUILD/fuzz-work/. Any crash,
# sanitizer report, invariant break (the harnesses abort()), timeout or out-of-memory fails.
# Prints per target: time, executions, exec/s, coverage (cov: edges, ft: features, libFuzzer's
# final DONE line), corpus size; the reproducer of a failure is BUILD/fuzz-work/<t>-crash-*.
#   usage: tools/fuzz.sh BUILD SECONDS [TARGET...]   (targets: ecu codec cli dbc)
set -uo pipefail
build=${1:?usage: tools/fuzz.sh BUILD SECONDS [TARGET...]}
secs=${2:?seconds}
shift 2
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(ecu codec cli dbc)
cd "$(dirname "$0")/.."
work=$build/fuzz-work
mkdir -p "$work"
declare -A maxlen=([ecu]=4096 [codec]=512 [cli]=1024 [dbc]=20000)
fail=0
rows=()
for t in "${targets[@]}"; do
  exe=$build/bin/hlad-fuzz-$t
  [ -x "$exe" ] || { echo "fuzz: $exe missing (make fuzz-build)"; exit 1; }
  seeds=tests/fuzz/corpus/$t
  [ "$t" != dbc ] || seeds=$build/fuzz-seeds/dbc  # made by the build from can_dbc/hlad.dbc
  [ -d "$seeds" ] || { echo "fuzz: $seeds missing"; exit 1; }
  mkdir -p "$work/$t"
  log=$work/$t.log
  echo "fuzz: $t for ${secs}s (seeds $seeds, log $log)"
  start=$(date +%s.%N)
  ASAN_OPTIONS=abort_on_error=1:detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$exe" "$work/$t" "$seeds" -max_total_time="$secs" -timeout=20 -rss_limit_mb=2048 \
    -max_len="${maxlen[$t]}" -print_final_stats=1 -artifact_prefix="$work/$t-" >"$log" 2>&1
  rc=$?
  end=$(date +%s.%N)
  done_line=$(grep -E '#[0-9]+[[:space:]]+DONE' "$log" | tail -1)
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  eps=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  cov=$(echo "$done_line" | sed -n 's/.*cov: \([0-9]*\).*/\1/p')
  ft=$(echo "$done_line" | sed -n 's/.* ft: \([0-9]*\).*/\1/p')
  corp=$(echo "$done_line" | sed -n 's/.*corp: \([0-9]*\/[0-9]*[a-zA-Z]*\).*/\1/p')
  wall=$(awk -v a="$start" -v b="$end" 'BEGIN{printf "%.1f", b-a}')
  result=ok
  if [ $rc -ne 0 ]; then
    result="FAILED (exit $rc)"
    fail=1
    grep -E 'INVARIANT BROKEN|ERROR: (AddressSanitizer|libFuzzer)|runtime error|SUMMARY' "$log" | head -5
    ls "$work/$t"-* 2>/dev/null | head -3
  fi
  rows+=("$(printf '%-6s %7ss %10s %8s %6s %7s %12s  %s' "$t" "$wall" "${execs:-?}" "${eps:-?}" "${cov:-?}" "${ft:-?}" "${corp:-?}" "$result")")
done
echo
printf '%-6s %8s %10s %8s %6s %7s %12s  %s\n' target time execs exec/s cov ft corpus result
for r in "${rows[@]}"; do echo "$r"; done
exit $fail
