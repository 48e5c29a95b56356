"""Checks of the pipeline against the synthetic cohort's hidden ground truth (tests and `make validate` only).

The study workflow never imports this module: the truth files stand in for what a real study cannot know.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from emgsim import MUSCLES
from emgsim.config import config_block
from emgsim.emg import preprocess as pp
from emgsim.emg import readers
from emgsim.emg.sheet import load_participants
from emgsim.study.excitation import ExcitationMapping
from emgsim.synth.cohort import TRUTH_DECIMATION


def read_truth_trial(truth_dir: Path, trial: str) -> pd.DataFrame:
    """The truth table of one trial: ``<trial>.csv.gz`` (digital twin) or ``<trial>.csv`` (negative
    control)."""
    gz = Path(truth_dir) / f"{trial}.csv.gz"
    return pd.read_csv(gz if gz.is_file() else Path(truth_dir) / f"{trial}.csv")


def true_mapping(truth_dir: Path) -> ExcitationMapping:
    """The twin's hidden mapping in the pipeline's units: gains on the max-normalised envelopes
    (``normalised_gains`` of ``truth/parameters.yaml``), shape factor and delay."""
    params = yaml.safe_load((Path(truth_dir) / "parameters.yaml").read_text())
    return ExcitationMapping(
        gains={m: float(g) for m, g in params["normalised_gains"].items()},
        shape_a=float(params["mapping"]["shape_a"]),
        delay_s=float(params["mapping"]["delay_s"]),
    )


def preprocess_cohort(config: Mapping, *, root: Path) -> dict[str, tuple]:
    """Read and preprocess every participant of ``config``'s sheet, in memory (no files written).

    Returns:
        participant id -> (recordings, :class:`~emgsim.emg.preprocess.ParticipantPreprocessing`).
    """
    sheet = load_participants(root / config["participants"], muscles=MUSCLES, root=root / config["raw_root"])
    results = {}
    for row in sheet.to_dict("records"):
        recs = readers.read_participant(
            row,
            root=root / config["raw_root"],
            muscles=MUSCLES,
            **readers.reader_options(config_block(config, "io")),
        )
        results[row["participant_id"]] = (
            recs,
            pp.preprocess_participant(
                recs,
                filters=pp.FilterSpec.from_config(config_block(config, "preprocess")),
                segmentation=pp.SegmentationSpec.from_config(config_block(config, "segmentation")),
                segmentation_source=row["segmentation"],
                dt_s=float(config["preprocess"]["resample_dt_s"]),
                muscles=MUSCLES,
            ),
        )
    return results


def envelope_recovery(results: Mapping[str, tuple], *, truth_root: Path) -> pd.DataFrame:
    """Pearson r between each recorded muscle's normalised envelope and its hidden drive.

    Args:
        results: participant id -> (recordings, :class:`~emgsim.emg.preprocess.ParticipantPreprocessing`).
        truth_root: folder holding ``<participant>/truth/<trial>.csv``.

    Returns:
        One row per participant and recorded muscle: ``participant_id, muscle, n_samples, pearson_r``,
        with the envelope taken at the truth file's samples (every
        :data:`~emgsim.synth.cohort.TRUTH_DECIMATION`-th raw sample) over all trials, rest segments included.
        Both signals are divided by their maximum across trials (the same normalisation); Pearson's r
        does not depend on it.
    """
    rows = []
    for pid, (_, result) in results.items():
        env: dict[str, list[np.ndarray]] = {}
        drive: dict[str, list[np.ndarray]] = {}
        for trial in result.trials:
            truth = read_truth_trial(Path(truth_root) / pid / "truth", trial.trial)
            for m, x in trial.normalised.items():
                sampled = x[::TRUTH_DECIMATION]
                n = min(len(sampled), len(truth))
                env.setdefault(m, []).append(sampled[:n])
                drive.setdefault(m, []).append(truth[f"drive_{m}"].to_numpy()[:n])
        for m in env:
            e, d = np.concatenate(env[m]), np.concatenate(drive[m])
            r = float(np.corrcoef(e / e.max(), d / d.max())[0, 1])
            rows.append({"participant_id": pid, "muscle": m, "n_samples": len(e), "pearson_r": round(r, 4)})
    return pd.DataFrame(rows)


#: Elbow flexors (one calibration group by default); the net flexor drive of the acceptance sums over them.
FLEXORS: tuple[str, ...] = ("BIClong", "BRA", "BRD")


def _net(cycles, mapping, members, spec, absent, quantity: str) -> float:
    """Sum over the cycles and samples of the net drive (``sum g e(t - d)``) or excitation of ``members``."""
    from emgsim.study import calibration as cal

    fun = cal.group_drive if quantity == "drive" else cal.group_excitation
    total = 0.0
    for c in cycles:
        env = cal.simulation_envelopes(c, spec=spec, absent_muscles=absent)
        total += float(np.sum(fun(c.time_s, env, mapping, members)))
    return total


def weakness_peak_ratios(
    model, cycle, mapping: ExcitationMapping, *, scenarios, spec, absent: tuple[str, ...]
) -> dict[str, float]:
    """Peak flexion of every weakness scenario over the healthy one, on ``cycle`` under ``mapping`` (the
    scenario operators act on the envelopes, the mapping after them, as in the workflow)."""
    from emgsim.biomech.simulate import SimulationOptions, simulate
    from emgsim.study import calibration as cal
    from emgsim.study.excitation import apply_mapping
    from emgsim.study.scenarios import apply_scenario

    table = pd.DataFrame({"time_s": cycle.time_s, "phase_pct": np.linspace(0.0, 100.0, cycle.time_s.size)})
    for m in MUSCLES:
        table[m] = cycle.envelopes[m]
    peaks = {}
    names = [scenarios.baseline.name] + [s.name for s in scenarios.family("weakness") if not s.is_baseline]
    for name in names:
        envelopes, _ = apply_scenario(table, scenarios[name], muscles=MUSCLES, absent_muscles=absent)
        env = cal.driving_envelopes(
            {m: envelopes[m].to_numpy() for m in MUSCLES}, spec=spec, absent_muscles=absent
        )
        sim = simulate(
            model,
            time_s=cycle.time_s,
            excitation=apply_mapping(cycle.time_s, env, mapping),
            initial_angle_deg=cycle.initial_angle_deg,
            options=SimulationOptions.from_model(model, label=f"{name} weakness ratio"),
        )
        peaks[name] = float(sim["angle_deg"].max())
    healthy = peaks.pop(scenarios.baseline.name)
    return {name: peak / healthy for name, peak in peaks.items()}


def true_weakness_peak_ratios(
    model, truth_dir: Path, trial: str, cycle: int, *, scenarios
) -> dict[str, float]:
    """The weakness peak-flexion ratios the twin itself would show on one of its cycles: the scenario
    operators act on the true mapped drive ``x(t) = g d(t - d_emd) = f_A^-1(u(t))`` (``u``: the solved
    excitations of ``<trial>.csv.gz``), then ``f_A`` with the true A gives the excitations, simulated from the
    cycle's true start angle over the cycle's window of ``cycles.tsv``: the ratios the true parameters give,
    without the preprocessing in between."""
    from emgsim.biomech.simulate import SimulationOptions, simulate
    from emgsim.study.excitation import inverse_shape_nonlinearity, shape_nonlinearity
    from emgsim.study.scenarios import apply_scenario

    truth = read_truth_trial(truth_dir, trial)
    cycles = pd.read_csv(Path(truth_dir) / "cycles.tsv", sep="\t", dtype={"trial": str})
    row = cycles[(cycles["trial"] == trial) & (cycles["cycle"] == cycle)].iloc[0]
    part = truth[(truth["time_s"] >= row["start_s"] - 1e-9) & (truth["time_s"] <= row["end_s"] + 1e-9)]
    shape_a = true_mapping(truth_dir).shape_a
    time_s = part["time_s"].to_numpy() - float(part["time_s"].iloc[0])
    table = pd.DataFrame({"time_s": time_s, "phase_pct": np.linspace(0.0, 100.0, time_s.size)})
    for m in MUSCLES:
        table[m] = inverse_shape_nonlinearity(part[f"excitation_{m}"].to_numpy(), shape_a)
    peaks = {}
    names = [scenarios.baseline.name] + [s.name for s in scenarios.family("weakness") if not s.is_baseline]
    for name in names:
        driven, _ = apply_scenario(table, scenarios[name], muscles=MUSCLES)
        sim = simulate(
            model,
            time_s=time_s,
            excitation={m: shape_nonlinearity(driven[m].to_numpy(), shape_a) for m in MUSCLES},
            initial_angle_deg=float(part["angle_deg"].iloc[0]),
            options=SimulationOptions.from_model(model, label=f"{truth_dir} {trial} {cycle} {name}"),
        )
        peaks[name] = float(sim["angle_deg"].max())
    healthy = peaks.pop(scenarios.baseline.name)
    return {name: peak / healthy for name, peak in peaks.items()}


def calibration_acceptance(
    model,
    activations: pd.DataFrame,
    *,
    truth_dir: Path,
    spec,
    scenarios,
    absent_muscles: tuple[str, ...] = (),
    participant_id: str = "",
) -> dict[str, float | int | str]:
    """Issue 13's acceptance figures of one twin participant: calibrate on the calibration cycles, then on the
    held-out cycles compare with the hidden truth (``truth_dir``).

    Returns (all on held-out cycles): ``held_out_rms_deg_median``, ``held_out_r_min``, the same RMS with the
    true mapping (``truth_rms_deg_median``), the ratios fitted/true of the net flexor drive
    (``sum g e(t - d)`` over the flexors), of the net flexor and triceps excitations, the delay error (ms),
    the weakness peak-flexion ratios of the calibrated mapping on the first held-out cycle's envelopes against
    those of the twin itself on that cycle (:func:`true_weakness_peak_ratios`; ``weakness_ratio_error_max``)
    and against the true mapping applied to the same envelopes (``weakness_ratio_error_vs_envelope_max``),
    the counts of cycles, the fitted and true parameters.
    """
    from emgsim.study import calibration as cal

    cycles = cal.cycles_from_activations(activations, muscles=model.muscles, source=participant_id)
    result = cal.calibrate(model, cycles, spec=spec, absent_muscles=absent_muscles, label=participant_id)
    held = [c for c in cycles if c.key in set(result.held_out_cycles)]
    truth = true_mapping(truth_dir)
    fitted = cal.summarise(
        cal.evaluation_table(
            cal.evaluate_cycles(model, held, result.mapping, spec=spec, absent_muscles=absent_muscles)
        )
    )
    true = cal.summarise(
        cal.evaluation_table(
            cal.evaluate_cycles(model, held, truth, spec=spec, absent_muscles=absent_muscles)
        )
    )

    def ratio(members: tuple[str, ...], quantity: str) -> float:
        want = _net(held, truth, members, spec, absent_muscles, quantity)
        return _net(held, result.mapping, members, spec, absent_muscles, quantity) / want

    fitted_w = weakness_peak_ratios(
        model, held[0], result.mapping, scenarios=scenarios, spec=spec, absent=absent_muscles
    )
    envelope_w = weakness_peak_ratios(
        model, held[0], truth, scenarios=scenarios, spec=spec, absent=absent_muscles
    )
    true_w = true_weakness_peak_ratios(model, truth_dir, held[0].trial, held[0].cycle, scenarios=scenarios)
    return {
        "participant_id": participant_id,
        "n_calibration_cycles": len(result.calibration_cycles),
        "n_held_out_cycles": len(held),
        "held_out_rms_deg_median": fitted["rms_deg_median"],
        "held_out_r_median": fitted["r_median"],
        "held_out_r_min": fitted["r_min"],
        "truth_rms_deg_median": true["rms_deg_median"],
        "flexor_drive_ratio": ratio(FLEXORS, "drive"),
        "flexor_excitation_ratio": ratio(FLEXORS, "excitation"),
        "triceps_excitation_ratio": ratio(("TRIlong",), "excitation"),
        "delay_error_ms": 1e3 * (result.delay_s - truth.delay_s),
        "weakness_ratio_error_max": max(abs(fitted_w[k] - true_w[k]) for k in true_w),
        "weakness_ratio_error_vs_envelope_max": max(abs(fitted_w[k] - envelope_w[k]) for k in true_w),
        **{f"weakness_ratio_{k}": v for k, v in fitted_w.items()},
        **{f"true_weakness_ratio_{k}": v for k, v in true_w.items()},
        **{f"gain_{g}": v for g, v in result.group_gains.items()},
        "shape_a": result.shape_a,
        "true_shape_a": truth.shape_a,
        "delay_s": result.delay_s,
        "true_delay_s": truth.delay_s,
        "calibration_wall_time_s": result.wall_time_s,
        "calibration_cpu_time_s": result.cpu_time_s,
    }


def cohort_acceptance(
    config: Mapping, *, root: Path, preprocessed: Mapping[str, tuple] | None = None, log=None
) -> pd.DataFrame:
    """:func:`calibration_acceptance` of every participant of ``config``'s sheet (truth in
    ``<raw>/<participant>/truth``), one row each, indexed by participant.

    Args:
        config: the study config (its sheet, scenarios, model and ``excitation_mapping``).
        root: the folder the config's paths are relative to (the repository).
        preprocessed: :func:`preprocess_cohort` of the same config, when already computed.
        log: called with each participant's row as it is done (e.g. ``print``), or ``None``.
    """
    from emgsim.biomech.model import load_model
    from emgsim.study import calibration as cal
    from emgsim.study.scenarios import load_scenarios

    model = load_model(Path(root) / config["model"])
    spec = cal.spec_from_config(config.get("excitation_mapping"), muscles=model.muscles)
    scenarios = load_scenarios(Path(root) / config["scenarios"], muscles=MUSCLES)
    results = preprocessed if preprocessed is not None else preprocess_cohort(config, root=Path(root))
    sheet = load_participants(
        Path(root) / config["participants"], muscles=MUSCLES, root=Path(root) / config["raw_root"]
    )
    rows = []
    for row in sheet.to_dict("records"):
        pid = row["participant_id"]
        first_trial = Path(row["trials"].split(";")[0])
        result = results[pid][1]
        rows.append(
            calibration_acceptance(
                model,
                result.activations,
                truth_dir=Path(root) / config["raw_root"] / first_trial.parent / "truth",
                spec=spec,
                scenarios=scenarios,
                absent_muscles=tuple(result.absent_muscles),
                participant_id=pid,
            )
        )
        if log is not None:
            log(rows[-1])
    return pd.DataFrame(rows).set_index("participant_id")
