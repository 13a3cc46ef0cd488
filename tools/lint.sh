#!/usr/bin/env bash
# make lint: one definition per class name over the whole tree (tools/odr_check.py), then
# cppcheck, cppcheck's MISRA C:2012 addon and clang-tidy over firmware/ and hal/ (the MISRA pass
# also over the generated codec) with the checked-in configuration (.clang-tidy,
# tools/cppcheck-suppressions.txt, tools/misra-deviations.txt: every deviation with its reason).
# Zero findings or a non-zero exit.
set -euo pipefail
build=${1:-build}
cd "${HLAD_LINT_ROOT:-$(dirname "$0")/..}"
[ -f "$build/compile_commands.json" ] || { echo "lint: $build/compile_commands.json missing (make build)"; exit 1; }
python3 tools/odr_check.py firmware hal host_sim tests can_dbc
mapfile -t sources < <(git ls-files 'firmware/*.cpp' 'hal/*.cpp' | grep -v '^firmware/target/')
echo "lint: cppcheck on ${#sources[@]} files"
cppcheck --quiet --error-exitcode=1 --inline-suppr --std=c++17 --language=c++ \
  --enable=warning,performance,portability --suppressions-list=tools/cppcheck-suppressions.txt \
  -I . -I "$build/generated" "${sources[@]}"
codec=$build/generated/hlad/can_codec.cpp
[ -f "$codec" ] || { echo "lint: $codec missing (make build)"; exit 1; }
echo "lint: cppcheck --addon=misra (MISRA C:2012) on ${#sources[@]} files + the generated codec"
misra_out=$(mktemp)
trap 'rm -f "$misra_out"' EXIT
# Only the addon's findings count here (the plain checks ran above with their own settings).
cppcheck --quiet --std=c++17 --language=c++ --addon=misra --inline-suppr \
  --suppressions-list=tools/misra-deviations.txt -I . -I "$build/generated" \
  --template='{file}:{line}: {id} {message}' "${sources[@]}" "$codec" 2>"$misra_out" ||
  { cat "$misra_out"; echo "lint: cppcheck --addon=misra failed to run"; exit 1; }
grep -q -E '^cppcheck: error|^Traceback|Bailing out' "$misra_out" &&
  { cat "$misra_out"; echo "lint: cppcheck --addon=misra failed to run"; exit 1; }
misra_n=$(grep -c 'misra-c2012-' "$misra_out" || true)
if [ "$misra_n" -ne 0 ]; then
  grep 'misra-c2012-' "$misra_out" | sort -u
  echo "lint: $misra_n MISRA finding(s) outside tools/misra-deviations.txt"
  exit 1
fi
echo "lint: MISRA clean ($(grep -c '^misra-c2012-' tools/misra-deviations.txt) deviations, tools/misra-deviations.txt)"
echo "lint: clang-tidy on ${#sources[@]} files (+ -Wcomma: MISRA 12.3)"
# One clang-tidy per file, in parallel; each file's output is kept and its status counted.
tidy_dir=$(mktemp -d)
trap 'rm -f "$misra_out"; rm -rf "$tidy_dir"' EXIT
printf '%s\n' "${sources[@]}" | xargs -P "$(nproc 2>/dev/null || echo 2)" -I{} sh -c \
  'o="$2/$(echo "$1" | tr / _)"; clang-tidy --quiet -p "$0" --extra-arg=-Wcomma "$1" >"$o.log" 2>&1 || echo "$1" >"$o.fail"' \
  "$build" {} "$tidy_dir"
cat "$tidy_dir"/*.log | grep -v -E '^[0-9]+ warnings? (and [0-9]+ errors? )?generated' || true
if ls "$tidy_dir"/*.fail >/dev/null 2>&1; then
  echo "lint: clang-tidy findings in: $(cat "$tidy_dir"/*.fail | tr '\n' ' ')"
  exit 1
fi
echo "lint: clean"
