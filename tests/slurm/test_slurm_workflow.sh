#!/usr/bin/env bash
# The quick workflow on a real single-node SLURM cluster through the SLURM profile:
#   1. starts the cluster (tests/slurm/slurm_cluster.sh: munge, MariaDB, slurmdbd, slurmctld, slurmd)
#   2. runs the quick workflow from scratch (results in results/slurmtest) with
#        snakemake --profile workflow/profiles/slurm --configfile <quick.yaml with that results dir>
#   3. checks that every simulation went through sbatch and only the simulations (the other
#      rules are localrules): sacct shows exactly one job per run, named after rule run, all
#      COMPLETED, each with its SLURM log; and that the figures exist and the checks against
#      the quick baselines pass
#   4. checks that the results equal a local run of the same configuration (results/quick, made
#      by the quick workflow if missing or out of date): byte-identical summaries and dataset
#      tables (up to the results directory named in their comments), since runs are fixed by
#      their seeds
#   5. runs an ensemble (seeds [1, 2] of one state point) through the profile: two run jobs,
#      both COMPLETED (and whether SLURM ran them side by side), and the combined table
#   6. stops the daemons (also on failure)
# Needs root (apt-get, daemons). Writes its record to results/slurmtest/slurm_test.txt.
#   tests/slurm/test_slurm_workflow.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
export USER=${USER:-root}
R=results/slurmtest
cfg=$(mktemp --suffix=.yaml)
trap 'tests/slurm/slurm_cluster.sh stop >/dev/null 2>&1 || true; rm -f "$cfg"' EXIT
python3 - "$cfg" <<'PY'
import sys, yaml
c = yaml.safe_load(open("workflow/config/quick.yaml"))
c["results"] = "results/slurmtest"
yaml.safe_dump(c, open(sys.argv[1], "w"), sort_keys=False)
PY
fail() { echo "FAIL: $*" >&2; exit 1; }

test -x build/release/engine/edmd || ./scripts/build.sh
tests/slurm/slurm_cluster.sh start

rm -rf "$R"
mkdir -p "$R"
t0=$(date +%Y-%m-%dT%H:%M:%S)
start=$(date +%s)
cmd=(snakemake --profile workflow/profiles/slurm --configfile "$cfg")
"${cmd[@]}" > "$R/snakemake.log" 2>&1 || { tail -40 "$R/snakemake.log" >&2; fail "slurm workflow"; }
wall=$(( $(date +%s) - start ))
tail -n 3 "$R/snakemake.log"
echo "slurm workflow: $wall s"

# 3. every run went through sbatch, nothing else did, and every job completed
sleep 2  # let slurmdbd record the last job's end
sacct -X -n -P --format=JobIdRaw,JobName%80,State,Elapsed -S "$t0" > "$R/sacct.txt"
nruns=$(ls "$R"/runs/*.h5 | wc -l)
njobs=$(wc -l < "$R/sacct.txt")
ncompleted=$(awk -F'|' '$3 == "COMPLETED"' "$R/sacct.txt" | wc -l)
nrunjobs=$(awk -F'|' '$2 ~ /^snakejob_run_/' "$R/sacct.txt" | wc -l)
nsubmitted=$(grep -c "has been submitted with SLURM jobid" "$R/snakemake.log" || true)
nlocal=$(grep -c "^localrule " "$R/snakemake.log" || true)
echo "runs: $nruns; SLURM jobs since $t0: $njobs ($ncompleted COMPLETED, $nrunjobs of rule run);" \
     "submitted by Snakemake: $nsubmitted; local jobs: $nlocal"
[ "$nruns" -gt 0 ] || fail "no runs"
[ "$njobs" -eq "$nruns" ] || { cat "$R/sacct.txt" >&2; fail "$njobs SLURM jobs for $nruns runs"; }
[ "$ncompleted" -eq "$njobs" ] || { cat "$R/sacct.txt" >&2; fail "not every SLURM job COMPLETED"; }
[ "$nrunjobs" -eq "$njobs" ] || { cat "$R/sacct.txt" >&2; fail "a SLURM job that is not a run"; }
[ "$nsubmitted" -eq "$nruns" ] || fail "Snakemake submitted $nsubmitted jobs for $nruns runs"
while IFS='|' read -r id _; do
  test -s ".snakemake/slurm_logs/rule_run/$id.log" || fail "no SLURM log of job $id"
done < "$R/sacct.txt"
test -f "$R/check/passed.txt" || fail "checks did not pass"
for f in "$R"/figures/fig{1,2,3,4,5,6,7,8}.{pdf,png}; do test -s "$f" || fail "$f"; done

# 4. the same numbers as a local run
snakemake --profile workflow/profiles/quick > "$R/local.log" 2>&1 || { tail -20 "$R/local.log" >&2; fail "local run"; }
nsum=0
for s in "$R"/summaries/*.txt; do
  cmp -s "$s" "results/quick/summaries/$(basename "$s")" || fail "$s differs from the local run"
  nsum=$((nsum + 1))
done
ntab=$(python3 - "$R" results/quick <<'PY'
import glob, os, sys
a, b = sys.argv[1:]
n = 0
for f in sorted(glob.glob(f"{a}/data/fig*/*.dat")):
    g = f"{b}/{os.path.relpath(f, a)}"
    if open(f).read().replace(a + "/", b + "/") != open(g).read():
        sys.exit(f"FAIL: {f} differs from {g}")
    n += 1
print(n)
PY
)
[ "$nsum" -eq "$nruns" ] || fail "$nsum summaries for $nruns runs"
# 5. an ensemble (seeds [1, 2] at one state point): two run jobs, side by side on the node
ecfg=$R/ens.yaml
python3 - "$cfg" "$ecfg" <<'PY'
import sys, yaml
c = yaml.safe_load(open(sys.argv[1]))
c["results"] = "results/slurmtest/ens"
c["run_sets"]["cn_e092"]["seeds"] = [1, 2]
yaml.safe_dump(c, open(sys.argv[2], "w"), sort_keys=False)
PY
t1=$(date +%Y-%m-%dT%H:%M:%S)
snakemake "$R/ens/data/fig5/sim_a.dat" "$R/ens/data/fig5/exp_cn_all_a.dat" \
  --profile workflow/profiles/slurm --configfile "$ecfg" > "$R/ens.log" 2>&1 \
  || { tail -30 "$R/ens.log" >&2; fail "ensemble through SLURM"; }
sleep 2
sacct -X -n -P --format=JobIdRaw,JobName%80,State,Start,End -S "$t1" > "$R/sacct_ens.txt"
ens=$(python3 - "$R/sacct_ens.txt" <<'PY'
import sys
from datetime import datetime
jobs = [l.strip().split("|") for l in open(sys.argv[1]) if l.strip()]
if len(jobs) != 2 or any(j[2] != "COMPLETED" or not j[1].startswith("snakejob_run_") for j in jobs):
    sys.exit(f"FAIL: ensemble jobs {jobs}")
t = [(datetime.fromisoformat(j[3]), datetime.fromisoformat(j[4])) for j in jobs]
both = max(a for a, _ in t) < min(b for _, b in t)
print(f"2 run jobs COMPLETED, {'side by side' if both else 'one after the other'} ({jobs[0][3]}..{jobs[0][4]}, {jobs[1][3]}..{jobs[1][4]})")
PY
) || fail "$ens"
grep -q "^# nu = 0.4: ensemble of seeds 1 2" "$R/ens/data/fig5/sim_a.dat" || fail "ensemble table"
echo "ensemble through SLURM: $ens"

{
  echo "date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "command: ${cmd[*]}"
  echo "wall time: $wall s"
  echo "runs: $nruns; SLURM jobs: $njobs, all COMPLETED, all rule run; local jobs: $nlocal"
  echo "identical to the local run: $nsum summaries, $ntab dataset tables"
  echo "ensemble (seeds 1 2, e = 0.92, nu = 0.40): $ens"
  echo "sacct (JobID|JobName|State|Elapsed):"
  cat "$R/sacct.txt"
} > "$R/slurm_test.txt"
echo "slurm workflow test: ok ($nruns runs through sbatch in $wall s, all COMPLETED; $nlocal local" \
     "jobs; $nsum summaries and $ntab dataset tables identical to the local run; ensemble: $ens)"
