# Stage 1: EMG preprocessing per participant (paper §2.2), and the participant's screening metrics (§3.1):
# the only rule that reads the raw recordings.


rule preprocess:
    input:
        # the participant's own sheet row is a param (row), not the whole sheet: adding a participant runs
        # only its jobs and the cohort-wide ones
        trials=trial_files,
    output:
        activations="results/preprocessed/{participant}/activations.parquet",
        cycles="results/preprocessed/{participant}/cycles.tsv",
        qc=report(
            "results/preprocessed/{participant}/qc.png",
            caption="../report/preprocess_qc.rst",
            category="1. Preprocessing",
            labels={"participant": "{participant}", "figure": "QC"},
        ),
        report="results/preprocessed/{participant}/report.json",
        # the measured value of every per-trial screening criterion (thresholds applied by rule screening)
        metrics="results/preprocessed/{participant}/screening_metrics.tsv",
    log:
        "results/logs/preprocess/{participant}.log",
    benchmark:
        "results/benchmarks/preprocess/{participant}.tsv"
    group:
        "participants"
    threads: 1
    resources:
        # one participant: max_rss 146-327 MB, 9-30 s (results/benchmarks/preprocess, 5 participants)
        mem_mb=1000,
        runtime=5,  # minutes
    params:
        # the config sections the step reads: a change re-runs the job (Snakemake params trigger); of the
        # screening section only the settings of the measurements, not the thresholds
        settings={k: config[k] for k in ("io", "preprocess", "segmentation")},
        measurements=SCREENING_MEASUREMENTS,
        row=participant_row,
        root=config["raw_root"],
    script:
        "../scripts/run.py"
