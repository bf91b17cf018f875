#!/usr/bin/env python3
"""Write a configuration's baselines from its complete datasets (the deliberate target only).

    update_baselines.py --name quick --data results/quick/data --dest figures/baselines/quick \
        --manifest results/quick/runs.json --engine build/release/engine/edmd \
        --benchmarks results/quick/benchmarks/runs --out receipt.txt FIG=TABLE ...

Replaces figures/baselines/<name>/figN/*.dat by copies of the dataset tables and writes
figures/baselines/<name>/meta.json: date, host, git commit / describe / dirty state, edmd
--version, the configuration name and every run's parameters (the manifest) with its wall time.
Given some tables only, it replaces those (and removes a figure's baseline tables that its
dataset no longer has) and keeps the earlier meta.json, for the tables it leaves, under
"earlier".
"""

import argparse
import datetime
import json
import os
import platform
import shutil
import subprocess
import sys

from tablelib import write_atomic


def out(cmd):
    try:
        return subprocess.run(cmd, capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError) as err:
        return f"unavailable ({err})"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--name", required=True)
    ap.add_argument("--data", required=True)
    ap.add_argument("--dest", required=True)
    ap.add_argument("--manifest", required=True)
    ap.add_argument("--engine", required=True)
    ap.add_argument("--benchmarks", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("tables", nargs="+", metavar="FIG/TABLE")
    a = ap.parse_args()

    # The repository's state before this script touches the baselines (otherwise the tables being
    # replaced would be reported as local modifications).
    dirty = out(["git", "status", "--porcelain", "--untracked-files=no"])
    git = {"commit": out(["git", "rev-parse", "HEAD"]),
           "describe": out(["git", "describe", "--always", "--dirty", "--tags"]),
           "dirty": dirty.splitlines() if dirty else []}
    figs = sorted({t.split("/")[0] for t in a.tables})
    for fig in figs:
        # A baseline table that the figure's dataset no longer has is stale; one that it has but
        # that is not written now stays (a write of some tables only).
        d = os.path.join(a.dest, fig)
        os.makedirs(d, exist_ok=True)
        for name in os.listdir(d):
            if not os.path.exists(os.path.join(a.data, fig, name)):
                os.remove(os.path.join(d, name))
    for t in a.tables:
        shutil.copyfile(os.path.join(a.data, t), os.path.join(a.dest, t))

    with open(a.manifest) as f:
        manifest = json.load(f)
    for rid, run in manifest["runs"].items():
        bench = os.path.join(a.benchmarks, f"{rid}.tsv")
        if os.path.exists(bench):
            with open(bench) as f:
                head, vals = f.readline().split("\t"), f.readline().split("\t")
            run["wall_seconds"] = float(vals[head.index("s")])
    # A write of some figures only keeps the record of the tables it leaves in place.
    earlier = None
    old_path = os.path.join(a.dest, "meta.json")
    if os.path.exists(old_path):
        try:
            with open(old_path) as f:
                old = json.load(f)
        except (OSError, ValueError):
            old = None
        if isinstance(old, dict):
            left = sorted(set(old.get("tables", [])) - set(a.tables))
            if left:
                earlier = {"tables": left, "meta": old}
    meta = {
        "note": ("git_* describe the repository when these baselines were written; engine is "
                 "`edmd --version` of the binary given to the workflow (the one that made the runs, "
                 "unless it was rebuilt since); runs holds every run's parameters and wall time; "
                 "earlier (a write of some figures only) holds the record of the tables it left"),
        "written": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "host": platform.node(),
        "configuration": a.name,
        "git_commit": git["commit"],
        "git_describe": git["describe"],
        "git_dirty_files": git["dirty"],
        "engine": out([a.engine, "--version"]),
        "tables": sorted(a.tables),
        "runs": manifest["runs"],
    }
    if earlier:
        meta["earlier"] = earlier
    write_atomic(os.path.join(a.dest, "meta.json"), json.dumps(meta, indent=1, sort_keys=True) + "\n")
    if meta["git_dirty_files"]:
        print(f"update_baselines: warning: the working tree has uncommitted changes "
              f"({len(meta['git_dirty_files'])} files), recorded in meta.json", file=sys.stderr)
    write_atomic(a.out, f"baselines of '{a.name}' written to {a.dest} at {meta['written']} "
                 f"from {meta['git_describe']} ({meta['engine']})\n")
    print(f"update_baselines: wrote {len(a.tables)} tables of {len(figs)} figures to {a.dest}",
          file=sys.stderr)


if __name__ == "__main__":
    main()
