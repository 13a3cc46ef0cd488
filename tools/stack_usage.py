#!/usr/bin/env python3
"""Worst-case stack of an ECU image from GCC's -fstack-usage / -fcallgraph-info=su output.

    tools/stack_usage.py --elf build/arm/hlad-ecu.elf --objdir build/arm [--limit 4096]

Reads every .ci file (VCG call graph with each function's frame size) under --objdir, keeps
the functions linked into the image (arm-none-eabi-nm), and walks the call graph from the
reset path (Reset_Handler -> hlad_startup -> main) and from every exception handler in the
vector table. Functions without a .ci (newlib, libgcc) get their frame and callees from the
disassembly (push/vpush/sub sp and bl/b.w), marked "asm". Indirect calls (gcc's
__indirect_call) are flagged and resolved to the worst function an indirect call can reach in
this image: the entries of every C++ vtable (_ZTV*) and of .init_array, unless a rule of
--indirect FILE (lines "CALLER_REGEX: TARGET_REGEX  # why", empty target = no call on this
target) says better for that caller. Recursion and dynamic
frames fail the check. Worst case = reset path + for each preemption level the exception
frame (104 bytes with the FPU's extended frame) + the deepest handler of that level: the
images run all their interrupts at one priority, so one interrupt level, plus one fault level.
Python 3 standard library only.
"""
import argparse
import glob
import os
import re
import subprocess
import sys

EXC_FRAME_FP = 104  # ARMv7-M extended exception frame: 8 core + 18 FP words (lazy stacking)
INDIRECT = "__indirect_call"
FAULTS = {"NMI_Handler", "HardFault_Handler", "MemManage_Handler", "BusFault_Handler",
          "UsageFault_Handler"}

node_re = re.compile(r'^node: \{ title: "([^"]+)" label: "((?:[^"\\]|\\.)*)"')
edge_re = re.compile(r'^edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')
size_re = re.compile(r'\\n(\d+) bytes \((static|dynamic|dynamic,bounded)\)')


def read_ci(objdir):
    frames, kinds, edges, where = {}, {}, {}, {}
    for path in glob.glob(os.path.join(objdir, "**", "*.ci"), recursive=True):
        with open(path) as f:
            for line in f:
                m = node_re.match(line)
                if m:
                    s = size_re.search(m.group(2))
                    if s:  # a function defined in this unit (callees-only nodes have no size)
                        name = m.group(1)
                        frames[name] = max(frames.get(name, 0), int(s.group(1)))
                        kinds[name] = s.group(2)
                        where[name] = m.group(2).split("\\n")[1] if "\\n" in m.group(2) else ""
                    continue
                m = edge_re.match(line)
                if m:
                    edges.setdefault(m.group(1), set()).add(m.group(2))
    return frames, kinds, edges, where


def read_asm(objdump, elf):
    """Frame and callees of every function, from the disassembly (for code without .ci)."""
    out = subprocess.run([objdump, "-d", "--no-show-raw-insn", elf], check=True,
                         capture_output=True, text=True).stdout
    frames, calls, fn = {}, {}, None
    for line in out.splitlines():
        m = re.match(r"^[0-9a-f]+ <([^>]+)>:$", line)
        if m:
            fn = m.group(1)
            frames[fn], calls[fn] = 0, set()
            continue
        if fn is None or "\t" not in line:
            continue
        ins = line.split("\t", 1)[1].strip()
        m = re.match(r"(push|stmdb\s+sp!,|vpush)(?:\.w)?\s*\{([^}]*)\}", ins)
        if m:
            regs = 0
            for part in m.group(2).split(","):
                part = part.strip()
                r = re.match(r"[rsd](\d+)-[rsd](\d+)", part)
                n = int(r.group(2)) - int(r.group(1)) + 1 if r else 1
                regs += n * (2 if part.startswith("d") else 1)
            frames[fn] += 4 * regs
            continue
        m = re.match(r"sub(?:\.w|w)?\s+sp,\s*(?:sp,\s*)?#(\d+)", ins)
        if m:
            frames[fn] += int(m.group(1))
            continue
        m = re.match(r"(?:bl|b\.w|b)\s+[0-9a-f]+ <([^>+]+)>", ins)
        if m and m.group(1) != fn:
            calls[fn].add(m.group(1))
        elif re.match(r"blx\s+r\d+", ins):
            calls[fn].add(INDIRECT)
    return frames, calls


def symbols(nm, elf):
    out = subprocess.run([nm, "-S", elf], check=True, capture_output=True, text=True).stdout
    funcs, objs = {}, {}
    for line in out.splitlines():
        p = line.split()
        if len(p) == 4:
            addr, size, kind, name = int(p[0], 16), int(p[1], 16), p[2], p[3]
            if kind in "tTwW":
                funcs[addr & ~1] = name
            objs[name] = (addr, size)
        elif len(p) == 3:
            objs[p[2]] = (int(p[0], 16), 0)
    return funcs, objs


def words(objdump, elf, start, stop, section=".text"):
    # -j: without it objdump also dumps the debug sections, whose addresses start at 0 too.
    out = subprocess.run([objdump, "-s", "-j", section, f"--start-address={start:#x}",
                          f"--stop-address={stop:#x}", elf], check=True,
                         capture_output=True, text=True).stdout
    data = b""
    for line in out.splitlines():
        # " ADDR WORD WORD WORD WORD  ASCII": the hex part ends at the first double space.
        if not re.match(r"^ [0-9a-f]+ [0-9a-f]", line):
            continue
        groups = line[1:].split("  ")[0].split()[1:]
        data += bytes.fromhex("".join(groups))
    return [int.from_bytes(data[i:i + 4], "little") for i in range(0, len(data) - 3, 4)]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--elf", required=True)
    ap.add_argument("--objdir", required=True)
    ap.add_argument("--limit", type=int, default=4096)
    ap.add_argument("--nm", default="arm-none-eabi-nm")
    ap.add_argument("--objdump", default="arm-none-eabi-objdump")
    ap.add_argument("--indirect", help="rules for indirect call sites")
    ap.add_argument("-v", "--verbose", action="store_true")
    args = ap.parse_args()

    funcs, objs = symbols(args.nm, args.elf)
    linked = set(funcs.values())
    ci_frames, kinds, ci_edges, where = read_ci(args.objdir)
    asm_frames, asm_calls = read_asm(args.objdump, args.elf)

    frame, callees, source = {}, {}, {}
    for fn in linked:
        if fn in ci_frames:
            frame[fn], source[fn] = ci_frames[fn], "ci"
            callees[fn] = {c for c in ci_edges.get(fn, ()) if c in linked or c == INDIRECT}
            # Calls the compiler itself emitted (memcpy for a copy loop, __aeabi_*) are in the
            # disassembly but not always in the .ci: take both.
            callees[fn] |= {c for c in asm_calls.get(fn, ()) if c in linked}
        else:
            frame[fn], source[fn] = asm_frames.get(fn, 0), "asm"
            callees[fn] = {c for c in asm_calls.get(fn, ()) if c in linked or c == INDIRECT}

    # Indirect call targets: C++ vtable entries and constructors in .init_array.
    targets = set()
    for name, (addr, size) in objs.items():
        if name.startswith("_ZTV") and size:
            targets |= {funcs[w & ~1] for w in words(args.objdump, args.elf, addr, addr + size)
                        if (w & ~1) in funcs}
    if "__init_array_start" in objs and "__init_array_end" in objs:
        a, b = objs["__init_array_start"][0], objs["__init_array_end"][0]
        if b > a:
            targets |= {funcs[w & ~1] for w in words(args.objdump, args.elf, a, b)
                        if (w & ~1) in funcs}

    rules = []
    if args.indirect:
        with open(args.indirect) as f:
            for line in f:
                line = line.split("#", 1)[0].strip()
                if line:
                    caller, _, target = line.partition(":")
                    rules.append((re.compile(caller.strip()), target.strip()))

    def indirect_targets(fn):
        for caller, target in rules:
            if caller.fullmatch(fn):
                return sorted(t for t in linked if target and re.fullmatch(target, t)), "rule"
        return sorted(targets), "vtable/init_array"

    problems, indirect_sites = [], {}
    memo, onpath = {}, []

    def depth(fn):
        if fn in memo:
            return memo[fn]
        if fn in onpath:
            problems.append("recursion: " + " -> ".join(onpath[onpath.index(fn):] + [fn]))
            return 0, [fn]
        onpath.append(fn)
        if kinds.get(fn, "static") != "static" and kinds.get(fn) != "dynamic,bounded":
            problems.append(f"dynamic stack frame: {fn} ({where.get(fn, '')})")
        best, best_path = 0, []
        for c in sorted(callees.get(fn, ())):
            if c == INDIRECT:
                tlist, how = indirect_targets(fn)
                indirect_sites[fn] = (len(tlist), how)
                for t in tlist:
                    d, p = depth(t)
                    if d > best:
                        best, best_path = d, ["(indirect)"] + p
                continue
            d, p = depth(c)
            if d > best:
                best, best_path = d, p
        onpath.pop()
        memo[fn] = (frame.get(fn, 0) + best, [fn] + best_path)
        return memo[fn]

    vec = objs.get("hlad_vector_table")
    handlers = []
    if vec:
        entries = words(args.objdump, args.elf, vec[0], vec[0] + vec[1], ".isr_vector")
        handlers = sorted({funcs[w & ~1] for w in entries[2:] if (w & ~1) in funcs})
    if "Reset_Handler" not in linked:
        print("stack: FAIL no Reset_Handler in", args.elf)
        return 1
    main_d, main_p = depth("Reset_Handler")
    irqs = [(depth(h), h) for h in handlers if h not in FAULTS and h != "Reset_Handler"]
    faults = [(depth(h), h) for h in handlers if h in FAULTS]
    irq_d, irq_p = max(irqs)[0] if irqs else (0, [])
    fault_d, fault_p = max(faults)[0] if faults else (0, [])
    total = main_d + (EXC_FRAME_FP + irq_d if irqs else 0) + (EXC_FRAME_FP + fault_d if faults else 0)

    name = os.path.basename(args.elf)
    def show(p):
        return " -> ".join(f"{x}[{frame.get(x, 0)}{'' if source.get(x) != 'asm' else ',asm'}]"
                           if x != "(indirect)" else x for x in p)
    print(f"stack {name}: reset path {main_d} B: {show(main_p)}")
    if irqs:
        print(f"stack {name}: deepest interrupt {irq_d} B (+{EXC_FRAME_FP} frame): {show(irq_p)}")
    if faults:
        print(f"stack {name}: deepest fault handler {fault_d} B (+{EXC_FRAME_FP} frame): {show(fault_p)}")
    for site, (n, how) in sorted(indirect_sites.items()):
        print(f"stack {name}: indirect call flagged in {site}: {n} possible targets ({how})")
    if args.verbose:
        for fn in sorted(linked, key=lambda f: -memo.get(f, (0,))[0])[:30]:
            if fn in memo:
                print(f"  {memo[fn][0]:6d} {frame[fn]:5d} {source[fn]:3s} {fn}")
    for p in problems:
        print(f"stack {name}: FAIL {p}")
    verdict = "ok" if total <= args.limit and not problems else "FAIL"
    print(f"stack {name}: worst case {total} B (limit {args.limit} B): {verdict}")
    return 0 if verdict == "ok" else 1


if __name__ == "__main__":
    sys.exit(main())
