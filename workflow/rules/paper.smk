# Stage 6: the paper's tables, figures, audit and claim-by-claim comparison (paper §3), from results only.


rule rulegraph:
    input:
        # the graph is drawn from the workflow's own files: an edit of them re-draws it (relative to the study
        # folder when inside it, so a moved checkout re-runs nothing)
        workflow=workflow_files,
    output:
        "results/paper/rulegraph.dot",
    log:
        "results/logs/rulegraph.log",
    params:
        # relative to the study folder when inside it, so a moved checkout re-runs nothing
        python=study_relative(sys.executable),
        snakefile=study_relative(workflow.main_snakefile),
        # the output's creation record names this rule (emgsim.report.records)
        record="rulegraph",
        # the rules in the graph depend on the modes run (no calibration without a recorded angle)
        modes=MODES,
    shell:
        "{params.python} -m snakemake -s {params.snakefile} --rulegraph --nolock all 2> {log}"
        " | {params.python} -m emgsim.cli rulegraph --out {output} --record {params.record} 2>> {log}"


rule paper_tables:
    input:
        outcomes="results/outcomes/{mode}/outcomes.parquet",
        scores="results/outcomes/{mode}/mqi.tsv",
        representative="results/screening/representative.txt",
        scenarios=config["scenarios"],
        # the published numbers our tables are shown beside (a change re-runs the job)
        table3=REFERENCE["table3.csv"],
        table4=REFERENCE["table4.csv"],
        literature=REFERENCE["literature_tables.yaml"],
    output:
        paper_table_outputs(),
        # the representative dataset, its screening flag, config hash and code version
        "results/tables/{mode}/metadata.json",
    log:
        "results/logs/paper_tables/{mode}.log",
    script:
        "../scripts/run.py"


rule paper_audit:
    input:
        # our elbow model: the gravity moment and inertia of the peak-flexion check
        model=config["model"],
        # the published numbers the audit recomputes (a change re-runs the job)
        table3=REFERENCE["table3.csv"],
        table4=REFERENCE["table4.csv"],
    output:
        "results/paper/audit.md",
    log:
        "results/logs/paper_audit.log",
    params:
        # the config sections the step reads: a change re-runs the job (Snakemake params trigger)
        settings=config["mqi"]["sensitivity"],
        audit=config["audit"],
    script:
        "../scripts/run.py"


rule paper_comparison:
    input:
        # the claims are judged in both modes, side by side (paper mode first)
        outcomes=expand("results/outcomes/{mode}/outcomes.parquet", mode=MODES),
        scores=expand("results/outcomes/{mode}/mqi.tsv", mode=MODES),
        representative="results/screening/representative.txt",
        scenarios=config["scenarios"],
        # the claims and the published numbers they are compared with (a change re-runs the job)
        claims=REFERENCE["claims.yaml"],
        table3=REFERENCE["table3.csv"],
        table4=REFERENCE["table4.csv"],
    output:
        md="results/paper/comparison.md",
        tsv=report(
            "results/paper/comparison.tsv",
            caption="../report/comparison.rst",
            category="6. Paper comparison",
            labels={"table": "claims"},
        ),
    log:
        "results/logs/paper_comparison.log",
    params:
        # the config sections the step reads: a change re-runs the job (Snakemake params trigger)
        settings=config["claims"],
        modes=MODES,
    script:
        "../scripts/run.py"


rule paper_figures:
    input:
        rulegraph="results/paper/rulegraph.dot",
        representative="results/screening/representative.txt",
        scenarios=config["scenarios"],
        simulations=lambda wc: all_simulations(wc.mode),
        excitations=lambda wc: all_excitations(wc.mode),
        outcomes="results/outcomes/{mode}/outcomes.parquet",
        scores="results/outcomes/{mode}/mqi.tsv",
        sensitivity="results/outcomes/{mode}/mqi_weight_sensitivity.tsv",
        # the paper's MQI values drawn beside ours (Figure 13)
        table4=REFERENCE["table4.csv"],
    output:
        paper_figure_outputs(),
    log:
        "results/logs/paper_figures/{mode}.log",
    benchmark:
        "results/benchmarks/paper_figures/{mode}.tsv"
    threads: 1
    resources:
        # all participants: max_rss 319 / 353 / 542 MB, 27 / 30 / 45 s at 5 / 20 / 100 participants
        # (benchmarks/RESULTS.md, "Scaling"; 208 s for 5 participants under load); sized for a few hundred
        mem_mb=2000,
        runtime=15,  # minutes
    params:
        simulation_keys=lambda wc: simulation_keys(wc.mode),
        formats=FIGURE_FORMATS,
    script:
        "../scripts/run.py"
