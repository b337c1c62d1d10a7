# The reproduction report: claims.csv and report.md (plus `snakemake --report` for the HTML report).

TARGETS.append(["results/report/report.md", "results/report/claims.csv"])

REPORT_FIGS = [f for f in ("fig02", "fig04", "fig05", "fig07", "fig10", "fig11", "fig14") if f in config["figures"]]


rule report:
    input:
        data=lambda wc: sorted({f for fig in REPORT_FIGS for f in figure_inputs(fig) if "results/analysis/" in f}),
        figures=lambda wc: expand("results/figures/{fig}.png", fig=FIGURES),
        code=code_inputs("workflow/scripts/report.py"),
    output:
        md="results/report/report.md",
        csv=report("results/report/claims.csv", category="Reproduction report", labels={"table": "claims"}),
    params:
        config=config,
    log:
        "results/logs/report/report.log",
    benchmark:
        "results/benchmarks/rules/report/report.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    script:
        "../scripts/report.py"
