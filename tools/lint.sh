#!/usr/bin/env bash
# make lint: cppcheck and clang-tidy over firmware/ and hal/ with the checked-in configuration
# (.clang-tidy, tools/cppcheck-suppressions.txt). Zero findings or a non-zero exit.
set -euo pipefail
build=${1:-build}
cd "$(dirname "$0")/.."
[ -f "$build/compile_commands.json" ] || { echo "lint: $build/compile_commands.json missing (make build)"; exit 1; }
mapfile -t sources < <(git ls-files 'firmware/*.cpp' 'hal/*.cpp' | grep -v '^firmware/target/')
echo "lint: cppcheck on ${#sources[@]} files"
cppcheck --quiet --error-exitcode=1 --inline-suppr --std=c++17 --language=c++ \
  --enable=warning,performance,portability --suppressions-list=tools/cppcheck-suppressions.txt \
  -I . -I "$build/generated" "${sources[@]}"
echo "lint: clang-tidy on ${#sources[@]} files"
clang-tidy --quiet -p "$build" "${sources[@]}" 2>&1 | grep -v -E '^[0-9]+ warnings? generated' || true
clang-tidy --quiet -p "$build" "${sources[@]}" >/dev/null 2>&1 || { echo "lint: clang-tidy findings"; exit 1; }
echo "lint: clean"
