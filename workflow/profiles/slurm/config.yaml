# snakemake --profile workflow/profiles/slurm : the simulations (rules run, run_first) through sbatch
# (Snakemake 7.21 --slurm); every other rule is a localrule (seconds each: summaries, tables,
# plots, checks, report) and runs where Snakemake runs.
# Site settings to adapt: slurm_account and slurm_partition (here those of the single-node test
# cluster of tests/slurm/), and the status polling below. Run jobs estimate their own runtime
# (minutes), mem_mb and cpus_per_task from N and the run length (run_resources in
# workflow/rules/common.smk).
configfile: [workflow/config/full.yaml]
slurm: true
jobs: 100
default-resources:
  - slurm_account=edmd
  - slurm_partition=debug
  - runtime=20
  - mem_mb=500
# at most one sacct call per second (Snakemake 7.21 polls each running job with sacct; its own
# default for --slurm is one call per 33 s, i.e. ~33 s of waiting per job). Lower it on a busy
# cluster whose admins ask for fewer calls (e.g. 0.1).
max-status-checks-per-second: 1
latency-wait: 60
retries: 1
rerun-incomplete: true
keep-going: false
printshellcmds: false
