#!/usr/bin/env python3
"""Lines of each function defined at column 0 (from its signature's last line
to the closing '}' at column 0), longest first; only those of at least
--min lines. The measure behind "every command handler is <= 60 lines":
    scripts/function_lengths.py toolbox/cli/*.cc --min 40
"""
import argparse
import re

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("files", nargs="+")
parser.add_argument("--min", type=int, default=1, help="report functions of at least this many lines")
args = parser.parse_args()

found = []
for path in args.files:
    lines = open(path).read().split("\n")
    start = None
    for i, line in enumerate(lines):
        if start is None and re.match(r"^[A-Za-z].*\)\s*(const)?\s*\{\s*$", line) \
                and not line.startswith(("namespace", "struct", "class", "enum")):
            start, name = i, line.split("(")[0]
        elif start is not None and line == "}":
            found.append((i - start + 1, path, name))
            start = None
for n, path, name in sorted(found, reverse=True):
    if n >= args.min:
        print(f"{n:4d}  {path}  {name}")
