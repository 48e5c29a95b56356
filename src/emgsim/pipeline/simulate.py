"""Stages 3-4, rule ``simulate``: every scenario (paper §2.4) simulated for one participant in one excitation
mode (EMG-driven forward dynamics, §2.3, §2.6)."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pandas as pd

from emgsim import MUSCLES
from emgsim.datafiles import write_parquet
from emgsim.errors import ConfigError
from emgsim.pipeline.common import participant_model, provenance_metadata
from emgsim.pipeline.runner import Named

#: Output names of rule simulate (its ``output:`` keys, one path per scenario) -> the keys of
#: :func:`simulate_step`'s ``outputs``.
SIMULATION_OUTPUTS: dict[str, str] = {
    "excitations": "excitations",
    "controls": "controls",
    "simulations": "simulation",
    "states": "states",
}


def selected_cycle(
    activations: pd.DataFrame, selected: pd.DataFrame, *, participant: str
) -> tuple[pd.DataFrame, dict]:
    """The participant's selected cycle (from screening) as a table starting at ``time_s = 0``.

    Returns the cycle's rows of ``activations`` and the selection row (``trial, cycle, initial_angle_deg``).
    """
    rows = selected[selected["participant_id"] == participant]
    if len(rows) != 1:
        raise ConfigError(
            f"screening/selected_cycles.tsv: expected one row for participant {participant!r}, "
            f"found {len(rows)}"
        )
    row = rows.iloc[0].to_dict()
    cycle = activations[(activations["trial"] == row["trial"]) & (activations["cycle"] == int(row["cycle"]))]
    if cycle.empty:
        raise ConfigError(
            f"participant {participant!r}: selected trial {row['trial']!r} cycle {row['cycle']} "
            "is not in the preprocessed activations"
        )
    return cycle.reset_index(drop=True), row


def mapped_excitations(
    excitations: pd.DataFrame,
    *,
    mode: str,
    calibration: Path | None,
    config: Mapping[str, Any],
    absent_muscles: tuple[str, ...],
) -> tuple[pd.DataFrame, dict[str, Any]]:
    """The scenario's envelopes (after its operators) mapped to excitations by the mode's mapping.

    ``paper``: the envelope is the excitation (the table is returned unchanged). ``calibrated``: the mapping
    of ``calibration`` (``results/calibration/{participant}/parameters.tsv``), u = f_A(g e(t - d)) on every
    recorded muscle; an unrecorded muscle by ``excitation_mapping.unrecorded_muscles`` (``zero``: passive
    only, as in paper mode; ``synergist:<m>``: ``m``'s envelope through the same mapping). Returns the table
    and the mapping as metadata.
    """
    if mode == "paper":
        return excitations, {"mode": "paper", "gains": {}, "shape_a": 0.0, "delay_s": 0.0}
    if mode != "calibrated" or calibration is None:
        raise ConfigError(f"excitation mode {mode!r}: expected 'paper', or 'calibrated' with a calibration")
    from emgsim.pipeline.calibrate import read_mapping
    from emgsim.study import calibration as cal
    from emgsim.study.excitation import apply_mapping

    mapping = read_mapping(calibration)
    spec = cal.spec_from_config(config.get("excitation_mapping"), muscles=MUSCLES, source="config.yaml")
    time_s = excitations["time_s"].to_numpy()
    envelopes = cal.driving_envelopes(
        {m: excitations[m].to_numpy() for m in MUSCLES}, spec=spec, absent_muscles=absent_muscles
    )
    try:
        mapped = apply_mapping(time_s, envelopes, mapping)
    except ValueError as err:
        raise ConfigError(f"{calibration}: {err}") from err
    out = excitations.copy()
    for m in MUSCLES:
        out[m] = mapped.get(m, 0.0 * time_s)
    meta = {
        "mode": "calibrated",
        "gains": {m: mapping.gain(m) for m in MUSCLES},
        "shape_a": mapping.shape_a,
        "delay_s": mapping.delay_s,
        "unrecorded_muscles": {m: spec.unrecorded_rule(m) for m in absent_muscles},
        "calibration": str(calibration),
    }
    return out, meta


def simulate_step(
    *,
    participant: str,
    config: Mapping[str, Any],
    mode: str = "paper",
    calibration: Path | None = None,
    activations: Path,
    selected_cycles: Path,
    scenarios_file: Path,
    model_file: Path,
    outputs: Mapping[str, Mapping[str, Path]],
) -> None:
    """Build and simulate scenarios for one participant (paper §2.4, §2.3, §2.6).

    For each scenario of ``outputs`` (scenario name -> the four paths), in order: apply its operators to the
    selected cycle's activations, write the excitations (parquet and OpenSim controls ``.sto``), simulate the
    elbow's forward dynamics from them, and write the simulation (parquet and OpenSim states ``.sto``).
    ``mode`` is the excitation mapping (:func:`mapped_excitations`), applied after the scenario operators so
    that "-20 % EMG" means what it means in the paper; ``calibration`` its parameters in calibrated mode.
    """
    from emgsim.biomech.simulate import (
        SimulationOptions,
        Simulator,
        muscle_model_metadata,
        solver_metadata,
        states_table,
    )
    from emgsim.biomech.sto import write_sto
    from emgsim.datafiles import read_parquet
    from emgsim.study.scenarios import apply_scenario, load_scenarios

    act, act_meta = read_parquet(activations)
    selected = pd.read_csv(selected_cycles, sep="\t", dtype={"participant_id": str, "trial": str})
    cycle, selection = selected_cycle(act, selected, participant=participant)
    scenarios = load_scenarios(scenarios_file, muscles=MUSCLES)
    overrides = dict(act_meta.get("model_overrides") or {})
    model = participant_model(model_file, overrides)
    absent = tuple(act_meta.get("absent_muscles", ()))
    # one simulator for the job: its CasADi graph and integrator are built once (the scenarios share the model
    # and the cycle's time grid); each run gets its own label for errors
    options = SimulationOptions.from_model(model, label=f"{participant} {mode} ({activations})")
    simulator = Simulator(model, options)
    for name, paths in outputs.items():
        scenario = scenarios[name]
        envelopes, scen_meta = apply_scenario(
            cycle[["time_s", "phase_pct", *MUSCLES]], scenario, muscles=MUSCLES, absent_muscles=absent
        )
        excitations, mapping_meta = mapped_excitations(
            envelopes, mode=mode, calibration=calibration, config=config, absent_muscles=absent
        )
        meta = provenance_metadata(
            config,
            participant_id=participant,
            scenario=name,
            family=scenario.family or "baseline",
            excitation_mode=mode,
            excitation_mapping=mapping_meta,
            trial=selection["trial"],
            cycle=int(selection["cycle"]),
            initial_angle_deg=float(selection["initial_angle_deg"]),
            initial_angle_source=str(selection.get("initial_angle_source", "recorded")),
            model_overrides=overrides,
            scenario_metadata=scen_meta,
        )
        write_parquet(excitations, paths["excitations"], metadata=meta)
        write_sto(
            paths["controls"],
            excitations[["time_s", *MUSCLES]],
            name=f"{participant}_{name}_{mode}_controls",
            in_degrees=False,
        )
        sim = simulator.run(
            time_s=excitations["time_s"].to_numpy(),
            excitation={m: excitations[m].to_numpy() for m in MUSCLES if m not in absent},
            initial_angle_deg=float(selection["initial_angle_deg"]),
            label=f"{participant} {name} {mode} ({activations})",
        )
        # the muscle model beyond the model file: tendon, damping, the excitation floor and how much of each
        # muscle's excitation it raised (absent muscles: all of it)
        muscle_model = {
            **muscle_model_metadata(model, tendon=options.tendon),
            "raised_to_min_excitation": sim.attrs["min_excitation"]["raised_fraction"],
        }
        write_parquet(
            sim,
            paths["simulation"],
            metadata={**meta, "muscle_model": muscle_model, "solver": solver_metadata(sim)},
        )
        write_sto(
            paths["states"],
            states_table(sim, model),
            name=f"{participant}_{name}_{mode}_states",
            in_degrees=True,
        )


def simulate(
    *, inputs: Named, outputs: Named, params: Named, wildcards: Named, config: Mapping[str, Any]
) -> None:
    """Rule ``simulate`` (one participant x mode): :func:`simulate_step`, then the runs' OpenSim files from
    the simulations it wrote (:func:`emgsim.pipeline.opensim.opensim_runs_step`)."""
    from emgsim.pipeline.opensim import RUN_FILES, opensim_runs_step

    paths = {
        name: {key: Path(getattr(outputs, kind)[i]) for kind, key in SIMULATION_OUTPUTS.items()}
        for i, name in enumerate(params.scenarios)
    }
    simulate_step(
        participant=wildcards.participant,
        config=config,
        mode=wildcards.mode,
        calibration=Path(inputs.calibration) if getattr(inputs, "calibration", None) else None,
        activations=Path(inputs.activations),
        selected_cycles=Path(inputs.selected),
        scenarios_file=Path(params.scenarios_file),
        model_file=Path(inputs.model),
        outputs=paths,
    )
    opensim_runs_step(
        participant=wildcards.participant,
        mode=wildcards.mode,
        model_file=Path(inputs.model),
        simulations={name: p["simulation"] for name, p in paths.items()},
        outputs={
            name: {kind: Path(getattr(outputs, f"opensim_{kind}")[i]) for kind in RUN_FILES}
            for i, name in enumerate(params.scenarios)
        },
    )
