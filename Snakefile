# Reproduction of Mitarai & Nakanishi, PRE 75, 031305 (2007): all eight figures, their checks
# against figures/baselines/ and the reproduction report. See workflow/README.md.
#
#   snakemake --cores all                          full size (workflow/config/full.yaml)
#   snakemake --profile workflow/profiles/quick     quick configuration (CI)
#   snakemake --profile workflow/profiles/slurm     on a SLURM cluster (simulations via sbatch)
#   targets: all (default), fig1 ... fig8, check, report, update_baselines (deliberate only)

from snakemake.utils import min_version

min_version("7.21")


if "name" not in config:

    configfile: "workflow/config/full.yaml"


wildcard_constraints:
    run="L[A-Za-z0-9_.]+",
    fig="fig[1-8]",
    tag="[A-Za-z0-9_.]+",


include: "workflow/rules/common.smk"
include: "workflow/rules/engine.smk"
include: "workflow/rules/runs.smk"
include: "workflow/rules/datasets.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/check.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/ensembles.smk"


localrules:
    all,
    fig1,
    fig2,
    fig3,
    fig4,
    fig5,
    fig6,
    fig7,
    fig8,
    # cheap rules (seconds each: tables, plots, checks, report) run where Snakemake runs; under
    # the SLURM profile only the simulations (rule run) go through sbatch, so the workflow does not
    # wait for the scheduler and its status polling on each of some 80 small jobs
    summary,
    manifest,
    sim_table,
    kt_table,
    ktgrid_table,
    export_table,
    plot,
    check_figure,
    check,
    claims,
    report,
    update_baselines,


rule all:
    default_target: True
    input:
        expand(f"{R}/figures/{{fig}}.{{ext}}", fig=FIGS, ext=["pdf", "png"]),
        f"{R}/runs.json",
        f"{R}/report/report.md",
        f"{R}/check/passed.txt",
        ensemble_targets(),
