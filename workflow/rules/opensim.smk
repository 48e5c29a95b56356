# The study's model and every simulation as OpenSim 4.6 files (issue 15; emgsim.pipeline.opensim,
# docs/notes/opensim.md): results/opensim/{participant}/model.osim (with the participant's overrides),
# results/opensim/{mode}/{participant}/{scenario}_controls.sto and _states.sto (OpenSim's conventions), the
# index runs.tsv and README.md. `make opensim-check` re-simulates them in OpenSim from these files alone.


rule opensim_model:
    input:
        # the participant's model overrides (hand load) are in its metadata
        activations="results/preprocessed/{participant}/activations.parquet",
        # the angle every run starts from: the coordinate's default value
        selected="results/screening/cycles/{participant}.tsv",
        model=config["model"],
    output:
        model="results/opensim/{participant}/model.osim",
    log:
        "results/logs/opensim/{participant}_model.log",
    threads: 1
    resources:
        mem_mb=800,
        runtime=5,  # minutes
    script:
        "../scripts/run.py"


rule opensim_index:
    input:
        model=config["model"],
        # the first run's states give the example's final time in README.md
        example_states=opensim_example_states(),
    output:
        index="results/opensim/runs.tsv",
        readme="results/opensim/README.md",
    log:
        "results/logs/opensim/index.log",
    params:
        runs=opensim_runs_list(),
        example=opensim_example_run(),
    script:
        "../scripts/run.py"
