#!/usr/bin/env python3
"""Where the instructions of a marked region go, by function (diagnosis, not a test).

    tools/insn_profile.py --elf build/arm/hlad-ecu-qemu.elf --plugin build/insncount/libinsncount.so \\
        [--region cycle] [--top 25]

Runs the image under tools/insncount with profile=FILE for the region's marker pair and maps
the executed translation blocks to the functions of the image (arm-none-eabi-nm -S).
Block granularity: a block is charged wholly to the function holding its first instruction.
"""
import argparse
import bisect
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from image_test import marker_addresses  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--elf", required=True)
    ap.add_argument("--plugin", required=True)
    ap.add_argument("--region", default="cycle")
    ap.add_argument("--top", type=int, default=25)
    ap.add_argument("--nm", default="arm-none-eabi-nm")
    ap.add_argument("--qemu", default="qemu-system-arm")
    ap.add_argument("--timeout", type=int, default=600)
    args = ap.parse_args()
    regions = marker_addresses(args.nm, args.elf)
    if args.region not in regions:
        print(f"insn_profile: no hlad_{args.region}_begin/end in {args.elf}")
        return 1
    b, e = regions[args.region]
    tmp = tempfile.mkdtemp(prefix="hlad-prof-")
    prof, counts = os.path.join(tmp, "profile.txt"), os.path.join(tmp, "counts.txt")
    plugin = f"{os.path.abspath(args.plugin)},region={args.region}:{b:#x}:{e:#x},out={counts},profile={prof}"
    subprocess.run([args.qemu, "-M", "mps2-an386", "-nographic", "-monitor", "none",
                    "-semihosting-config", "enable=on,target=native", "-icount", "shift=0,sleep=off",
                    "-kernel", args.elf, "-plugin", plugin], capture_output=True, timeout=args.timeout)
    out = subprocess.run([args.nm, "-S", "-n", "-C", args.elf], check=True, capture_output=True,
                         text=True).stdout
    starts, names, ends = [], [], []
    for line in out.splitlines():
        p = line.split(None, 3)
        if len(p) == 4 and p[2] in "tTwW":
            starts.append(int(p[0], 16) & ~1)
            ends.append((int(p[0], 16) & ~1) + int(p[1], 16))
            names.append(p[3])
    per_fn, total = {}, 0
    with open(prof) as f:
        for line in f:
            _, pc, n, execs = line.split()
            pc, cost = int(pc, 16), int(n) * int(execs)
            i = bisect.bisect_right(starts, pc) - 1
            name = names[i] if i >= 0 and pc < ends[i] else f"?{pc:#x}"
            per_fn[name] = per_fn.get(name, 0) + cost
            total += cost
    passes = sum(1 for line in open(counts) if line.startswith(args.region + "["))
    print(f"insn_profile: region {args.region}, {passes} passes, {total} instructions "
          f"({total // max(passes, 1)} per pass)")
    for name, cost in sorted(per_fn.items(), key=lambda kv: -kv[1])[:args.top]:
        print(f"  {100.0 * cost / total:5.1f} %  {cost // max(passes, 1):>8} /pass  {name[:110]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
