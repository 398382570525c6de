#!/usr/bin/env python3
"""Fails if a function in the sources is longer than the limit (the style rule "no function
longer than 80 lines"; tests exempt).

    function_length.py [--root DIR] [--limit N] [--ctags PROGRAM] [DIR ...]

DIRs (default: solver verification) are searched under --root (default: the repository) by
Universal Ctags for C++ function definitions; a function's length is its end line minus its start
line plus one, as ctags reports them.  Files named *_test.cpp and files under a directory named
tests are exempt.  Prints one line per offender, FILE:LINE: FUNCTION is N lines (limit L), and
exits 1 if there is any; exits 2 if Universal Ctags is missing or fails.
"""
import argparse
import os
import subprocess
import sys

INSTALL_HINT = "install universal-ctags (scripts/install-deps.sh installs it)"


def universal_ctags(program):
    """Exits with the install hint unless `program` runs and is Universal Ctags (which alone
    reports the end line of a definition)."""
    try:
        version = subprocess.run([program, "--version"], capture_output=True, text=True).stdout
    except OSError:
        version = ""
    if "Universal Ctags" not in version:
        what = "is not Universal Ctags" if version else "not found"
        print(f"function_length: {program} {what}: {INSTALL_HINT}", file=sys.stderr)
        sys.exit(2)


def exempt(path):
    parts = path.replace(os.sep, "/").split("/")
    return parts[-1].endswith("_test.cpp") or "tests" in parts[:-1]


def functions(program, root, dirs):
    """(file, start line, end line, name) of every C++ function definition under root/dirs."""
    fmt = "%{end}\t%n\t%F\t%N"
    cmd = [program, "-R", "--languages=C++", "--kinds-C++=f", "--fields=+ne", "-x",
           f"--_xformat={fmt}", *dirs]
    r = subprocess.run(cmd, cwd=root, capture_output=True, text=True)
    if r.returncode != 0:
        print(f"function_length: {' '.join(cmd)} failed:\n{r.stderr}", file=sys.stderr)
        sys.exit(2)
    for line in r.stdout.splitlines():
        end, start, path, name = line.split("\t", 3)
        if end.isdigit() and start.isdigit():
            yield os.path.normpath(path), int(start), int(end), name


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--root", default=os.path.dirname(os.path.dirname(here)))
    ap.add_argument("--limit", type=int, default=80)
    ap.add_argument("--ctags", default="ctags")
    ap.add_argument("dirs", nargs="*", default=["solver", "verification"])
    args = ap.parse_args()
    universal_ctags(args.ctags)
    offenders = []
    for path, start, end, name in functions(args.ctags, args.root, args.dirs):
        n = end - start + 1
        if n > args.limit and not exempt(path):
            offenders.append((path, start, name, n))
    for path, start, name, n in sorted(offenders):
        print(f"{path}:{start}: {name} is {n} lines (limit {args.limit})")
    return 1 if offenders else 0


if __name__ == "__main__":
    sys.exit(main())
