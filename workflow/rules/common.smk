# Helpers shared by the rules: the participants sheet, wildcard constraints, input functions.
import functools
from pathlib import Path

from snakemake.exceptions import WorkflowError

from emgsim.biomech.model_config import read_model_config
from emgsim.config import (
    STUDY_REFERENCE_FILES,
    config_block,
    data_root,
    reference_file,
    study_relative,
)
from emgsim.report.provenance import config_input_files, relative_posix
from emgsim.study.scenarios import load_scenarios
from emgsim.study.screening import measurement_settings
from emgsim.pipeline.preprocess import participants_table
from emgsim.pipeline.runner import load_or_exit
import sys

# raw_root resolved (realpath): inside the project unless allow_external_data_root (emgsim.config.data_root).
DATA_ROOT = load_or_exit(data_root, config, source="config/config.yaml")

# load_participants validates the sheet against the bundled participants schema (plus semantic
# checks: muscle names, unique ids, existing files inside DATA_ROOT, symlinks followed) and reports the
# file, row and column of any problem.
participants = load_or_exit(
    participants_table, Path(config["participants"]), root=DATA_ROOT
)
PARTICIPANTS = list(participants["participant_id"])

# The published reference files the study reads (config reference_data, default the bundled copy): every rule
# that reads one declares it as an input, so editing one re-runs exactly its dependants. Named relative to the
# study folder when inside it (emgsim.config.study_relative), so a moved checkout re-runs nothing.
REFERENCE = {
    name: study_relative(load_or_exit(reference_file, config, name))
    for name in STUDY_REFERENCE_FILES
}

# config/model.yaml is checked now (schema and consistency, without building the model), so a mistake there
# is one line naming the file and the key before any job runs, not a failure of every simulation job.
load_or_exit(read_model_config, Path(config["model"]))


# Excitation modes (config excitation_mapping, emgsim.study.calibration): every participant x scenario is
# simulated in both; a participant without a goniometer cannot be calibrated and runs in paper mode only.
ACTIVE_MODE = config_block(config, "excitation_mapping")["mode"]
CALIBRATED = [
    p
    for p in PARTICIPANTS
    if isinstance(participants.loc[p, "angle_channel"], str)
    and participants.loc[p, "angle_channel"].strip()
]
for _p in PARTICIPANTS:
    if _p not in CALIBRATED:
        print(
            f"emgsim: participant {_p} has no angle channel (participants sheet): the excitation mapping "
            "cannot be calibrated, so it runs in paper mode only",
            file=sys.stderr,
        )


def calibration_settings():
    """The ``excitation_mapping`` settings a calibration depends on: all but the active ``mode`` (switching
    the active mode re-runs screening, not the calibrations or simulations)."""
    return {
        k: v
        for k, v in config_block(config, "excitation_mapping").items()
        if k != "mode"
    }


def mapping_settings(wildcards):
    """What a simulation job's excitations depend on beyond its inputs: the unrecorded-muscle rule, in
    calibrated mode (the fitted mapping itself is the input parameters.tsv)."""
    if wildcards.mode != "calibrated":
        return "paper mode: the envelope is the excitation"
    return config_block(config, "excitation_mapping")["unrecorded_muscles"]


def mode_participants(mode):
    """The participants simulated in ``mode`` (calibrated: those with a recorded angle)."""
    return list(PARTICIPANTS) if mode == "paper" else list(CALIBRATED)


#: The modes the study runs (paper first): calibrated only when someone can be calibrated.
MODES = [m for m in ("paper", "calibrated") if mode_participants(m)]
#: The mode the notebooks show: the active one, or paper when nobody could be calibrated.
SHOWN_MODE = ACTIVE_MODE if ACTIVE_MODE in MODES else "paper"


def active_mode_of(participant):
    """The mode whose healthy baseline screens ``participant``: the active mode, or paper without an angle."""
    return ACTIVE_MODE if participant in mode_participants(ACTIVE_MODE) else "paper"


# The screening settings the preprocess jobs measure with (the thresholds are applied by rule screening).
SCREENING_MEASUREMENTS = load_or_exit(measurement_settings, config["screening"])


# The scenarios (paper §2.4): healthy baseline + families x levels, validated by load_scenarios.
SCENARIOS = load_or_exit(load_scenarios, config["scenarios"])


def scenario_definitions():
    """The operators of every scenario, as plain data: a parameter of rule simulate, so that editing a
    scenario in config/scenarios.yaml re-runs the simulations (Snakemake's params trigger).
    """
    return {
        name: [op.to_config() for op in SCENARIOS[name].operators]
        for name in SCENARIOS.names
    }


wildcard_constraints:
    participant="|".join(PARTICIPANTS),
    mode="|".join(MODES),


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
        name=[
            "activations.parquet",
            "cycles.tsv",
            "qc.png",
            "report.json",
            "screening_metrics.tsv",
        ],
    )


def simulation_keys(mode):
    """'participant/scenario' of every simulation of ``mode``, in a fixed order (participants, then
    scenarios)."""
    return [f"{p}/{s}" for p in mode_participants(mode) for s in SCENARIOS.names]


def all_simulations(mode):
    """Simulation tables of every participant x scenario of ``mode``, in the order of simulation_keys()."""
    return [
        f"results/simulations/{mode}/{key}.parquet" for key in simulation_keys(mode)
    ]


def all_excitations(mode):
    """Scenario excitation tables of every participant x scenario of ``mode`` (simulation_keys() order)."""
    return [f"results/scenarios/{mode}/{key}.parquet" for key in simulation_keys(mode)]


def all_opensim_files():
    """The OpenSim files of every mode x participant x scenario: controls (.sto), simulated states (.sto)."""
    out = []
    for mode in MODES:
        keys = simulation_keys(mode)
        out += [f"results/scenarios/{mode}/{k}.sto" for k in keys]
        out += [f"results/simulations/{mode}/{k}_states.sto" for k in keys]
    return out


def calibration_outputs():
    """The calibration of every participant with a recorded angle (rule calibrate)."""
    return expand(
        "results/calibration/{participant}/{name}",
        participant=CALIBRATED,
        name=["parameters.tsv", "held_out.tsv", "report.json", "held_out.png"],
    )


def mode_inputs(wildcards):
    """Extra inputs of a simulation job: the participant's calibration in calibrated mode."""
    if wildcards.mode == "calibrated":
        return {
            "calibration": f"results/calibration/{wildcards.participant}/parameters.tsv"
        }
    return {}


def final_outputs():
    """Every final output of the study except the provenance manifest (which hashes all of these)."""
    screening = expand(
        "results/screening/{name}",
        name=[
            "screening.tsv",
            "summary.tsv",
            "representative.txt",
            "selection.md",
            "heatmap.png",
            "selected_cycles.tsv",
        ],
    )
    screening += expand(
        "results/screening/cycles/{participant}.tsv", participant=PARTICIPANTS
    )
    outcomes = expand(
        "results/outcomes/{mode}/{name}",
        mode=MODES,
        name=[
            "outcomes.parquet",
            "outcomes.tsv",
            "mqi.tsv",
            "mqi_weight_sensitivity.tsv",
            "mqi_ranking_stability.tsv",
        ],
    )
    return (
        preprocessed_outputs()
        + screening
        + calibration_outputs()
        + [f for mode in MODES for f in all_excitations(mode) + all_simulations(mode)]
        + all_opensim_files()
        + opensim_outputs()
        + outcomes
        + paper_outputs()
        + notebook_outputs()
    )


def all_outputs():
    """Every output of the study (the target of the `all` rule): the final outputs and their manifest."""
    return final_outputs() + ["results/provenance.json", "results/provenance.html"]


def raw_inputs():
    """Every raw trial file of every participant in the sheet (paths relative to the working directory)."""
    root = Path(config["raw_root"])
    return sorted(
        {str(root / p) for trials in participants["trials"] for p in trials.split(";")}
    )


@functools.cache
def _outputs_by_prefix():
    """Every output pattern of every rule, grouped by the text before its first wildcard: built on first use,
    when the DAG is built (input functions and parameters run then, once every rule is defined).
    """
    index = {}
    for r in workflow.rules:
        for o in r.output:
            index.setdefault(str(o).split("{", 1)[0], []).append((r, o))
    return tuple(index.items())


@functools.cache
def producing_rules(path):
    """The rules with an output pattern that matches ``path`` (Snakemake's matching); only the patterns whose
    constant prefix ``path`` starts with are tried."""
    makers = {}
    for prefix, outputs in _outputs_by_prefix():
        if path.startswith(prefix):
            for r, o in outputs:
                if r not in makers and o.match(path):
                    makers[r] = None
    return list(makers)


def static_rule_inputs():
    """Fixed-path input files of any rule, made by none (e.g. a model or reference table): path -> kind."""
    found = {}
    for r in workflow.rules:
        for item in r.input:
            if (
                callable(item)
                or not isinstance(item, str)
                or "{" in item
                or not Path(item).is_file()
            ):
                continue
            if not producing_rules(item):
                found.setdefault(
                    relative_posix(item, root=Path.cwd()), f"input of rule {r.name}"
                )
    return found


def provenance_inputs(wildcards=None):
    """Study inputs the manifest hashes: path -> kind (config file, file named by a config key, raw data,
    fixed input of a rule). Evaluated when the DAG is built, so rules included later are seen too.
    """
    kinds = {
        relative_posix(f, root=Path.cwd()): "config file" for f in workflow.configfiles
    }
    for path, kind in config_input_files(config, root=Path.cwd()).items():
        kinds.setdefault(path, kind)
    for path in raw_inputs():
        kinds.setdefault(relative_posix(path, root=Path.cwd()), "raw data")
    for path, kind in static_rule_inputs().items():
        kinds.setdefault(path, kind)
    return dict(sorted(kinds.items()))


def provenance_input_files(wildcards):
    """The paths of :func:`provenance_inputs` (input function of rule provenance)."""
    return list(provenance_inputs(wildcards))


def output_producers(wildcards):
    """Final output -> {"rule", "wildcards"}: the rule whose output pattern makes it (Snakemake's matching)."""
    producers = {}
    for path in final_outputs():
        makers = producing_rules(path)
        if len(makers) != 1:
            names = ", ".join(sorted(r.name for r in makers)) or "none"
            raise WorkflowError(
                f"{path}: expected exactly one rule to make it, found {names}"
            )
        wc = makers[0].get_wildcards(path)
        producers[path] = {
            "rule": makers[0].name,
            "wildcards": {k: str(v) for k, v in wc.items()},
        }
    return producers


# (screening stage)
def screening_preprocessed(name):
    """One preprocessed output of every participant (e.g. screening_metrics.tsv), in PARTICIPANTS order."""
    return expand(
        "results/preprocessed/{participant}/{name}", participant=PARTICIPANTS, name=name
    )


# (paper stage)
TABLES = ["table1", "table2", "table3", "table4", "table3_cohort", "table4_cohort"]


# (paper stage) the formats of the paper figures (config figure_formats; png always among them)
FIGURE_FORMATS = list(config["figure_formats"])


# (paper stage)
def figure_names():
    """figure01..figure13 and the cohort (mean ± SD) variants of the kinematics and moment figures."""
    return (
        [f"figure{n:02d}" for n in range(1, 14)]
        + [f"figure{n:02d}_cohort" for n in (3, 4, 6, 7, 8, 9, 11, 12)]
        + ["mqi_weight_sensitivity"]
    )


# (paper stage)
def paper_table_outputs():
    """The paper tables of one mode (csv, md, tex; the mode stays a wildcard); the csv of each is shown in
    the Snakemake report with its caption."""
    out = []
    for table in TABLES:
        # (`report(` must not start a line in a .smk file: Snakemake would read it as the report: keyword)
        shown = report(
            f"results/tables/{{mode}}/{table}.csv",
            caption=f"../report/{table}.rst",
            category="5. Paper tables",
            subcategory="{mode} mode",
            labels={"table": table, "mode": "{mode}"},
        )
        out.append(shown)
        out += [
            f"results/tables/{{mode}}/{table}.md",
            f"results/tables/{{mode}}/{table}.tex",
        ]
    return out


def paper_figure_outputs():
    """The paper figures of one mode (every FIGURE_FORMATS format; the mode stays a wildcard); the png of
    each is shown in the Snakemake report with its caption."""
    out = []
    for name in figure_names():
        # (`report(` must not start a line in a .smk file: Snakemake would read it as the report: keyword)
        shown = report(
            f"results/figures/{{mode}}/{name}.png",
            caption=f"../report/{name}.rst",
            category="4. Paper figures",
            subcategory="{mode} mode",
            labels={"figure": name, "mode": "{mode}"},
        )
        out.append(shown)
        out += [
            f"results/figures/{{mode}}/{name}.{fmt}"
            for fmt in FIGURE_FORMATS
            if fmt != "png"
        ]
    return out


def paper_outputs():
    return (
        expand(
            "results/tables/{mode}/{table}.{fmt}",
            mode=MODES,
            table=TABLES,
            fmt=["csv", "md", "tex"],
        )
        + expand("results/tables/{mode}/metadata.json", mode=MODES)
        + expand(
            "results/figures/{mode}/{name}.{fmt}",
            mode=MODES,
            name=figure_names(),
            fmt=FIGURE_FORMATS,
        )
        + [
            "results/paper/audit.md",
            "results/paper/comparison.md",
            "results/paper/comparison.tsv",
        ]
        + ["results/paper/rulegraph.dot"]
    )


# (notebooks stage)
#: The notebooks in notebooks/ (without .ipynb) that rule `notebooks` executes into results/notebooks/.
NOTEBOOKS = ["explore_results", "paper_audit"]


# (notebooks stage)
#: Longest run time of one notebook cell (s). Not a scientific parameter (it changes no result, only when a
#: hung kernel is given up), so it lives here rather than in config.yaml; a cell takes a few seconds.
NOTEBOOK_CELL_TIMEOUT_S = 600


# (notebooks stage)
def notebook_outputs():
    """The executed notebooks (targets of `rule all`)."""
    return expand("results/notebooks/{notebook}.ipynb", notebook=NOTEBOOKS)


# (notebooks stage)
def notebook_source(wildcards):
    """The source notebook in the repository (next to the Snakefile, so --directory runs find it), relative to
    the study folder when inside it (a moved checkout re-runs nothing)."""
    return study_relative(
        Path(workflow.main_snakefile).parent
        / "notebooks"
        / f"{wildcards.notebook}.ipynb"
    )


# (notebooks stage)
def notebook_data(wildcards):
    """The result files a notebook reads (rerun when one changes)."""
    mode = SHOWN_MODE
    common = ["results/screening/representative.txt"] + all_simulations(mode)
    if wildcards.notebook == "explore_results":
        return (
            common
            + all_excitations(mode)
            + [
                "results/screening/selected_cycles.tsv",
                f"results/outcomes/{mode}/outcomes.parquet",
                f"results/outcomes/{mode}/mqi.tsv",
            ]
        )
    return common + [
        f"results/outcomes/{mode}/mqi_weight_sensitivity.tsv",
        f"results/outcomes/{mode}/mqi_ranking_stability.tsv",
        REFERENCE["table3.csv"],
        REFERENCE["table4.csv"],
    ]


# (paper stage)
def workflow_files(wildcards):
    """The Snakefile and every file it includes (an input function: evaluated once all are included), as the
    rules name paths (:func:`emgsim.config.study_relative`)."""
    return [
        study_relative(f.get_path_or_uri(secret_free=False)) for f in workflow.included
    ]


# (simulate stage)
def simulation_outputs(kind):
    """Output patterns of a simulation job, one per scenario (mode and participant stay wildcards)."""
    pattern = {
        "excitations": "results/scenarios/{{mode}}/{{participant}}/{scenario}.parquet",
        "controls": "results/scenarios/{{mode}}/{{participant}}/{scenario}.sto",
        "simulation": "results/simulations/{{mode}}/{{participant}}/{scenario}.parquet",
        "states": "results/simulations/{{mode}}/{{participant}}/{scenario}_states.sto",
    }[kind]
    return expand(pattern, scenario=SCENARIOS.names)


# (opensim stage)
def opensim_runs_list():
    """Every simulation of the study as a row of results/opensim/runs.tsv: mode, participant, scenario and
    family (the baseline's family is 'baseline'), in the order of simulation_keys() per mode.
    """
    return [
        {
            "mode": mode,
            "participant_id": p,
            "scenario": s,
            "family": SCENARIOS[s].family or "baseline",
        }
        for mode in MODES
        for p in mode_participants(mode)
        for s in SCENARIOS.names
    ]


# (opensim stage)
def opensim_run_outputs(kind):
    """The OpenSim files of every run (rule simulate exports them; mode and participant stay wildcards), one
    file per scenario."""
    return expand(
        "results/opensim/{{mode}}/{{participant}}/{scenario}_{kind}.sto",
        scenario=SCENARIOS.names,
        kind=kind,
    )


# (opensim stage)
def opensim_outputs():
    """results/opensim/: each participant's model.osim, each run's controls and states, runs.tsv, README.md."""
    runs = opensim_runs_list()
    return (
        expand("results/opensim/{participant}/model.osim", participant=PARTICIPANTS)
        + [
            f"results/opensim/{r['mode']}/{r['participant_id']}/{r['scenario']}_{kind}.sto"
            for r in runs
            for kind in ("controls", "states")
        ]
        + ["results/opensim/runs.tsv", "results/opensim/README.md"]
    )


# (opensim stage)
def opensim_example_run():
    """The run README.md of results/opensim shows: the first of the mode the notebooks show."""
    return next(r for r in opensim_runs_list() if r["mode"] == SHOWN_MODE)


# (opensim stage)
def opensim_example_states():
    r = opensim_example_run()
    return (
        f"results/opensim/{r['mode']}/{r['participant_id']}/{r['scenario']}_states.sto"
    )
