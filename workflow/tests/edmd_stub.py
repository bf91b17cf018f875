#!/usr/bin/env python3
"""edmd contract stub: the engine's CLI contract with SYNTHETIC numbers, for testing the
workflow's plumbing only (DAG, reruns, interruption, checker, report) independently of the
engine's progress. Nothing it prints is physics; never use it for results.

    workflow/tests/test_workflow.sh --stub     runs the workflow tests against it

Implements: --version; run (writes a JSON file, atomically, under the .h5 name); summary;
theory --e / --from; export cn_all | cn_interval | rdf | corr | profile. Environment:
EDMD_STUB_SLEEP (seconds per run, default 0.05), EDMD_STUB_REALIZATION (changes the noise, as a
round-off change of the real engine changes the trajectory).
"""

import argparse
import json
import math
import os
import random
import signal
import sys
import time

OBSERVERS = {"tcoll", "cn", "rdf", "corr", "profile"}


def fail(msg, code=2):
    print(f"edmd: error: {msg}", file=sys.stderr)
    sys.exit(code)


def load(path):
    if not os.path.exists(path):
        fail(f"{path}: no such file", 1)
    with open(path) as f:
        return json.load(f)


def rng(p, salt):
    real = os.environ.get("EDMD_STUB_REALIZATION", "0")
    return random.Random(f"{p['seed']}:{p['nu']:.6f}:{p['e']:.6f}:{real}:{salt}")


def base_values(p):
    nu, e = p["nu"], p["e"]
    g = (1 - nu / 2) / (1 - nu) ** 3 * (1 + 3 * (1 - e) * nu ** 2)
    T = 0.3 / (1 - e * e) ** 0.8 / (0.2 + nu)
    Tc = T * (1 - 0.8 * nu ** 3 * (1.2 - e))
    N = 2 * nu * (1 + 4 * nu * g) * T
    S = 0.25 * N * (1 - 0.3 * nu * (1 - e))
    w = 14 * g * math.sqrt(T) * nu
    return {
        "temperature": T, "pressure_xx": 1.03 * N, "pressure_yy": 0.98 * N, "pressure_zz": 0.99 * N,
        "pressure_xy": 0.0, "pressure_xz": -S, "pressure_yz": 0.0, "normal_stress": N,
        "shear_stress": S, "stress_ratio": S / N, "dissipation_rate": S, "collision_frequency": w,
        "energy_balance": 0.0, "collisional_temperature": Tc, "g0_measured": g,
        "g0_measured_coll": g * math.sqrt(T / Tc), "rdf_contact_peak": 3 * g / e,
        "uniformity_nu": 0.01, "uniformity_ux": 0.01, "uniform": 1.0,
        "cn_interval_temperature": T * 1.05, "cn_interval_fraction": 0.2 * (1 - nu),
        "stationary": 1.0, "tc_elastic_fraction": 0.0,
    }


def scalars(p):
    r = rng(p, "scalars")
    rel = 0.01 * math.sqrt(1000.0 / p["collisions_per_particle"])
    keep = ["temperature", "pressure_xx", "pressure_yy", "pressure_zz", "pressure_xy", "pressure_xz",
            "pressure_yz", "normal_stress", "shear_stress", "stress_ratio", "dissipation_rate",
            "collision_frequency", "energy_balance", "stationary", "tc_elastic_fraction"]
    if "tcoll" in p["observe"]:
        keep += ["collisional_temperature", "g0_measured", "g0_measured_coll"]
    if "rdf" in p["observe"]:
        keep += ["rdf_contact_peak"]
    if "cn" in p["observe"]:
        keep += ["cn_interval_temperature", "cn_interval_fraction"]
    if "profile" in p["observe"]:
        keep += ["uniformity_nu", "uniformity_ux", "uniform"]
    out = {}
    for k, v in base_values(p).items():
        if k not in keep:
            continue
        if k in ("uniform", "stationary", "tc_elastic_fraction"):
            out[k] = (v, 0.0)
            continue
        err = rel * (abs(v) if v != 0 else 0.05)
        out[k] = (v + r.gauss(0, err), err)
    return out


def cmd_run(a):
    nu, e = a.nu, a.e
    if not 0 < nu < 0.64 or not 0 < e <= 1:
        fail("--nu must be in (0, 0.64) and --e in (0, 1]")
    obs = [o for o in (a.observe.split(",") if a.observe else []) if o]
    bad = [o for o in obs if o not in OBSERVERS]
    if bad:
        fail(f"--observe: unknown observer '{bad[0]}'")
    box = [float(x) for x in a.box.split(",")]
    n = round(nu * box[0] * box[1] * box[2] * 6 / math.pi)
    p = {"nu": nu, "e": e, "box": box, "seed": a.seed, "relax": a.relax, "N": n,
         "collisions_per_particle": a.collisions_per_particle, "observe": obs, "tc_time": a.tc_time}
    tmp = f"{a.out}.tmp.{os.getpid()}"

    def interrupted(sig, frame):  # as edmd: an interrupted run leaves no output
        if os.path.exists(tmp):
            os.remove(tmp)
        sys.exit(128 + sig)

    signal.signal(signal.SIGTERM, interrupted)
    signal.signal(signal.SIGINT, interrupted)
    with open(tmp, "w") as f:
        f.write("{")
    steps = 10
    for i in range(steps):
        time.sleep(float(os.environ.get("EDMD_STUB_SLEEP", "0.05")) / steps)
        if not a.quiet:
            print(f"edmd: production: {100 * (i + 1) / steps:5.1f}%", file=sys.stderr)
    with open(tmp, "w") as f:
        json.dump({"stub": True, "params": p}, f)
    os.replace(tmp, a.out)
    print(f"edmd: wrote {a.out} (N = {n}, stub)", file=sys.stderr)


def cmd_summary(a):
    for path in a.files:
        p = load(path)["params"]
        if len(a.files) > 1:
            print(f"# {path}")
        for k, (v, err) in sorted(scalars(p).items()):
            print(f"{k} {v:.12g} {err:.6g}")


def theory_row(nu, e, g0=None):
    g = g0 if g0 is not None else (1 - nu / 2) / (1 - nu) ** 3
    f1 = 6 / math.pi * nu * (1 + 2 * (1 + e) * nu * g)
    f2 = 0.2 * (1 + nu * g)
    f3 = 2 * (1 - e * e) * nu * nu * g
    T = f2 / f3
    return [nu, g, f1, f2, f3, T, f1 * T, f2 * math.sqrt(T), f3 * T ** 1.5,
            math.sqrt(f2 * f3) / f1, 14 * g * math.sqrt(T) * nu]


def cmd_theory(a):
    if a.from_:
        print("# Kinetic theory at measured state points (STUB: synthetic)")
        print("# nu e T T_coll omega0 g0m_T g0m_Tcoll N_T S_T Gamma_T S_over_N_T N_Tcoll Gamma_Tcoll")
        for path in a.from_:
            p = load(path)["params"]
            s = scalars(p)
            if "collisional_temperature" not in s:
                fail(f"{path}: no collisional_temperature in the run (run it with --observe tcoll)", 1)
            T, Tc, w, g = (s["temperature"][0], s["collisional_temperature"][0],
                           s["collision_frequency"][0], s["g0_measured"][0])
            row = theory_row(p["nu"], p["e"], g)
            f1, f2, f3 = row[2], row[3], row[4]
            vals = [p["nu"], p["e"], T, Tc, w, g, g * 1.1, f1 * T, f2 * math.sqrt(T), f3 * T ** 1.5,
                    f2 * math.sqrt(T) / (f1 * T), f1 * Tc, f3 * Tc ** 1.5]
            print(" ".join(f"{v:.10g}" for v in vals))
        return
    if a.e is None:
        fail("theory: --e or --from is required")
    print("# Kinetic theory (STUB: synthetic)")
    print(f"# e = {a.e}")
    print("# nu g0 f1 f2 f3 T N S Gamma S_over_N omega0")
    n = int(round((a.nu_max - a.nu_min) / a.dnu))
    for i in range(n + 1):
        nu = a.nu_min + i * a.dnu
        print(" ".join(f"{v:.10g}" for v in theory_row(nu, a.e)))


def cmd_export(a):
    p = load(a.file)["params"]
    r = rng(p, a.what)
    s = scalars(p)
    need = {"cn_all": "cn", "cn_interval": "cn", "rdf": "rdf", "corr": "corr", "profile": "profile"}
    if a.what not in need:
        fail(f"export: unknown table '{a.what}'")
    if need[a.what] not in p["observe"]:
        fail(f"{a.file}: no {need[a.what]} data in the run (run it with --observe {need[a.what]})", 1)
    T = s["temperature"][0]
    Tc = s.get("collisional_temperature", (T, 0))[0]
    print(f"# edmd export {a.what} (STUB: synthetic)")
    if a.what.startswith("cn"):
        width = Tc if a.what == "cn_all" else T
        print(f"# T = {T:.10g}")
        print(f"# T_coll = {Tc:.10g}")
        print("# cn_lo cn_hi cn P P_err")
        dc = 0.1 * math.sqrt(T)
        for i in range(60):
            lo, hi = i * dc, (i + 1) * dc
            c = 0.5 * (lo + hi)
            P = c / (2 * width) * math.exp(-c * c / (4 * width))
            err = 0.02 * P + 1e-4
            print(f"{lo:.10g} {hi:.10g} {c:.10g} {P + r.gauss(0, err):.10g} {err:.6g}")
    elif a.what == "rdf":
        print("# r_lo r_hi r g g_err")
        peak = s["rdf_contact_peak"][0]
        for i in range(400):
            lo = 0.99 + i * 0.005
            hi, rr = lo + 0.005, lo + 0.0025
            g = 0.0 if rr < 1 else 1 + (peak - 1) * math.exp(-(rr - 1) / 0.02) + 0.3 * math.cos(6.3 * rr) * math.exp(-(rr - 1))
            err = 0.0 if g == 0 else 0.02 * g
            print(f"{lo:.10g} {hi:.10g} {rr:.10g} {g + (r.gauss(0, err) if err else 0):.10g} {err:.6g}")
    elif a.what == "corr":
        comps = a.components.split(",") if a.components else [f"{g}:{ab}" for g in "xyz" for ab in ("xx", "xy", "xz", "yy", "yz", "zz")]
        hdr = ["R"] + [x for c in comps for x in (f"C_{c[0]}_{c[2:]}", f"C_{c[0]}_{c[2:]}_err")]
        print("# " + " ".join(hdr))
        for i in range(60):
            R = 0.05 + 0.1 * i
            vals = [R]
            for c in comps:
                amp = 0.05 * T if c[2] == c[3] else 0.01 * T
                amp *= 2 if c[2] == c[0] and c[3] == c[0] else 1
                v = amp * math.cos(2 * math.pi * R) * math.exp(-R / 2) if R > 0.9 else 0.0
                err = 0.005 * T
                vals += [v + r.gauss(0, err), err]
            print(" ".join(f"{v:.10g}" for v in vals))
    elif a.what == "profile":
        print("# z nu nu_err ux ux_err ux_minus_shear ux_minus_shear_err T T_err")
        lz = p["box"][2]
        for i in range(20):
            z = -lz / 2 + (i + 0.5) * lz / 20
            print(f"{z:.10g} {p['nu']:.10g} 0.001 {z:.10g} 0.01 0 0.01 {T:.10g} {0.01 * T:.6g}")


def main():
    if len(sys.argv) > 1 and sys.argv[1] == "--version":
        print("edmd-stub 0.0 (contract stub: synthetic numbers, not physics)")
        return
    ap = argparse.ArgumentParser(prog="edmd")
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--nu", type=float, required=True)
    r.add_argument("--e", type=float, required=True)
    r.add_argument("--box", default="20,10,40")
    r.add_argument("--shear-rate", type=float, default=1.0)
    r.add_argument("--seed", type=int, default=1)
    r.add_argument("--relax", type=float, default=0.0)
    r.add_argument("--collisions-per-particle", type=float, required=True)
    r.add_argument("--out", required=True)
    r.add_argument("--observe", default="")
    r.add_argument("--tc-time", type=float, default=0.0)
    r.add_argument("--batches", type=int, default=50)
    r.add_argument("--target-error", type=float)
    r.add_argument("--quiet", action="store_true")
    r.add_argument("--temperature")
    r.add_argument("--min-collisions-per-particle", type=float)
    r.add_argument("--observer-param", action="append")
    s = sub.add_parser("summary")
    s.add_argument("files", nargs="+")
    t = sub.add_parser("theory")
    t.add_argument("--e", type=float)
    t.add_argument("--g0", default="torquato")
    t.add_argument("--nu-min", type=float, default=0.1)
    t.add_argument("--nu-max", type=float, default=0.62)
    t.add_argument("--dnu", type=float, default=0.01)
    t.add_argument("--from", dest="from_", nargs="+")
    x = sub.add_parser("export")
    x.add_argument("file")
    x.add_argument("what")
    x.add_argument("--components")
    a = ap.parse_args()
    {"run": cmd_run, "summary": cmd_summary, "theory": cmd_theory, "export": cmd_export}[a.cmd](a)


if __name__ == "__main__":
    main()
