#!/usr/bin/env python3
"""Write the reproduction report (Markdown and HTML) from the workflow's outputs.

    report.py --name quick --results results/quick --template paper/report_template.md \
        --engine build/release/engine/edmd --manifest results/quick/runs.json \
        --claims results/quick/claims/verdicts.json --captions paper/claims.yaml \
        --md report.md --html report.html CHECK1.json ...

Reads only the workflow's text outputs (check verdicts, claim verdicts, run manifest, run
summaries, benchmarks, run logs); figures are linked, not embedded.
"""

import argparse
import datetime
import html
import json
import os
import platform
import re
import string
import subprocess
import sys

import yaml

from tablelib import write_atomic


def out(cmd):
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
        return (r.stdout or r.stderr).strip().splitlines()[0] if (r.stdout or r.stderr).strip() else "?"
    except (OSError, subprocess.SubprocessError) as err:
        return f"unavailable ({err})"


def read_kv(path):
    vals = {}
    if os.path.exists(path):
        for line in open(path):
            s = line.split()
            if len(s) >= 2 and not s[0].startswith("#"):
                vals[s[0]] = (s[1], s[2] if len(s) > 2 else "")
    return vals


def read_bench(path):
    if not os.path.exists(path):
        return {}
    with open(path) as f:
        head = f.readline().rstrip("\n").split("\t")
        vals = f.readline().rstrip("\n").split("\t")
    return dict(zip(head, vals))


def ffloat(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return float("nan")


def fnum(x, spec=".4g"):
    try:
        return format(float(x), spec)
    except (TypeError, ValueError):
        return str(x)


def hms(s):
    s = int(round(s))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}"


VERDICT_MARK = {"holds": "holds", "fails": "**fails**", "not evaluated": "not evaluated"}


def claims_table(claims):
    if not claims:
        return "(none)"
    rows = ["| claim | statement | verdict | numbers |", "|---|---|---|---|"]
    for c in claims:
        nums = "<br>".join(n.replace("|", "/") for n in c["numbers"])
        rows.append(f"| {c['id']} | {c['statement']} | {VERDICT_MARK[c['verdict']]} | {nums} |")
    return "\n".join(rows)


def check_text(v):
    if v["passed"]:
        worst = v.get("worst")
        w = (f"; largest gap {worst['gap_over_allowed']:.2f} of the allowed one ({worst['where']})"
             if worst else "")
        s = (f"**Check: passed** — {v['measured_points']} measured points "
             f"(k_eff = {v['k_eff']:.2f}, r = {v['r']:g}), {v['exact_values']} exact values{w}.")
    else:
        lines = "\n".join(f"- {m}" for m in v["failures"][:30])
        more = f"\n- ... ({v['n_failures'] - 30} more)" if v["n_failures"] > 30 else ""
        s = (f"**Check: FAILED** — {v['n_failures']} failures (k_eff = {v['k_eff']:.2f}, "
             f"r = {v['r']:g}):\n\n{lines}{more}")
    if v.get("skipped"):
        s += "\n\n" + "\n".join(f"- not compared: {x}" for x in v["skipped"])
    if v.get("new"):
        s += ("\n\nNot checked, no baseline (new in the configuration; `snakemake update_baselines` "
              "records them):\n\n" + "\n".join(f"- {x}" for x in v["new"][:30]))
        if v.get("n_new", 0) > 30:
            s += f"\n- ... ({v['n_new'] - 30} more)"
    return s


def md_to_html(md, title):
    """A small Markdown subset: headings, paragraphs, lists, pipe tables, images, links, code,
    bold and italics (the constructs of the template and of this script)."""

    def inline(t):
        t = html.escape(t, quote=False)
        t = t.replace("&lt;br&gt;", "<br>")
        t = re.sub(r"!\[([^\]]*)\]\(([^)]+)\)", r'<img alt="\1" src="\2" style="max-width:100%">', t)
        t = re.sub(r"\[([^\]]+)\]\(([^)]+)\)", r'<a href="\2">\1</a>', t)
        t = re.sub(r"`([^`]+)`", r"<code>\1</code>", t)
        t = re.sub(r"\*\*([^*]+)\*\*", r"<b>\1</b>", t)
        t = re.sub(r"\*([^*]+)\*", r"<i>\1</i>", t)
        return t

    out, para, lines, i = [], [], md.splitlines(), 0

    def flush():
        if para:
            out.append("<p>" + inline(" ".join(para)) + "</p>")
            para.clear()

    while i < len(lines):
        line = lines[i]
        if not line.strip():
            flush()
        elif line.startswith("#"):
            flush()
            n = len(line) - len(line.lstrip("#"))
            out.append(f"<h{n}>{inline(line[n:].strip())}</h{n}>")
        elif line.startswith("- "):
            flush()
            out.append("<ul>")
            while i < len(lines) and lines[i].startswith("- "):
                out.append(f"<li>{inline(lines[i][2:])}</li>")
                i += 1
            out.append("</ul>")
            continue
        elif line.startswith("|"):
            flush()
            rows = []
            while i < len(lines) and lines[i].startswith("|"):
                rows.append([c.strip() for c in lines[i].strip().strip("|").split("|")])
                i += 1
            out.append("<table>")
            for j, r in enumerate(rows):
                if j == 1 and all(set(c) <= set("-:") for c in r):
                    continue
                tag = "th" if j == 0 else "td"
                out.append("<tr>" + "".join(f"<{tag}>{inline(c)}</{tag}>" for c in r) + "</tr>")
            out.append("</table>")
            continue
        else:
            para.append(line.strip())
        i += 1
    flush()
    style = ("body{font-family:sans-serif;max-width:70em;margin:auto;padding:1em;line-height:1.4}"
             "table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #bbb;"
             "padding:0.2em 0.5em;vertical-align:top;font-size:90%}code{background:#f2f2f2}")
    return (f"<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{html.escape(title)}</title>"
            f"<style>{style}</style></head><body>\n" + "\n".join(out) + "\n</body></html>\n")


def ensembles_text(R):
    """The ensembles' consistency (results/<name>/ensembles/consistency.txt, written only when
    the configuration has state points with several seeds), one row per combined file."""
    path = f"{R}/ensembles/consistency.txt"
    if not os.path.exists(path):
        return ""
    per = {}
    for line in open(path):
        f = line.split()
        if not f or f[0].startswith("#") or len(f) != 7:
            continue
        e = per.setdefault(f[0], {"n": 0, "chi2": 0.0, "dof": 0, "pmin": 1.0, "worst": "", "flag": 0})
        e["n"] += 1
        e["chi2"] += float(f[2])
        e["dof"] += int(f[3])
        e["flag"] += int(f[6])
        if float(f[5]) <= e["pmin"]:
            e["pmin"], e["worst"] = float(f[5]), f[1]
    rows = ["| combined file | quantities | Σχ² / Σdof | smallest p (quantity) | p < 0.001 |",
            "|---|---|---|---|---|"]
    for name, e in sorted(per.items()):
        rows.append(f"| `{os.path.relpath(name, R)}` | {e['n']} | {e['chi2']:.4g} / {e['dof']} = "
                    f"{e['chi2'] / e['dof']:.3g} | {e['pmin']:.3g} ({e['worst']}) | {e['flag']} |")
    return ("**Ensembles.** State points run with several seeds are combined from the seeds' "
            "`edmd summary` and `edmd export` outputs (workflow/README.md, \"Ensembles\"). "
            "Consistency of the seeds' scatter with their batch-means errors: χ² about the "
            "inverse-variance mean, n − 1 degrees of freedom per quantity (per bin for tables); "
            "the quantities of one state point are correlated (T, the stresses and Γ move "
            "together), so their χ² are not independent. Details: "
            f"`{path}`.\n\n" + "\n".join(rows))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--name", required=True)
    ap.add_argument("--results", required=True)
    ap.add_argument("--template", required=True)
    ap.add_argument("--engine", required=True)
    ap.add_argument("--manifest", required=True)
    ap.add_argument("--claims", required=True)
    ap.add_argument("--captions", required=True)
    ap.add_argument("--baselines", required=True)
    ap.add_argument("--md", required=True)
    ap.add_argument("--html", required=True)
    ap.add_argument("verdicts", nargs="+")
    a = ap.parse_args()
    R = a.results
    checks = {}
    for p in a.verdicts:
        with open(p) as f:
            v = json.load(f)
        checks[v["figure"]] = v
    with open(a.claims) as f:
        claims = json.load(f)["claims"]
    with open(a.captions) as f:
        captions = yaml.safe_load(f).get("figures", {})
    with open(a.manifest) as f:
        runs = json.load(f)["runs"]

    # --- versions ---------------------------------------------------------------------------
    versions = [
        ("edmd", out([a.engine, "--version"])),
        ("git", f"{out(['git', 'describe', '--always', '--dirty', '--tags'])} "
                f"(commit {out(['git', 'rev-parse', 'HEAD'])})"),
        ("Snakemake", out(["snakemake", "--version"])),
        ("gnuplot", out(["gnuplot", "--version"])),
        ("Python", platform.python_version()),
        ("OS", f"{platform.platform()}"
               + (f", Debian {open('/etc/debian_version').read().strip()}"
                  if os.path.exists("/etc/debian_version") else "")),
        ("host", f"{platform.node()}, {os.cpu_count()} CPUs"),
    ]
    vtext = "\n".join(f"- {k}: `{v}`" for k, v in versions)

    # --- runs ---------------------------------------------------------------------------------
    rows = ["| run | e | ν | box | N | observers | C | relax | T | uniform | stationary | TC elastic fraction | wall | CPU | rate [coll/s] |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    total_wall = total_cpu = 0.0
    for rid, r in sorted(runs.items(), key=lambda kv: (kv[1]["params"]["box"], kv[1]["params"]["e"], kv[1]["params"]["nu"])):
        p = r["params"]
        s = read_kv(f"{R}/summaries/{rid}.txt")
        b = read_bench(f"{R}/benchmarks/runs/{rid}.tsv")
        wall = ffloat(b.get("s"))
        cpu = ffloat(b.get("cpu_time"))
        total_wall += wall if wall == wall else 0
        total_cpu += cpu if cpu == cpu else 0
        n, rate = "", ""
        log = f"{R}/logs/runs/{rid}.log"
        if os.path.exists(log):
            txt = open(log, errors="replace").read()
            m = re.search(r"N = (\d+)", txt)
            n = m.group(1) if m else ""
            m = re.search(r"([0-9.]+e[+-]?\d+) collisions/s\)", txt)
            rate = m.group(1) if m else ""
        T = s.get("temperature", ("", ""))
        uni = s.get("uniform", ("n/a", ""))[0]
        stat = s.get("stationary", ("n/a", ""))[0]
        tcf = s.get("tc_elastic_fraction", ("n/a", ""))[0]
        rows.append(f"| `{rid}` | {p['e']:g} | {p['nu']:g} | {'×'.join(format(x, 'g') for x in p['box'])} | "
                    f"{n} | {','.join(r['observe'])} | {p['collisions_per_particle']:g} | {p['relax']:g} | "
                    f"{fnum(T[0])} ± {fnum(T[1], '.2g')} | {uni} | {stat} | {fnum(tcf, '.3g')} | {hms(wall) if wall == wall else '?'} | "
                    f"{hms(cpu) if cpu == cpu else '?'} | {rate} |")
    runs_text = (f"{len(runs)} runs; total wall time of the runs {hms(total_wall)}, CPU time "
                 f"{hms(total_cpu)} (the elapsed time of the whole workflow is shorter when jobs "
                 "run in parallel).\n\n" + "\n".join(rows))

    ens = ensembles_text(R)
    if ens:
        runs_text += "\n\n" + ens

    # --- figures ------------------------------------------------------------------------------
    by_fig = {}
    for c in claims:
        by_fig.setdefault(c["figure"], []).append(c)
    fig_parts = []
    for i in range(1, 9):
        fig = f"fig{i}"
        v = checks.get(fig)
        fig_parts.append(
            f"### Fig. {i}\n\n{captions.get(fig, '')}\n\n"
            f"![Fig. {i}](../figures/{fig}.png)\n\n"
            f"[PDF](../figures/{fig}.pdf) · data: `{R}/data/{fig}/`\n\n"
            + (check_text(v) if v else "**Check: missing**") + "\n\n"
            + (claims_table(by_fig.get(fig, [])) if by_fig.get(fig) else "No claim of the paper is tied to this figure alone.")
        )
    # --- summary ------------------------------------------------------------------------------
    passed = [f for f, v in sorted(checks.items()) if v["passed"]]
    failed = [f for f, v in sorted(checks.items()) if not v["passed"]]
    counts = {k: sum(1 for c in claims if c["verdict"] == k) for k in ("holds", "fails", "not evaluated")}
    summary = [
        f"- Checks against the baselines: **{len(passed)} of {len(checks)} figures passed**"
        + (f"; failed: {', '.join(failed)}" if failed else "") + ".",
        f"- Claims of the paper: **{counts['holds']} hold, {counts['fails']} fail, "
        f"{counts['not evaluated']} not evaluated** (of {len(claims)}).",
    ]
    for c in claims:
        summary.append(f"- {c['id']} ({c['figure']}): {VERDICT_MARK[c['verdict']]} — {c['statement']}")
    note = ""
    if a.name != "full":
        note = ("> This is not the full-size reproduction: the configuration uses smaller boxes and "
                "shorter runs (see its YAML file). Its figures show the workflow working, not "
                "converged physics; claims may fail or be not evaluated for that reason.")
    text = string.Template(open(a.template).read()).safe_substitute(
        name=a.name, results=R, baselines=a.baselines,
        date=datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
        config_note=note, summary="\n".join(summary), versions=vtext,
        figures="\n\n".join(fig_parts), other_claims=claims_table(by_fig.get("all", [])),
        runs=runs_text)
    write_atomic(a.md, text)
    write_atomic(a.html, md_to_html(text, f"Reproduction report ({a.name})"))
    print(f"report: {a.md}, {a.html}", file=sys.stderr)


if __name__ == "__main__":
    main()
