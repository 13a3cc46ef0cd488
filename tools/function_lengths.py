#!/usr/bin/env python3
"""Lines per function (definition line to closing brace) in C++ sources, longest first.

    tools/function_lengths.py [--top N] [--max LINES] [DIR...]   (default: firmware hal)

Function extents come from universal-ctags (--fields=+ne: start line and end line). Prints the
N longest (default 10); with --max, exits 1 when any function is longer than LINES.
"""
import argparse
import json
import subprocess
import sys


def functions(dirs):
    cmd = ["ctags", "--output-format=json", "--fields=+ne", "--kinds-C++=f", "--languages=C++",
           "--map-C++=+.hpp", "--map-C++=+.h", "-R", "-f", "-"] + dirs
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    rows = []
    for line in out.splitlines():
        tag = json.loads(line)
        if tag.get("_type") != "tag" or "end" not in tag:
            continue
        name = (tag["scope"] + "::" if "scope" in tag else "") + tag["name"]
        rows.append((tag["end"] - tag["line"] + 1, tag["path"], tag["line"], name))
    return sorted(rows, key=lambda r: (-r[0], r[1], r[2]))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dirs", nargs="*", default=["firmware", "hal"])
    ap.add_argument("--top", type=int, default=10)
    ap.add_argument("--max", type=int, help="fail when a function has more lines than this")
    args = ap.parse_args()
    rows = functions(args.dirs)
    print(f"function lengths in {' '.join(args.dirs)}: {len(rows)} functions, longest {args.top}:")
    for n, path, line, name in rows[: args.top]:
        print(f"  {n:4d}  {path}:{line}  {name}")
    if args.max is not None:
        over = [r for r in rows if r[0] > args.max]
        for n, path, line, name in over:
            print(f"function_lengths: {path}:{line} {name} has {n} lines (max {args.max})", file=sys.stderr)
        return 1 if over else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
