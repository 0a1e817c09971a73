#!/usr/bin/env python3
"""Checks the library's shape (README, "Layout"); CI runs it as the CTest test `layout`.

  scripts/check_layout.py [--report N]

1. Every `#include "skelmo/<area>/..."` points down the chain of areas below: an area may include
   its own files and those of areas on earlier levels, never a later level or another area of
   its own level.
2. No file in skelmo/ is over 500 lines.
3. No function in skelmo/ is over 100 lines (Universal Ctags gives each function's first and last
   line; a lambda counts with the function it is in).
Prints one line per problem and exits 1 if there is any; --report N also lists the N longest
functions and files.
"""
import argparse
import pathlib
import re
import subprocess
import sys

# Levels, lowest first; areas on one level are independent of each other.
CHAIN = [
    ["core"],
    ["asset"],
    ["render", "zoo", "zeroad"],
    ["fit"],
    ["data"],
    ["diffusion", "ik"],
    ["model"],
    ["train"],
    ["sample"],
    ["eval"],
    ["cli"],
]
MAX_FILE_LINES = 500
MAX_FUNCTION_LINES = 100
INCLUDE = re.compile(r'^\s*#\s*include\s+"skelmo/([a-z_]+)/')

ROOT = pathlib.Path(__file__).resolve().parent.parent
LEVEL = {area: i for i, areas in enumerate(CHAIN) for area in areas}


def sources():
    return sorted(p for p in (ROOT / "skelmo").rglob("*") if p.suffix in (".h", ".cpp"))


def include_problems(files):
    problems = []
    for path in files:
        area = path.relative_to(ROOT / "skelmo").parts[0]
        if area not in LEVEL:
            problems.append(f"{path.relative_to(ROOT)}: area '{area}' is not in the chain")
            continue
        for number, line in enumerate(path.read_text().splitlines(), 1):
            match = INCLUDE.match(line)
            if not match or match.group(1) == area:
                continue
            target = match.group(1)
            if target not in LEVEL or LEVEL[target] >= LEVEL[area]:
                problems.append(f"{path.relative_to(ROOT)}:{number}: {area} includes {target}, "
                                f"which is not below it in the chain")
    return problems


def file_lengths(files):
    return sorted(((len(p.read_text().splitlines()), str(p.relative_to(ROOT))) for p in files),
                  reverse=True)


def function_lengths(files):
    """(lines, file, name) of every function ctags finds, longest first."""
    out = subprocess.run(["ctags", "--languages=C++", "--kinds-C++=f", "--fields=+ne", "-o", "-"]
                         + [str(p) for p in files], check=True, capture_output=True, text=True)
    lengths = []
    for row in out.stdout.splitlines():
        fields = row.split("\t")
        start = end = None
        for field in fields[3:]:
            if field.startswith("line:"):
                start = int(field[5:])
            elif field.startswith("end:"):
                end = int(field[4:])
        if start is not None and end is not None:
            path = str(pathlib.Path(fields[1]).resolve().relative_to(ROOT))
            lengths.append((end - start + 1, path, fields[0]))
    return sorted(lengths, reverse=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--report", type=int, default=0, metavar="N",
                        help="also list the N longest functions and files")
    args = parser.parse_args()
    files = sources()
    problems = include_problems(files)
    files_by_length = file_lengths(files)
    functions = function_lengths(files)
    problems += [f"{path}: {n} lines (at most {MAX_FILE_LINES})"
                 for n, path in files_by_length if n > MAX_FILE_LINES]
    problems += [f"{path}: function {name} is {n} lines (at most {MAX_FUNCTION_LINES})"
                 for n, path, name in functions if n > MAX_FUNCTION_LINES]
    if args.report:
        print("longest functions:")
        for n, path, name in functions[:args.report]:
            print(f"  {n:4d}  {path}  {name}")
        print("longest files:")
        for n, path in files_by_length[:args.report]:
            print(f"  {n:4d}  {path}")
    for problem in problems:
        print(problem)
    print(f"[layout] {len(files)} files, {len(functions)} functions: "
          f"{len(problems)} problem{'s' if len(problems) != 1 else ''}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
