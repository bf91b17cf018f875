# Ensembles: a state point run with several independent seeds (config `seeds`), one run job per
# seed; the members' edmd summary / export / theory outputs are combined here by
# combine_ensemble.py (equal weights by default, errors sqrt(sum err_i^2)/n; chi2/dof of the
# seeds' scatter against their errors in the comments and in ensembles/consistency.txt).
# Nothing here exists for a configuration without ensembles: single-seed results are made by
# the rules of runs.smk and datasets.smk alone, exactly as before.

if ENSEMBLES:

    localrules:
        ensemble_summary,
        ensemble_consistency,

    rule ensemble_summary:
        input:
            summaries=lambda w: [summary_file(r) for r in ENSEMBLES[w.ens]["runs"]],
            script="workflow/scripts/combine_ensemble.py",
        output:
            f"{R}/ensembles/{{ens}}.txt",
        wildcard_constraints:
            ens="L[A-Za-z0-9_.+]+",
        params:
            label=lambda w: ensemble_label(w.ens),
            weights=ENSEMBLE_WEIGHTS,
            py=PY,
        log:
            f"{R}/logs/ensembles/{{ens}}.log",
        conda:
            "../envs/tools.yaml"
        shell:
            "{params.py} {input.script} summary --weights {params.weights} --label '{params.label}' "
            "--out {output} {input.summaries} 2> {log}"

    rule ensemble_consistency:
        input:
            summaries=[ensemble_summary_file(e) for e in sorted(ENSEMBLES)],
            tables=[f"{R}/data/{t}" for t in ENS_EXP_TABLES],
            script="workflow/scripts/combine_ensemble.py",
        output:
            f"{R}/ensembles/consistency.txt",
        params:
            py=PY,
        log:
            f"{R}/logs/ensembles/consistency.log",
        conda:
            "../envs/tools.yaml"
        shell:
            "{params.py} {input.script} report --out {output} {input.summaries} {input.tables} 2> {log}"


if ENS_EXP_TABLES:

    localrules:
        export_ensemble,

    ruleorder: export_ensemble > export_table

    rule export_ensemble:
        input:
            engine=ENGINE,
            runs=ens_exp_runs,
            script="workflow/scripts/combine_ensemble.py",
        output:
            f"{R}/data/{{table}}",
        wildcard_constraints:
            table=ENS_EXP_RE,
        params:
            args=lambda w: ens_exp_args(w),
            label=ens_exp_label,
            weights=ENSEMBLE_WEIGHTS,
            tmp=lambda w: ensemble_tmp(w.table),
            members=lambda w, input: " ".join(
                f"{ensemble_tmp(w.table)}/{Path(f).stem}.dat" for f in input.runs
            ),
            py=PY,
        log:
            f"{R}/logs/data/{{table}}.log",
        conda:
            "../envs/tools.yaml"
        shell:
            "rm -rf {params.tmp} && mkdir -p {params.tmp} && set -- {params.members} && "
            "for f in {input.runs}; do {input.engine} export $f {params.args} > $1; shift; done 2> {log} && "
            "{params.py} {input.script} table --weights {params.weights} --label '{params.label}' "
            "--members '{input.runs}' --out {output} {params.members} 2>> {log} && rm -rf {params.tmp}"


if ENS_KT_TABLES:

    localrules:
        kt_ensemble,

    ruleorder: kt_ensemble > kt_table

    rule kt_ensemble:
        input:
            engine=ENGINE,
            runs=ens_kt_runs,
            script="workflow/scripts/combine_ensemble.py",
        output:
            f"{R}/data/{{table}}",
        wildcard_constraints:
            table=ENS_KT_RE,
        params:
            rows=lambda w: f"{ensemble_tmp(w.table)}.dat",
            py=PY,
        log:
            f"{R}/logs/data/{{table}}.log",
        conda:
            "../envs/tools.yaml"
        shell:
            "mkdir -p $(dirname {params.rows}) && "
            "{input.engine} theory --from {input.runs} > {params.rows} 2> {log} && "
            "{params.py} {input.script} rows --group nu,e --out {output} {params.rows} 2>> {log} && "
            "rm {params.rows}"
