#!/usr/bin/env python3
"""Compares a C or C++ example's CSV with the command line's, column by column (.ci/run).

    compare_with_cli.py [--prefix P] OURS.csv CLI.csv [COLUMN=RELATIVE_TOLERANCE ...]

Every column both files have is compared row by row: exactly (the same double) unless a
tolerance is given for it, relative to the column's largest magnitude (`dl*=1e-12`: every column
whose name starts with dl). With --prefix, only our columns named P + a name are compared, with
the command line's column of that name (the firmware's fw_tau1 with tau1). Exits 1 naming the first
difference. Standard library only.
"""
import csv
import sys


def read(path, prefix=None):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if prefix is not None:
        rows = [{k[len(prefix):]: v for k, v in r.items() if k.startswith(prefix)} for r in rows]
    if not rows:
        sys.exit(f"{path}: no rows")
    return rows


def main():
    args = sys.argv[1:]
    prefix = None
    if args[:1] == ["--prefix"]:
        prefix, args = args[1], args[2:]
    ours_path, cli_path, *specs = args
    tolerances = {}
    for spec in specs:
        name, value = spec.split("=")
        tolerances[name] = float(value)
    ours, cli = read(ours_path, prefix), read(cli_path)
    if len(ours) != len(cli):
        sys.exit(f"{ours_path}: {len(ours)} rows, {cli_path}: {len(cli)}")
    columns = [c for c in ours[0] if c in cli[0]]

    def tolerance(c):
        for name, tol in tolerances.items():
            if name == c or name.endswith("*") and c.startswith(name[:-1]):
                return tol
        return 0.0

    missing = [n for n in tolerances if not any(tolerance(c) == tolerances[n] for c in columns)]
    if missing:
        sys.exit(f"no column {missing} in both files")
    for c in columns:
        a = [float(r[c]) for r in ours]
        b = [float(r[c]) for r in cli]
        scale = max(max(abs(v) for v in b), sys.float_info.min)
        tol = tolerance(c)
        for line, (x, y) in enumerate(zip(a, b), start=2):
            if abs(x - y) > tol * scale:
                sys.exit(f"{c}, line {line}: {x!r} against the command line's {y!r} (tolerance {tol} of {scale:g})")
        worst = max(abs(x - y) for x, y in zip(a, b)) / scale
        print(f"  {c}: {len(a)} rows, largest difference {worst:.1e} of {scale:.3g}"
              + (" (exact)" if tol == 0 else f" (tolerance {tol:g})"))
    print(f"{ours_path}: {len(columns)} columns agree with the command line")


main()
