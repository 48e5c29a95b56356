# Stage 3-4: virtual-impairment scenarios (paper §2.4) and EMG-driven forward dynamics (§2.3, §2.6).
#
# One job per excitation mode x participant x scenario family: it applies the family's operators to the participant's
# selected cycle, writes each scenario's control file, and simulates it. Grouping by family keeps Python
# start-up from dominating the run, and adding a family (or a level to a family) in config/scenarios.yaml
# creates (or re-runs) only that family's jobs: the family's operators are a rule parameter, and the scenarios
# file is read but not declared as an input (it is hashed in the provenance manifest as a config file). The healthy baseline is its own job ("baseline").


for _family in JOB_FAMILIES:

    rule:
        name:
            f"simulate_{_family}"
        input:
            # calibrated mode: the participant's fitted mapping (rule calibrate)
            unpack(mode_inputs),
            activations="results/preprocessed/{participant}/activations.parquet",
            selected="results/screening/cycles/{participant}.tsv",
            model=config["model"],
        output:
            excitations=family_outputs(_family, "excitations"),
            controls=family_outputs(_family, "controls"),
            simulations=family_outputs(_family, "simulation"),
            states=family_outputs(_family, "states"),
        log:
            f"results/logs/simulate/{{mode}}/{{participant}}_{_family}.log",
        benchmark:
            f"results/benchmarks/simulate/{{mode}}/{{participant}}_{_family}.tsv"
        # on a cluster, batched into group jobs of up to `group-components` of them (profiles/slurm)
        group:
            "simulations"
        # the same for every family, so a family added in config/scenarios.yaml gets them too: one
        # participant x family, max_rss 146-299 MB, 16-106 s (results/benchmarks/simulate; one job of an earlier
        # study run reached 540 MB)
        threads: 1
        resources:
            mem_mb=1600,
            runtime=10,  # minutes
        params:
            family=_family,
            scenarios=family_scenarios(_family),
            # the family's definition, not the whole scenarios file, decides when its jobs re-run
            definition=family_definition(_family),
            scenarios_file=config["scenarios"],
            # the mapping's settings (unrecorded muscles) enter the calibrated excitations
            excitation_mapping=mapping_settings,
        script:
            "../scripts/run.py"
