#!/usr/bin/env python3
"""Combine the outputs of independent seeds of one state point (an ensemble); no physics.

    combine_ensemble.py summary --weights equal --label 's1 s2' --out E.txt S1.txt S2.txt
    combine_ensemble.py table   --weights equal --out T.dat  T1.dat T2.dat      (edmd export)
    combine_ensemble.py rows    --group nu,e    --out K.dat  K.dat.all          (edmd theory)
    combine_ensemble.py report  --out consistency.txt  E1.txt E2.txt T.dat ...  (the chi2 lines)

summary: `edmd summary` files (lines 'name value error') -> the same format, every scalar
  combined over the members. table: `edmd export` tables of the members -> one table, every
  value column X with an error column X_err combined row by row (bin by bin); the other columns
  (keys, bin edges, centres) must agree between members, except histograms with run-calibrated
  bins (columns K_lo, K_hi), which are first put on the bins of the first member (overlap
  weights, the density taken as uniform within a bin, as check_figure.py does); a bin is then
  combined over the members whose range covers it. rows: a table whose rows repeat a state
  point once per member (`edmd theory --from` of every member) -> one row per state point (the
  --group columns), every column the plain mean over the members (theory values, no errors).
  report: the consistency lines of combined summaries and tables, one table for all ensembles.

Weights (--weights):
  equal             mean x = sum x_i / n, error sqrt(sum s_i^2) / n (independent runs of equal
                    length: unbiased, and the default)
  inverse-variance  x = sum w_i x_i / sum w_i, w_i = 1/s_i^2, error 1/sqrt(sum w_i) (falls back
                    to equal weights where an error is zero or not a number)
Consistency: for every combined value chi2 = sum (x_i - x_w)^2 / s_i^2 about the
inverse-variance mean x_w, with n - 1 degrees of freedom, and p = P(chi2' >= chi2); written as
'#' comment lines (per scalar for summaries, per column summed over rows for tables, with the
number of rows whose own p is below 0.001). chi2/dof near 1 means the seeds scatter as their
batch-means errors say; much above 1 means the errors are underestimated (or a seed differs).
"""

import argparse
import math
import re
import sys

from tablelib import TableError, fmt, parse_number, read_summary, read_table, write_atomic

P_FLAG = 1e-3


def gammaq(a, x):
    """Regularised upper incomplete gamma Q(a, x) (series / continued fraction)."""
    if x <= 0:
        return 1.0
    gln = math.lgamma(a)
    if x < a + 1:
        term = total = 1.0 / a
        ap = a
        for _ in range(1000):
            ap += 1
            term *= x / ap
            total += term
            if abs(term) < abs(total) * 1e-15:
                break
        return max(0.0, 1.0 - total * math.exp(-x + a * math.log(x) - gln))
    b = x + 1 - a
    c = 1 / 1e-300
    d = 1 / b
    h = d
    for i in range(1, 1000):
        an = -i * (i - a)
        b += 2
        d = an * d + b
        d = 1e-300 if abs(d) < 1e-300 else d
        c = b + an / c
        c = 1e-300 if abs(c) < 1e-300 else c
        d = 1 / d
        h *= d * c
        if abs(d * c - 1) < 1e-15:
            break
    return math.exp(-x + a * math.log(x) - gln) * h


def chi2_p(chi2, dof):
    return gammaq(dof / 2.0, chi2 / 2.0) if dof > 0 else math.nan


def combine(xs, ss, weights):
    """(value, error, chi2, dof) of independent estimates xs with errors ss."""
    n = len(xs)
    finite = all(math.isfinite(s) and s > 0 for s in ss)
    if weights == "inverse-variance" and finite:
        w = [1 / s ** 2 for s in ss]
        x = sum(wi * xi for wi, xi in zip(w, xs)) / sum(w)
        s = 1 / math.sqrt(sum(w))
    else:
        x = sum(xs) / n
        s = math.sqrt(sum(si ** 2 for si in ss)) / n
    if finite and n > 1:
        w = [1 / si ** 2 for si in ss]
        xw = sum(wi * xi for wi, xi in zip(w, xs)) / sum(w)
        chi2 = sum((xi - xw) ** 2 / si ** 2 for xi, si in zip(xs, ss))
        return x, s, chi2, n - 1
    return x, s, math.nan, 0


def weights_text(weights):
    return ("equal weights: mean, error sqrt(sum err_i^2)/n" if weights == "equal" else
            "inverse-variance weights: sum(x_i/err_i^2)/sum(1/err_i^2), error 1/sqrt(sum 1/err_i^2)")


def chi2_text(chi2, dof, flagged=None, rows=None):
    if dof == 0:
        return "chi2/dof = n/a (zero or undefined errors)"
    p = chi2_p(chi2, dof)
    out = f"chi2/dof = {chi2:.4g}/{dof} = {chi2 / dof:.3g} (p = {p:.3g})"
    if flagged is not None:
        out += f", rows with p < {P_FLAG:g}: {flagged} of {rows}"
    return out


# --------------------------------------------------------------------------------------------
def read_summary_values(path):
    text = read_summary(path, "combine_ensemble")
    vals = {k: (parse_number(v), parse_number(e)) for k, (v, e) in text.items()}
    return vals, list(text)


def cmd_summary(a):
    members = [read_summary_values(p) for p in a.files]
    names = [n for n in members[0][1] if all(n in m[0] for m in members)]
    missing = sorted({n for m in members for n in m[1]} - set(names))
    lines = [f"# ensemble of {len(a.files)} independent runs ({a.label}); {weights_text(a.weights)}",
             "# members: " + " ".join(a.files)]
    if missing:
        lines.append("# not in every member (left out): " + " ".join(missing))
    body = []
    for n in names:
        xs = [m[0][n][0] for m in members]
        ss = [m[0][n][1] for m in members]
        x, s, chi2, dof = combine(xs, ss, a.weights)
        body.append(f"{n} {fmt(x)} {fmt(s)}")
        lines.append(f"# consistency {n}: {chi2_text(chi2, dof)}; members "
                     + " ".join(f"{fmt(xi)}+-{fmt(si)}" for xi, si in zip(xs, ss)))
    write_atomic(a.out, "\n".join(lines + body) + "\n")


# --------------------------------------------------------------------------------------------
def bin_columns(t):
    """[(lo, hi)] column pairs K_lo, K_hi of a histogram table."""
    return [(c, c[:-3] + "_hi") for c in t.columns if c.endswith("_lo") and c[:-3] + "_hi" in t.columns]


def same_plain(t, ref, cols, rel=1e-9):
    if len(t.rows) != len(ref.rows):
        return False
    for c in cols:
        for x, y in zip(t.col(c), ref.col(c)):
            if not (x == y or (math.isnan(x) and math.isnan(y)) or abs(x - y) <= rel * max(abs(x), abs(y))):
                return False
    return True


def onto_bins(t, ref, lo_c, hi_c, values):
    """Values (density) and errors of table t on the bins of ref: {row: {col: (x, s)}}, only for
    ref bins inside t's range."""
    lo, hi = t.col(lo_c), t.col(hi_c)
    first, last = min(lo), max(hi)
    idx = [(c, t.columns.index(c), t.columns.index(e)) for c, e in values]
    out = {}
    j = 0
    for k, (l0, h0) in enumerate(zip(ref.col(lo_c), ref.col(hi_c))):
        if l0 < first - 1e-12 * abs(first) or h0 > last * (1 + 1e-12):
            continue
        width = h0 - l0
        acc = {c: [0.0, 0.0] for c, _ in values}
        while j > 0 and hi[j - 1] > l0:   # edges ascend: start at the first overlapping bin
            j -= 1
        while j < len(lo) and hi[j] <= l0:
            j += 1
        for i in range(j, len(lo)):
            if lo[i] >= h0:
                break
            w = min(hi[i], h0) - max(lo[i], l0)
            if w <= 0:
                continue
            row = t.rows[i]
            for c, ic, ie in idx:
                acc[c][0] += row[ic] * w / width
                acc[c][1] += (row[ie] * w / width) ** 2
        out[k] = {c: (v[0], math.sqrt(v[1])) for c, v in acc.items()}
    return out


def cmd_table(a):
    try:
        tabs = [read_table(p) for p in a.files]
    except TableError as e:
        sys.exit(f"combine_ensemble: {e}")
    ref = tabs[0]
    for t in tabs[1:]:
        if t.columns != ref.columns:
            sys.exit(f"combine_ensemble: {t.path}: columns {t.columns} differ from {ref.path}: {ref.columns}")
    values = ref.values()
    plain = [c for c in ref.columns if c not in {x for v in values for x in v}]
    bins = bin_columns(ref)
    rebinned = []
    per_row = []  # per member: {row index: {col: (x, s)}}
    for t in tabs:
        if same_plain(t, ref, plain):
            per_row.append({k: {c: (r[t.columns.index(c)], r[t.columns.index(e)]) for c, e in values}
                            for k, r in enumerate(t.rows)})
        elif len(bins) == 1:
            per_row.append(onto_bins(t, ref, bins[0][0], bins[0][1], values))
            rebinned.append(t.path)
        else:
            sys.exit(f"combine_ensemble: {t.path}: columns {', '.join(plain)} differ from {ref.path} "
                     "(the members are not the same table of one state point)")
    stats = {c: [0.0, 0, 0, 0] for c, _ in values}  # chi2, dof, flagged rows, rows
    rows = []
    for k, r in enumerate(ref.rows):
        row = list(r)
        for c, e in values:
            got = [m[k][c] for m in per_row if k in m]
            x, s, chi2, dof = combine([g[0] for g in got], [g[1] for g in got], a.weights)
            row[ref.columns.index(c)] = x
            row[ref.columns.index(e)] = s
            if dof:
                st = stats[c]
                st[0] += chi2
                st[1] += dof
                st[2] += chi2_p(chi2, dof) < P_FLAG
                st[3] += 1
        rows.append(row)
    # comments: those every member shares as they are; the others per member
    shared = [c for c in ref.comments if all(c in t.comments for t in tabs[1:])]
    lines = [f"# ensemble of {len(tabs)} independent runs ({a.label}); {weights_text(a.weights)}",
             "# members: " + (a.members or " ".join(a.files))]
    if rebinned:
        lines.append(f"# bins: those of the first member; {len(rebinned)} member(s) with other "
                     "(run-calibrated) bins put on them by overlap (density uniform within a bin); "
                     "a bin combines the members whose range covers it")
    for c, _ in values:
        chi2, dof, flagged, n = stats[c]
        lines.append(f"# consistency {c}: {chi2_text(chi2, dof, flagged, n)}")
    lines += shared
    for i, t in enumerate(tabs):
        lines += [f"# [member {i + 1}] {c.lstrip('#').strip()}" for c in t.comments if c not in shared]
    lines.append("# " + " ".join(ref.columns))
    lines += [" ".join(fmt(x) for x in row) for row in rows]
    write_atomic(a.out, "\n".join(lines) + "\n")


# --------------------------------------------------------------------------------------------
def cmd_rows(a):
    try:
        t = read_table(a.files[0])
    except TableError as e:
        sys.exit(f"combine_ensemble: {e}")
    group = [c for c in a.group.split(",") if c]
    for c in group:
        t.col(c)
    groups, order = {}, []
    for r in t.rows:
        key = tuple(r[t.columns.index(c)] for c in group)
        if key not in groups:
            groups[key] = []
            order.append(key)
        groups[key].append(r)
    sizes = sorted({len(g) for g in groups.values()})
    lines = [f"# ensemble: every column the mean over the {'/'.join(map(str, sizes))} members of each "
             f"state point ({', '.join(group)}) of the rows below"]
    lines += t.comments
    lines.append("# " + " ".join(t.columns))
    for key in order:
        g = groups[key]
        lines.append(" ".join(fmt(sum(r[i] for r in g) / len(g)) for i in range(len(t.columns))))
    write_atomic(a.out, "\n".join(lines) + "\n")


CONSISTENCY = re.compile(r"^# consistency (\S+): chi2/dof = (\S+)/(\d+) = \S+ \(p = (\S+)\)")


def cmd_report(a):
    lines = ["# Consistency of the ensembles: chi2 of the seeds' scatter about their inverse-variance",
             "# mean, against their own errors, with n - 1 degrees of freedom per value (summed over",
             "# the rows of a table); p = P(chi2' >= chi2). flag: p < 0.001 (the errors of the seeds",
             "# do not account for their scatter, or a seed differs). Information, not a check.",
             "# file quantity chi2 dof chi2_per_dof p flag"]
    flagged = 0
    for path in a.files:
        with open(path) as f:
            for line in f:
                if not line.startswith("#"):
                    break
                m = CONSISTENCY.match(line)
                if m:
                    name, chi2, dof, p = m.group(1), float(m.group(2)), int(m.group(3)), float(m.group(4))
                    flag = int(p < P_FLAG)
                    flagged += flag
                    lines.append(f"{path} {name} {fmt(chi2)} {dof} {fmt(chi2 / dof)} {p:.3g} {flag}")
    lines.insert(4, f"# flagged: {flagged}")
    write_atomic(a.out, "\n".join(lines) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    for name in ("summary", "table", "rows", "report"):
        p = sub.add_parser(name)
        p.add_argument("--out", required=True)
        p.add_argument("--weights", choices=["equal", "inverse-variance"], default="equal")
        p.add_argument("--label", default="", help="what the members are (e.g. seeds 1 2 3)")
        p.add_argument("--group", default="nu,e", help="rows: columns that identify a state point")
        p.add_argument("--members", default="", help="table: the members' names for the header")
        p.add_argument("files", nargs="+")
    a = ap.parse_args()
    {"summary": cmd_summary, "table": cmd_table, "rows": cmd_rows, "report": cmd_report}[a.cmd](a)


if __name__ == "__main__":
    main()
