#!/usr/bin/env bash
# Tests of the Snakemake workflow, on the quick configuration (workflow/config/quick.yaml):
#   1. snakemake --lint is clean (full and quick configurations, and quick with ensembles)
#   2. the quick workflow from scratch: every rule runs, the eight figures exist as non-empty
#      PDF and PNG, the report is written, the checks against figures/baselines/quick pass
#   3. update_baselines writes baseline tables equal to the data, with meta.json (into a scratch
#      directory, not over the committed baselines)
#   4. the checker: a perturbed dataset makes `snakemake check` fail with a message naming the
#      figure, the point, both values and the allowed gap; restoring it makes the check pass; a
#      row without a baseline (a state point added to the configuration) is reported as not
#      checked while the other points are checked, and a baseline row missing is a failure
#   5. re-running with nothing changed does no work
#   6. changing one state point in the config reruns only what depends on it (dry run)
#   7. deleting one figure reruns only its plot
#   8. interrupting: SIGTERM to Snakemake, SIGTERM and SIGINT to the whole process group,
#      leave no output that Snakemake would take as complete
#   9. the final state is complete and up to date
#  10. ensembles: a state point with seeds [1, 2] is two run jobs, and its tables combine them
#      (equal-weight mean, error sqrt(s1^2 + s2^2)/2, chi2/dof reported); a single-seed
#      configuration runs no ensemble rule
#
#   workflow/tests/test_workflow.sh            real engine (build/release/engine/edmd)
#   workflow/tests/test_workflow.sh --stub     the engine contract stub (plumbing only, fast)
#   WFTEST_CORES=1 workflow/tests/test_workflow.sh   on one core (default: 2)
#
# Runs from the repository root; uses results/quick (or results/stubtest) and results/wftest.
set -euo pipefail
cd "$(dirname "$0")/../.."

STUB=0
for a in "$@"; do
  case "$a" in
    --stub) STUB=1 ;;
    *) echo "usage: $0 [--stub]" >&2; exit 2 ;;
  esac
done

T=results/wftest
rm -rf "$T"
mkdir -p "$T"
if [ "$STUB" = 1 ]; then
  CFG=$T/stub.yaml
  python3 - "$CFG" <<'EOF'
import sys, yaml
c = yaml.safe_load(open("workflow/config/quick.yaml"))
c.update(name="stubtest", results="results/stubtest")
c["engine"] = {"binary": "workflow/tests/edmd_stub.py", "build_if_missing": False}
c["check"]["baselines"] = "results/wftest/stub_baselines"
yaml.safe_dump(c, open(sys.argv[1], "w"), sort_keys=False)
EOF
  R=results/stubtest
  export EDMD_STUB_SLEEP=${EDMD_STUB_SLEEP:-0.05}
else
  CFG=workflow/config/quick.yaml
  R=results/quick
  test -x build/release/engine/edmd || { echo "build the engine first (scripts/build.sh)" >&2; exit 1; }
fi
CORES=${WFTEST_CORES:-2}
SMK=(snakemake --configfile "$CFG" --profile workflow/profiles/quick --cores "$CORES")
ENGINE=$(python3 -c "import yaml,sys; print(yaml.safe_load(open(sys.argv[1]))['engine']['binary'])" "$CFG")

pass=0
ok() { pass=$((pass + 1)); echo "ok $pass - $*"; }
fail() { echo "FAIL - $*" >&2; exit 1; }
step() { echo "# $*"; }

# jobs of a dry run as "rule output" lines
dry_jobs() {
  "${SMK[@]}" -n "$@" 2>&1 | python3 -c '
import sys
rule = None
for line in sys.stdin:
    s = line.strip()
    if s.startswith(("rule ", "localrule ")) and s.endswith(":"):
        rule = s.split()[1][:-1]
    elif s.startswith("output:") and rule:
        print(rule, s.split()[1].rstrip(","))
        rule = None
    elif s.startswith("jobid:") and rule:
        print(rule, "-")
        rule = None
'
}

SECONDS=0
# ---------------------------------------------------------------------------------------------
step "1. lint"
python3 - "$CFG" "$T/ens_lint.yaml" <<'EOF'
import sys, yaml
c = yaml.safe_load(open(sys.argv[1]))
c["run_sets"]["cn_e092"]["seeds"] = [1, 2]   # with ensembles, their rules are linted too
c["run_sets"]["sweep"]["seeds"] = [1, 2]
yaml.safe_dump(c, open(sys.argv[2], "w"), sort_keys=False)
EOF
for c in workflow/config/full.yaml "$CFG" "$T/ens_lint.yaml"; do
  out=$(snakemake --lint --configfile "$c" 2>&1) || fail "lint ($c): $out"
  grep -q "Congratulations, your workflow is in a good condition" <<<"$out" || fail "lint ($c): $out"
done
ok "snakemake --lint is clean"
# the full configuration's longest run (the 40^3 box of Fig. 7) is the one scheduled first
# (awk reads to the end: an early exit would kill snakemake with SIGPIPE under pipefail)
first=$(snakemake --configfile workflow/config/full.yaml --cores 2 -n -F 2>&1 |
        awk '/^rule run_first:/{f=1} f&&/output:/{print $2; f=0}')
[ "$first" = "results/full/runs/L40x40x40_e0.92_nu0.550_s1.h5" ] || fail "run_first picks '$first', not the 40^3 run"
ok "the longest run is scheduled first (rule run_first)"

# ---------------------------------------------------------------------------------------------
step "2. quick workflow from scratch"
rm -rf "$R"
if [ "$STUB" = 1 ]; then
  # the stub has no committed baselines: write them first, from a complete stub run
  "${SMK[@]}" update_baselines > "$T/stub_baselines.log" 2>&1 || fail "stub baselines"
fi
start=$SECONDS
"${SMK[@]}" > "$T/quick.log" 2>&1 || { tail -40 "$T/quick.log" >&2; fail "quick workflow"; }
echo "  quick workflow: $((SECONDS - start)) s"
for rule in run summary manifest sim_table kt_table ktgrid_table export_table plot check_figure \
            claims report check all; do
  grep -Eq "^(local)?rule $rule:" "$T/quick.log" || [ "$STUB" = 1 ] || fail "rule $rule did not run"
done
ok "every rule of the default target ran"
for i in 1 2 3 4 5 6 7 8; do
  for ext in pdf png; do
    test -s "$R/figures/fig$i.$ext" || fail "missing or empty $R/figures/fig$i.$ext"
  done
done
file "$R/figures/fig1.pdf" | grep -q PDF || fail "fig1.pdf is not a PDF"
file "$R/figures/fig1.png" | grep -q PNG || fail "fig1.png is not a PNG"
ok "eight figures as non-empty PDF and PNG"
test -s "$R/report/report.md" && test -s "$R/report/report.html" || fail "report missing"
grep -q "Check: passed" "$R/report/report.md" || fail "report shows no passed check"
ok "report written (Markdown and HTML)"
test -s "$R/check/passed.txt" || fail "checks did not pass"
ok "checks against the baselines pass"

# ---------------------------------------------------------------------------------------------
step "3. update_baselines (into a scratch directory)"
"${SMK[@]}" update_baselines --config "check={baselines: $T/baselines}" > "$T/baselines.log" 2>&1 \
  || { tail -20 "$T/baselines.log" >&2; fail "update_baselines"; }
for f in "$R"/data/fig*/*.dat; do
  cmp -s "$f" "$T/baselines/${f#"$R"/data/}" || fail "baseline copy of $f differs"
done
python3 - "$T/baselines/meta.json" <<'EOF' || fail "meta.json incomplete"
import json, sys
m = json.load(open(sys.argv[1]))
assert m["git_commit"] and m["git_describe"] and m["engine"] and m["runs"], m.keys()
assert all("args" in r for r in m["runs"].values())
EOF
ok "update_baselines writes the tables and meta.json (git version, engine, run parameters)"
# A write of some tables only: the others stay, a stale one goes, meta.json keeps their record.
echo stale > "$T/baselines/fig5/stale.dat"
echo changed > "$T/baselines/fig5/sim_a.dat"
python3 workflow/scripts/update_baselines.py --name quick --data "$R/data" --dest "$T/baselines" \
  --manifest "$R/runs.json" --engine "$ENGINE" --benchmarks "$R/benchmarks/runs" \
  --out "$T/partial.txt" fig5/exp_cn_all_a.dat 2> "$T/partial.log" \
  || { cat "$T/partial.log" >&2; fail "partial update_baselines"; }
cmp -s "$R/data/fig5/exp_cn_all_a.dat" "$T/baselines/fig5/exp_cn_all_a.dat" || fail "partial write: table not written"
grep -qx changed "$T/baselines/fig5/sim_a.dat" || fail "partial write replaced a table it was not given"
test ! -e "$T/baselines/fig5/stale.dat" || fail "partial write kept a table the dataset does not have"
python3 - "$T/baselines/meta.json" <<'EOF' || fail "partial write: meta.json lost the earlier record"
import json, sys
m = json.load(open(sys.argv[1]))
assert m["tables"] == ["fig5/exp_cn_all_a.dat"], m["tables"]
assert "fig5/sim_a.dat" in m["earlier"]["tables"] and m["earlier"]["meta"]["runs"], m.get("earlier", {}).keys()
EOF
ok "update_baselines of some tables keeps the others and their record"

# ---------------------------------------------------------------------------------------------
step "4. the checker fails on a perturbed dataset"
D="$R/data/fig3/sim_e0.92.dat"
cp -p "$D" "$T/saved.dat"
python3 - "$D" <<'EOF'
import sys
path = sys.argv[1]
lines = open(path).read().splitlines()
hdr = [l for l in lines if l.startswith("#")][-1].lstrip("#").split()
i, j = hdr.index("dissipation_rate"), hdr.index("dissipation_rate_err")
rows = [k for k, l in enumerate(lines) if not l.startswith("#")]
k = rows[-1]                       # the densest state point
f = lines[k].split()
f[i] = repr(float(f[i]) * 1.2 + 10 * float(f[j]))
lines[k] = " ".join(f)
open(path, "w").write("\n".join(lines) + "\n")
EOF
if "${SMK[@]}" check > "$T/perturbed.log" 2>&1; then fail "check passed on a perturbed dataset"; fi
grep -E "CHECK FAILED fig3: sim_e0.92.dat nu=[0-9.]+ dissipation_rate: [0-9.e+-]+ ± [0-9.e+-]+ vs baseline [0-9.e+-]+ ± [0-9.e+-]+: \|diff\| = [0-9.e+-]+ > allowed [0-9.e+-]+" \
  "$T/perturbed.log" > "$T/perturbed.msg" || { cat "$T/perturbed.log" >&2; fail "failure message"; }
echo "  $(head -1 "$T/perturbed.msg")"
ok "perturbed dataset: snakemake check fails, naming figure, point, both values and allowed gap"
cp "$T/saved.dat" "$D"            # restored content, new time: its dependents are redone
"${SMK[@]}" check > "$T/restored.log" 2>&1 || { tail -20 "$T/restored.log" >&2; fail "check after restoring"; }
ok "restored dataset: snakemake check passes"
# A state point added to the configuration: its row has no baseline. It is reported as not
# checked and the other points are still checked; a point of the baseline that the dataset
# lacks is a failure.
edit_rows() {  # edit_rows FILE add|drop: a copy of the last row at a new nu, or the first row dropped
  python3 - "$1" "$2" <<'EOF'
import sys
path, what = sys.argv[1], sys.argv[2]
lines = open(path).read().splitlines()
hdr = [l for l in lines if l.startswith("#")][-1].lstrip("#").split()
rows = [k for k, l in enumerate(lines) if not l.startswith("#")]
if what == "add":
    f = lines[rows[-1]].split()
    f[hdr.index("nu")] = "0.4321"
    lines.append(" ".join(f))
else:
    del lines[rows[0]]
open(path, "w").write("\n".join(lines) + "\n")
EOF
}
edit_rows "$D" add
"${SMK[@]}" check > "$T/added.log" 2>&1 || { tail -20 "$T/added.log" >&2; fail "check with a new state point"; }
grep -q "check: not checked, no baseline: fig3: sim_e0.92.dat: point nu=0.4321 without a baseline" "$T/added.log" \
  || { cat "$T/added.log" >&2; fail "the new point is not reported"; }
python3 - "$R/check/fig3.json" <<'EOF' || fail "verdict of a dataset with a new point"
import json, sys
v = json.load(open(sys.argv[1]))
assert v["passed"] and v["n_new"] == 1 and "nu=0.4321" in v["new"][0], v
assert v["measured_points"] > 0, v
EOF
grep -q "nu=0.4321 without a baseline" "$R/report/report.md" || fail "the report does not list the new point"
ok "a state point without a baseline: reported as not checked (gate, verdict, report), the others checked"
cp "$T/saved.dat" "$D"
edit_rows "$D" drop
if "${SMK[@]}" check > "$T/dropped.log" 2>&1; then fail "check passed with a baseline point missing"; fi
grep -q "CHECK FAILED fig3: sim_e0.92.dat: point nu=[0-9.]* of the baseline is missing" "$T/dropped.log" \
  || { cat "$T/dropped.log" >&2; fail "failure message of a missing point"; }
ok "a baseline point missing from the dataset: snakemake check fails, naming it"
cp "$T/saved.dat" "$D"
"${SMK[@]}" check > "$T/restored2.log" 2>&1 || { tail -20 "$T/restored2.log" >&2; fail "check after restoring"; }
"${SMK[@]}" > "$T/after_restore.log" 2>&1 || fail "workflow after restoring"

# ---------------------------------------------------------------------------------------------
step "5. nothing changed: no work"
out=$("${SMK[@]}" -n 2>&1)
grep -q "Nothing to be done" <<<"$out" || { echo "$out" >&2; fail "a re-run with nothing changed has work"; }
ok "re-running with nothing changed does no work"

# ---------------------------------------------------------------------------------------------
step "6. one state point changed"
python3 - "$CFG" "$T/changed.yaml" <<'EOF'
import sys, yaml
c = yaml.safe_load(open(sys.argv[1]))
c.setdefault("overrides", []).append({"match": {"e": [0.92], "nu": [0.30]}, "set": {"relax": 12}})
yaml.safe_dump(c, open(sys.argv[2], "w"), sort_keys=False)
EOF
SMK_SAVED=("${SMK[@]}")
SMK=(snakemake --configfile "$T/changed.yaml" --profile workflow/profiles/quick --cores "$CORES")
dry_jobs > "$T/changed.jobs"
SMK=("${SMK_SAVED[@]}")
python3 - "$T/changed.jobs" "$R" <<'EOF' || { cat "$T/changed.jobs" >&2; fail "one state point: wrong jobs"; }
import sys
jobs = [l.split() for l in open(sys.argv[1]) if l.strip()]
R = sys.argv[2]
runs = [o for r, o in jobs if r == "run"]
assert runs == [f"{R}/runs/L10x5x20_e0.92_nu0.300_s1.h5"], runs
plots = sorted(o.split("/")[-1] for r, o in jobs if r == "plot")
assert plots == ["fig1.pdf", "fig2.pdf", "fig3.pdf", "fig4.pdf", "fig8.pdf"], plots
assert not [o for r, o in jobs if r in ("export_table", "ktgrid_table")], "exports/theory grids rerun"
tables = sorted(o[len(R) + 6:] for r, o in jobs if r in ("sim_table", "kt_table"))
assert all("e0.92" in t for t in tables), tables
assert len(tables) == 8, tables   # sim: fig1 fig2(g0m) fig3 fig4 fig8; kt: fig1 fig3 fig8
print("  jobs:", ", ".join(sorted({r for r, _ in jobs})), f"({len(jobs)} jobs)")
EOF
ok "changing one state point reruns that run and only what depends on it"

# ---------------------------------------------------------------------------------------------
step "7. one figure deleted"
rm "$R/figures/fig3.pdf"
dry_jobs > "$T/deleted.jobs"
python3 - "$T/deleted.jobs" "$R" <<'EOF' || { cat "$T/deleted.jobs" >&2; fail "deleted figure: wrong jobs"; }
import sys
jobs = sorted(tuple(l.split()) for l in open(sys.argv[1]) if l.strip())
assert jobs == [("all", "-"), ("plot", f"{sys.argv[2]}/figures/fig3.pdf")], jobs
EOF
"${SMK[@]}" > "$T/replot.log" 2>&1 || fail "re-plotting fig3"
test -s "$R/figures/fig3.pdf" || fail "fig3.pdf not re-made"
ok "deleting one figure reruns only its plot"

# ---------------------------------------------------------------------------------------------
step "8. interruption"
# the longest run of the configuration is re-made and interrupted while edmd runs
RUN=$(python3 - "$R" <<'EOF'
import glob, sys
best = max(glob.glob(f"{sys.argv[1]}/benchmarks/runs/*.tsv"),
           key=lambda p: float((open(p).read().split("\n")[1].split("\t")[0]).replace("NA", "0") or 0))
print(best.split("/")[-1][:-4])
EOF
)
H5="$R/runs/$RUN.h5"
LOG="$R/logs/runs/$RUN.log"
[ "$STUB" = 1 ] && export EDMD_STUB_SLEEP=20

interrupt() {  # $1: what to signal (snakemake | group), $2: signal
  # The checkpoint an earlier interruption left would make this run a resume of its last
  # fraction, short enough to finish before the signal (a quick run takes ~1.5 s): start afresh.
  rm -f "$LOG" "$H5.checkpoint"
  setsid "${SMK[@]}" --force "$H5" > "$T/interrupt_$1_$2.log" 2>&1 &
  local pid=$! n=0
  # wait until the engine process itself runs (edmd prints progress only every 5 s, and a quick
  # run can finish within that, so do not wait for its output): in the new session, a process
  # whose command line starts with the engine, not the rule's shell that names it
  until pgrep -s "$pid" -f "^[^ ]*(edmd[^ ]*|python3 [^ ]*edmd_stub\.py) run .*$RUN" > /dev/null; do
    sleep 0.05; n=$((n + 1)); [ $n -lt 1200 ] || fail "edmd did not start"
  done
  sleep 0.2  # its signal handlers are installed at start-up
  if [ "$1" = group ]; then kill -s "$2" -- "-$pid"; else kill -s "$2" "$pid"; fi
  wait "$pid" || true
}

check_consistent() {  # Snakemake must not take any incomplete output as complete
  local out
  out=$("${SMK[@]}" -n 2>&1) || { echo "$out" >&2; fail "$1: dry run fails after interruption"; }
  grep -qi "IncompleteFiles\|seem to be incomplete" <<<"$out" && { echo "$out" >&2; fail "$1: incomplete files"; }
  ls "$R"/runs/*.tmp* >/dev/null 2>&1 && fail "$1: temporary run files left"
  for f in "$R"/runs/*.h5; do
    "$ENGINE" summary "$f" > /dev/null 2>&1 || fail "$1: $f is not a complete run file"
  done
  true
}

interrupt snakemake TERM
grep -q "Will exit after finishing currently running jobs" "$T/interrupt_snakemake_TERM.log" \
  || { cat "$T/interrupt_snakemake_TERM.log" >&2; fail "SIGTERM to snakemake: not graceful"; }
test -s "$H5" || fail "SIGTERM to snakemake: the running job was not completed"
check_consistent "SIGTERM to snakemake"
ok "SIGTERM to Snakemake: the running job completes, no incomplete output"

for sig in TERM INT; do
  interrupt group "$sig"
  test -e "$H5" && fail "SIG$sig to the process group: $H5 exists"
  check_consistent "SIG$sig to the process group"
  dry_jobs "$H5" > "$T/after_$sig.jobs"
  grep -q "^run $H5$" "$T/after_$sig.jobs" || fail "SIG$sig: the interrupted run is not to be redone"
  ok "SIG$sig to the process group: no output left; asked for, the run is redone"
done
[ "$STUB" = 1 ] && export EDMD_STUB_SLEEP=0.05

# ---------------------------------------------------------------------------------------------
step "9. complete again"
"${SMK[@]}" all "$H5" > "$T/final.log" 2>&1 || { tail -30 "$T/final.log" >&2; fail "final run"; }
test -s "$H5" || fail "the interrupted run was not re-made"
out=$("${SMK[@]}" -n 2>&1)
grep -q "Nothing to be done" <<<"$out" || fail "final state not up to date"
ok "complete and up to date after the interruptions (checks pass)"

# ---------------------------------------------------------------------------------------------
step "10. ensembles"
grep -Eq "^(local)?rule (ensemble_summary|export_ensemble|kt_ensemble|ensemble_consistency):" \
  "$T/quick.log" && fail "a single-seed configuration ran ensemble rules"
E=$T/ens
python3 - "$CFG" "$T/ens.yaml" "$E" <<'EOF'
import sys, yaml
c = yaml.safe_load(open(sys.argv[1]))
c["results"] = sys.argv[3]
c["run_sets"]["cn_e092"]["seeds"] = [1, 2]
yaml.safe_dump(c, open(sys.argv[2], "w"), sort_keys=False)
EOF
ENS_TARGETS=("$E/data/fig5/sim_a.dat" "$E/data/fig5/exp_cn_all_a.dat")
SMK_SAVED=("${SMK[@]}")
SMK=(snakemake --configfile "$T/ens.yaml" --profile workflow/profiles/quick --cores "$CORES")
dry_jobs "${ENS_TARGETS[@]}" > "$T/ens.jobs"
python3 - "$T/ens.jobs" "$E" <<'EOF' || { cat "$T/ens.jobs" >&2; fail "ensemble: wrong jobs"; }
import sys
jobs = [l.split() for l in open(sys.argv[1]) if l.strip()]
E = sys.argv[2]
runs = sorted(o for r, o in jobs if r == "run")
assert runs == [f"{E}/runs/L10x5x20_e0.92_nu0.400_s{s}.h5" for s in (1, 2)], runs
assert [o for r, o in jobs if r == "ensemble_summary"] == [f"{E}/ensembles/L10x5x20_e0.92_nu0.400_s1+2.txt"], jobs
assert [o for r, o in jobs if r == "export_ensemble"] == [f"{E}/data/fig5/exp_cn_all_a.dat"], jobs
EOF
ok "a state point with seeds [1, 2]: two run jobs, one ensemble summary, one combined export"
"${SMK[@]}" "${ENS_TARGETS[@]}" > "$T/ens.log" 2>&1 || { tail -30 "$T/ens.log" >&2; fail "ensemble workflow"; }
SMK=("${SMK_SAVED[@]}")
for s in 1 2; do
  "$ENGINE" export "$E/runs/L10x5x20_e0.92_nu0.400_s$s.h5" cn_all > "$T/ens_cn_s$s.dat" || fail "export s$s"
done
python3 - "$E" "$T" <<'EOF' || fail "ensemble: combined tables"
import math, statistics, sys
sys.path.insert(0, "workflow/scripts")
from tablelib import read_table
E, T = sys.argv[1:]
def summary(path):
    return {s[0]: (float(s[1]), float(s[2])) for s in (l.split() for l in open(path))
            if s and not s[0].startswith("#")}
m = [summary(f"{E}/summaries/L10x5x20_e0.92_nu0.400_s{s}.txt") for s in (1, 2)]
t = read_table(f"{E}/data/fig5/sim_a.dat")
close = lambda a, b: abs(a - b) <= 1e-8 * max(abs(a), abs(b), 1e-300)
for c in ("temperature", "collisional_temperature", "cn_interval_temperature", "cn_interval_fraction"):
    (x1, s1), (x2, s2) = m[0][c], m[1][c]
    x, s = t.col(c)[0], t.col(c + "_err")[0]
    assert x1 != x2, f"{c}: the seeds give the same value"
    assert close(x, (x1 + x2) / 2), (c, x, x1, x2)
    assert close(s, math.sqrt(s1 ** 2 + s2 ** 2) / 2), (c, s, s1, s2)
    print(f"  {c}: {x1:.6g} ± {s1:.3g} and {x2:.6g} ± {s2:.3g} -> {x:.6g} ± {s:.3g}")
summ = open(f"{E}/ensembles/L10x5x20_e0.92_nu0.400_s1+2.txt").read()
assert "# consistency temperature: chi2/dof = " in summ, summ[:500]
# the c_n histogram: on the first seed's bins, every bin combined from both seeds
h, h1, h2 = (read_table(p) for p in (f"{E}/data/fig5/exp_cn_all_a.dat", f"{T}/ens_cn_s1.dat",
                                     f"{T}/ens_cn_s2.dat"))
assert h.col("cn_lo") == h1.col("cn_lo") and h.col("cn_hi") == h1.col("cn_hi"), "not seed 1's bins"
assert any(c.startswith("# consistency P: chi2/dof = ") for c in h.comments), h.comments
ratio = statistics.median(s / s1 for s, s1 in zip(h.col("P_err"), h1.col("P_err")) if s1 > 0)
assert 0.5 < ratio < 0.85, f"median error ratio combined/seed 1 = {ratio} (expected about 1/sqrt 2)"
mass = lambda t: sum(p * (b - a) for a, b, p in zip(t.col("cn_lo"), t.col("cn_hi"), t.col("P")))
assert abs(mass(h) - (mass(h1) + mass(h2)) / 2) < 0.01, (mass(h), mass(h1), mass(h2))
print(f"  c_n histogram: median error ratio to one seed {ratio:.3f}, probability {mass(h):.4f}")
EOF
ok "ensemble tables: mean of the two seeds, error sqrt(s1^2 + s2^2)/2, chi2/dof reported"
if [ "$STUB" = 1 ]; then  # the whole ensemble workflow's report (cheap with the stub only)
  "${SMK_SAVED[0]}" --configfile "$T/ens.yaml" --profile workflow/profiles/quick --cores "$CORES" \
    report > "$T/ens_report.log" 2>&1 || { tail -30 "$T/ens_report.log" >&2; fail "ensemble report"; }
  grep -q '^| `ensembles/L10x5x20_e0.92_nu0.400_s1+2.txt` | ' "$E/report/report.md" \
    || fail "the report shows no ensemble consistency"
  ok "ensemble workflow: consistency table written and shown in the report"
fi

echo "all $pass workflow tests passed in ${SECONDS} s"
