#!/bin/sh
# No heap, no exception machinery, no run-time double, proven on the linked ECU images:
# fails when arm-none-eabi-nm shows any forbidden symbol, and names the project objects that
# pull each one in, following library-internal references (e.g. __aeabi_f2lz -> __fixunssfdi
# -> __aeabi_dmul) through the linker map's cross-reference table (-Wl,--cref).
#   tools/image_symbols.sh build/arm/hlad-ecu.elf build/arm/hlad-ecu-qemu.elf
NM=${NM:-arm-none-eabi-nm} exec python3 - "$@" <<'PY'
import os, re, subprocess, sys

# Heap: malloc family and newlib's reentrant versions, sbrk; C++ operator new/delete (all
# overloads: _Znw* _Zna* _Zdl* _Zda*); exceptions and their run time; thread-safe statics;
# soft double (AEABI names and the libgcc __*df* names, conversions to and from double).
FORBIDDEN = re.compile(
    r"^(malloc|free|calloc|realloc|_malloc_r|_free_r|_calloc_r|_realloc_r|_sbrk|_sbrk_r|"
    r"_Znw.*|_Zna.*|_Zdl.*|_Zda.*|__cxa_throw|__cxa_allocate_exception|__cxa_begin_catch|"
    r"__cxa_end_catch|__cxa_rethrow|__gxx_personality_v0|__cxa_guard_acquire|"
    r"__cxa_guard_release|__cxa_atexit|_Unwind_Resume|__aeabi_d.*|__aeabi_[fil2u]*2d|"
    r"__aeabi_ul2d|__aeabi_l2d|__[a-z]*df[0-9]|__extendsfdf2|__truncdfsf2|__float[a-z]*df|"
    r"__fix[a-z]*df[a-z]*)$")


def cref(map_path):
    """symbol -> (defining object, [referencing objects]) from the map's cross-reference table."""
    table, sym = {}, None
    in_table = False
    with open(map_path) as f:
        for line in f:
            if line.startswith("Cross Reference Table"):
                in_table = True
                continue
            if not in_table or not line.strip() or line.startswith("Symbol"):
                continue
            if not line[0].isspace():
                p = line.split()
                sym = p[0]
                table[sym] = (p[1] if len(p) > 1 else "?", [])
            elif sym:
                table[sym][1].append(line.strip())
    return table


def project_users(sym, table, depth=0, seen=None):
    """Objects outside the toolchain's libraries that (transitively) reference sym."""
    seen = set() if seen is None else seen
    users = []
    for obj in table.get(sym, ("", []))[1]:
        if obj in seen or depth > 8:
            continue
        seen.add(obj)
        if "/usr/lib/" in obj:  # a libgcc/newlib member: who uses what it defines?
            for s2, (definer, _) in table.items():
                if definer == obj:
                    users += [f"{u} (via {s2})" if "via" not in u else u
                              for u in project_users(s2, table, depth + 1, seen)]
        else:
            users.append(obj)
    return users


status = 0
for elf in sys.argv[1:]:
    if not os.path.isfile(elf):
        print(f"image_symbols: {elf}: no such image")
        status = 1
        continue
    names = {l.split()[-1] for l in subprocess.run([os.environ.get("NM", "arm-none-eabi-nm"), elf],
             check=True, capture_output=True, text=True).stdout.splitlines() if l.strip()}
    bad = sorted(n for n in names if FORBIDDEN.match(n))
    if not bad:
        print(f"image_symbols: ok {elf} (no heap, no exceptions, no soft double)")
        continue
    status = 1
    print(f"image_symbols: FAIL {elf} contains forbidden symbols: {' '.join(bad)}")
    map_path = elf[:-4] + ".map" if elf.endswith(".elf") else elf + ".map"
    if os.path.isfile(map_path):
        table = cref(map_path)
        culprits = {}
        for s in bad:
            for u in project_users(s, table):
                culprits.setdefault(u, set()).add(s)
        for obj, syms in sorted(culprits.items()):
            print(f"  pulled in by {obj}: {' '.join(sorted(syms))}")
sys.exit(status)
PY
