#!/usr/bin/env python3
"""make mutation: a fixed list of mutations of the supervisor and the limit code (flip a
comparison, drop a check, change a limit), each applied alone to a copy of the tree under
build/mutation/ (the real sources are never touched), rebuilt and run against the safety tests
(test_supervisor, test_cycle, the fuzz invariants on the ECU seed corpus, the loopback bus-load
test, test_rejected_data). Every mutant must be killed (some test fails); a surviving mutant is reported and the
script exits 1. A mutant that no longer matches the source (the code moved on) or does not compile
is an error of this list (exit 2), not a kill. Prints the table mutant -> killed by.

usage: tools/mutation.py [--build-dir build/mutation] [--only NAME...] [--jobs N] [--worktree]
"""
import argparse
import os
import shutil
import subprocess
import sys
import time

SUP = "firmware/supervisor/supervisor.cpp"
SUPH = "firmware/supervisor/supervisor.hpp"
ECU = "firmware/cycle/ecu.cpp"

# (name, file, original text (must occur exactly once), replacement, what it breaks)
MUTANTS = [
    ("rejections-off-by-one", SUP, "s.rejects_in_row >= params_.max_rejections",
     "s.rejects_in_row > params_.max_rejections", "6 rejections in a row needed instead of 5"),
    ("length-check-weakened", SUP, "if (f.dlc != row.length) {", "if (f.dlc > row.length) {",
     "short frames accepted"),
    ("checksum-check-dropped", SUP, "if (row.e2e && !f.checksum_ok) {", "if (row.e2e && false) {",
     "E2E checksum ignored"),
    ("frozen-counter-accepted", SUP, "if (had && advance == 0U) {", "if (false) {",
     "a frozen COUNTER accepted"),
    ("counter-jump-widened", SUP, "if (had && advance > params_.max_counter_jump) {",
     "if (had && advance > params_.max_counter_jump + 8U) {", "any COUNTER jump accepted"),
    ("range-check-and", SUP,
     "(f.signal[i] < row.range[i].lo || f.signal[i] > row.range[i].hi)",
     "(f.signal[i] < row.range[i].lo && f.signal[i] > row.range[i].hi)",
     "plausibility ranges never fail"),
    ("timeout-doubled", SUP, "now_us - s.last_accept_us > timeout_us",
     "now_us - s.last_accept_us > 2U * timeout_us", "timeouts twice as long"),
    ("no-recovery-frames", SUP, "s.lost_once ? params_.recovery_frames : kStartupFrames",
     "kStartupFrames", "a lost message valid again after one frame"),
    ("class-ok-inverted", SUP, "if (kChecks[m].loss == loss && !state_[m].valid) {",
     "if (kChecks[m].loss != loss && !state_[m].valid) {", "loss classes swapped"),
    ("active-loss-to-degraded", SUP,
     "    case Mode::kActive:\n      if (!in.fault_class_ok) {\n        go(Mode::kFault);",
     "    case Mode::kActive:\n      if (!in.fault_class_ok) {\n        go(Mode::kDegraded);",
     "ego data lost in active: degraded instead of fault"),
    ("no-recover-hold", SUP, "if (hold_ >= params_.recover_hold_cycles) {", "if (hold_ >= 1U) {",
     "degraded -> active without the hold"),
    ("fault-straight-to-active", SUP,
     "    case Mode::kFault:\n      if (in.fault_class_ok) {\n        go(Mode::kDegraded);",
     "    case Mode::kFault:\n      if (in.fault_class_ok) {\n        go(Mode::kActive);",
     "fault -> active, skipping degraded"),
    ("init-commands-active", SUP,
     "return Requests{Radians::zero(), MetersPerSecond2::zero(), false, false};",
     "return Requests{Radians::zero(), MetersPerSecond2::zero(), true, false};",
     "requests active in init"),
    ("fault-straightens-wheels", SUP, "return Requests{nominal.delta_f, min(nominal.a_x, p.a_fault), true, true};",
     "return Requests{Radians::zero(), min(nominal.a_x, p.a_fault), true, true};",
     "fault straightens the wheels, not the car"),
    ("fault-without-emergency-jerk", SUP,
     "return Requests{nominal.delta_f, min(nominal.a_x, p.a_fault), true, true};",
     "return Requests{nominal.delta_f, min(nominal.a_x, p.a_fault), true, false};",
     "fault brakes at the normal jerk"),
    ("degraded-no-controlled-stop", SUP, "controlled_stop ? min(nominal.a_x, p.a_degraded) : nominal.a_x",
     "nominal.a_x", "degraded never stops"),
    ("degraded-stops-at-once", SUP, "controlled_stop ? min(nominal.a_x, p.a_degraded) : nominal.a_x",
     "min(nominal.a_x, p.a_degraded)", "degraded brakes without a reason ahead"),
    ("speed-bound-dropped", SUP, "return min(fx::atan(t), p.delta_max);",
     "return max(fx::atan(t), p.delta_max);",
     "no speed-dependent angle bound"),
    ("steer-rate-unlimited", SUP,
     "clamp(d_target - delta_prev_, -params_.delta_step_max, params_.delta_step_max);",
     "d_target - delta_prev_;", "steering rate limit dropped"),
    ("final-angle-bound-dropped", SUP, "Radians delta = clamp(delta_prev_ + d_step, -bound, bound);",
     "Radians delta = delta_prev_ + d_step;", "the absolute angle bound after the rate limit dropped"),
    ("ax-range-dropped", SUP,
     "const MetersPerSecond2 a_target = clamp(in.req.a_x, params_.a_x_min, params_.a_x_max);",
     "const MetersPerSecond2 a_target = in.req.a_x;", "a_x range dropped"),
    ("jerk-unlimited", SUP, "a_prev_ + clamp(a_target - a_prev_, -a_step_max, a_step_max);",
     "a_prev_ + clamp(a_target - a_prev_, -a_step_max.mul_int(100), a_step_max.mul_int(100));",
     "jerk limit 100x wider"),
    ("delta-max-raised", SUPH, "Radians::from_double(s.delta_max),",
     "Radians::from_double(s.delta_max * 1.2),", "|delta_f| bound 0.6 rad instead of 0.5"),
    ("jerk-max-doubled", SUPH, "MetersPerSecond2::from_double(s.jerk_max * c.cycle_time),",
     "MetersPerSecond2::from_double(2.0 * s.jerk_max * c.cycle_time),", "jerk bound doubled"),
    ("ax-max-raised", SUPH, "MetersPerSecond2::from_double(s.a_x_max),",
     "MetersPerSecond2::from_double(s.a_x_max + 1.0),", "a_x upper bound +1 m/s^2"),
    ("actuator-fault-ignored", ECU,
     "return in_.steer_available && !in_.steer_fault && in_.pt_available && !in_.pt_fault;",
     "return in_.steer_available && in_.pt_available;",
     "STEER_FAULT / PT_FAULT ignored"),
    ("rejected-data-used", ECU, "    ++status_.rx_rejected;\n    return false;\n",
     "    ++status_.rx_rejected;\n", "the data of rejected frames is used"),
    ("tx-unsealed", ECU,
     "  can::pack(msg, f.data);\n  can::e2e_seal(f.id, f.data, f.dlc);",
     "  can::pack(msg, f.data);",
     "the ECU's frames sent without their CHECKSUM"),
]

# The safety tests (target, how to run it from the build dir).
TESTS = [
    ("test_supervisor", ["bin/test_supervisor"]),
    ("test_cycle", ["bin/test_cycle"]),
    ("fuzz_replay_ecu", ["bin/hlad-fuzz-ecu-replay", "{src}/tests/fuzz/corpus/ecu"]),
    ("test_busload_loopback", ["bin/test_busload_loopback"]),
    ("test_rejected_data", ["bin/test_rejected_data"]),
]
TARGETS = ["test_supervisor", "test_cycle", "hlad-fuzz-ecu-replay", "test_busload_loopback",
           "test_rejected_data"]


def sh(cmd, cwd=None, timeout=None):
    return subprocess.run(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                          timeout=timeout, text=True)


def copy_tree(repo, dst, worktree):
    """HEAD (git archive: what CI tests, stable while others edit the working tree), or with
    --worktree the working tree's tracked files as they are."""
    if os.path.isdir(dst):
        shutil.rmtree(dst)
    os.makedirs(dst)
    if not worktree:
        archive = subprocess.run(["git", "archive", "HEAD"], cwd=repo, stdout=subprocess.PIPE, check=True).stdout
        subprocess.run(["tar", "-x", "-C", dst], input=archive, check=True)
        return
    files = subprocess.run(["git", "ls-files", "-z"], cwd=repo, stdout=subprocess.PIPE,
                           check=True).stdout.decode().split("\0")
    for f in files:
        if not f or not os.path.isfile(os.path.join(repo, f)):
            continue
        os.makedirs(os.path.join(dst, os.path.dirname(f)), exist_ok=True)
        shutil.copy2(os.path.join(repo, f), os.path.join(dst, f))


def run_tests(build, src):
    killers = []
    for name, cmd in TESTS:
        argv = [c.replace("{src}", src) for c in cmd]
        argv[0] = os.path.join(build, argv[0])
        try:
            r = sh(argv, cwd=build, timeout=300)
            if r.returncode != 0:
                killers.append(name)
        except subprocess.TimeoutExpired:
            killers.append(name + "(timeout)")
    return killers


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build-dir", default="build/mutation")
    ap.add_argument("--only", nargs="*")
    ap.add_argument("--jobs", default="2")
    ap.add_argument("--worktree", action="store_true",
                    help="mutate the working tree's files instead of HEAD's")
    a = ap.parse_args()
    repo = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
    work = os.path.abspath(os.path.join(repo, a.build_dir))
    src, build = os.path.join(work, "src"), os.path.join(work, "build")
    mutants = [m for m in MUTANTS if not a.only or m[0] in a.only]
    t0 = time.time()
    print(f"mutation: copying {'the working tree' if a.worktree else 'HEAD'} to {src} (the real "
          "sources are not touched)")
    copy_tree(repo, src, a.worktree)
    r = sh(["cmake", "-S", src, "-B", build, "-DCMAKE_BUILD_TYPE=Release"])
    if r.returncode != 0:
        print(r.stdout)
        return 2
    def build_targets():
        return sh(["cmake", "--build", build, "-j", a.jobs, "--target"] + TARGETS)
    r = build_targets()
    if r.returncode != 0:
        print(r.stdout[-4000:])
        print("mutation: the unmutated tree does not build")
        return 2
    base = run_tests(build, src)
    if base:
        print(f"mutation: the unmutated tree fails {base}: fix that first")
        return 2
    print(f"mutation: baseline passes {[t for t, _ in TESTS]}; {len(mutants)} mutants")
    rows, survivors, errors = [], [], []
    for name, rel, old, new, what in mutants:
        path = os.path.join(src, rel)
        with open(path) as fh:
            text = fh.read()
        n = text.count(old)
        if n != 1:
            errors.append(name)
            rows.append((name, rel, what, f"ERROR: pattern found {n} times"))
            continue
        try:
            with open(path, "w") as fh:
                fh.write(text.replace(old, new))
            r = build_targets()
            if r.returncode != 0:
                errors.append(name)
                rows.append((name, rel, what, "ERROR: does not compile"))
                continue
            killers = run_tests(build, src)
        finally:
            with open(path, "w") as fh:
                fh.write(text)  # restored after each mutant
        if killers:
            rows.append((name, rel, what, ", ".join(killers)))
        else:
            survivors.append(name)
            rows.append((name, rel, what, "SURVIVED"))
        print(f"  {name}: {rows[-1][3]}", flush=True)
    build_targets()  # leave the scratch build matching the unmutated copy
    w = max(len(r[0]) for r in rows)
    print()
    print(f"{'mutant':<{w}}  {'file':<36} killed by")
    for name, rel, what, res in rows:
        print(f"{name:<{w}}  {rel:<36} {res}")
    killed = len(rows) - len(survivors) - len(errors)
    print(f"\nmutation: {killed}/{len(rows)} killed, {len(survivors)} survived, {len(errors)} "
          f"invalid, {time.time() - t0:.0f} s")
    if errors:
        print("mutation: invalid mutants (update tools/mutation.py): " + ", ".join(errors))
        return 2
    if survivors:
        print("mutation: SURVIVING mutants (the safety tests miss them): " + ", ".join(survivors))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
