#!/usr/bin/env bash
# make coverage: line, function and branch coverage of firmware/ and hal/ from every host ctest
# plus the vcan runs (test_socketcan, test_ecu_vcan, test_busload_vcan), printed as a summary and
# per file. The build (BUILD, default build/coverage) is Debug (-O0, so the branches gcov counts
# are the source's) with --coverage (-DHLAD_COVERAGE=ON).
# The vcan runs go through tools/vcan/run-in-vcan.sh: in its QEMU mode the guest sees the host's /
# read-only and BUILD writable at the same path (--rw), so the .gcda files land in BUILD as for a
# direct run. An excluded line or branch carries a GCOVR_EXCL comment saying why it cannot run.
#   usage: tools/coverage.sh [BUILD]     (JOBS: parallel jobs, default nproc)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/coverage}
jobs=${JOBS:-$(nproc 2>/dev/null || echo 2)}
t0=$(date +%s)
mkdir -p "$build"
# -O0 with the coverage counters runs the closed-loop tests 50-200 times slower than Release
# (test_faults: 4.8 s there, over 960 s here on a loaded 2-core machine): time-outs x 20.
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Debug -DHLAD_COVERAGE=ON -DHLAD_TEST_TIMEOUT_SCALE=20 \
  > "$build/configure.log" 2>&1 ||
  { cat "$build/configure.log"; exit 1; }
cmake --build "$build" -j "$jobs"
t_build=$(date +%s)
abs=$(cd "$build" && pwd)
find "$abs" -name '*.gcda' -delete
status=0
(cd "$build" && ctest -j "$jobs" --output-on-failure) || status=1
for t in test_socketcan test_ecu_vcan test_busload_vcan; do
  tools/vcan/run-in-vcan.sh --timeout 900 --rw "$abs" -- "$abs/bin/$t" || status=1
done
t_tests=$(date +%s)
gcovr_args=(--root . --object-directory "$abs" --filter 'firmware/' --filter 'hal/' --exclude-unreachable-branches
            --exclude-throw-branches)
gcovr "${gcovr_args[@]}" --json "$abs/coverage.json"
echo "== coverage of firmware/ and hal/: lines per file"
gcovr --add-tracefile "$abs/coverage.json" --root . --txt
echo "== branches per file"
gcovr --add-tracefile "$abs/coverage.json" --root . --txt --branches
echo "== summary"
gcovr --add-tracefile "$abs/coverage.json" --root . --print-summary --txt /dev/null
echo "coverage: build $((t_build - t0)) s, tests and vcan runs $((t_tests - t_build)) s, report $(($(date +%s) - t_tests)) s"
[ $status -eq 0 ] || { echo "coverage: a test failed (figures above are from the runs that finished)"; exit 1; }
