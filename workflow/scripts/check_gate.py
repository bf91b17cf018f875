#!/usr/bin/env python3
"""Fail (exit 1) if any figure's check failed, printing every failure; else write --out.

    check_gate.py --out passed.txt CHECK1.json CHECK2.json ...
"""

import argparse
import json
import sys

from tablelib import write_atomic


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("verdicts", nargs="+")
    a = ap.parse_args()
    lines, failed = [], 0
    for path in a.verdicts:
        with open(path) as f:
            v = json.load(f)
        state = "passed" if v["passed"] else f"FAILED ({v['n_failures']} failures)"
        fresh = v.get("n_new", 0)
        lines.append(f"{v['figure']}: {state}; {v['measured_points']} measured points, "
                     f"k_eff = {v['k_eff']:.2f}, r = {v['r']:g}; baseline {v['baseline']}"
                     + (f"; {fresh} new rows or tables without a baseline, not checked" if fresh else ""))
        for msg in v.get("new", []):
            print(f"check: not checked, no baseline: {v['figure']}: {msg}", file=sys.stderr)
        if not v["passed"]:
            failed += 1
            for msg in v["failures"]:
                print(f"CHECK FAILED {msg}", file=sys.stderr)
    for line in lines:
        print(line, file=sys.stderr)
    if failed:
        print(f"check: {failed} of {len(a.verdicts)} figures differ from their baselines "
              "beyond the tolerance (see above and the report)", file=sys.stderr)
        sys.exit(1)
    write_atomic(a.out, "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
