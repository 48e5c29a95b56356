# Stage 2: dataset screening and the representative dataset (paper §3.1). One cheap job over everyone.
# Input helpers live here (not in common.smk) because only this rule uses them.


rule select_cycles:
    input:
        trials=screening_raw_trials,
        sheet=config["participants"],
        activations=screening_preprocessed("activations.parquet"),
        cycles=screening_preprocessed("cycles.tsv"),
        reports=screening_preprocessed("report.json"),
    output:
        selected_cycles="results/screening/selected_cycles.tsv",
    params:
        # the config sections the step reads: a change re-runs the job (Snakemake params trigger)
        settings={k: config[k] for k in ("io", "preprocess", "screening")},
        participants=PARTICIPANTS,
        root=config["raw_root"],
    log:
        "results/logs/screening/select_cycles.log",
    benchmark:
        "results/benchmarks/screening/select_cycles.tsv"
    script:
        "../scripts/screening.py"


rule screening:
    input:
        trials=screening_raw_trials,
        sheet=config["participants"],
        activations=screening_preprocessed("activations.parquet"),
        cycles=screening_preprocessed("cycles.tsv"),
        reports=screening_preprocessed("report.json"),
        # the forward-dynamics criterion: the healthy baseline simulation of every participant's cycle
        simulations=expand(
            "results/simulations/{participant}/{scenario}.parquet",
            participant=PARTICIPANTS,
            scenario=SCENARIOS.baseline.name,
        ),
    output:
        table="results/screening/screening.tsv",
        summary="results/screening/summary.tsv",
        representative="results/screening/representative.txt",
        selection=report(
            "results/screening/selection.md",
            caption="../report/screening_selection.rst",
            category="2. Screening",
            labels={"table": "selection"},
        ),
        heatmap=report(
            "results/screening/heatmap.png",
            caption="../report/screening_heatmap.rst",
            category="2. Screening",
            labels={"figure": "heat map"},
        ),
    params:
        # the config sections the step reads: a change re-runs the job (Snakemake params trigger)
        settings={k: config[k] for k in ("io", "preprocess", "screening")},
        participants=PARTICIPANTS,
        root=config["raw_root"],
    log:
        "results/logs/screening/screening.log",
    benchmark:
        "results/benchmarks/screening/screening.tsv"
    script:
        "../scripts/screening.py"
