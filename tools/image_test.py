#!/usr/bin/env python3
"""Runs the qemu ECU image under the instruction-count plugin and checks the cycle budget.

    tools/image_test.py --elf build/arm/hlad-ecu-qemu.elf --bench-elf build/arm/hlad-bench-qemu.elf \
        --plugin build/insncount/libinsncount.so

Passes when the image exits with status 0 (its own sanity verdict: lane change done, no
collision), every one of the expected cycles was counted, and the worst cycle stays within the
budget (100,000 instructions per 10 ms cycle, about 6 % of a 168 MHz core). Prints worst,
median and the worst cycle's index; from the bench image, the full game solve (region `solve`)
and the kernels (region `bench`, named by the image's `bench_kernel[i] NAME` lines), printed
without pass/fail. Python 3 standard library.
"""
import argparse
import re
import statistics
import subprocess
import sys
import tempfile
import os

MARKERS = ("cycle", "solve", "bench", "belcm")


def marker_addresses(nm, elf):
    out = subprocess.run([nm, elf], check=True, capture_output=True, text=True).stdout
    syms = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 3:
            syms[parts[2]] = int(parts[0], 16)
    regions = {}
    for m in MARKERS:
        b, e = syms.get(f"hlad_{m}_begin"), syms.get(f"hlad_{m}_end")
        if b is not None and e is not None:
            regions[m] = (b, e)
    return regions


def print_bench(passes, log):
    """Prints the kernels; the game's jobs summed up by kind. False when a job outran its weight."""
    names = re.findall(r"^bench_kernel\[(\d+)\] (.+)$", log, re.M)
    bench = passes.get("bench", [])
    ok = True
    jobs = {}  # kind -> (weight, largest count, runs)
    if bench:
        print("bench-arm: instructions per call (fixed point vs single-precision float, M4F):")
        slices = 0
        for i, n in enumerate(bench):
            label = names[i][1] if i < len(names) else f"kernel {i}"
            job = re.match(r"game job (.+) \(weight (\d+)\)$", label)
            if job:
                w, top, runs = jobs.get(job.group(1), (int(job.group(2)), 0, 0))
                jobs[job.group(1)] = (w, max(top, n), runs + 1)
                continue
            print(f"  {label:<48} {n:>9}")
            if label.startswith("game slice"):
                slices += n
            if label.startswith("SecOC: two frames authenticated"):
                print(f"  {'  CMAC per frame (two frames per AES call)':<48} {n // 2:>9}")
        if slices:
            print(f"  {'sum of the slices':<48} {slices:>9}")
    if jobs:
        print("bench-arm: the game's jobs one by one (5 situations x 2 models, pruned and exhaustive), largest count against the weight:")
        for kind, (w, top, runs) in jobs.items():
            over = top > w
            ok = ok and not over
            print(f"  {'job ' + kind:<24} {runs:>4} runs, largest {top:>7}, weight {w:>7} "
                  f"({100.0 * top / w:5.1f} %){'  FAIL over its weight' if over else ''}")
    return ok


def run_image(args, elf):
    """Runs one image under the plugin: (exit status, semihosting log, passes by region, total)."""
    regions = marker_addresses(args.nm, elf)
    if not regions:
        return None, f"no marker functions in {elf}\n", {}, None
    fd, counts_path = tempfile.mkstemp(prefix="hlad-insncount-", suffix=".txt")
    os.close(fd)
    plugin = ",".join([os.path.abspath(args.plugin)] +
                      [f"region={n}:{b:#x}:{e:#x}" for n, (b, e) in regions.items()] +
                      [f"out={counts_path}"])
    # -icount shift=0: one instruction per virtual ns, so SysTick and the counts are
    # deterministic; sleep=off: WFI jumps to the next tick instead of waiting in real time.
    cmd = [args.qemu, "-M", "mps2-an386", "-nographic", "-monitor", "none",
           "-semihosting-config", "enable=on,target=native", "-icount", "shift=0,sleep=off",
           "-kernel", elf, "-plugin", plugin]
    try:
        run = subprocess.run(cmd, capture_output=True, text=True, timeout=args.timeout)
    except subprocess.TimeoutExpired:
        os.unlink(counts_path)
        return None, f"{elf} did not exit within {args.timeout} s\n", {}, None
    passes, total = {}, None
    with open(counts_path) as f:
        for line in f:
            m = re.match(r"(\w+)\[(\d+)\]=(\d+)$", line.strip())
            if m:
                passes.setdefault(m.group(1), []).append(int(m.group(3)))
            elif line.startswith("total_insns="):
                total = int(line.split("=")[1])
    if args.counts:
        os.replace(counts_path, f"{args.counts}.{os.path.basename(elf)}.txt")
    else:
        os.unlink(counts_path)
    # Semihosting output goes to qemu's stderr.
    return run.returncode, run.stderr + run.stdout, passes, total


def stm32_boot_smoke(args, elf):
    """The production image on QEMU's netduinoplus2 (STM32F405: same core, flash and SRAM map;
    no RCC, no bxCAN model). RCC reads as 0, so the HSE and the PLL never report ready: the check
    is that the vector table and the reset path reach main, and that clock_init's bounded waits
    end, after which the image waits off the bus (the CPU idles: QEMU has no timer to run)."""
    syms = {}
    for line in subprocess.run([args.nm, elf], check=True, capture_output=True,
                               text=True).stdout.splitlines():
        p = line.split()
        if len(p) == 3:
            syms[p[2]] = int(p[0], 16)
    fd, counts = tempfile.mkstemp(prefix="hlad-stm32-", suffix=".txt")
    os.close(fd)
    plugin = (f"{os.path.abspath(args.plugin)},region=boot:{syms['Reset_Handler']:#x}:"
              f"{syms['main']:#x},out={counts}")
    proc = subprocess.Popen([args.qemu, "-M", "netduinoplus2", "-nographic", "-monitor", "none",
                             "-icount", "shift=0,sleep=off", "-kernel", elf, "-plugin", plugin],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        proc.wait(timeout=4)
    except subprocess.TimeoutExpired:
        proc.terminate()  # the plugin writes its counts at exit
        proc.wait(timeout=10)
    text = open(counts).read()
    os.unlink(counts)
    boot = re.search(r"^boot\[0\]=(\d+)$", text, re.M)
    total = re.search(r"^total_insns=(\d+)$", text, re.M)
    if not boot or not total:
        print(f"image-test: FAIL {os.path.basename(elf)} on netduinoplus2 did not reach main")
        return False
    # Unbounded polling would run for the whole 4 s (billions of instructions under icount).
    idle = int(total.group(1)) < 50_000_000
    print(f"image-test: {'' if idle else 'FAIL '}{os.path.basename(elf)} on QEMU netduinoplus2 "
          f"(STM32F405, no RCC model): reset to main in {boot.group(1)} instructions, then the "
          f"CPU {'idles' if idle else 'never idles'} after {int(total.group(1))} in all (HSE and "
          f"PLL never ready there: the bounded clock waits run out and main stays off the bus)")
    return idle


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--elf", required=True, help="the qemu ECU image")
    ap.add_argument("--bench-elf", help="the qemu bench image (solve and kernel counts)")
    ap.add_argument("--stm32-elf", help="the production image: boot smoke test on netduinoplus2")
    ap.add_argument("--plugin", required=True)
    ap.add_argument("--qemu", default="qemu-system-arm")
    ap.add_argument("--nm", default="arm-none-eabi-nm")
    ap.add_argument("--budget", type=int, default=100000, help="instructions per cycle")
    ap.add_argument("--cycles", type=int, default=1500, help="cycles the run must count")
    ap.add_argument("--timeout", type=int, default=300, help="seconds of wall time per image")
    ap.add_argument("--counts", help="keep the per-pass counts in COUNTS.<image>.txt")
    ap.add_argument("--bench-only", action="store_true",
                    help="run the bench image only and print its counts, no pass/fail")
    args = ap.parse_args()

    ok = True
    if not args.bench_only:
        rc, log, passes, total = run_image(args, args.elf)
        sys.stdout.write(log)
        if rc is None:
            print("image-test: FAIL " + log.strip())
            return 1
        if rc != 0:
            print(f"image-test: FAIL the image exited with status {rc} (0 = sane run)")
            ok = False
        cyc = passes.get("cycle", [])
        if len(cyc) != args.cycles:
            print(f"image-test: FAIL counted {len(cyc)} cycles, expected {args.cycles}")
            ok = False
        if cyc:
            worst = max(cyc)
            idx = cyc.index(worst)
            over = sum(1 for c in cyc if c > args.budget)
            print(f"image-test: cycles {len(cyc)}, instructions per cycle: worst {worst} "
                  f"(cycle {idx}, t = {idx / 100:.2f} s), median {int(statistics.median(cyc))}, "
                  f"mean {sum(cyc) / len(cyc):.0f}, min {min(cyc)}; budget {args.budget}: "
                  f"worst uses {100.0 * worst / args.budget:.1f} %, {over} cycles over; "
                  f"{worst / 1680000 * 100:.2f} % of a 168 MHz core at 1 instruction per clock")
            if worst > args.budget:
                print(f"image-test: FAIL worst cycle {worst} > budget {args.budget}")
                ok = False
        if total is not None:
            print(f"image-test: whole run {total} instructions (plant included)")
    if args.stm32_elf and not args.bench_only:
        ok = stm32_boot_smoke(args, args.stm32_elf) and ok
    if args.bench_elf:
        rc, log, passes, _ = run_image(args, args.bench_elf)
        if rc != 0:
            sys.stdout.write(log)
            print(f"image-test: FAIL the bench image exited with status {rc}")
            ok = False
        else:
            for line in log.splitlines():
                if not line.startswith("bench_kernel["):
                    print(line)
        sol = passes.get("solve", [])
        if sol:
            print(f"image-test: one full game solve (fixed point, all slices): {sol[0]} instructions")
        ok = print_bench(passes, log) and ok
    if args.bench_only:
        return 0
    print("image-test: PASS" if ok else "image-test: FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
