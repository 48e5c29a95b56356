# Stage 5: outcome measures, MQI and weight sensitivity over every participant x scenario (paper §2.5-2.8),
# one job per excitation mode.


rule outcomes:
    input:
        simulations=lambda wc: all_simulations(wc.mode),
        scenarios=config["scenarios"],
        # the paper's Table 4: the weights of the mqi_table4 column
        table4=REFERENCE["table4.csv"],
    output:
        outcomes="results/outcomes/{mode}/outcomes.parquet",
        outcomes_tsv="results/outcomes/{mode}/outcomes.tsv",
        scores=report(
            "results/outcomes/{mode}/mqi.tsv",
            caption="../report/mqi_scores.rst",
            category="3. Outcomes and MQI",
            subcategory="{mode} mode",
            labels={"table": "MQI", "mode": "{mode}"},
        ),
        sensitivity="results/outcomes/{mode}/mqi_weight_sensitivity.tsv",
        ranking="results/outcomes/{mode}/mqi_ranking_stability.tsv",
    log:
        "results/logs/outcomes/{mode}.log",
    benchmark:
        "results/benchmarks/outcomes/{mode}.tsv"
    threads: 1
    resources:
        # all participants: max_rss 249 / 296 / 511 MB, 7 / 14 / 51 s at 5 / 20 / 100 participants
        # (benchmarks/RESULTS.md, "Scaling"); sized for a few hundred
        mem_mb=2000,
        runtime=20,  # minutes
    params:
        # the config sections the step reads: a change re-runs the job (Snakemake params trigger)
        settings={k: config[k] for k in ("outcomes", "similarity_points", "mqi")},
        simulation_keys=lambda wc: simulation_keys(wc.mode),
    script:
        "../scripts/run.py"
