"""Digital-twin synthetic cohort: recordings that are dynamically consistent with the project's own model.

The negative-control generator :mod:`emgsim.synth` draws the neural drive and the goniometer angle
independently, so the drive, simulated, does not produce the recorded motion. Here the motion *is* what the
model (``config/model.yaml``, engine of :func:`emgsim.biomech.simulate.simulate`) produces from hidden
excitations:

1. Per participant: a resting angle, a mean cycle duration and peak flexion (paper Table 3: 85 deg), the
   hidden true EMG-to-excitation mapping u = f_A(g e(t - d)) (:mod:`emgsim.study.excitation`; flexor-group
   gain, triceps gain, shape A, delay d) and the rest excitation: flexors at a fixed tonic level, the triceps
   level solved so that the static equilibrium lies at the resting angle
   (:func:`emgsim.biomech.tracking.rest_equilibrium`).
2. Per trial: rest, 8-9 cycles separated by pauses, rest (as :mod:`emgsim.synth`). Each cycle's target angle
   is a minimum-jerk flexion to the peak and return (Flash & Hogan 1985) with cycle-to-cycle variability.
3. Per cycle: the direct-collocation tracking problem (:func:`emgsim.biomech.tracking.solve_tracking`) on a
   window from ``window_margin_s`` before onset to as long after completion, starting and ending at the rest
   equilibrium; rest and pause segments hold the rest excitation. The triceps keeps a braking burst as an
   excitation floor around peak flexion (``excitation_floor`` in the config).
4. The whole trial's excitations (piecewise linear on the 5 ms grid) are replayed open loop through
   :func:`emgsim.biomech.simulate.simulate`; the replay must reproduce every cycle's collocation angle to
   ``replay_tolerance_deg`` RMS, else :class:`TwinGenerationError`. The goniometer records the *replayed*
   angle (interpolated to 2000 Hz by a cubic Hermite spline through the simulated angle and velocity) plus
   noise, so the data are exactly what the engine produces.
5. Neural drive from the excitations by the inverse mapping, drive_m(t) = f_A^-1(u_m(t + d)) / g_m, with the
   group gain chosen so that the group's largest drive over all trials is a drawn ``peak_drive`` fraction.
   Normalised envelopes e_m (the pipeline divides each by its maximum across trials) mapped with gains
   g_m max(drive_m) give back u; the net flexor drive sum_flexors g_m drive_m(t) = sum f_A^-1(u_m(t + d)) is
   invariant to that normalisation. The drive modulates the raw EMG exactly as in :mod:`emgsim.synth`
   (carrier, noise, mains, drift, artefacts, crosstalk, dropouts; same file formats and writers).

Ground truth goes to ``<participant>/truth/``: ``trialNN.csv.gz`` (gzip-compressed CSV, 200 Hz = the
excitation grid: drive and excitation of all four muscles, replayed clean angle, target angle),
``cycles.tsv`` (cycle boundaries, solve windows, tracking and replay errors) and ``parameters.yaml`` (the
true mapping and rest state).

Determinism: seeded; byte-identical on the same machine and software stack. Elsewhere IPOPT (MUMPS, BLAS,
compiler of the JIT code) may take other rounding paths: expect excitations to agree to about 1e-7 and the
angle to about 1e-5 deg (the IPOPT tolerance 1e-8 on a well-conditioned problem), not bit for bit; the
seeded EMG noise is unaffected but multiplies the drive, so written EMG values may differ in the last digit.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import jsonschema
import numpy as np
import pandas as pd
import yaml
from scipy.interpolate import CubicHermiteSpline
from scipy.optimize import brentq

from emgsim import EXTENSORS, FLEXORS, MUSCLES
from emgsim.biomech.model import ElbowModel, load_model
from emgsim.biomech.simulate import SimulationOptions, simulate
from emgsim.biomech.tracking import (
    RestEquilibrium,
    TrackingSolution,
    check_replay,
    rest_equilibrium,
    solve_tracking,
    tracking_options_from_config,
)
from emgsim.errors import ConfigError, EmgsimError
from emgsim.resources import schema_path
from emgsim.study.excitation import ExcitationMapping, inverse_shape_nonlinearity
from emgsim.synth.cohort import (
    TRUTH_DECIMATION,
    ParticipantSynthSpec,
    SynthTrial,
    _dropouts,
    participant_specs,
    recorded_emg,
    sheet_row,
    write_trial_file,
)
from emgsim.yamlio import load_bundled, read_yaml

#: JSON schema of ``config/twin.yaml`` (package data).
SCHEMA_PATH = schema_path("twin")
#: Muscle groups with one gain each (per-muscle spread optional).
GROUPS: dict[str, tuple[str, ...]] = {"flexors": FLEXORS, "triceps": EXTENSORS}


class TwinGenerationError(EmgsimError, RuntimeError):
    """The digital-twin cohort cannot be generated as configured (names the participant, trial or cycle)."""


class TwinConfigError(ConfigError):
    """``config/twin.yaml`` is invalid (names the file and the field)."""


def load_config(path: Path | str) -> dict[str, Any]:
    """Read and validate the twin config against ``emgsim/schemas/twin.schema.yaml``.

    Raises:
        TwinConfigError: unreadable file, schema violation (names the field) or inconsistent values.
    """
    path = Path(path)
    cfg = read_yaml(path, what="twin config", error=TwinConfigError)
    validate_config(cfg, source=str(path))
    return cfg


def validate_config(cfg: Any, *, source: str = "<twin config>") -> None:
    """Schema and consistency checks of a twin config mapping (raises :class:`TwinConfigError`)."""
    schema = load_bundled(SCHEMA_PATH.read_text(encoding="utf-8"))
    validator = jsonschema.Draft202012Validator(schema)
    errors = sorted(validator.iter_errors(cfg), key=lambda e: list(e.absolute_path))
    if errors:
        e = errors[0]
        where = ".".join(str(p) for p in e.absolute_path) or "(top level)"
        raise TwinConfigError(f"{source}: field {where}: {e.message}")
    decimation = cfg["excitation_dt_s"] * cfg["sampling_rate_hz"]
    if abs(decimation - round(decimation)) > 1e-9 or round(decimation) != TRUTH_DECIMATION:
        raise TwinConfigError(
            f"{source}: excitation_dt_s x sampling_rate_hz must be {TRUTH_DECIMATION} (the truth files hold "
            f"every {TRUTH_DECIMATION}th raw sample = the excitation grid), got {decimation:g}"
        )
    if cfg["movement"]["pause_s"][0] < 2 * cfg["tracking"]["window_margin_s"]:
        raise TwinConfigError(
            f"{source}: field movement.pause_s: the shortest pause must be at least twice "
            "tracking.window_margin_s (neighbouring solve windows must not overlap)"
        )
    if cfg["movement"]["rest_s"] < cfg["tracking"]["window_margin_s"]:
        raise TwinConfigError(f"{source}: field movement.rest_s: shorter than tracking.window_margin_s")


# --------------------------------------------------------------------------------------------------------
# Target motion and excitation floor
# --------------------------------------------------------------------------------------------------------
def minimum_jerk(s: np.ndarray) -> np.ndarray:
    """Minimum-jerk position profile 10 s^3 - 15 s^4 + 6 s^5 on [0, 1] (clipped outside)."""
    s = np.clip(np.asarray(s, dtype=float), 0.0, 1.0)
    return s**3 * (10.0 - 15.0 * s + 6.0 * s**2)


def target_angle_deg(
    time_from_onset_s: np.ndarray, *, rest_deg: float, peak_deg: float, duration_s: float, peak_phase: float
) -> np.ndarray:
    """Target elbow angle of one cycle: minimum-jerk flexion to ``peak_deg`` at ``peak_phase``, then return
    to ``rest_deg`` at ``duration_s``; ``rest_deg`` before onset and after completion."""
    phase = np.asarray(time_from_onset_s, dtype=float) / duration_s
    up = minimum_jerk(phase / peak_phase)
    down = 1.0 - minimum_jerk((phase - peak_phase) / (1.0 - peak_phase))
    return rest_deg + (peak_deg - rest_deg) * np.where(phase <= peak_phase, up, down)


def triceps_floor(
    time_from_onset_s: np.ndarray, *, duration_s: float, peak_phase: float, floor_cfg: Mapping[str, float]
) -> np.ndarray:
    """Triceps excitation floor: ``min`` plus the braking burst (raised cosine) around peak flexion."""
    phase = np.asarray(time_from_onset_s, dtype=float) / duration_s
    z = (phase - peak_phase - floor_cfg["triceps_burst_centre_offset_phase"]) / floor_cfg[
        "triceps_burst_width_phase"
    ]
    burst = np.where(np.abs(z) < 0.5, 0.5 * (1.0 + np.cos(2.0 * np.pi * z)), 0.0)
    return floor_cfg["min"] + floor_cfg["triceps_burst_amplitude"] * burst


# --------------------------------------------------------------------------------------------------------
# Participant, trial and cycle plans
# --------------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ParticipantTwin:
    """Hidden per-participant values (before the gains, which need the solved excitations)."""

    duration_s: float
    peak_deg: float
    rest: RestEquilibrium
    shape_a: float
    delay_s: float
    peak_drive: dict[str, float]  # group -> largest drive over all trials (fraction of maximal drive)
    gain_spread: dict[str, float]  # muscle -> multiplicative spread of its gain within the group
    emg_gain_mv: dict[str, float]


@dataclass(frozen=True)
class CyclePlan:
    """One cycle on the excitation grid: onset/completion sample indices and its target."""

    cycle: int
    onset: int
    end: int
    duration_s: float
    peak_deg: float
    peak_phase: float


def model_floor(model: ElbowModel, muscle: str) -> float:
    """The model's ``min_excitation`` of ``muscle``: no excitation of the twin lies below it (the engine that
    replays the twin drives every muscle with at least this)."""
    return float(model.parameters[muscle].min_excitation)


def solve_rest(model: ElbowModel, *, rest_angle_deg: float, cfg: Mapping[str, Any]) -> RestEquilibrium:
    """Rest equilibrium at ``rest_angle_deg``: flexors at their tonic level, triceps level solved for (both at
    least the model's ``min_excitation``)."""
    flex = float(cfg["rest_excitation"]["flexors"])
    lo, hi = cfg["rest_excitation"]["triceps_search"]
    lo = max(float(lo), max(model_floor(model, m) for m in EXTENSORS))

    def excitation(tri: float) -> dict[str, float]:
        return {m: (tri if m in EXTENSORS else max(flex, model_floor(model, m))) for m in model.muscles}

    def miss(tri: float) -> float:
        return rest_equilibrium(model, excitation(tri)).angle_deg - rest_angle_deg

    m_lo, m_hi = miss(lo), miss(hi)
    if not (m_lo > 0.0 > m_hi):
        raise TwinGenerationError(
            f"rest_excitation.triceps_search [{lo}, {hi}]: no triceps tonic level gives a resting angle of "
            f"{rest_angle_deg:.2f} deg (resting angles {m_lo + rest_angle_deg:.2f} .. "
            f"{m_hi + rest_angle_deg:.2f} deg)"
        )
    tri = brentq(miss, lo, hi, xtol=1e-13, rtol=1e-13)
    return rest_equilibrium(model, excitation(tri))


def participant_twin(
    rng: np.random.Generator, model: ElbowModel, cfg: Mapping[str, Any], spec: ParticipantSynthSpec
) -> ParticipantTwin:
    """Draw one participant's hidden values."""
    mv, pv, tm = cfg["movement"], cfg["participant_variability"], cfg["true_mapping"]
    duration = mv["cycle_duration_s"] + pv["duration_sd_s"] * rng.standard_normal()
    peak = mv["peak_angle_deg"] + pv["peak_sd_deg"] * rng.standard_normal()
    rest_angle = mv["rest_angle_deg"] + pv["rest_sd_deg"] * rng.standard_normal()
    emg_gain = {
        m: cfg["emg"]["gain_mv"][m] * float(np.exp(pv["gain_log_sd"] * rng.standard_normal()))
        for m in MUSCLES
    }
    shape_a = float(rng.uniform(*tm["shape_a"]))
    # on the excitation grid, so that the delayed drive maps back onto the grid samples exactly
    h = float(cfg["excitation_dt_s"])
    delay = float(np.round(rng.uniform(*tm["delay_s"]) / h) * h)
    peak_drive = {g: float(rng.uniform(*tm["peak_drive"])) for g in GROUPS}
    spread = {m: float(np.exp(tm["gain_spread_log_sd"] * rng.standard_normal())) for m in MUSCLES}
    try:
        rest = solve_rest(model, rest_angle_deg=rest_angle, cfg=cfg)
    except TwinGenerationError as exc:
        raise TwinGenerationError(f"{spec.participant_id}: {exc}") from exc
    return ParticipantTwin(float(duration), float(peak), rest, shape_a, delay, peak_drive, spread, emg_gain)


def plan_trial(
    rng: np.random.Generator, twin: ParticipantTwin, cfg: Mapping[str, Any]
) -> tuple[int, list[CyclePlan]]:
    """Cycle timings of one trial on the excitation grid; returns (number of grid samples, cycles)."""
    h = float(cfg["excitation_dt_s"])
    mv, cv = cfg["movement"], cfg["cycle_variability"]
    lo, hi = cfg["cycles_per_trial"]
    n_cycles = int(rng.integers(lo, hi + 1))
    k = int(round(mv["rest_s"] / h))
    cycles = []
    for c in range(n_cycles):
        duration = twin.duration_s * (1.0 + cv["duration_cv"] * rng.standard_normal())
        duration = float(np.clip(duration, *mv["cycle_duration_range_s"]))
        peak = twin.peak_deg * (1.0 + cv["peak_cv"] * rng.standard_normal())
        peak_phase = mv["peak_phase"] + cv["peak_phase_sd"] * rng.standard_normal()
        n = int(round(duration / h))
        cycles.append(CyclePlan(c + 1, k, k + n, n * h, float(peak), float(peak_phase)))
        k += n
        if c < n_cycles - 1:
            k += int(round(rng.uniform(*mv["pause_s"]) / h))
    return k + int(round(mv["rest_s"] / h)) + 1, cycles


# --------------------------------------------------------------------------------------------------------
# Solving, replaying, mapping
# --------------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class SolvedTrial:
    """Excitations and replayed motion of one trial on the excitation grid."""

    time_s: np.ndarray
    excitation: np.ndarray  # (muscles, samples)
    target_deg: np.ndarray
    replay: pd.DataFrame  # emgsim.biomech.simulate output of the whole trial
    cycles: pd.DataFrame  # per-cycle boundaries and metrics
    solve_times_s: list[float]


def _window(plan: CyclePlan, margin: int) -> slice:
    return slice(plan.onset - margin, plan.end + margin + 1)


def solve_trial(
    model: ElbowModel,
    *,
    twin: ParticipantTwin,
    n_samples: int,
    cycles: list[CyclePlan],
    time_s: np.ndarray,
    cfg: Mapping[str, Any],
    label: str,
) -> SolvedTrial:
    """Track every cycle of one trial, replay the whole trial open loop and check the replay per cycle.

    Raises:
        TrackingError: a cycle's IPOPT solve failed (names ``label`` and the cycle).
        ReplayError: the replay misses a cycle's collocation angle by ``replay_tolerance_deg`` or more.
    """
    tcfg = cfg["tracking"]
    h = float(cfg["excitation_dt_s"])
    margin = int(round(tcfg["window_margin_s"] / h))
    rest = twin.rest
    u = np.tile(rest.excitation[:, None], (1, n_samples))
    target = np.full(n_samples, rest.angle_deg)
    solutions: list[tuple[CyclePlan, slice, TrackingSolution]] = []
    solve_times = []
    for plan in cycles:
        win = _window(plan, margin)
        t_win = time_s[win]
        rel = t_win - time_s[plan.onset]
        target_win = target_angle_deg(
            rel,
            rest_deg=rest.angle_deg,
            peak_deg=plan.peak_deg,
            duration_s=plan.duration_s,
            peak_phase=plan.peak_phase,
        )
        u_min = float(cfg["excitation_floor"]["min"])
        floor: dict[str, float | np.ndarray] = {m: max(u_min, model_floor(model, m)) for m in model.muscles}
        for m in EXTENSORS:
            floor[m] = np.maximum(
                triceps_floor(
                    rel,
                    duration_s=plan.duration_s,
                    peak_phase=plan.peak_phase,
                    floor_cfg=cfg["excitation_floor"],
                ),
                model_floor(model, m),
            )
        options = tracking_options_from_config(tcfg, label=f"{label} cycle {plan.cycle}")
        sol = solve_tracking(
            model,
            time_s=t_win,
            target_angle_deg=target_win,
            rest=rest,
            excitation_floor=floor,
            options=options,
        )
        solve_times.append(sol.solve_time_s)
        u[:, win] = np.clip(sol.excitation, 0.0, 1.0)
        target[win] = target_win
        solutions.append((plan, win, sol))
    sim_options = SimulationOptions.from_model(
        model, integrator=str(tcfg.get("replay_integrator", "cvodes")), label=label
    )
    replay = simulate(
        model,
        time_s=time_s,
        excitation={m: u[i] for i, m in enumerate(model.muscles)},
        initial_angle_deg=rest.angle_deg,
        options=sim_options,
    )
    angle = replay["angle_deg"].to_numpy()
    rows = []
    for plan, win, sol in solutions:
        rms = check_replay(
            sol.angle_deg,
            angle[win],
            tolerance_deg=float(tcfg["replay_tolerance_deg"]),
            label=f"{label} cycle {plan.cycle}",
        )
        inside = slice(plan.onset, plan.end + 1)
        rows.append(
            {
                "cycle": plan.cycle,
                "start_s": time_s[plan.onset],
                "end_s": time_s[plan.end],
                "peak_s": time_s[plan.onset] + plan.peak_phase * plan.duration_s,
                "window_start_s": time_s[win.start],
                "window_end_s": time_s[win.stop - 1],
                "target_peak_deg": plan.peak_deg,
                "peak_angle_deg": float(angle[inside].max()),
                "tracking_rms_deg": float(np.sqrt(np.mean((angle[win] - target[win]) ** 2))),
                "replay_rms_deg": rms,
                "ipopt_iterations": sol.iterations,
            }
        )
    return SolvedTrial(time_s, u, target, replay, pd.DataFrame(rows), solve_times)


def true_gains(
    twin: ParticipantTwin, trials: list[SolvedTrial], muscles: tuple[str, ...]
) -> dict[str, float]:
    """Gains g_m: per group, the largest f_A^-1(u) over all trials and group muscles divided by the drawn
    ``peak_drive``, times each muscle's spread factor.

    Raises:
        TwinGenerationError: a gain leaves the calibration bounds [0.005, 1] or a drive exceeds 1.
    """
    idx = {m: i for i, m in enumerate(muscles)}
    gains: dict[str, float] = {}
    for group, members in GROUPS.items():
        x_peak = max(
            float(np.max(inverse_shape_nonlinearity(tr.excitation[idx[m]], twin.shape_a)))
            / twin.gain_spread[m]
            for tr in trials
            for m in members
        )
        g_group = x_peak / twin.peak_drive[group]
        for m in members:
            gains[m] = g_group * twin.gain_spread[m]
    for m, g in gains.items():
        if not 0.005 <= g <= 1.0:
            raise TwinGenerationError(
                f"true gain of {m} = {g:.4g} lies outside the calibration bounds [0.005, 1] "
                "(true_mapping.peak_drive or excitation levels in config/twin.yaml)"
            )
    return gains


def drive_from_excitations(
    raw_time_s: np.ndarray,
    grid_time_s: np.ndarray,
    excitation: np.ndarray,
    mapping: ExcitationMapping,
    muscles: tuple[str, ...],
) -> dict[str, np.ndarray]:
    """drive_m(t) = f_A^-1(u_m(t + d)) / g_m on the raw time base (u linear between grid samples, held at the
    last sample beyond the end)."""
    out = {}
    for i, m in enumerate(muscles):
        u = np.interp(raw_time_s + mapping.delay_s, grid_time_s, excitation[i])
        out[m] = np.asarray(inverse_shape_nonlinearity(u, mapping.shape_a), dtype=float) / mapping.gain(m)
    return out


def _emg_trial(
    rng: np.random.Generator,
    *,
    raw_t: np.ndarray,
    drive: Mapping[str, np.ndarray],
    angle_clean_deg: np.ndarray,
    cycles: pd.DataFrame,
    twin: ParticipantTwin,
    spec: ParticipantSynthSpec,
    cfg: Mapping[str, Any],
) -> SynthTrial:
    """Raw EMG and goniometer of one trial from the drive and the replayed angle (as :func:`synth_trial`)."""
    n = raw_t.size
    emg = recorded_emg(
        rng,
        time_s=raw_t,
        drive=drive,
        gains_mv=twin.emg_gain_mv,
        recorded=spec.recorded,
        reversals_s=cycles["peak_s"].tolist() + cycles["end_s"].tolist(),
        cfg=cfg,
    )
    goniometer = angle_clean_deg + cfg["goniometer"]["noise_deg"] * rng.standard_normal(n)
    cyc = cycles[["cycle", "start_s", "end_s", "peak_s"]].copy()
    return SynthTrial(
        time_s=raw_t,
        emg_mv=emg,
        angle_deg=goniometer,
        drive=dict(drive),
        angle_clean_deg=angle_clean_deg,
        cycles=cyc,
    )


def _write_truth(path: Path, solved: SolvedTrial, drive_grid: Mapping[str, np.ndarray]) -> None:
    """Truth table on the excitation grid (every TRUTH_DECIMATION-th raw sample)."""
    table = pd.DataFrame(
        {
            "time_s": solved.time_s,
            **{f"drive_{m}": drive_grid[m] for m in MUSCLES},
            **{f"excitation_{m}": solved.excitation[i] for i, m in enumerate(MUSCLES)},
            "angle_deg": solved.replay["angle_deg"].to_numpy(),
            "target_angle_deg": solved.target_deg,
        }
    )
    # gzip without a time stamp: compressed (the cohort stays under 30 MB) and byte-reproducible
    table.to_csv(path, index=False, float_format="%.7g", compression={"method": "gzip", "mtime": 0})


def _parameters(
    spec: ParticipantSynthSpec,
    twin: ParticipantTwin,
    mapping: ExcitationMapping,
    drive_max: Mapping[str, float],
) -> dict[str, Any]:
    return {
        "participant_id": spec.participant_id,
        "mapping": {
            "gains": {m: float(mapping.gain(m)) for m in MUSCLES},
            "shape_a": float(mapping.shape_a),
            "delay_s": float(mapping.delay_s),
        },
        "note": (
            "u = f_A(g e(t - d)) with e the drive (fraction of maximal drive). The pipeline normalises "
            "each envelope to its maximum across trials, e_norm ~ drive / drive_max, so the gains it can "
            "recover are normalised_gains = g * drive_max; sum over flexors of g * drive is "
            "normalisation-invariant."
        ),
        "drive_max": {m: float(drive_max[m]) for m in MUSCLES},
        "normalised_gains": {m: float(mapping.gain(m) * drive_max[m]) for m in MUSCLES},
        "peak_drive": {g: float(v) for g, v in twin.peak_drive.items()},
        "rest": {
            "angle_deg": float(twin.rest.angle_deg),
            "excitation": {m: float(twin.rest.excitation[i]) for i, m in enumerate(MUSCLES)},
        },
        "movement": {"cycle_duration_s": float(twin.duration_s), "peak_angle_deg": float(twin.peak_deg)},
        "emg_gain_mv": {m: float(twin.emg_gain_mv[m]) for m in MUSCLES},
    }


def write_cohort(
    cfg: Mapping[str, Any],
    out_dir: Path,
    *,
    repo_root: Path,
    log: Any = None,
    model: ElbowModel | None = None,
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Generate the digital-twin cohort into ``out_dir`` (seeded; byte-identical on one machine).

    Writes ``<id>/trialNN.<ext>`` and ``<id>/truth/`` per participant and ``participants.tsv``.

    Args:
        cfg: the validated twin config (:func:`load_config`).
        out_dir: output folder (created).
        repo_root: the sheet's trial paths are relative to it, and so is ``cfg["model"]`` when relative.
        log: optional callable taking a progress line (e.g. ``print``).
        model: the model the twins move (default ``cfg["model"]``), e.g. one holding a hand load
            (:func:`emgsim.biomech.model.with_hand_load`) for a loaded recording.

    Returns:
        (participants sheet, per-cycle report with solve times: the report is not written, solve times are
        machine-dependent).
    """
    validate_config(dict(cfg))
    model = load_model(Path(repo_root) / cfg["model"]) if model is None else model
    if tuple(model.muscles) != MUSCLES:
        raise TwinGenerationError(f"{cfg['model']}: the model muscles must be {MUSCLES} in this order")
    fs = float(cfg["sampling_rate_hz"])
    decim = TRUTH_DECIMATION
    out_dir = Path(out_dir)
    rows, report = [], []
    for index, spec in enumerate(participant_specs(cfg)):
        rng_plan = np.random.default_rng([int(cfg["seed"]), index, 0])
        rng_emg = np.random.default_rng([int(cfg["seed"]), index, 1])
        twin = participant_twin(rng_plan, model, cfg, spec)
        solved: list[SolvedTrial] = []
        for k in range(spec.n_trials):
            label = f"{spec.participant_id} trial{k + 1:02d}"
            n_grid, cycles = plan_trial(rng_plan, twin, cfg)
            raw_t = np.arange((n_grid - 1) * decim + 1) / fs
            grid_t = raw_t[::decim]
            start = time.perf_counter()
            tr = solve_trial(
                model, twin=twin, n_samples=n_grid, cycles=cycles, time_s=grid_t, cfg=cfg, label=label
            )
            solved.append(tr)
            rep = tr.cycles.copy()
            rep.insert(0, "trial", f"trial{k + 1:02d}")
            rep.insert(0, "participant_id", spec.participant_id)
            rep["solve_time_s"] = tr.solve_times_s
            report.append(rep)
            if log is not None:
                log(
                    f"{label}: {len(cycles)} cycles in {time.perf_counter() - start:.1f} s, replay RMS max "
                    f"{rep['replay_rms_deg'].max():.2e} deg, peaks {rep['peak_angle_deg'].min():.1f}-"
                    f"{rep['peak_angle_deg'].max():.1f} deg"
                )
        gains = true_gains(twin, solved, model.muscles)
        mapping = ExcitationMapping(gains=gains, shape_a=twin.shape_a, delay_s=twin.delay_s)
        pdir = out_dir / spec.participant_id
        (pdir / "truth").mkdir(parents=True, exist_ok=True)
        ext = {"csv": "csv", "tsv": "tsv", "delimited": "txt", "c3d": "c3d"}[spec.file_format]
        trial_paths, truth_cycles = [], []
        drive_max = dict.fromkeys(MUSCLES, 0.0)
        for k, tr in enumerate(solved):
            name = f"trial{k + 1:02d}"
            raw_t = np.arange((tr.time_s.size - 1) * decim + 1) / fs
            drive = drive_from_excitations(raw_t, tr.time_s, tr.excitation, mapping, model.muscles)
            for m in MUSCLES:
                if np.max(drive[m]) > 1.0 + 1e-12:
                    raise TwinGenerationError(f"{spec.participant_id} {name}: drive of {m} exceeds 1")
                drive_max[m] = max(drive_max[m], float(np.max(drive[m])))
            spline = CubicHermiteSpline(
                tr.time_s, tr.replay["angle_deg"].to_numpy(), tr.replay["velocity_deg_s"].to_numpy()
            )
            angle_clean = spline(raw_t)
            angle_clean[::decim] = tr.replay["angle_deg"].to_numpy()
            trial = _emg_trial(
                rng_emg,
                raw_t=raw_t,
                drive=drive,
                angle_clean_deg=angle_clean,
                cycles=tr.cycles,
                twin=twin,
                spec=spec,
                cfg=cfg,
            )
            dropouts = _dropouts(rng_emg, raw_t.size, cfg) if spec.file_format != "c3d" else []
            path = pdir / f"{name}.{ext}"
            write_trial_file(path, trial, spec, sampling_rate_hz=fs, dropouts=dropouts)
            trial_paths.append(path.resolve().relative_to(Path(repo_root).resolve()).as_posix())
            _write_truth(pdir / "truth" / f"{name}.csv.gz", tr, {m: drive[m][::decim] for m in MUSCLES})
            cyc = tr.cycles.copy()
            cyc.insert(0, "trial", name)
            cyc["dropout_samples"] = sum(length for _, length in dropouts)
            truth_cycles.append(cyc)
        pd.concat(truth_cycles).to_csv(
            pdir / "truth" / "cycles.tsv", sep="\t", index=False, float_format="%.6g"
        )
        params = _parameters(spec, twin, mapping, drive_max)
        (pdir / "truth" / "parameters.yaml").write_text(
            "# Hidden true values of this digital-twin participant (emgsim.synth.twin); "
            "the pipeline never reads them.\n" + yaml.safe_dump(params, sort_keys=False, width=110),
            encoding="utf-8",
        )
        rows.append(sheet_row(spec, trial_paths, sampling_rate_hz=fs))
    sheet = pd.DataFrame(rows)
    out_dir.mkdir(parents=True, exist_ok=True)
    sheet.to_csv(out_dir / "participants.tsv", sep="\t", index=False)
    return sheet, pd.concat(report, ignore_index=True)


def read_parameters(path: Path | str) -> dict[str, Any]:
    """Read a participant's ``truth/parameters.yaml``."""
    return yaml.safe_load(Path(path).read_text(encoding="utf-8"))


def mapping_from_parameters(params: Mapping[str, Any]) -> ExcitationMapping:
    """The true :class:`ExcitationMapping` of a ``parameters.yaml`` (gains on the un-normalised drive)."""
    m = params["mapping"]
    return ExcitationMapping(gains=dict(m["gains"]), shape_a=float(m["shape_a"]), delay_s=float(m["delay_s"]))
