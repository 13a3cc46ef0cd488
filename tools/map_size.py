#!/usr/bin/env python3
"""Where an image's flash goes: the linker map's input sections by object and by symbol.

    tools/map_size.py build/arm/hlad-ecu.map [--top 40] [--by object|symbol]

Reads the GNU ld map (-Wl,-Map) of an image and sums, for the output sections that load from
flash (.isr_vector, .text, .ARM.exidx, .data's initialisers), the size of every input section by
the object (archive member) it came from, or by the input section's name (with -ffunction-sections
and -fdata-sections, one function or constant each; demangled with c++filt when it is there).
Fill between input sections is reported as alignment. Python 3 standard library.
"""
import argparse
import re
import shutil
import subprocess
import sys

FLASH_OUTPUTS = (".isr_vector", ".text", ".ARM.exidx", ".data")
SECTION = re.compile(r"^ (\.[^\s]+)(?:\s+(0x[0-9a-f]+)\s+(0x[0-9a-f]+)\s+(.+))?$")
CONT = re.compile(r"^\s+(0x[0-9a-f]+)\s+(0x[0-9a-f]+)\s+(.+)$")
OUTPUT = re.compile(r"^(\.[^\s]+)\s+(0x[0-9a-f]+)\s+(0x[0-9a-f]+)")


def object_name(path):
    m = re.search(r"([^/()]+)\(([^)]+)\)$", path)  # lib.a(member.o)
    if m:
        return f"{m.group(1)}({m.group(2)})"
    return path.rsplit("/", 1)[-1]


def parse(map_path):
    """Yields (output section, input section, address, size, object) of the loaded sections."""
    lines = open(map_path, encoding="utf-8", errors="replace").read().splitlines()
    try:
        start = lines.index("Linker script and memory map")
    except ValueError:
        sys.exit(f"{map_path}: not a GNU ld map (no memory map)")
    out = None
    pending = None
    for line in lines[start + 1:]:
        m = OUTPUT.match(line)
        if m:
            out = m.group(1)
            pending = None
            continue
        if out not in FLASH_OUTPUTS:
            continue
        if pending is not None:
            c = CONT.match(line)
            pending_name = pending
            pending = None
            if c:
                yield out, pending_name, int(c.group(1), 16), int(c.group(2), 16), object_name(c.group(3))
                continue
        s = SECTION.match(line)
        if s:
            if s.group(2) is None:
                pending = s.group(1)  # name too long: address, size and object on the next line
            else:
                yield out, s.group(1), int(s.group(2), 16), int(s.group(3), 16), object_name(s.group(4))


def demangle(names):
    tool = shutil.which("arm-none-eabi-c++filt") or shutil.which("c++filt")
    if not tool or not names:
        return {n: n for n in names}
    raw = [n.split(".", 2)[-1] if n.startswith((".text.", ".rodata.", ".data.")) else n for n in names]
    res = subprocess.run([tool], input="\n".join(raw), capture_output=True, text=True, check=True)
    return dict(zip(names, res.stdout.splitlines()))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("map")
    ap.add_argument("--top", type=int, default=40)
    ap.add_argument("--by", choices=("object", "symbol"), default="object")
    args = ap.parse_args()
    rows = [r for r in parse(args.map) if r[3] > 0]
    # The .data output section is in RAM; its initialisers are what loads from flash (same size).
    total = sum(r[3] for r in rows)
    sums = {}
    for out, name, _addr, size, obj in rows:
        key = obj if args.by == "object" else (name, obj)
        sums[key] = sums.get(key, 0) + size
    if args.by == "symbol":
        names = demangle(sorted({k[0] for k in sums}))
        sums = {(names[k[0]], k[1]): v for k, v in sums.items()}
    print(f"{args.map}: {total} B in {len(rows)} input sections of {', '.join(FLASH_OUTPUTS)}")
    for key, size in sorted(sums.items(), key=lambda kv: -kv[1])[: args.top]:
        label = key if args.by == "object" else f"{key[0]}  [{key[1]}]"
        print(f"  {size:>7}  {100.0 * size / total:5.1f} %  {label}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
