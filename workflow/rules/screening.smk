# Stage 2: dataset screening and the representative dataset (paper §3.1). Cheap jobs over everyone: they read
# each participant's screening_metrics.tsv (measured by its preprocess job) and activations, never raw data.


rule select_cycle:
    # one participant's typical cycle among its passing trials (the cycle its scenarios are simulated on):
    # per participant, so that adding a participant does not re-run anyone else's simulations
    input:
        metrics="results/preprocessed/{participant}/screening_metrics.tsv",
        activations="results/preprocessed/{participant}/activations.parquet",
        # the screening spec carries the model's joint range (elbow.range_deg)
        model=config["model"],
    output:
        selected_cycle="results/screening/cycles/{participant}.tsv",
    log:
        "results/logs/screening/select_cycle/{participant}.log",
    benchmark:
        "results/benchmarks/screening/select_cycle/{participant}.tsv"
    group:
        "participants"
    threads: 1
    resources:
        # one participant: a few seconds, ~250 MB (as rule screening per participant)
        mem_mb=1000,
        runtime=10,  # minutes
    params:
        # the config section the step reads: a change re-runs the job (Snakemake params trigger)
        settings=config["screening"],
    script:
        "../scripts/run.py"


rule screening:
    input:
        metrics=screening_preprocessed("screening_metrics.tsv"),
        activations=screening_preprocessed("activations.parquet"),
        # the forward-dynamics criterion: the healthy baseline simulation of every participant's cycle, in
        # the active excitation mode (paper mode for a participant without a recorded angle)
        simulations=[
            f"results/simulations/{active_mode_of(p)}/{p}/{SCENARIOS.baseline.name}.parquet"
            for p in PARTICIPANTS
        ],
        # the joint range the baseline is checked against is the model's (elbow.range_deg); the
        # dynamic-consistency criterion uses the model with the activations' envelopes and angle
        model=config["model"],
    output:
        # every participant's selected cycle (rule select_cycle's rows, recomputed from the same inputs)
        selected_cycles="results/screening/selected_cycles.tsv",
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
    log:
        "results/logs/screening/screening.log",
    benchmark:
        "results/benchmarks/screening/screening.tsv"
    threads: 1
    resources:
        # all participants: max_rss 305 MB, 59 s for 5 participants (results/benchmarks/screening); as
        # a few hundred
        mem_mb=1000,
        runtime=30,  # minutes
    params:
        # the config section the step reads: a change re-runs the job (Snakemake params trigger)
        settings=config["screening"],
        participants=PARTICIPANTS,
        # the excitation mode of each participant's baseline (the active mode; paper without an angle)
        baseline_modes=[active_mode_of(p) for p in PARTICIPANTS],
    script:
        "../scripts/run.py"
