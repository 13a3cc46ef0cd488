#!/bin/sh
# No heap, no exception machinery, no run-time double, proven on the linked ECU images:
# fails when arm-none-eabi-nm shows any forbidden symbol, and names the objects that pull each
# one in (from the linker map's cross-reference table, -Wl,--cref).
#   tools/image_symbols.sh build/arm/hlad-ecu.elf build/arm/hlad-ecu-qemu.elf
set -u
NM=${NM:-arm-none-eabi-nm}
# Heap: malloc family and newlib's reentrant versions, sbrk; C++ operator new/delete (all
# overloads: _Znw* _Zna* _Zdl* _Zda*); exceptions and their run time; thread-safe statics;
# soft double (AEABI names and the libgcc __*df* names, conversions to and from double).
FORBIDDEN='^(malloc|free|calloc|realloc|_malloc_r|_free_r|_calloc_r|_realloc_r|_sbrk|_sbrk_r|_Znw.*|_Zna.*|_Zdl.*|_Zda.*|__cxa_throw|__cxa_allocate_exception|__cxa_begin_catch|__cxa_end_catch|__cxa_rethrow|__gxx_personality_v0|__cxa_guard_acquire|__cxa_guard_release|__cxa_atexit|_Unwind_Resume|__aeabi_d.*|__aeabi_[fil2u]*2d|__aeabi_ul2d|__aeabi_l2d|__[a-z]*df[0-9]|__extendsfdf2|__truncdfsf2|__float[a-z]*df|__fix[a-z]*df[a-z]*)$'
status=0
for elf in "$@"; do
  if [ ! -f "$elf" ]; then
    echo "image_symbols: $elf: no such image" >&2
    status=1
    continue
  fi
  bad=$($NM "$elf" | awk '{print $NF}' | grep -E "$FORBIDDEN" | sort -u)
  if [ -n "$bad" ]; then
    status=1
    echo "image_symbols: FAIL $elf contains forbidden symbols:"
    map="${elf%.elf}.map"
    for s in $bad; do
      echo "  $s"
      if [ -f "$map" ]; then
        # --cref table: the symbol's line names the defining object, the following indented
        # lines the objects that reference it (the module to fix).
        awk -v s="$s" 'found && /^[^ ]/ {exit} found {print "      referenced by " $1} $1==s {found=1; print "      defined in " $2}' "$map"
      fi
    done
  else
    echo "image_symbols: ok $elf (no heap, no exceptions, no soft double)"
  fi
done
exit $status
