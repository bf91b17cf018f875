#!/usr/bin/env python3
"""Compare one figure's dataset with its baseline, point by point; write a JSON verdict.

Tolerance rule, per table kind (file-name prefix):
  sim_*, exp_*   measured: a value column X with error column X_err passes when
                   |x - x0| <= k_eff * sqrt(s^2 + s0^2) + r * |x0|
                 with k_eff = max(k, z) and z the two-sided normal quantile of family_alpha / n,
                 n the number of measured points of the figure (so that a figure with thousands
                 of histogram bins is not expected to fail by chance). Other columns (bin edges,
                 bin centres) must agree to exact_r.
  ktgrid_*       deterministic (kinetic-theory grid): every column to exact_r.
  kt_*           theory at measured state points (no errors): to derived_r, or not compared
                 when derived_r is not given (its measured inputs are compared elsewhere).
Rows are matched by their key columns; a row or table of the baseline that the dataset lacks, or
a column that differs, is a failure. A row or table that only the dataset has (a state point or
an e added to the configuration) is new: listed in the verdict as not checked, not a failure, so
that adding a state point keeps every point of the baseline checked without failing on the new
one (`snakemake update_baselines` records it).
Exception: the c_n histograms (exp_cn_*) have bins scaled by a calibration temperature. edmd
fixes it by the run's parameters (the workflow's runs: the same edges for every trajectory of a
state point), but an unsheared or elastic run from a file, or one made with cn.temperature=0 or
by an older edmd, calibrates by its own first collisions, and then the edges move with the
trajectory. When the edges agree, P is compared bin by bin, each bin with its own batch-means
error. When they differ, both histograms are integrated over the same coarse intervals (groups
of --rebin baseline bins, a density taken as uniform within a bin) over the range that both
cover (their c_max moves too), and the probabilities of these intervals are compared by the rule above with
the errors of their bins added linearly: the fluctuations of neighbouring bins are correlated
(a fluctuation of the temperature lifts a whole tail at once), so the error of a sum cannot be
had from the bins' errors alone, and their sum is its upper bound (adding in quadrature, which
assumes independent bins, underestimated the tail intervals of P_all at nu = 0.58 about
threefold: benchmarks/LOG.md, session 24).
The verdict never raises on data: it is written to --out and check_gate.py turns it into the
exit status. Every failure names the figure, the table, the point, both values with their
errors and the allowed gap.
"""

import argparse
import json
import math
import os
import statistics
import sys

from tablelib import TableError, read_table, write_atomic

MAX_LISTED = 200
CALIBRATED_BINS = ("exp_cn_",)


def kind_of(name):
    for prefix, kind in (("sim_", "measured"), ("exp_", "measured"),
                         ("ktgrid_", "exact"), ("kt_", "derived")):
        if name.startswith(prefix):
            return kind
    return "unknown"


def key_text(t, key):
    if t is None:
        return f"c_n in [{key[0]:.4g}, {key[1]:.4g})"
    return ", ".join(f"{k}={v:.6g}" for k, v in zip(t.key, key))


def same_edges(t, b, rel):
    if len(t.rows) != len(b.rows):
        return False
    return all(close(x, y, rel, 1e-12) for c in ("cn_lo", "cn_hi")
               for x, y in zip(t.col(c), b.col(c)))


def interval_mass(t, lo, hi):
    """Probability of [lo, hi) of a histogram table (density uniform within a bin) and the
    upper bound of its error (the bins' errors added linearly: they are correlated)."""
    m = e = 0.0
    for l, h, p, s in zip(t.col("cn_lo"), t.col("cn_hi"), t.col("P"), t.col("P_err")):
        w = min(h, hi) - max(l, lo)
        if w > 0:
            m += p * w
            e += s * w
    return m, e


def rebinned(t, b, n):
    """[(interval, mass of t, mass of b)] over groups of n bins of the baseline b."""
    lo0, hi0 = b.col("cn_lo"), b.col("cn_hi")
    top = min(max(t.col("cn_hi")), max(hi0))  # the range both histograms cover
    out = []
    for g in range(0, len(lo0), n):
        lo, hi = lo0[g], hi0[min(g + n, len(lo0)) - 1]
        if hi <= top * (1 + 1e-12):
            out.append(((lo, hi), interval_mass(t, lo, hi), interval_mass(b, lo, hi)))
    return out


def round_key(key):
    return tuple(float(f"{v:.9g}") for v in key)


def close(a, b, rel, absolute=1e-300):
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return abs(a - b) <= rel * abs(b) + absolute


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--figure", required=True)
    ap.add_argument("--data", required=True, help="directory of the figure's dataset")
    ap.add_argument("--baseline", required=True, help="directory of the figure's baseline")
    ap.add_argument("--tables", required=True, nargs="+", help="table file names of the dataset")
    ap.add_argument("--k", type=float, required=True)
    ap.add_argument("--r", type=float, required=True)
    ap.add_argument("--family-alpha", type=float, required=True)
    ap.add_argument("--exact-r", type=float, required=True)
    ap.add_argument("--derived-r", type=float, default=None)
    ap.add_argument("--rebin", type=int, default=20,
                    help="baseline bins per coarse interval for histograms with moved edges")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()

    fig = a.figure
    failures, skipped, new, stat_points, exact_points = [], [], [], [], []
    if not os.path.isdir(a.baseline):
        failures.append(f"{fig}: no baseline directory {a.baseline} (write one from a complete run "
                        "with `snakemake update_baselines`)")
    else:
        extra = sorted(set(f for f in os.listdir(a.baseline) if f.endswith(".dat")) - set(a.tables))
        for name in extra:
            failures.append(f"{fig}: baseline table {name} is not part of the dataset any more")
    for name in a.tables if os.path.isdir(a.baseline) else []:
        kind = kind_of(name)
        bpath = os.path.join(a.baseline, name)
        if not os.path.exists(bpath):
            new.append(f"{name}: a table without a baseline (new in the configuration)")
            continue
        try:
            t = read_table(os.path.join(a.data, name))
            b = read_table(bpath)
        except (TableError, OSError) as err:
            failures.append(f"{fig}: {name}: {err}")
            continue
        if t.columns != b.columns or t.key != b.key:
            failures.append(f"{fig}: {name}: columns differ from the baseline: "
                            f"{' '.join(t.columns)} vs baseline {' '.join(b.columns)}")
            continue
        if kind == "derived" and a.derived_r is None:
            skipped.append(f"{name}: theory at the measured state points, not compared "
                           "(its inputs are compared in the measured tables)")
            continue
        if name.startswith(CALIBRATED_BINS) and not same_edges(t, b, a.exact_r):
            try:
                for (lo, hi), (m, sm), (m0, sm0) in rebinned(t, b, a.rebin):
                    stat_points.append((name, (lo, hi), "P(interval)", m, sm, m0, sm0, None))
            except TableError as err:
                failures.append(f"{fig}: {name}: {err}")
            continue
        rows = {round_key(t.key_of(r)): r for r in t.rows}
        brows = {round_key(b.key_of(r)): r for r in b.rows}
        if len(rows) != len(t.rows) or len(brows) != len(b.rows):
            failures.append(f"{fig}: {name}: key columns {t.key} do not identify the rows")
            continue
        for k in sorted(set(brows) - set(rows)):
            failures.append(f"{fig}: {name}: point {key_text(t, k)} of the baseline is missing")
        for k in sorted(set(rows) - set(brows)):
            new.append(f"{name}: point {key_text(t, k)} without a baseline (new in the configuration)")
        idx = {c: i for i, c in enumerate(t.columns)}
        for k in sorted(set(rows) & set(brows)):
            r, r0 = rows[k], brows[k]
            if kind == "measured":
                for c, ce in t.values():
                    stat_points.append((name, k, c, r[idx[c]], r[idx[ce]], r0[idx[c]], r0[idx[ce]], t))
                plain = t.plain()
                rel = a.exact_r
            elif kind == "exact":
                plain = [c for c in t.columns if c not in t.key]
                rel = a.exact_r
            elif kind == "derived":
                plain = [c for c in t.columns if c not in t.key]
                rel = a.derived_r
            else:
                failures.append(f"{fig}: {name}: unknown table kind")
                break
            for c in plain:
                x, x0 = r[idx[c]], r0[idx[c]]
                exact_points.append(1)
                if not close(x, x0, rel):
                    failures.append(f"{fig}: {name} {key_text(t, k)} {c}: {x:.10g} vs baseline "
                                    f"{x0:.10g}: |diff| = {abs(x - x0):.3g} > allowed "
                                    f"{rel * abs(x0):.3g} (relative {rel:g})")

    n = len(stat_points)
    k_eff = a.k
    if n > 0:
        z = statistics.NormalDist().inv_cdf(1.0 - a.family_alpha / (2.0 * n))
        k_eff = max(a.k, z)
    worst = None
    for name, k, c, x, s, x0, s0, t in stat_points:  # t None: a rebinned histogram interval
        s = 0.0 if math.isnan(s) else abs(s)
        s0 = 0.0 if math.isnan(s0) else abs(s0)
        if math.isnan(x) or math.isnan(x0):
            if not (math.isnan(x) and math.isnan(x0)):
                failures.append(f"{fig}: {name} {key_text(t, k)} {c}: {x} vs baseline {x0}")
            continue
        allowed = k_eff * math.hypot(s, s0) + a.r * abs(x0)
        gap = abs(x - x0)
        ratio = gap / allowed if allowed > 0 else (0.0 if gap == 0 else math.inf)
        if worst is None or ratio > worst[0]:
            worst = (ratio, f"{name} {key_text(t, k)} {c}")
        if gap > allowed:
            failures.append(f"{fig}: {name} {key_text(t, k)} {c}: {x:.6g} ± {s:.2g} vs baseline "
                            f"{x0:.6g} ± {s0:.2g}: |diff| = {gap:.3g} > allowed {allowed:.3g} "
                            f"(k_eff = {k_eff:.2f}, r = {a.r:g})")

    verdict = {
        "figure": fig,
        "passed": not failures,
        "measured_points": n,
        "exact_values": len(exact_points),
        "k": a.k, "k_eff": k_eff, "r": a.r, "family_alpha": a.family_alpha,
        "exact_r": a.exact_r, "derived_r": a.derived_r,
        "worst": {"gap_over_allowed": worst[0], "where": worst[1]} if worst else None,
        "n_failures": len(failures),
        "failures": failures[:MAX_LISTED],
        "skipped": skipped,
        "new": new[:MAX_LISTED] + ([f"... and {len(new) - MAX_LISTED} more"] if len(new) > MAX_LISTED else []),
        "n_new": len(new),
        "baseline": a.baseline,
    }
    if len(failures) > MAX_LISTED:
        verdict["failures"].append(f"... and {len(failures) - MAX_LISTED} more")
    write_atomic(a.out, json.dumps(verdict, indent=1) + "\n")
    status = "passed" if not failures else f"FAILED ({len(failures)} failures)"
    extra = f"; {len(new)} new rows or tables without a baseline, not checked" if new else ""
    print(f"check {fig}: {status}; {n} measured points (k_eff = {k_eff:.2f}), "
          f"{len(exact_points)} exact values{extra}", file=sys.stderr)


if __name__ == "__main__":
    main()
