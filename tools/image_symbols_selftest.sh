#!/bin/sh
# The check of tools/image_symbols.sh must be able to fail: an object that uses the heap,
# operator new, an exception and a run-time double has to be rejected with each symbol named.
set -u
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat > "$tmp/bad.cpp" <<'CPP'
#include <cstdlib>
double scale(double x) { return x * 2.5 + 1.0; }
void* grab() { return std::malloc(16); }
int* make() { return new int(3); }
void boom() { throw 1; }
CPP
arm-none-eabi-g++ -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -O2 -c \
  "$tmp/bad.cpp" -o "$tmp/bad.elf" || exit 1
out=$("$(dirname "$0")/image_symbols.sh" "$tmp/bad.elf")
if [ $? -eq 0 ]; then
  echo "image_symbols selftest: FAIL the checker accepted an object with heap/new/throw/double"
  exit 1
fi
for s in malloc _Znwj __cxa_throw __cxa_allocate_exception __aeabi_dmul __aeabi_dadd; do
  case "$out" in
    *"$s"*) ;;
    *) echo "image_symbols selftest: FAIL $s not reported"; echo "$out"; exit 1 ;;
  esac
done
echo "image_symbols selftest: ok (heap, new, throw and double are all caught)"
