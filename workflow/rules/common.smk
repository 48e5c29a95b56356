# Helpers shared by the rules: the participants sheet, wildcard constraints, input functions.
from pathlib import Path

import emgsim
from emgsim.scenarios import load_scenarios
from emgsim.steps import participants_table
from emgsim.workflow import load_or_exit



# load_participants validates the sheet against workflow/schemas/participants.schema.yaml (plus semantic
# checks: muscle names, unique ids, existing files) and reports the file, row and column of any problem.
participants = load_or_exit(
    participants_table, Path(config["participants"]), root=Path(config["raw_root"])
)
PARTICIPANTS = list(participants["participant_id"])


# The scenarios (paper §2.4): healthy baseline + families x levels, validated by load_scenarios.
SCENARIOS = load_or_exit(load_scenarios, config["scenarios"])
#: Simulation jobs: the baseline alone, then one job per family (its levels, without the baseline).
JOB_FAMILIES = ["baseline", *SCENARIOS.families]


def family_scenarios(family):
    """Scenario names simulated by one family job ('baseline' is the healthy scenario alone)."""
    if family == "baseline":
        return [SCENARIOS.baseline.name]
    return [s.name for s in SCENARIOS.family(family) if not s.is_baseline]


wildcard_constraints:
    participant="|".join(PARTICIPANTS),


def participant_row(wildcards):
    """The participants-sheet row of a participant, as a plain dict of strings."""
    return participants.loc[wildcards.participant].to_dict()


def trial_files(wildcards):
    """Raw trial files of a participant (relative to raw_root)."""
    row = participant_row(wildcards)
    return [str(Path(config["raw_root"]) / p) for p in row["trials"].split(";")]


def preprocessed_outputs():
    return expand(
        "results/preprocessed/{participant}/{name}",
        participant=PARTICIPANTS,
        name=["activations.parquet", "cycles.tsv", "qc.png", "report.json"],
    )


def simulation_keys():
    """'participant/scenario' of every simulation, in a fixed order (participants, then scenarios)."""
    return [f"{p}/{s}" for p in PARTICIPANTS for s in SCENARIOS.names]


def all_simulations():
    """Simulation tables of every participant x scenario, in the order of simulation_keys()."""
    return [f"results/simulations/{key}.parquet" for key in simulation_keys()]


def all_excitations():
    """Scenario excitation tables of every participant x scenario, in the order of simulation_keys()."""
    return [f"results/scenarios/{key}.parquet" for key in simulation_keys()]


def all_outputs():
    """Every final output of the study (the target of `rule all`)."""
    screening = expand(
        "results/screening/{name}",
        name=["screening.tsv", "summary.tsv", "representative.txt", "selection.md", "heatmap.png",
              "selected_cycles.tsv"],
    )
    return preprocessed_outputs() + screening + all_simulations() + expand(
        "results/outcomes/{name}",
        name=["outcomes.parquet", "outcomes.tsv", "mqi.tsv", "mqi_weight_sensitivity.tsv",
              "mqi_ranking_stability.tsv"],
    ) + paper_outputs() + notebook_outputs()
