#!/usr/bin/env python3
"""Run time against statistical error (issue 6): how long must a production be for a given
relative error of T, N, S, Gamma and T_coll, and how large is the systematic size effect?

State points: e = 0.92, gammadot = 1, nu = 0.40 and 0.58.
  * 20 x 10 x 40 box, SEEDS independent chains: a start run (Lubachevsky–Stillinger preparation,
    --relax 30, 10 collisions per particle) and then, continuing each from the previous one's
    final configuration (--from, --relax 0), productions of LENGTHS collisions per particle.
  * 40 x 40 x 40 box, one chain with BIG_LENGTHS.
Every run is `edmd run ... --observe tcoll --quiet`; values and batch-means errors come from
`edmd summary`; the CPU time of each run is the user + system time of the edmd process
(getrusage of the child), so a loaded machine changes it less than wall time.

  benchmarks/accuracy_study.py [--edmd build/bench/engine/edmd] [--work DIR] [--out DIR]
                               [--seeds 1,2,3] [--lengths 100,300,1000,3000]
                               [--big-lengths 100,300,1000] [--no-big]

Writes (default --out benchmarks/data):
  accuracy_runs.dat     one row per production run: box, nu, seed, length, N, CPU seconds and
                        every quantity with its error (the data of figures/bench_accuracy.gp)
  accuracy_fit.dat      per state point (20 x 10 x 40) and quantity: the fitted exponent of the
                        reported relative error against the length (expect -1/2; also after
                        correcting for correlated batches), the shortest length whose batch means
                        are nearly uncorrelated (below it the reported error is too small), the
                        amplitude A of rel. error = A / sqrt(C) from the longer runs, the length
                        and the production CPU time for a 1% error, and the scatter of the seeds'
                        means against the reported errors
  accuracy_size.dat     per state point and quantity: inverse-variance means of the productions
                        of >= 1000 collisions per particle of each box (errors corrected for
                        correlated batches), their difference and that difference in units of
                        its error
Run files go to --work (default build/accuracy, reused if present: delete it to rerun).
Render:  gnuplot -c figures/bench_accuracy.gp figures/style.gp benchmarks/data OUTBASE
"""
import argparse
import math
import os
import platform
import resource
import subprocess
import sys
import time

QUANTITIES = [  # (column stem, summary name, description)
    ("T", "temperature", "granular temperature [m sigma^2 gammadot^2]"),
    ("N", "normal_stress", "normal stress [m sigma^-1 gammadot^2]"),
    ("S", "shear_stress", "shear stress -Sigma_xz [m sigma^-1 gammadot^2]"),
    ("G", "dissipation_rate", "dissipation rate Gamma [m sigma^-1 gammadot^3]"),
    ("Tc", "collisional_temperature", "collisional temperature T_coll [m sigma^2 gammadot^2]"),
]
E = 0.92
NUS = [0.40, 0.58]
REUSED = [0]


def run_edmd(edmd, args, out):
    """Runs `edmd run ARGS --out OUT` unless OUT exists; returns the CPU seconds of the process
    (or the value recorded next to an existing file)."""
    cpu_file = out + ".cpu"
    if os.path.exists(out) and os.path.exists(cpu_file):
        REUSED[0] += 1
        with open(cpu_file) as f:
            return float(f.read())
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.time()
    cmd = [edmd, "run", *args, "--observe", "tcoll", "--quiet", "--out", out]
    subprocess.run(cmd, check=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    print(f"  {os.path.basename(out)}: {cpu:.1f} s CPU, {time.time() - t0:.1f} s wall", file=sys.stderr, flush=True)
    with open(cpu_file, "w") as f:
        f.write(f"{cpu:.4f}\n")
    return cpu


def summary(edmd, path):
    out = subprocess.run([edmd, "summary", path], check=True, capture_output=True, text=True).stdout
    res = {}
    for line in out.splitlines():
        w = line.split()
        if len(w) == 3 and not line.startswith("#"):
            res[w[0]] = (float(w[1]), float(w[2]))
    return res


def h5attr(path, attr):
    """A scalar attribute (OBJECT/NAME) of a run file, read with h5dump (0 if absent)."""
    out = subprocess.run(["h5dump", "-a", attr, path], capture_output=True, text=True).stdout
    for line in out.splitlines():
        if line.strip().startswith("(0):"):
            return float(line.split(":")[1])
    return 0.0


def chain(edmd, work, box, nu, seed, lengths):
    """Start run plus productions continued one from the other; returns rows (dicts)."""
    tag = f"{box.replace(',', 'x')}_nu{nu:.2f}_s{seed}"
    start = os.path.join(work, f"{tag}_start.h5")
    base = ["--nu", f"{nu}", "--e", f"{E}", "--box", box]
    cpu0 = run_edmd(edmd, [*base, "--seed", str(seed), "--relax", "30", "--collisions-per-particle", "10"], start)
    rows, prev = [], start
    for c in lengths:
        out = os.path.join(work, f"{tag}_C{c}.h5")
        cpu = run_edmd(edmd, [*base, "--from", prev, "--relax", "0", "--collisions-per-particle", str(c)], out)
        s = summary(edmd, out)
        row = {"box": box, "nu": nu, "seed": seed, "C": c, "cpu": cpu, "start_cpu": cpu0}
        for stem, name, _ in QUANTITIES:
            row[stem], row[stem + "_err"] = s[name]
            row[stem + "_rho"] = h5attr(out, f"/results/{name}/batch_autocorrelation")
        row["N_particles"] = int(h5attr(out, "/parameters/N"))
        row["strain"] = h5attr(out, "/diagnostics/production_time")
        rows.append(row)
        prev = out
    return rows


def fit_loglog(xs, ys):
    """Least-squares slope and intercept of log y against log x."""
    lx = [math.log(x) for x in xs]
    ly = [math.log(y) for y in ys]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    sxx = sum((a - mx) ** 2 for a in lx)
    b = sum((a - mx) * (c - my) for a, c in zip(lx, ly)) / sxx
    return b, my - b * mx


RHO_OK = 0.3
SIZE_MIN_C = 1000


def inflation(rho):
    """Error inflation for correlated batch means, sqrt((1 + rho)/(1 - rho)), rho clamped to [0, 0.9]."""
    r = min(max(rho, 0.0), 0.9)
    return math.sqrt((1 + r) / (1 - r))


def weighted(vals):
    w = [1.0 / e ** 2 for _, e in vals]
    m = sum(v * wi for (v, _), wi in zip(vals, w)) / sum(w)
    return m, 1.0 / math.sqrt(sum(w))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--edmd", default="build/bench/engine/edmd")
    ap.add_argument("--work", default="build/accuracy")
    ap.add_argument("--out", default="benchmarks/data")
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--lengths", default="100,300,1000,3000")
    ap.add_argument("--big-lengths", default="100,300,1000")
    ap.add_argument("--no-big", action="store_true")
    a = ap.parse_args()
    seeds = [int(s) for s in a.seeds.split(",")]
    lengths = [int(c) for c in a.lengths.split(",")]
    big_lengths = [int(c) for c in a.big_lengths.split(",")]
    os.makedirs(a.work, exist_ok=True)
    os.makedirs(a.out, exist_ok=True)
    load0 = os.getloadavg()
    version = subprocess.run([a.edmd, "--version"], capture_output=True, text=True).stdout.strip()

    rows = []
    for nu in NUS:
        for seed in seeds:
            print(f"20x10x40 nu={nu} seed={seed}", file=sys.stderr, flush=True)
            rows += chain(a.edmd, a.work, "20,10,40", nu, seed, lengths)
        if not a.no_big:
            print(f"40x40x40 nu={nu} seed=1", file=sys.stderr, flush=True)
            rows += chain(a.edmd, a.work, "40,40,40", nu, 1, big_lengths)
    load1 = os.getloadavg()
    nruns = len(rows) + len({(r["box"], r["nu"], r["seed"]) for r in rows})
    reused = REUSED[0]
    total_cpu = sum(r["cpu"] for r in rows) + sum({(r["box"], r["nu"], r["seed"]): r["start_cpu"] for r in rows}.values())

    head = [
        f"# accuracy study (issue 6): e = {E}, gammadot = 1; edmd run --observe tcoll; chains of productions continued with --from",
        f"# command: {' '.join(sys.argv)}",
        f"# edmd: {version}; host: {platform.node()} ({os.cpu_count()} cores); load average {load0[0]:.2f} at start, {load1[0]:.2f} at end"
        f" of this invocation ({reused} of {nruns} runs reused from {a.work} with the CPU time recorded when they ran)",
        f"# total CPU of all runs including the start runs: {total_cpu:.0f} s",
    ]
    # --- every run ---
    cols = ["Lx", "Ly", "Lz", "nu", "seed", "C", "N_particles", "strain", "cpu_s", "cpu_per_C"]
    for stem, _, _ in QUANTITIES:
        cols += [stem, stem + "_err", stem + "_rel", stem + "_rho"]
    with open(os.path.join(a.out, "accuracy_runs.dat"), "w") as f:
        f.write("\n".join(head) + "\n")
        f.write("# one row per production run; C = production length in collisions per particle; cpu_s = CPU seconds of the\n"
                "# edmd process (production + reading the start file + writing); cpu_per_C = cpu_s / C; strain = gammadot t of\n"
                "# the production; X_err = batch-means error (50 batches) from edmd summary; X_rel = X_err / X; X_rho = lag-1\n"
                "# autocorrelation of the 50 batch means (attribute batch_autocorrelation; the error is not corrected for it)\n")
        for stem, name, desc in QUANTITIES:
            f.write(f"# {stem} = {name}: {desc}\n")
        f.write("# " + " ".join(cols) + "\n")
        for r in rows:
            L = r["box"].split(",")
            v = [*L, f"{r['nu']:.2f}", str(r["seed"]), str(r["C"]), str(r["N_particles"]), f"{r['strain']:.5g}",
                 f"{r['cpu']:.3f}", f"{r['cpu'] / r['C']:.6g}"]
            for stem, _, _ in QUANTITIES:
                v += [f"{r[stem]:.10g}", f"{r[stem + '_err']:.6g}", f"{r[stem + '_err'] / abs(r[stem]):.6g}",
                      f"{r[stem + '_rho']:.3f}"]
            f.write(" ".join(v) + "\n")

    # --- fits: small box ---
    fit_cols = ["nu", "quantity", "slope", "slope_corrected", "C_reliable", "A", "C_1pct", "cpu_per_C", "cpu_fixed_s",
                "cpu_1pct_s", "seed_scatter_ratio", "rho_at_Cmax"]
    fits = []
    for nu in NUS:
        rs = [r for r in rows if r["box"] == "20,10,40" and r["nu"] == nu]
        if not rs:
            continue
        # CPU time of a run = fixed + cpu_per_c * C (least squares over the runs)
        mc = sum(r["C"] for r in rs) / len(rs)
        mt = sum(r["cpu"] for r in rs) / len(rs)
        cpu_per_c = sum((r["C"] - mc) * (r["cpu"] - mt) for r in rs) / sum((r["C"] - mc) ** 2 for r in rs)
        cpu_fixed = mt - cpu_per_c * mc
        lengths_here = sorted(set(r["C"] for r in rs))
        for stem, _, _ in QUANTITIES:
            xs = [r["C"] for r in rs]
            ys = [r[stem + "_err"] / abs(r[stem]) for r in rs]
            slope, _ = fit_loglog(xs, ys)
            yc = [y * inflation(r[stem + "_rho"]) for y, r in zip(ys, rs)]
            slope_c, _ = fit_loglog(xs, yc)
            # the shortest length from which on the batch means are nearly uncorrelated (seed-mean rho <= RHO_OK)
            mean_rho = {c: sum(r[stem + "_rho"] for r in rs if r["C"] == c) / sum(1 for r in rs if r["C"] == c)
                        for c in lengths_here}
            ok = [c for c in lengths_here if all(mean_rho[d] <= RHO_OK for d in lengths_here if d >= c)]
            c_rel = ok[0] if ok else lengths_here[-1]
            # amplitude of rel. error = A / sqrt(C): geometric mean over the runs with C >= c_rel
            sel = [(x, y) for x, y in zip(xs, ys) if x >= c_rel]
            A = math.exp(sum(math.log(y * math.sqrt(x)) for x, y in sel) / len(sel))
            c1 = (A / 0.01) ** 2
            # scatter of the seeds' means against the mean reported error, lengths >= c_rel
            ratios = []
            for c in lengths_here:
                at = [r for r in rs if r["C"] == c]
                if len(at) < 2 or c < c_rel:
                    continue
                m = sum(r[stem] for r in at) / len(at)
                sd = math.sqrt(sum((r[stem] - m) ** 2 for r in at) / (len(at) - 1))
                ratios.append(sd / (sum(r[stem + "_err"] for r in at) / len(at)))
            scatter = math.sqrt(sum(x * x for x in ratios) / len(ratios)) if ratios else float("nan")
            fits.append([f"{nu:.2f}", stem, f"{slope:.3f}", f"{slope_c:.3f}", str(c_rel) if ok else f"{c_rel}?",
                         f"{A:.4g}", f"{c1:.4g}", f"{cpu_per_c:.5g}", f"{cpu_fixed:.3g}", f"{c1 * cpu_per_c:.4g}",
                         f"{scatter:.3f}", f"{mean_rho[lengths_here[-1]]:.3f}"])
    with open(os.path.join(a.out, "accuracy_fit.dat"), "w") as f:
        f.write("\n".join(head) + "\n")
        f.write(f"# 20 x 10 x 40 box, all seeds. slope = fitted exponent of the reported rel. error against C over all runs\n"
                f"# (expect -0.5); slope_corrected = the same for the errors inflated by sqrt((1 + rho)/(1 - rho)), rho the\n"
                f"# lag-1 autocorrelation of the batch means clamped to [0, 0.9]; C_reliable = shortest length from which on the\n"
                f"# seeds' mean rho stays <= {RHO_OK} (batches longer than the correlation time; '?' = never: the longest length);\n"
                f"# A = geometric mean of rel_err * sqrt(C) over the runs with C >= C_reliable, i.e. rel. error = A / sqrt(C);\n"
                f"# C_1pct = (A / 0.01)^2 collisions per particle for a 1% error (the reported error is trustworthy only for\n"
                f"# C >= C_reliable); cpu_per_C, cpu_fixed_s = slope and intercept of a straight-line fit of the runs' CPU seconds\n"
                f"# against C; cpu_1pct_s = C_1pct * cpu_per_C (production only; preparation and relaxation extra);\n"
                f"# seed_scatter_ratio = rms over the lengths >= C_reliable of (standard deviation of the seeds' means) / (mean\n"
                f"# reported error), ~1 if the errors are right (with 3 seeds it scatters by ~50% per length);\n"
                f"# rho_at_Cmax = seeds' mean rho at the longest length\n")
        f.write("# " + " ".join(fit_cols) + "\n")
        for r in fits:
            f.write(" ".join(r) + "\n")

    # --- size ---
    size_cols = ["nu", "quantity", "small", "small_err", "big", "big_err", "diff_rel", "diff_in_errors"]
    with open(os.path.join(a.out, "accuracy_size.dat"), "w") as f:
        f.write("\n".join(head) + "\n")
        f.write(f"# small = 20 x 10 x 40 (productions of all seeds), big = 40 x 40 x 40: inverse-variance means of the runs with\n"
                f"# C >= {SIZE_MIN_C}, each run's error inflated by sqrt((1 + rho)/(1 - rho)) (rho = lag-1 autocorrelation of its batch\n"
                f"# means clamped to [0, 0.9]); diff_rel = big / small - 1; diff_in_errors = (big - small) / sqrt(small_err^2 + big_err^2)\n")
        f.write("# " + " ".join(size_cols) + "\n")
        for nu in NUS:
            sm = [r for r in rows if r["box"] == "20,10,40" and r["nu"] == nu]
            bg = [r for r in rows if r["box"] == "40,40,40" and r["nu"] == nu]
            if not sm or not bg:
                continue
            for stem, _, _ in QUANTITIES:
                ms, es = weighted([(r[stem], r[stem + "_err"] * inflation(r[stem + "_rho"])) for r in sm if r["C"] >= SIZE_MIN_C])
                mb, eb = weighted([(r[stem], r[stem + "_err"] * inflation(r[stem + "_rho"])) for r in bg if r["C"] >= SIZE_MIN_C])
                f.write(f"{nu:.2f} {stem} {ms:.8g} {es:.4g} {mb:.8g} {eb:.4g} {mb / ms - 1:.5f} "
                        f"{(mb - ms) / math.hypot(es, eb):.2f}\n")
    print(f"total CPU {total_cpu:.0f} s; tables in {a.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
