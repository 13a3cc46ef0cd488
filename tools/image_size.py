#!/usr/bin/env python3
"""Flash and RAM of each ECU image by section, and its worst-case stack, against the limits.

    tools/image_size.py --objdir build/arm [--indirect firmware/target/stack_indirect.txt] \
        build/arm/hlad-ecu.elf build/arm/hlad-ecu-qemu.elf

Flash = every allocated section loaded from flash (vectors, code and constants, unwind index,
the .data initialisers); static RAM = .data + .bss (the 4 KiB .stack reservation is the stack
budget, reported apart). Limits (firmware/target/README.md): flash <= 128 KiB, static RAM <= 32 KiB, worst-case
stack <= 4 KiB (tools/stack_usage.py). The production image's flash goal (64 KiB) is printed with
its distance; it becomes the limit once the image meets it with room to spare. Python 3 standard
library.
"""
import argparse
import os
import subprocess
import sys

FLASH_LIMIT = 128 * 1024
FLASH_GOAL_BY_IMAGE = {"hlad-ecu.elf": 64 * 1024}  # the production image; the qemu one has its plant
RAM_LIMIT = 32 * 1024
STACK_LIMIT = 4 * 1024
FLASH_SECTIONS = (".isr_vector", ".text", ".ARM.exidx", ".data", ".hlad_key_slot")
RAM_SECTIONS = (".data", ".bss")


def sections(size_tool, elf):
    out = subprocess.run([size_tool, "-A", elf], check=True, capture_output=True, text=True).stdout
    result = []
    for line in out.splitlines():
        p = line.split()
        if len(p) == 3 and p[0].startswith(".") and p[1].isdigit():
            result.append((p[0], int(p[1]), int(p[2])))
    return result


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("elfs", nargs="+")
    ap.add_argument("--objdir", required=True)
    ap.add_argument("--size", default="arm-none-eabi-size")
    ap.add_argument("--indirect", help="indirect-call rules for stack_usage.py")
    args = ap.parse_args()
    here = os.path.dirname(os.path.abspath(__file__))
    ok = True
    for elf in args.elfs:
        name = os.path.basename(elf)
        secs = sections(args.size, elf)
        print(f"size {name}:")
        print(f"  {'section':<14} {'bytes':>8}  {'address':>10}  in")
        for sec, size, addr in secs:
            where = []
            if sec in FLASH_SECTIONS:
                where.append("flash")
            if sec in RAM_SECTIONS:
                where.append("RAM")
            if sec == ".stack":
                where.append("RAM (stack reservation)")
            if where:
                print(f"  {sec:<14} {size:>8}  {addr:#010x}  {' + '.join(where)}")
        flash = sum(s for n, s, _ in secs if n in FLASH_SECTIONS)
        ram = sum(s for n, s, _ in secs if n in RAM_SECTIONS)
        stack_res = sum(s for n, s, _ in secs if n == ".stack")
        f_ok, r_ok = flash <= FLASH_LIMIT, ram <= RAM_LIMIT
        print(f"  flash {flash} B ({flash / 1024:.1f} KiB) of {FLASH_LIMIT // 1024} KiB: "
              f"{'ok' if f_ok else 'FAIL'}")
        goal = FLASH_GOAL_BY_IMAGE.get(name)
        if goal is not None:
            print(f"  flash goal {goal // 1024} KiB: " +
                  (f"{goal - flash} B left" if flash <= goal else f"{flash - goal} B over"))
        print(f"  static RAM {ram} B ({ram / 1024:.1f} KiB) of {RAM_LIMIT // 1024} KiB: "
              f"{'ok' if r_ok else 'FAIL'}; stack reservation {stack_res} B")
        st = subprocess.run([sys.executable, os.path.join(here, "stack_usage.py"), "--elf", elf,
                             "--objdir", args.objdir, "--limit", str(STACK_LIMIT)] +
                            (["--indirect", args.indirect] if args.indirect else []))
        ok = ok and f_ok and r_ok and st.returncode == 0
    print("make size: " + ("all limits hold" if ok else "FAIL: a limit is exceeded"))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
