# One simulation per distinct run (state point, box, run length, seed; observers merged).
# edmd writes the .h5 under a temporary name and renames it when complete; a killed run leaves
# only the temporary file (removed before the next attempt), never the output.


rule run:
    input:
        engine=ENGINE,
    output:
        h5=f"{R}/runs/{{run}}.h5",
    params:
        args=lambda w: run_args(w.run),
    log:
        f"{R}/logs/runs/{{run}}.log",
    benchmark:
        f"{R}/benchmarks/runs/{{run}}.tsv"
    threads: 1
    resources:
        runtime=lambda w: run_resources(w.run)["runtime"],
        mem_mb=lambda w: run_resources(w.run)["mem_mb"],
        cpus_per_task=1,
    conda:
        "../envs/engine.yaml"
    shell:
        "rm -f {output.h5}.tmp* && "
        "echo '+ edmd run {params.args} --out {output.h5}' > {log} && "
        "{input.engine} run {params.args} --out {output.h5} 2>> {log}"


# The longest runs (FIRST_RUNS, common.smk) are the same rule with a higher priority: the
# scheduler starts them before the others.
use rule run as run_first with:
    wildcard_constraints:
        run="|".join(re.escape(r) for r in FIRST_RUNS) or "(?!)",
    priority: 10


ruleorder: run_first > run


rule summary:
    input:
        engine=ENGINE,
        h5=f"{R}/runs/{{run}}.h5",
    output:
        f"{R}/summaries/{{run}}.txt",
    log:
        f"{R}/logs/summaries/{{run}}.log",
    conda:
        "../envs/engine.yaml"
    shell:
        "{input.engine} summary {input.h5} > {output}.tmp 2> {log} && mv {output}.tmp {output}"


rule manifest:
    output:
        f"{R}/runs.json",
    params:
        text=manifest_text(),
    log:
        f"{R}/logs/manifest.log",
    run:
        write_text_atomic(output[0], params.text)
