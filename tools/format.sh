#!/usr/bin/env bash
# make format / the clang-format part of make lint: the project's .clang-format over every tracked
# C/C++ source. `--check` changes nothing, prints each file that differs and fails if any does.
set -euo pipefail
cd "$(dirname "$0")/.."
mapfile -t files < <(git ls-files 'firmware/*' 'hal/*' 'can_dbc/*' 'host_sim/*' 'tests/*' 'tools/*' |
  grep -E '\.(c|h|cpp|hpp)$')
if [ "${1:-}" != "--check" ]; then
  clang-format -i "${files[@]}"
  echo "format: ${#files[@]} files formatted"
  exit 0
fi
differ=0
for f in "${files[@]}"; do
  if ! clang-format --dry-run --Werror "$f" >/dev/null 2>&1; then
    echo "format: $f differs from .clang-format ($(clang-format --dry-run "$f" 2>&1 | grep -c 'warning:') lines)"
    differ=$((differ + 1))
  fi
done
if [ "$differ" -ne 0 ]; then
  echo "format: $differ of ${#files[@]} files differ (make format fixes them)"
  exit 1
fi
echo "format: ${#files[@]} files, zero differences from .clang-format"
