# Stage 6: Figures 2-14 (PNG and PDF) from the stage outputs each one reads (cylimpact.figures.NEEDS).

TARGETS.append(lambda: expand("results/figures/{fig}.{ext}", fig=FIGURES, ext=("png", "pdf")))


rule figure:
    input:
        data=lambda wc: figure_inputs(wc.fig),
        # figures.style imports the figure's module by name: name it here too
        code=lambda wc: code_inputs("workflow/scripts/figure.py", f"cylimpact.figures.{wc.fig}"),
    output:
        png=report("results/figures/{fig}.png", category="Figures", labels=lambda wc: figure_report_labels(wc.fig)),
        pdf="results/figures/{fig}.pdf",
    params:
        entry=lambda wc: config["figures"][wc.fig],
        sweeps=lambda wc: {sid: SWEEPS[sid] for sid in figure_sweeps(wc.fig)},
        order=lambda wc: figure_sweeps(wc.fig),
        analysis=config["analysis"],
        provenance=lambda wc: figure_provenance(wc.fig),
    wildcard_constraints:
        fig=r"fig[0-9]{2}",
    log:
        "results/logs/figure/{fig}.log",
    benchmark:
        "results/benchmarks/rules/figure/{fig}.tsv"
    threads: 1
    resources:
        **figure_resources(),
    script:
        "../scripts/figure.py"


# Every stage output some figure reads, without rendering (snakemake figure_data).
rule figure_data:
    input:
        lambda wc: sorted({f for fig in FIGURES for f in figure_inputs(fig)}),


localrules:
    figure_data,
