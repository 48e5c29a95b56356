# Stages 3-4: virtual-impairment scenarios (paper §2.4) and EMG-driven forward dynamics (§2.3, §2.6).
#
# One job per excitation mode x participant: it applies every scenario's operators (the healthy baseline and
# each family's levels, config/scenarios.yaml) to the participant's selected cycle, writes each scenario's
# control file, simulates it with one integrator built once, and exports the run as OpenSim files (what rule
# opensim_runs did in jobs of its own). One job rather than one per family: a job's start-up (imports, model
# load) costs 1.5-3 CPU-s, its 13 simulations about 0.3 s (docs/notes/speed.md). The scenarios' operators are
# a rule parameter, so adding or editing a family (or a level) in config/scenarios.yaml re-runs these jobs and
# what depends on them (screening included: the baseline is re-written), nothing upstream; the scenarios file
# is read but not declared as an input (it is hashed in the provenance manifest as a config file).


rule simulate:
    input:
        # calibrated mode: the participant's fitted mapping (rule calibrate)
        unpack(mode_inputs),
        activations="results/preprocessed/{participant}/activations.parquet",
        selected="results/screening/cycles/{participant}.tsv",
        model=config["model"],
    output:
        excitations=simulation_outputs("excitations"),
        controls=simulation_outputs("controls"),
        simulations=simulation_outputs("simulation"),
        states=simulation_outputs("states"),
        # the same runs as OpenSim 4.6 files (the OpenSim round trip, workflow/rules/opensim.smk)
        opensim_controls=opensim_run_outputs("controls"),
        opensim_states=opensim_run_outputs("states"),
    log:
        "results/logs/simulate/{mode}/{participant}.log",
    benchmark:
        "results/benchmarks/simulate/{mode}/{participant}.tsv"
    # on a cluster, batched into group jobs of up to `group-components` of them (profiles/slurm)
    group:
        "simulations"
    # one participant x mode, 13 scenarios: max_rss 227-231 MB, 1.8-2.8 s with the dopri5 engine
    # (results/benchmarks/simulate; the 30 min leave room for integrator: cvodes, about 1 s per scenario)
    threads: 1
    resources:
        mem_mb=1600,
        runtime=30,  # minutes
    params:
        scenarios=SCENARIOS.names,
        # the scenarios' definitions, not the whole scenarios file, decide when the jobs re-run
        definition=scenario_definitions(),
        scenarios_file=config["scenarios"],
        # the mapping's settings (unrecorded muscles) enter the calibrated excitations
        excitation_mapping=mapping_settings,
    script:
        "../scripts/run.py"
