#!/usr/bin/env python3
"""Two class definitions with one qualified name in different headers break the one-definition
rule: the linker keeps one copy of their inline members (constructors, destructors) for both, and
the program misbehaves only in builds that do not inline them (a Debug build). The compiler cannot
see it; this check lists every named-namespace class, struct or enum defined in more than one
source file (the sources are clang-formatted: namespace-scope definitions start in column 0).
Usage: odr_check.py DIR...; exit 1 on a clash."""
import pathlib
import re
import sys

NAMESPACE_OPEN = re.compile(r"^namespace\s*([\w:]*)\s*\{")
NAMESPACE_CLOSE = re.compile(r"^\}\s*//\s*namespace")
DEFINITION = re.compile(r"^(?:struct|class|enum class|enum struct|union)\s+(\w+)(?:\s+final)?\s*(?::[^;{]*)?\{")


def definitions(path):
    """(qualified name, line) of the namespace-scope type definitions in one clang-formatted file."""
    scope = []
    found = []
    anonymous = 0
    for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
        opened = NAMESPACE_OPEN.match(line)
        if opened:
            name = opened.group(1)
            scope.append(name)
            anonymous += name == ""
            continue
        if NAMESPACE_CLOSE.match(line) and scope:
            anonymous -= scope.pop() == ""
            continue
        defined = DEFINITION.match(line)
        if defined and anonymous == 0:
            found.append(("::".join(s for s in scope if s) + "::" + defined.group(1), number))
    return found


def main(dirs):
    seen = {}
    for d in dirs:
        for path in sorted(p for ext in ("*.hpp", "*.cpp") for p in pathlib.Path(d).rglob(ext)):
            for name, line in definitions(path):
                seen.setdefault(name, []).append(f"{path}:{line}")
    clashes = {name: places for name, places in seen.items() if len(places) > 1}
    for name, places in sorted(clashes.items()):
        print(f"odr: {name} is defined in {len(places)} headers: {', '.join(places)}")
    print(f"odr: {sum(len(p) for p in seen.values())} type definitions, {len(clashes)} clash(es)")
    return 1 if clashes else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:] or ["firmware", "hal", "host_sim", "tests", "can_dbc"]))
