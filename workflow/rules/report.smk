# The paper's claims evaluated on the datasets, and the reproduction report (Markdown + HTML).
# Figures enter the report as links: only the PNGs are inputs (the same plot job makes the PDF),
# ancient() so that re-rendering a figure whose PNG still exists (e.g. after its PDF was deleted)
# does not rewrite the report, whose content does not depend on the image bytes.


rule claims:
    input:
        tables=[t for fig in FIGS for t in table_files(fig)],
        summaries=[summary_file(rid) for rid in sorted(RUNS)],
        claims=config["report"]["claims"],
        script="workflow/scripts/claims.py",
    output:
        f"{R}/claims/verdicts.json",
    params:
        data=lambda w: f"{R}/data",
        summaries=lambda w: f"{R}/summaries",
        py=PY,
    log:
        f"{R}/logs/claims.log",
    conda:
        "../envs/tools.yaml"
    shell:
        "{params.py} {input.script} --claims {input.claims} --data {params.data} "
        "--summaries {params.summaries} --out {output} 2> {log}"


rule report:
    input:
        figures=ancient(expand(f"{R}/figures/{{fig}}.png", fig=FIGS)),
        verdicts=expand(f"{R}/check/{{fig}}.json", fig=FIGS),
        claims=f"{R}/claims/verdicts.json",
        manifest=f"{R}/runs.json",
        summaries=[summary_file(rid) for rid in sorted(RUNS)],
        benchmarks=[f"{R}/benchmarks/runs/{rid}.tsv" for rid in sorted(RUNS)],
        ensembles=ensemble_targets(),
        template=config["report"]["template"],
        captions=config["report"]["claims"],
        engine=ENGINE,
        script="workflow/scripts/report.py",
    output:
        md=f"{R}/report/report.md",
        html=f"{R}/report/report.html",
    params:
        results=lambda w: R,
        baselines=BASE,
        name=config["name"],
        py=PY,
    log:
        f"{R}/logs/report.log",
    conda:
        "../envs/tools.yaml"
    shell:
        "{params.py} {input.script} --name {params.name} --results {params.results} "
        "--template {input.template} --engine {input.engine} --manifest {input.manifest} "
        "--claims {input.claims} --captions {input.captions} --baselines {params.baselines} "
        "--md {output.md} --html {output.html} {input.verdicts} 2> {log}"
