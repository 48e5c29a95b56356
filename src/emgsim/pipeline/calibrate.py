"""Rule ``calibrate`` (one participant): the calibrated excitation mapping, fitted on calibration cycles and
judged on held-out cycles (:mod:`emgsim.study.calibration`).

Writes ``results/calibration/{participant}/``:

* ``parameters.tsv``: one row per fitted parameter (group gains, shape factor A, delay d) with its unit,
  bounds, the inverse-moment fit it started from and whether it ended on a bound; the mapping the
  ``calibrated`` simulations read back with :func:`read_mapping`.
* ``held_out.tsv``: per cycle (calibration cycles too, ``role`` says which), angle RMS (deg), Pearson r and
  peak-flexion error (deg) of the forward simulation at the study's integrator tolerances.
* ``report.json``: the spec used (groups, bounds, calibration cycles, the rule for unrecorded muscles), the
  held-out summary and the optimizer's status.
* ``held_out.png``: measured vs simulated angle on every cycle.

Wall and CPU time go to the log (they are not reproducible, so not in the data files).
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pandas as pd

from emgsim.datafiles import write_json, write_tsv
from emgsim.errors import ConfigError
from emgsim.pipeline.common import participant_model, provenance_metadata
from emgsim.pipeline.runner import Named

LOG = logging.getLogger(__name__)

#: Columns of ``parameters.tsv``.
PARAMETER_COLUMNS: tuple[str, ...] = (
    "parameter",
    "group",
    "muscles",
    "value",
    "unit",
    "initial_value",
    "lower_bound",
    "upper_bound",
    "at_bound",
)


def parameters_table(result: Any, spec: Any) -> pd.DataFrame:
    """``parameters.tsv`` of a :class:`~emgsim.study.calibration.CalibrationResult`."""

    def at_bound(value: float, bounds: tuple[float, float]) -> bool:
        span = bounds[1] - bounds[0]
        return bool(min(abs(value - bounds[0]), abs(value - bounds[1])) <= 1e-6 * span)

    rows = []
    for group, members in spec.groups:
        if group not in result.group_gains:
            continue
        g = float(result.group_gains[group])
        rows.append(
            {
                "parameter": "gain",
                "group": group,
                "muscles": ",".join(members),
                "value": g,
                "unit": "-",
                "initial_value": float(result.initial.group_gains.get(group, float("nan"))),
                "lower_bound": spec.gain_bounds[0],
                "upper_bound": spec.gain_bounds[1],
                "at_bound": at_bound(g, spec.gain_bounds),
            }
        )
    everyone = ",".join(m for _, members in spec.groups for m in members)
    for name, value, unit, initial, bounds in (
        ("shape_a", result.shape_a, "-", spec.initial_shape_a, spec.shape_bounds),
        ("delay_s", result.delay_s, "s", result.initial.delay_s, spec.delay_bounds_s),
    ):
        rows.append(
            {
                "parameter": name,
                "group": "*",
                "muscles": everyone,
                "value": float(value),
                "unit": unit,
                "initial_value": float(initial),
                "lower_bound": bounds[0],
                "upper_bound": bounds[1],
                "at_bound": at_bound(float(value), bounds),
            }
        )
    return pd.DataFrame(rows, columns=list(PARAMETER_COLUMNS))


def read_mapping(path: Path) -> Any:
    """The :class:`~emgsim.study.excitation.ExcitationMapping` of a ``parameters.tsv`` (rule ``calibrate``).

    Raises:
        ConfigError: a missing column, parameter or muscle list (names the file).
    """
    from emgsim.study.excitation import ExcitationMapping

    table = pd.read_csv(path, sep="\t", dtype={"parameter": str, "group": str, "muscles": str})
    missing = [c for c in ("parameter", "muscles", "value") if c not in table.columns]
    if missing:
        raise ConfigError(f"{path}: missing column(s) {missing}; expected {list(PARAMETER_COLUMNS)}")
    gains: dict[str, float] = {}
    for row in table[table["parameter"] == "gain"].itertuples(index=False):
        for m in str(row.muscles).split(","):
            gains[m] = float(row.value)
    scalars = {}
    for name in ("shape_a", "delay_s"):
        part = table[table["parameter"] == name]
        if len(part) != 1:
            raise ConfigError(f"{path}: expected one row with parameter {name!r}, found {len(part)}")
        scalars[name] = float(part["value"].iloc[0])
    try:
        return ExcitationMapping(gains=gains, shape_a=scalars["shape_a"], delay_s=scalars["delay_s"])
    except ValueError as err:
        raise ConfigError(f"{path}: {err}") from err


def calibrate_step(
    *,
    participant: str,
    config: Mapping[str, Any],
    activations: Path,
    model_file: Path,
    out_parameters: Path,
    out_held_out: Path,
    out_report: Path,
    out_figure: Path,
) -> None:
    """Calibrate one participant's excitation mapping and evaluate it on every cycle (module docstring).

    Raises:
        NoAngleError: the participant has no recorded angle (the workflow runs paper mode only for them and
            never schedules this step; called directly, the message says so).
    """
    from emgsim.datafiles import read_parquet
    from emgsim.report.calibration_figure import calibration_figure
    from emgsim.report.figures import save_figure
    from emgsim.study import calibration as cal

    act, meta = read_parquet(activations)
    overrides = dict(meta.get("model_overrides") or {})
    model = participant_model(model_file, overrides)
    spec = cal.spec_from_config(config.get("excitation_mapping"), muscles=model.muscles, source="config.yaml")
    absent = tuple(meta.get("absent_muscles", ()))
    cycles = cal.cycles_from_activations(act, muscles=model.muscles, source=str(activations))
    label = f"{participant} ({activations})"
    if cycles and cycles[0].angle_deg is None:
        raise cal.NoAngleError(
            f"{label}: no recorded elbow angle (participants sheet: angle_channel empty), so the excitation "
            "mapping cannot be calibrated; this participant runs in paper mode only"
        )
    result = cal.calibrate(model, cycles, spec=spec, absent_muscles=absent, label=label)
    LOG.info(
        "%s: calibrated in %.1f s wall, %.1f s CPU (%d simulations per calibration cycle)",
        participant,
        result.wall_time_s,
        result.cpu_time_s,
        result.n_simulations,
    )
    evaluations = cal.evaluate_cycles(
        model,
        cycles,
        result.mapping,
        spec=spec,
        absent_muscles=absent,
        calibration_keys=result.calibration_cycles,
        label=label,
    )
    table = cal.evaluation_table(evaluations)
    write_tsv(parameters_table(result, spec), out_parameters)
    write_tsv(table, out_held_out)
    unrecorded = {m: spec.unrecorded_rule(m) for m in absent}
    report = provenance_metadata(
        config,
        participant_id=participant,
        groups={g: list(ms) for g, ms in spec.groups},
        fit_shape=spec.fit_shape,
        calibration_cycles=[list(k) for k in result.calibration_cycles],
        held_out_cycles=[list(k) for k in result.held_out_cycles],
        absent_muscles=list(absent),
        model_overrides=overrides,
        unrecorded_muscles=unrecorded,
        calibration_rms_deg_at_fit_tolerance=result.calibration_rms_deg,
        held_out=cal.summarise(table, role="held_out"),
        calibration=cal.summarise(table, role="calibration"),
        optimizer_status=result.optimizer_status,
        optimizer_message=result.optimizer_message,
        n_simulations_per_cycle=result.n_simulations,
    )
    write_json(report, out_report)
    gains = ", ".join(f"g_{g} = {v:.4f}" for g, v in result.group_gains.items())
    held = cal.summarise(table, role="held_out")
    title = (
        f"{participant}: calibrated mapping ({gains}, A = {result.shape_a:.2f}, "
        f"d = {1000 * result.delay_s:.0f} ms)"
        f"; held-out median RMS {held['rms_deg_median']:.2f} deg, min r {held['r_min']:.3f}"
    )
    save_figure(calibration_figure(evaluations, title=title), out_figure, close=True)


def calibrate(
    *, inputs: Named, outputs: Named, params: Named, wildcards: Named, config: Mapping[str, Any]
) -> None:
    """Rule ``calibrate`` (one participant): :func:`calibrate_step`."""
    calibrate_step(
        participant=wildcards.participant,
        config=config,
        activations=Path(inputs.activations),
        model_file=Path(inputs.model),
        out_parameters=Path(outputs.parameters),
        out_held_out=Path(outputs.held_out),
        out_report=Path(outputs.report),
        out_figure=Path(outputs.figure),
    )
