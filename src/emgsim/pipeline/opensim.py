"""Rules ``opensim_model``, ``opensim_index`` and the export of rule ``simulate``: the study's model and runs
as OpenSim files.

``results/opensim/`` lets a reviewer re-run every simulation of the study in OpenSim 4.6 (GUI, ``opensim-cmd``
or Python) with nothing else:

* ``{participant}/model.osim``: the participant's model (the study's ``model.yaml`` with the participant's
  overrides, e.g. a hand-held load, as recorded by rule preprocess), exported by
  :func:`emgsim.biomech.osim_export.write_osim`; its coordinate's default value is the angle every run of the
  participant starts from.
* ``{mode}/{participant}/{scenario}_controls.sto``: the excitations that drove emgsim's simulation (the
  scenario's excitations raised to ``min_excitation``, :func:`emgsim.biomech.simulate.controls_table`), one
  column per muscle.
* ``{mode}/{participant}/{scenario}_states.sto``: emgsim's simulated states in OpenSim's own convention (SI
  units, ``inDegrees=no``, exactly the model's state variables,
  :func:`emgsim.biomech.simulate.opensim_states_table`); its first row is the initial state.
* ``runs.tsv``: one row per run (mode, participant, scenario, family, the three files) and ``README.md``.

``python -m emgsim.biomech.opensim_reference roundtrip --root results/opensim`` (``make opensim-check``)
re-simulates the runs in OpenSim from these files alone and compares the angles (docs/notes/opensim.md).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from emgsim.datafiles import write_text, write_tsv
from emgsim.errors import ConfigError
from emgsim.pipeline.common import participant_model
from emgsim.pipeline.runner import Named

#: The OpenSim files of a run (:func:`opensim_runs_step`) -> file-name suffix after the scenario name.
RUN_FILES: dict[str, str] = {"controls": "_controls.sto", "states": "_states.sto"}
#: The integrator accuracy the round trip uses (OpenSim RK-Merson; emgsim's CVODES runs at model.yaml's
#: rtol = atol = 1e-8).
ROUNDTRIP_ACCURACY = 1e-8


def _tendon(model: Any) -> str:
    return str(model.simulation["tendon"])


def check_representable(model: Any, *, where: str) -> None:
    """Raise a :class:`ConfigError` when OpenSim 4.6 would integrate ``model`` differently from emgsim."""
    from emgsim.biomech.osim_export import opensim_differences

    differences = opensim_differences(model, tendon=_tendon(model))
    if differences:
        raise ConfigError(
            f"{where}: the model is not exactly representable in OpenSim 4.6 ("
            + "; ".join(differences)
            + "): use simulation.tendon: rigid, or fiber_damping: 0 with min_excitation > 0 "
            "(docs/notes/opensim.md)"
        )


def opensim_model_step(
    *, participant: str, activations: Path, selected_cycle: Path, model_file: Path, out: Path
) -> None:
    """Write the participant's ``model.osim`` (module docstring)."""
    from emgsim.biomech.osim_export import write_osim
    from emgsim.datafiles import read_parquet

    _, meta = read_parquet(activations)
    model = participant_model(model_file, meta.get("model_overrides"))
    check_representable(model, where=str(model_file))
    row = pd.read_csv(selected_cycle, sep="\t", dtype={"participant_id": str, "trial": str})
    if len(row) != 1 or str(row["participant_id"].iloc[0]) != participant:
        raise ConfigError(f"{selected_cycle}: expected the one selected cycle of participant {participant!r}")
    floor = min(model.parameters[m].min_excitation for m in model.muscles)
    write_osim(
        model,
        out,
        initial_angle_deg=float(row["initial_angle_deg"].iloc[0]),
        default_activation=floor if floor > 0 else 0.05,
    )


def opensim_runs_step(
    *,
    participant: str,
    mode: str,
    model_file: Path,
    simulations: Mapping[str, Path],
    outputs: Mapping[str, Mapping[str, Path]],
) -> None:
    """Write every scenario's controls and states of one mode x participant (module docstring).

    ``simulations`` maps scenario to its simulation parquet; ``outputs`` maps scenario to
    ``{"controls", "states"}``.
    The model is rebuilt from each simulation's recorded ``model_overrides``; the tendon model and the
    excitation floor the simulation recorded must be the model file's (else the files would not match).
    """
    from emgsim.biomech.simulate import controls_table, muscle_model_metadata, opensim_states_table
    from emgsim.biomech.sto import write_sto
    from emgsim.datafiles import read_parquet

    for scenario, path in simulations.items():
        sim, meta = read_parquet(path)
        # built once per process for the same overrides (participant_model); the check is about 1 ms
        model = participant_model(model_file, meta.get("model_overrides"))
        check_representable(model, where=str(model_file))
        recorded = meta.get("muscle_model") or {}
        expected = muscle_model_metadata(model)
        for field in ("tendon", "min_excitation"):
            if recorded.get(field) != expected[field]:
                raise ConfigError(
                    f"{path}: simulated with {field} {recorded.get(field)!r}, but {model_file} gives "
                    f"{expected[field]!r} (re-run the simulation)"
                )
        stem = f"{participant}_{scenario}_{mode}"
        write_sto(
            outputs[scenario]["controls"],
            controls_table(sim, model),
            name=f"{stem}_controls",
            in_degrees=False,
        )
        write_sto(
            outputs[scenario]["states"],
            opensim_states_table(sim, model, tendon=_tendon(model)),
            name=f"{stem}_states",
            in_degrees=False,
        )


def runs_index(runs: Sequence[Mapping[str, str]]) -> pd.DataFrame:
    """``runs.tsv``: per run, mode, participant, scenario, family and files (relative to results/opensim)."""
    rows = []
    for r in runs:
        mode, participant, scenario = r["mode"], r["participant_id"], r["scenario"]
        rows.append(
            {
                "mode": mode,
                "participant_id": participant,
                "scenario": scenario,
                "family": r["family"],
                "model": f"{participant}/model.osim",
                "controls": f"{mode}/{participant}/{scenario}{RUN_FILES['controls']}",
                "states": f"{mode}/{participant}/{scenario}{RUN_FILES['states']}",
            }
        )
    return pd.DataFrame(
        rows, columns=["mode", "participant_id", "scenario", "family", "model", "controls", "states"]
    )


def forward_setup_xml(*, model: str, controls: str, states: str, final_time_s: float, results: str) -> str:
    """An OpenSim 4.6 ``ForwardTool`` setup (``opensim-cmd run-tool``): paths relative to the setup file."""
    return (
        '<?xml version="1.0" encoding="UTF-8" ?>\n'
        '<OpenSimDocument Version="40600">\n'
        '  <ForwardTool name="emgsim_forward">\n'
        f"    <model_file>{model}</model_file>\n"
        f"    <results_directory>{results}</results_directory>\n"
        "    <initial_time>0</initial_time>\n"
        f"    <final_time>{final_time_s!r}</final_time>\n"
        "    <solve_for_equilibrium_for_auxiliary_states>false</solve_for_equilibrium_for_auxiliary_states>\n"
        "    <maximum_number_of_integrator_steps>100000</maximum_number_of_integrator_steps>\n"
        f"    <integrator_error_tolerance>{ROUNDTRIP_ACCURACY!r}</integrator_error_tolerance>\n"
        '    <ControllerSet name="Controllers">\n'
        "      <objects>\n"
        "        <ControlSetController>\n"
        f"          <controls_file>{controls}</controls_file>\n"
        "        </ControlSetController>\n"
        "      </objects>\n"
        "    </ControllerSet>\n"
        f"    <states_file>{states}</states_file>\n"
        "  </ForwardTool>\n"
        "</OpenSimDocument>\n"
    )


def readme_text(
    model: Any, index: pd.DataFrame, *, example: Mapping[str, str], example_final_time_s: float
) -> str:
    """``results/opensim/README.md``: what the files are and how to load them (GUI, opensim-cmd, Python);
    ``example`` (mode, participant_id, scenario) is the run the instructions name."""
    tendon = _tendon(model)
    floors = sorted({model.parameters[m].min_excitation for m in model.muscles})
    damping = sorted({model.parameters[m].fiber_damping for m in model.muscles})
    rows = index[
        (index["mode"] == example["mode"])
        & (index["participant_id"] == example["participant_id"])
        & (index["scenario"] == example["scenario"])
    ]
    if len(rows) != 1:
        raise ConfigError(f"results/opensim README: example run {dict(example)} is not in the index")
    first = rows.iloc[0]
    setup = forward_setup_xml(
        model=first["model"],
        controls=first["controls"],
        states=first["states"],
        final_time_s=example_final_time_s,
        results="forward_results",
    )
    fibre = (
        "rigid tendon (`ignore_tendon_compliance`), fibre damping "
        + ", ".join(f"{d:g}" for d in damping)
        + " (OpenSim honours it with a rigid tendon)"
        if tendon == "rigid"
        else "compliant tendon (explicit mode), fibre damping " + ", ".join(f"{d:g}" for d in damping)
    )
    floor_text = ", ".join(f"{f:g}" for f in floors)
    return f"""# The study's simulations as OpenSim 4.6 files

Written by the workflow (rules `opensim_model`, `simulate`, `opensim_index`; docs/notes/opensim.md). Every
simulation of the study can be re-run in OpenSim 4.6 from this folder alone.

- `{{participant}}/model.osim`: the participant's elbow model, `DeGrooteFregly2016Muscle` muscles with
  {fibre}. A participant's hand-held load is merged into the forearm body. The coordinate's default value is
  the angle the participant's runs start from.
- `{{mode}}/{{participant}}/{{scenario}}_controls.sto`: the excitation of every muscle on the simulation grid,
  linear in between. This is what drove emgsim's simulation: the scenario's excitation raised to
  `min_excitation` = {floor_text} (the muscles' `min_control`; an unrecorded muscle sits at that floor).
- `{{mode}}/{{participant}}/{{scenario}}_states.sto`: emgsim's simulated states in OpenSim's convention (SI
  units, `inDegrees=no`, exactly the model's state variables). The first row is the initial state.
- `runs.tsv`: one row per run: mode, participant, scenario, family and its three files.

`{{mode}}` is `paper` (the normalised envelope is the excitation) or `calibrated` (the participant's fitted
mapping). The simulation tables are in `results/simulations/`; `results/scenarios/*.sto` hold the scenario's
excitations before the `min_excitation` floor, so drive OpenSim with the controls here.

## OpenSim GUI
File > Open Model: `{first["model"]}`. File > Load Motion: `{first["states"]}` (emgsim's motion).
Tools > Forward Dynamics: controls `{first["controls"]}`,
initial states `{first["states"]}`, the time range of the file,
"Solve for equilibrium for actuator states" off, integrator tolerance 1e-8; then compare its states with the
loaded motion.

## opensim-cmd
Save this as `results/opensim/forward_example.xml` (paths are relative to the setup file) and run
`opensim-cmd run-tool results/opensim/forward_example.xml`; OpenSim writes its states to
`results/opensim/forward_results/`. For another run, change the three file names and `final_time` (the last
time of the states file).

<!-- forward-setup -->
```xml
{setup}```
<!-- /forward-setup -->

## Python
```python
import opensim as osim
model = osim.Model("{first["model"]}")
model.addController(osim.PrescribedController("{first["controls"]}"))  # linear between samples
model.initSystem()
states = osim.TimeSeriesTable("{first["states"]}")
start = osim.State(osim.StatesTrajectory.createFromStatesTable(model, states).get(0))
manager = osim.Manager(model)
manager.setIntegratorAccuracy(1e-8)
manager.initialize(start)
end = manager.integrate(states.getIndependentColumn()[-1])
```

## The check
`make opensim-check` (`python -m emgsim.biomech.opensim_reference roundtrip --root results/opensim`) does the
above for every run and compares OpenSim's elbow angle with emgsim's: RMS difference at most 0.5 deg per run
(measured: `benchmarks/RESULTS.md`, "OpenSim round trip").
"""


def opensim_model(
    *, inputs: Named, outputs: Named, params: Named, wildcards: Named, config: Mapping[str, Any]
) -> None:
    """Rule ``opensim_model`` (one participant): :func:`opensim_model_step`."""
    opensim_model_step(
        participant=wildcards.participant,
        activations=Path(inputs.activations),
        selected_cycle=Path(inputs.selected),
        model_file=Path(inputs.model),
        out=Path(outputs.model),
    )


def opensim_index(
    *, inputs: Named, outputs: Named, params: Named, wildcards: Named, config: Mapping[str, Any]
) -> None:
    """Rule ``opensim_index``: ``runs.tsv`` and ``README.md`` of results/opensim/."""
    from emgsim.biomech.model import load_model
    from emgsim.biomech.sto import read_sto

    index = runs_index(list(params.runs))
    if index.empty:
        raise ConfigError("no simulation to export to OpenSim (no participant in any excitation mode)")
    model = load_model(Path(inputs.model))
    states = read_sto(Path(inputs.example_states))
    write_tsv(index, Path(outputs.index))
    final_time = float(states["time"].iloc[-1])
    write_text(
        readme_text(model, index, example=params.example, example_final_time_s=final_time),
        Path(outputs.readme),
    )
