# Stage 5: outcome measures, MQI and weight sensitivity over every participant x scenario (paper §2.5-2.8).


rule outcomes:
    input:
        simulations=all_simulations(),
        scenarios=config["scenarios"],
    output:
        outcomes="results/outcomes/outcomes.parquet",
        outcomes_tsv="results/outcomes/outcomes.tsv",
        scores=report(
            "results/outcomes/mqi.tsv",
            caption="../report/mqi_scores.rst",
            category="3. Outcomes and MQI",
            labels={"table": "MQI"},
        ),
        sensitivity="results/outcomes/mqi_weight_sensitivity.tsv",
        ranking="results/outcomes/mqi_ranking_stability.tsv",
    log:
        "results/logs/outcomes.log",
    benchmark:
        "results/benchmarks/outcomes.tsv"
    threads: 1
    resources:
        # all participants: max_rss 249 / 296 / 511 MB, 7 / 14 / 51 s at 5 / 20 / 100 participants
        # (benchmarks/RESULTS.md, "Scaling"); sized for a few hundred
        mem_mb=2000,
        runtime=20,  # minutes
    params:
        # the config sections the step reads: a change re-runs the job (Snakemake params trigger)
        settings={k: config[k] for k in ("outcomes", "similarity_points", "mqi")},
        simulation_keys=simulation_keys(),
    script:
        "../scripts/run.py"
