# Configuration, run expansion and the lookups used by the rules (functions only, no rules).
#
# Plumbing only: which runs exist, which observers each needs, which table files make up each
# figure's dataset and which edmd command makes each of them. No physics is computed here.

import hashlib
import json
import math
import os
import re
import sys
from pathlib import Path

from snakemake.utils import validate

validate(config, schema="../schemas/config.schema.json")

PY = sys.executable  # the Python that runs Snakemake (Debian's, with python3-yaml)
R = config["results"]
ENGINE = config["engine"]["binary"]
CHECK = config["check"]
BASE = CHECK["baselines"]
FIGS = [f"fig{i}" for i in range(1, 9)]
FIG_SCRIPTS = {
    "fig1": "figures/fig01_stress_ratio.gp",
    "fig2": "figures/fig02_radial_distribution.gp",
    "fig3": "figures/fig03_dissipation_normal_stress.gp",
    "fig4": "figures/fig04_temperatures.gp",
    "fig5": "figures/fig05_cn_distributions_e092.gp",
    "fig6": "figures/fig06_cn_distribution_e070.gp",
    "fig7": "figures/fig07_velocity_correlations.gp",
    "fig8": "figures/fig08_shear_stress.gp",
}
# Observers that each figure's run sets need (by the figure's config key naming the set).
FIG_NEEDS = {
    "fig1": {"runs": ["tcoll"]},
    "fig2": {"rdf_runs": ["rdf"], "g0_runs": ["tcoll"]},
    "fig3": {"runs": ["tcoll"]},
    "fig4": {"runs": ["tcoll"]},
    "fig5": {"runs": ["cn", "tcoll"]},
    "fig6": {"runs": ["cn", "tcoll"]},
    "fig7": {"runs": ["corr", "tcoll"]},
    "fig8": {"runs": ["tcoll"]},
}
OBSERVER_ORDER = ["tcoll", "cn", "rdf", "corr", "profile"]
SETS = config["run_sets"]
DEFAULTS = config["defaults"]


class ConfigError(Exception):
    pass


def fmt_e(e):
    """0.7 -> '0.70', 0.925 -> '0.925' (file-name form of a restitution coefficient)."""
    s = f"{e:.4f}".rstrip("0")
    return s if len(s.split(".")[1]) >= 2 else f"{e:.2f}"


def fmt_nu(nu):
    return f"{nu:.3f}"


def num(x):
    """Shortest faithful decimal form of a number for command lines and keys."""
    return format(float(x), ".12g")


def _same(a, b):
    return abs(float(a) - float(b)) <= 1e-9


def _matches(sel, set_name, p):
    if "set" in sel and set_name not in sel["set"]:
        return False
    if "e" in sel and not any(_same(p["e"], e) for e in sel["e"]):
        return False
    if "nu" in sel and not any(_same(p["nu"], nu) for nu in sel["nu"]):
        return False
    if "nu_min" in sel and p["nu"] < sel["nu_min"] - 1e-12:
        return False
    if "nu_max" in sel and p["nu"] > sel["nu_max"] + 1e-12:
        return False
    if "box" in sel and not all(_same(a, b) for a, b in zip(sel["box"], p["box"])):
        return False
    return True


def _set_observers():
    """Observers of every run set: its own, the defaults, and what its figures need."""
    obs = {name: set(s.get("observe", [])) | set(DEFAULTS.get("observe", [])) for name, s in SETS.items()}
    for fig, needs in FIG_NEEDS.items():
        for key, observers in needs.items():
            name = config["figures"][fig][key]
            if name not in SETS:
                raise ConfigError(f"figures.{fig}.{key}: no run set named '{name}'")
            obs[name] |= set(observers)
    return obs


def _seeds(s, p):
    """Seeds of one request: an override's seeds/seed, else the set's, else the defaults'."""
    if "seeds" in p:
        return [int(x) for x in p.pop("seeds")]
    return [p["seed"]]


def _expand_runs():
    set_obs = _set_observers()
    requests = []
    for name, s in SETS.items():
        for e in s["e"]:
            for nu in s["nu"]:
                p = {
                    "box": [float(x) for x in s["box"]],
                    "e": float(e),
                    "nu": float(nu),
                    "seed": s.get("seed", DEFAULTS["seed"]),
                    "shear_rate": float(s.get("shear_rate", DEFAULTS["shear_rate"])),
                    "relax": float(s["relax"]),
                    "collisions_per_particle": float(s["collisions_per_particle"]),
                    "target_error": s.get("target_error"),
                    "min_collisions_per_particle": s.get("min_collisions_per_particle"),
                    "tc_time": float(s.get("tc_time", DEFAULTS["tc_time"])),
                    "batches": int(s.get("batches", DEFAULTS["batches"])),
                    "observer_params": dict(s.get("observer_params", {})),
                }
                t0 = s.get("initial_temperature", DEFAULTS.get("initial_temperature"))
                if t0 is not None:
                    p["initial_temperature"] = t0
                # an ensemble (several independent seeds of the state point): the set's seeds,
                # else the defaults' unless the set names its own single seed
                if "seeds" in s:
                    p["seeds"] = list(s["seeds"])
                elif "seed" not in s and "seeds" in DEFAULTS:
                    p["seeds"] = list(DEFAULTS["seeds"])
                for ov in config.get("overrides", []):
                    if _matches(ov["match"], name, p):
                        p.update({k: v for k, v in ov["set"].items() if k != "observer_params"})
                        p["observer_params"].update(ov["set"].get("observer_params", {}))
                        if "seed" in ov["set"] and "seeds" not in ov["set"]:
                            p.pop("seeds", None)
                point = (name, round(p["e"], 9), round(p["nu"], 9))
                seeds = _seeds(s, p)
                if len(set(seeds)) != len(seeds):
                    raise ConfigError(f"run set '{name}', e = {e}, nu = {nu}: repeated seeds {seeds}")
                for seed in seeds:
                    requests.append((name, dict(p, seed=seed), point))
    # identical runs (same key) are one simulation; observers are merged
    by_key = {}
    for name, p, point in requests:
        key = json.dumps({k: (num(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else
                              [num(x) for x in v] if isinstance(v, list) else v)
                          for k, v in sorted(p.items()) if v != {}}, sort_keys=True)
        entry = by_key.setdefault(key, {"params": p, "observe": set(), "sets": []})
        entry["observe"] |= set_obs[name]
        entry["sets"].append(name)
        point_keys = POINT_KEYS.setdefault(point, [])
        if key not in point_keys:
            point_keys.append(key)
    # readable ids; a hash suffix only if two different runs would share one
    def base_id(p):
        box = "x".join(format(x, "g") for x in p["box"])
        return f"L{box}_e{fmt_e(p['e'])}_nu{fmt_nu(p['nu'])}_s{p['seed']}"
    groups = {}
    for key in by_key:
        groups.setdefault(base_id(by_key[key]["params"]), []).append(key)
    runs, lookup, rid_of = {}, {}, {}
    for bid, keys in groups.items():
        for key in keys:
            rid = bid if len(keys) == 1 else f"{bid}_{hashlib.sha1(key.encode()).hexdigest()[:6]}"
            entry = by_key[key]
            entry["observe"] = [o for o in OBSERVER_ORDER if o in entry["observe"]]
            entry["sets"] = sorted(set(entry["sets"]))
            runs[rid] = entry
            rid_of[key] = rid
    for point, keys in POINT_KEYS.items():
        lookup[point] = [rid_of[k] for k in keys]
    return runs, lookup


POINT_KEYS = {}  # (set, e, nu) -> run keys of its seeds, in the configured order
RUNS, RUNS_OF = _expand_runs()


def point_runs(set_name, e, nu):
    """The runs of one state point of a run set: one, or one per seed of an ensemble."""
    return RUNS_OF[(set_name, round(float(e), 9), round(float(nu), 9))]


def _ensembles():
    """Ensembles (state points run with several seeds): id -> {runs, seeds}; the id is the run
    id without its seed part followed by _s<seed>+<seed>+... (a hash suffix if not unique)."""
    by_runs = {}
    for rids in RUNS_OF.values():
        if len(rids) > 1:
            by_runs[tuple(rids)] = None
    ens, names = {}, {}
    for rids in by_runs:
        p = RUNS[rids[0]]["params"]
        box = "x".join(format(x, "g") for x in p["box"])
        seeds = [RUNS[r]["params"]["seed"] for r in rids]
        eid = f"L{box}_e{fmt_e(p['e'])}_nu{fmt_nu(p['nu'])}_s" + "+".join(str(x) for x in seeds)
        names.setdefault(eid, []).append(rids)
    for eid, lists in names.items():
        for rids in lists:
            name = eid if len(lists) == 1 else f"{eid}_{hashlib.sha1(' '.join(rids).encode()).hexdigest()[:6]}"
            ens[name] = {"runs": list(rids), "seeds": [RUNS[r]["params"]["seed"] for r in rids]}
            by_runs[rids] = name
    return ens, by_runs


ENSEMBLES, ENSEMBLE_OF_RUNS = _ensembles()
ENSEMBLE_WEIGHTS = config.get("ensemble", {}).get("weights", "equal")


def point_ensemble(set_name, e, nu):
    """Ensemble id of a state point, or None for a single run."""
    rids = point_runs(set_name, e, nu)
    return ENSEMBLE_OF_RUNS[tuple(rids)] if len(rids) > 1 else None


def run_id(set_name, e, nu):
    """The run of a single-seed state point (an ensemble has several: point_runs)."""
    rids = point_runs(set_name, e, nu)
    if len(rids) != 1:
        raise ConfigError(f"run set '{set_name}', e = {e}, nu = {nu}: an ensemble of {len(rids)} runs")
    return rids[0]


def ensemble_summary_file(eid):
    return f"{R}/ensembles/{eid}.txt"


def point_summary(set_name, e, nu):
    """The summary of a state point: its run's, or the combined summary of its ensemble."""
    eid = point_ensemble(set_name, e, nu)
    return ensemble_summary_file(eid) if eid else summary_file(point_runs(set_name, e, nu)[0])


def ensemble_label(eid):
    return "seeds " + " ".join(str(x) for x in ENSEMBLES[eid]["seeds"])


def run_file(rid):
    return f"{R}/runs/{rid}.h5"


def summary_file(rid):
    return f"{R}/summaries/{rid}.txt"


def run_args(rid):
    """The edmd run options of one run (everything except --out)."""
    p, obs = RUNS[rid]["params"], RUNS[rid]["observe"]
    args = [
        f"--nu {num(p['nu'])}", f"--e {num(p['e'])}",
        "--box " + ",".join(num(x) for x in p["box"]),
        f"--shear-rate {num(p['shear_rate'])}", f"--seed {p['seed']}",
        f"--relax {num(p['relax'])}",
        f"--collisions-per-particle {num(p['collisions_per_particle'])}",
        f"--batches {p['batches']}",
    ]
    if p["tc_time"] > 0:
        args.append(f"--tc-time {num(p['tc_time'])}")
    t0 = p.get("initial_temperature")
    if t0 is not None:
        args.append(f"--temperature {t0 if t0 == 'theory' else num(t0)}")
    if p.get("target_error") is not None:
        args.append(f"--target-error {num(p['target_error'])}")
        if p.get("min_collisions_per_particle") is not None:
            args.append(f"--min-collisions-per-particle {num(p['min_collisions_per_particle'])}")
    if obs:
        args.append("--observe " + ",".join(obs))
    for k, v in sorted(p.get("observer_params", {}).items()):
        args.append(f"--observer-param {k}={num(v) if isinstance(v, (int, float)) else v}")
    return " ".join(args)


def e_desc(set_name):
    """Restitution coefficients of a set in the paper's legend order (0.98, 0.92, 0.70)."""
    return sorted((float(e) for e in SETS[set_name]["e"]), reverse=True)


def nu_sorted(set_name):
    return sorted(float(nu) for nu in SETS[set_name]["nu"])


# ---------------------------------------------------------------------------------------------
# Figure datasets. File-name prefixes fix how a table is made and how it is checked:
#   sim_*    collected from `edmd summary` of the runs (value and *_err columns; measured)
#   exp_*    `edmd export RUN WHAT` (measured)
#   kt_*     `edmd theory --from RUNS` (theory at the measured state points; derived)
#   ktgrid_* `edmd theory --e E ...` (deterministic tables)
# ---------------------------------------------------------------------------------------------

def _panels(set_name):
    pts = [(float(e), float(nu)) for e in SETS[set_name]["e"] for nu in nu_sorted(set_name)]
    return [(chr(ord("a") + i), e, nu) for i, (e, nu) in enumerate(pts)]


def _figure_tables(fig):
    f = config["figures"][fig]
    t = {}
    if fig in ("fig1", "fig3", "fig4", "fig8"):
        cols = {
            "fig1": ["stress_ratio"],
            "fig3": ["dissipation_rate", "normal_stress", "pressure_xx", "pressure_yy",
                     "pressure_zz", "energy_balance"],
            "fig4": ["temperature", "collisional_temperature"],
            "fig8": ["shear_stress"],
        }[fig]
        for e in e_desc(f["runs"]):
            t[f"sim_e{fmt_e(e)}.dat"] = {"kind": "sim", "set": f["runs"], "e": e, "columns": cols}
            if fig != "fig4":
                t[f"kt_e{fmt_e(e)}.dat"] = {"kind": "kt", "set": f["runs"], "e": e}
    elif fig == "fig2":
        rdf_set, g0_set = f["rdf_runs"], f["g0_runs"]
        if len(SETS[rdf_set]["nu"]) != 1:
            raise ConfigError(f"figures.fig2.rdf_runs: run set '{rdf_set}' must hold one nu")
        nu_rdf = float(SETS[rdf_set]["nu"][0])
        for e in e_desc(rdf_set):
            t[f"exp_rdf_e{fmt_e(e)}.dat"] = {"kind": "exp", "set": rdf_set, "e": e, "nu": nu_rdf,
                                             "what": "rdf"}
            t[f"sim_peak_e{fmt_e(e)}.dat"] = {"kind": "sim", "set": rdf_set, "e": e,
                                              "columns": ["rdf_contact_peak"]}
        for e in e_desc(g0_set):
            t[f"sim_g0m_e{fmt_e(e)}.dat"] = {"kind": "sim", "set": g0_set, "e": e,
                                             "columns": ["g0_measured"]}
        th = config["theory"]
        e0 = e_desc(g0_set)[0]  # g0,T does not depend on e
        t["ktgrid_g0T.dat"] = {"kind": "ktgrid", "e": e0, "nu_min": th["nu_min"],
                               "nu_max": th["nu_max"], "dnu": th["dnu"]}
        t["ktgrid_g0T_at.dat"] = {"kind": "ktgrid", "e": e0, "nu_min": nu_rdf, "nu_max": nu_rdf,
                                  "dnu": th["dnu"]}
    elif fig in ("fig5", "fig6"):
        for tag, e, nu in _panels(f["runs"]):
            for what in ("cn_all", "cn_interval"):
                t[f"exp_{what}_{tag}.dat"] = {"kind": "exp", "set": f["runs"], "e": e, "nu": nu,
                                              "what": what}
            t[f"sim_{tag}.dat"] = {"kind": "sim", "set": f["runs"], "e": e, "nu_only": [nu],
                                   "columns": ["temperature", "collisional_temperature",
                                               "cn_interval_temperature", "cn_interval_fraction"]}
    elif fig == "fig7":
        s = f["runs"]
        pts = [(float(e), float(nu)) for e in SETS[s]["e"] for nu in SETS[s]["nu"]]
        if len(pts) != 1:
            raise ConfigError(f"figures.fig7.runs: run set '{s}' must hold one state point")
        e, nu = pts[0]
        missing = {"x:xx", "x:xy", "x:xz", "x:yy", "x:yz", "x:zz", "y:yy", "z:zz"} - set(f["components"])
        if missing:
            raise ConfigError(f"figures.fig7.components: missing {sorted(missing)}")
        t["exp_corr.dat"] = {"kind": "exp", "set": s, "e": e, "nu": nu, "what": "corr",
                             "components": f["components"]}
        t["sim_corr.dat"] = {"kind": "sim", "set": s, "e": e,
                             "columns": ["temperature", "collisional_temperature"]}
    return t


FIG_TABLES = {fig: _figure_tables(fig) for fig in FIGS}


def spec(fig, name):
    try:
        return FIG_TABLES[fig][name]
    except KeyError:
        raise ConfigError(f"{fig} has no table {name} (known: {sorted(FIG_TABLES[fig])})")


def table_files(fig):
    return [f"{R}/data/{fig}/{name}" for name in FIG_TABLES[fig]]


def _sim_rows(s):
    """[(nu, summary file)] of a sim_/kt_ table: a run's summary, or an ensemble's combined one."""
    nus = s.get("nu_only", nu_sorted(s["set"]))
    return [(nu, point_summary(s["set"], s["e"], nu)) for nu in sorted(nus)]


def _ensemble_rows(s):
    """[(nu, ensemble id)] of the rows of a sim_/kt_ table that are ensembles."""
    nus = s.get("nu_only", nu_sorted(s["set"]))
    rows = [(nu, point_ensemble(s["set"], s["e"], nu)) for nu in sorted(nus)]
    return [(nu, eid) for nu, eid in rows if eid]


def sim_inputs(w):
    return [f for _, f in _sim_rows(spec(w.fig, f"sim_{w.tag}.dat"))]


def sim_args(w):
    s = spec(w.fig, f"sim_{w.tag}.dat")
    rows = " ".join(f"--row {num(nu)} {f}" for nu, f in _sim_rows(s))
    ens = _ensemble_rows(s)
    note = ("".join(f" --comment 'nu = {num(nu)}: ensemble of {ensemble_label(eid)} ({ENSEMBLE_WEIGHTS} "
                    "weights, combine_ensemble.py; chi2/dof in its summary)'" for nu, eid in ens)
            if ens else "")
    return (f"--key nu --columns {','.join(s['columns'])} "
            f"--comment 'e = {fmt_e(s['e'])}' --comment 'run set: {s['set']}' "
            f"--comment 'values: edmd summary (value, batch-means error)'{note} {rows}")


def _kt_runs(s):
    nus = s.get("nu_only", nu_sorted(s["set"]))
    return [rid for nu in sorted(nus) for rid in point_runs(s["set"], s["e"], nu)]


def kt_inputs(w):
    return [run_file(rid) for rid in _kt_runs(spec(w.fig, f"kt_{w.tag}.dat"))]


def ktgrid_args(w):
    s = spec(w.fig, f"ktgrid_{w.tag}.dat")
    return (f"--e {num(s['e'])} --g0 {config['theory']['g0']} --nu-min {num(s['nu_min'])} "
            f"--nu-max {num(s['nu_max'])} --dnu {num(s['dnu'])}")


def _exp_runs(s):
    return point_runs(s["set"], s["e"], s["nu"])


def exp_input(w):
    # an ensemble's table is made by export_ensemble (ruleorder); its first run stands here
    s = spec(w.fig, f"exp_{w.tag}.dat")
    return run_file(_exp_runs(s)[0])


def _exp_args(s):
    comps = f" --components {','.join(s['components'])}" if s.get("components") else ""
    return f"{s['what']}{comps}"


def exp_args(w):
    return _exp_args(spec(w.fig, f"exp_{w.tag}.dat"))


def _split_table(path):
    fig, name = path.split("/")
    return fig, name


def _ensemble_tables():
    """Tables (fig/name under data/) made from ensembles: exp_ of an ensemble state point and
    kt_ with an ensemble row. Their rules (export_ensemble, kt_ensemble) take precedence over
    export_table and kt_table, and exist only when the configuration has ensembles."""
    exp, kt = [], []
    for fig, tables in FIG_TABLES.items():
        for name, t in tables.items():
            if t["kind"] == "exp" and len(_exp_runs(t)) > 1:
                exp.append(f"{fig}/{name}")
            elif t["kind"] == "kt" and _ensemble_rows(t):
                kt.append(f"{fig}/{name}")
    return exp, kt


ENS_EXP_TABLES, ENS_KT_TABLES = _ensemble_tables()
# wildcard constraints of the ensemble rules: exactly these tables
ENS_EXP_RE = "|".join(re.escape(t) for t in ENS_EXP_TABLES)
ENS_KT_RE = "|".join(re.escape(t) for t in ENS_KT_TABLES)


def ensemble_tmp(table):
    """Scratch path of one ensemble table's members (removed when the table is written)."""
    return f"{R}/ensembles/.tmp_{table.replace(os.sep, '_')}"


def ens_exp_runs(w):
    fig, name = _split_table(w.table)
    return [run_file(rid) for rid in _exp_runs(spec(fig, name))]


def ens_exp_args(w):
    return _exp_args(spec(*_split_table(w.table)))


def ens_exp_label(w):
    fig, name = _split_table(w.table)
    s = spec(fig, name)
    return ensemble_label(point_ensemble(s["set"], s["e"], s["nu"]))


def ens_kt_runs(w):
    fig, name = _split_table(w.table)
    return [run_file(rid) for rid in _kt_runs(spec(fig, name))]


def ensemble_targets():
    """Outputs that exist only with ensembles (the consistency table; part of target all)."""
    return [f"{R}/ensembles/consistency.txt"] if ENSEMBLES else []


def plot_args(w):
    """Figure-specific arguments of the gnuplot scripts (after style, data dir, output base)."""
    f = config["figures"][w.fig]
    elist = lambda name: " ".join(fmt_e(e) for e in e_desc(name))
    if w.fig in ("fig1", "fig3", "fig8"):
        return f"'{elist(f['runs'])}'"
    if w.fig == "fig2":
        return f"'{elist(f['rdf_runs'])}' '{elist(f['g0_runs'])}' '{num(SETS[f['rdf_runs']]['nu'][0])}'"
    if w.fig == "fig4":
        inset = [float(x) for x in f.get("inset_e", [0.98])]
        es = e_desc(f["runs"])
        main = " ".join(fmt_e(e) for e in es if not any(_same(e, x) for x in inset))
        ins = " ".join(fmt_e(e) for e in es if any(_same(e, x) for x in inset))
        return f"'{main}' '{ins}'"
    if w.fig in ("fig5", "fig6"):
        return "'" + " ".join(f"{tag}:{fmt_e(e)}:{num(nu)}" for tag, e, nu in _panels(f["runs"])) + "'"
    if w.fig == "fig7":
        s = f["runs"]
        return f"'{fmt_e(float(SETS[s]['e'][0]))}' '{num(SETS[s]['nu'][0])}' '{'x'.join(format(float(x), 'g') for x in SETS[s]['box'])}'"
    raise ConfigError(w.fig)


def baseline_files(fig):
    """The committed baseline tables of a figure (source files: no rule writes them)."""
    d = Path(BASE) / fig
    return sorted(str(p) for p in d.glob("*.dat")) if d.is_dir() else []


def manifest_text():
    """Every run's parameters, observers and sets (JSON): the report's and the baselines' record."""
    return json.dumps({"name": config["name"], "runs": {rid: {"params": r["params"], "observe": r["observe"],
                       "sets": r["sets"], "args": run_args(rid)} for rid, r in sorted(RUNS.items())}},
                      indent=1, sort_keys=True)


def write_text_atomic(path, text):
    tmp = f"{path}.tmp"
    Path(tmp).write_text(text)
    os.replace(tmp, path)


def warn_if_engine_stale():
    """Warn (do not fail) if engine sources are newer than the binary: results would come from it."""
    b = Path(ENGINE)
    if ENGINE != "build/release/engine/edmd" or not b.exists():
        return
    t = b.stat().st_mtime
    newer = [str(p) for d in ("engine",) for p in Path(d).rglob("*")
             if p.is_file() and p.stat().st_mtime > t]
    if newer:
        print(f"warning: {len(newer)} engine source file(s) are newer than {ENGINE} "
              f"(e.g. {newer[0]}); the workflow uses the binary as it is. Rebuild "
              "(cmake --build build/release --target edmd) to use them: every run that depends "
              "on the binary is then redone.", file=sys.stderr)


warn_if_engine_stale()


def run_resources(rid):
    """Cluster resources of one run from its size and length (SLURM profile): N from nu and the
    box; runtime from relaxation + production collisions at a deliberately low 1e5 collisions/s
    (dense states relax with up to ~10^3 collisions per particle per unit strain), memory ~2 kB
    per particle (engine state, neighbour lists, observers) plus the process."""
    p = RUNS[rid]["params"]
    n = p["nu"] * p["box"][0] * p["box"][1] * p["box"][2] * 6.0 / 3.141592653589793
    collisions = n / 2.0 * p["collisions_per_particle"] + n * 1000.0 * p["relax"]
    return {
        "runtime": int(10 + collisions / 1e5 / 60.0),
        "mem_mb": int(300 + 0.002 * n),
        "cpus_per_task": 1,
    }


def _first_runs():
    """Runs that start first: those whose estimated cost (run_resources) is at least three times
    the median run's. Longest jobs first is the classic rule for the makespan of independent jobs;
    without it the 40^3 run of Fig. 7, a third of the full workflow's CPU time, started only after
    most of the sweep and set the wall time alone (measured: it started 13 min into a 24.9 min run and took 10.9)."""
    cost = {rid: run_resources(rid)["runtime"] for rid in RUNS}
    if not cost:
        return []
    median = sorted(cost.values())[len(cost) // 2]
    return sorted(rid for rid, c in cost.items() if c >= 3 * median)


FIRST_RUNS = _first_runs()

