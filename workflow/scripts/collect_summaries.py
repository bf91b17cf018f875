#!/usr/bin/env python3
"""Collect scalars of `edmd summary` outputs into one table (rows = runs), no computation.

    collect_summaries.py --key nu --columns temperature,collisional_temperature \
        --comment 'e = 0.92' --row 0.10 A.txt --row 0.15 B.txt --out table.dat

Each summary file holds lines 'name value error' (and '#' lines). The table gets the key column
(the state-point value given with --row) and, for every requested scalar, the columns NAME and
NAME_err, copied verbatim. A requested scalar missing from a summary is an error.
"""

import argparse
import sys

from tablelib import fmt, read_summary, write_atomic


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--key", required=True, help="name of the key column (e.g. nu)")
    ap.add_argument("--columns", required=True, help="comma-separated scalar names")
    ap.add_argument("--comment", action="append", default=[], help="comment line for the header")
    ap.add_argument("--row", nargs=2, action="append", required=True, metavar=("KEY", "SUMMARY"))
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    names = [c for c in a.columns.split(",") if c]
    lines = [f"# {c}" for c in a.comment]
    lines.append(f"# key: {a.key}")
    lines.append("# " + " ".join([a.key] + [x for n in names for x in (n, n + "_err")]))
    for key, path in a.row:
        s = read_summary(path, "collect_summaries")
        missing = [n for n in names if n not in s]
        if missing:
            sys.exit(f"collect_summaries: {path} has no {', '.join(missing)} "
                     f"(scalars present: {' '.join(sorted(s))})")
        lines.append(" ".join([fmt(float(key))] + [x for n in names for x in s[n]]))
    write_atomic(a.out, "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
