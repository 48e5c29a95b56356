"""Dynamically consistent verification data with a known excitation mapping (for calibration tests).

Unlike the committed synthetic cohort (:mod:`emgsim.synth.cohort`, which draws the EMG drive and the
goniometer angle independently), every cycle here is produced by the study's engine itself:

1. A smooth flexion-extension target ``q*(t)`` (rest -> peak -> rest, 7th-order smooth bump) per cycle.
2. Feed-forward excitations for it: inverse dynamics along ``q*`` gives the active moment needed
   (:func:`emgsim.study.calibration.moments_along_angle`); the triceps gets a tonic level plus a braking burst
   around peak flexion, the three flexors share the activation that supplies the rest of the moment; the
   activation dynamics are inverted sample by sample to get the excitation. Each flexor then gets a small
   muscle-specific time shift (they are not identical signals).
3. Envelopes by the inverse of the *true* mapping, ``e_m(t) = f_A^-1(u_m(t + d)) / g_m``, normalised to a
   maximum of 1 per muscle over the whole data set (as preprocessing does), so the true gains are expressed
   in normalised-envelope units and are equal within the flexor group.
4. The recorded angle is the engine's forward simulation of ``apply_mapping(envelopes, true mapping)`` from
   the cycle's initial angle at rest (exactly as the study simulates), plus optional goniometer noise;
   optional envelope noise is added after simulating (so the true mapping no longer reproduces the angle
   exactly, and a test can compare with what the truth achieves).

The output is an ``activations.parquet``-shaped table (``trial, cycle, time_s, phase_pct, <muscles>,
angle_deg``), plus the truth.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from emgsim.biomech.model import ElbowModel
from emgsim.biomech.simulate import SimulationOptions, Simulator
from emgsim.study.calibration import moments_along_angle
from emgsim.study.excitation import ExcitationMapping, apply_mapping, inverse_shape_nonlinearity

FLEXORS = ("BIClong", "BRA", "BRD")
EXTENSOR = "TRIlong"
#: Muscle-specific time shift of each flexor's excitation relative to the common flexor drive (s).
FLEXOR_SHIFTS_S = {"BIClong": 0.0, "BRA": 0.015, "BRD": -0.010}


@dataclass(frozen=True)
class ConsistentData:
    """Constructed data: the activations table, the true mapping and the clean (noise-free) envelopes."""

    activations: pd.DataFrame
    truth: ExcitationMapping
    clean_envelopes: Mapping[tuple[str, int], Mapping[str, np.ndarray]]
    target_angle_deg: Mapping[tuple[str, int], np.ndarray]


def _bump(s: np.ndarray) -> np.ndarray:
    """Smooth 0 -> 1 -> 0 bump on s in [0, 1] (zero velocity and acceleration at both ends), peak at 0.5."""
    s = np.clip(s, 0.0, 1.0)
    return 64.0 * s**3 * (1.0 - s) ** 3


def _gauss(t: np.ndarray, centre: float, width: float) -> np.ndarray:
    return np.exp(-0.5 * ((t - centre) / width) ** 2)


def _invert_activation(
    model: ElbowModel, muscle: str, time_s: np.ndarray, activation: np.ndarray
) -> np.ndarray:
    """Excitation that makes the engine's activation dynamics follow ``activation``.

    :func:`emgsim.biomech.muscle.activation_derivative` is ``da/dt = R(u, a) (u - a)`` with
    ``R = (f + 1/2) / (tau_act z) + (1/2 - f) z / tau_deact``, ``f = tanh(b (u - a)) / 2``,
    ``z = 1/2 + 3a/2``;
    solved for ``u`` by fixed-point iteration (R depends on u only through the flat tanh).
    """
    p = model.parameters[muscle]
    dt = float(time_s[1] - time_s[0])
    a = np.asarray(activation, dtype=float)
    adot = np.gradient(a, dt)
    z = 0.5 + 1.5 * a
    u = a.copy()
    for _ in range(30):
        f = 0.5 * np.tanh(p.activation_smoothing * (u - a))
        rate = (f + 0.5) / (p.activation_time_constant_s * z) + (0.5 - f) * z / p.deactivation_time_constant_s
        u = np.clip(a + adot / rate, 0.0, 1.0)
    return u


def _shift(time_s: np.ndarray, x: np.ndarray, shift_s: float) -> np.ndarray:
    """x(t - shift) with the end values held."""
    return np.interp(time_s - shift_s, time_s, x)


def make_consistent_data(
    model: ElbowModel,
    *,
    shape_a: float,
    delay_s: float,
    flexor_scale: float = 1.0,
    triceps_scale: float = 1.0,
    n_trials: int = 2,
    cycles_per_trial: int = 3,
    seed: int = 0,
    dt_s: float = 0.005,
    envelope_noise: float = 0.0,
    angle_noise_deg: float = 0.0,
    options: SimulationOptions | None = None,
) -> ConsistentData:
    """Build the data set (module docstring). The true gains follow from the design and the normalisation:
    ``g_m = f_A^-1(peak excitation of m over the data set)``, equal for the three flexors.

    Args:
        model: the elbow model.
        shape_a, delay_s: true shape factor A and electromechanical delay d (s).
        flexor_scale, triceps_scale: factors on the feed-forward design's flexor / triceps excitation
            (1 = the design; >1 for the flexors over-drives the movement).
        n_trials, cycles_per_trial: size.
        seed: random seed (cycle durations, peaks, triceps levels, noise).
        dt_s: grid (s).
        envelope_noise: SD of white noise added to each normalised envelope after simulating (-),
            low-passed at 5 Hz like a linear envelope; then the envelopes are renormalised to max 1.
        angle_noise_deg: SD of white goniometer noise (deg).
        options: integrator options of the truth simulation (default: the model's, with CVODES).
    """
    rng = np.random.default_rng(seed)
    # CVODES, as when the committed cohort was generated: the cohort in data/raw regenerates byte for byte
    opts = options or SimulationOptions.from_model(model, integrator="cvodes", label="consistent data")
    delay = delay_s
    designs = []
    for trial in range(1, n_trials + 1):
        for cycle in range(1, cycles_per_trial + 1):
            duration = float(rng.uniform(2.3, 2.9))
            q0 = float(rng.uniform(6.0, 10.0))
            peak = float(rng.uniform(75.0, 100.0))
            peak_at = float(rng.uniform(0.42, 0.55))
            t = np.arange(int(np.floor(duration / dt_s + 1e-9)) + 1) * dt_s
            # asymmetric bump: time warp so that the peak falls at `peak_at` of the cycle
            s = t / duration
            warped = np.where(s < peak_at, 0.5 * s / peak_at, 0.5 + 0.5 * (s - peak_at) / (1.0 - peak_at))
            q_target = q0 + (peak - q0) * _bump(warped)
            mom = moments_along_angle(model, t, q_target, lowpass_hz=None)
            # triceps: tonic co-contraction and a braking burst around peak flexion (activation, -)
            tonic = float(rng.uniform(0.008, 0.015))
            brake = float(rng.uniform(0.01, 0.025))
            a_tri = tonic + brake * _gauss(t, peak_at * duration - 0.15, 0.18)
            need = mom.required_active_moment_nm - a_tri * mom.unit_active_moment_nm[EXTENSOR]
            flex_unit = sum(mom.unit_active_moment_nm[m] for m in FLEXORS)
            a_flex = np.maximum(need / flex_unit, 0.003)
            u_flex = _invert_activation(model, "BIClong", t, a_flex)
            u_tri = _invert_activation(model, EXTENSOR, t, a_tri)
            designs.append((f"trial{trial:02d}", cycle, t, q_target, u_flex, u_tri))
    # excitations of every muscle, extended by d at the end (hold) so that e(t) = f^-1(u(t + d)) / g
    raw: dict[tuple[str, int], dict[str, np.ndarray]] = {}
    for label, cycle, t, _, u_flex, u_tri in designs:
        ext_t = np.arange(int(round((t[-1] + delay) / dt_s)) + 1) * dt_s
        u_ext_f = np.interp(ext_t, t, u_flex)
        u_ext_e = np.interp(ext_t, t, u_tri)
        per = {m: _shift(ext_t, u_ext_f, FLEXOR_SHIFTS_S[m]) for m in FLEXORS}
        per[EXTENSOR] = u_ext_e
        raw[(label, cycle)] = {m: np.interp(t + delay, ext_t, u) for m, u in per.items()}
    # scale the flexors to one common data-set maximum (shared normalised gain) and keep the triceps ratio
    u_max = {m: max(float(np.max(v[m])) for v in raw.values()) for m in (*FLEXORS, EXTENSOR)}
    flex_scale, tri_scale = flexor_scale, triceps_scale
    target_peak_flex = float(np.mean([u_max[m] for m in FLEXORS]))
    clean: dict[tuple[str, int], dict[str, np.ndarray]] = {}
    gains: dict[str, float] = {}
    for m in (*FLEXORS, EXTENSOR):
        peak_u = target_peak_flex * flex_scale if m in FLEXORS else u_max[m] * tri_scale
        g = float(inverse_shape_nonlinearity(np.array(peak_u), shape_a))
        gains[m] = g
        for key, v in raw.items():
            u_scaled = v[m] / u_max[m] * peak_u
            clean.setdefault(key, {})[m] = np.asarray(inverse_shape_nonlinearity(u_scaled, shape_a)) / g
    true_mapping = ExcitationMapping(gains=gains, shape_a=shape_a, delay_s=delay)
    sim = None
    rows = []
    targets = {}
    for label, cycle, t, q_target, _, _ in designs:
        env = clean[(label, cycle)]
        if sim is None:
            sim = Simulator(model, opts)
        df = sim.run(
            time_s=t, excitation=apply_mapping(t, env, true_mapping), initial_angle_deg=float(q_target[0])
        )
        angle = df["angle_deg"].to_numpy() + rng.normal(0.0, angle_noise_deg, t.size) * (angle_noise_deg > 0)
        targets[(label, cycle)] = q_target
        rows.append((label, cycle, t, angle))
    # envelope noise (after the truth simulation), low-passed like a linear envelope, then renormalised
    noisy = {k: dict(v) for k, v in clean.items()}
    if envelope_noise > 0:
        from emgsim.emg.preprocess import low_pass

        for v in noisy.values():
            for m in v:
                n = rng.normal(0.0, envelope_noise * np.sqrt(0.5 / (5.0 * dt_s)), v[m].size)
                v[m] = np.clip(
                    v[m] + low_pass(n, sampling_rate_hz=1.0 / dt_s, cutoff_hz=5.0, order=4), 0.0, None
                )
        for m in (*FLEXORS, EXTENSOR):
            peak = max(float(np.max(v[m])) for v in noisy.values())
            for v in noisy.values():
                v[m] = v[m] / peak
    parts = []
    for label, cycle, t, angle in rows:
        part = pd.DataFrame({"trial": label, "cycle": cycle, "time_s": t, "phase_pct": 100.0 * t / t[-1]})
        for m in model.muscles:
            part[m] = noisy[(label, cycle)].get(m, np.zeros_like(t))
        part["angle_deg"] = angle
        parts.append(part)
    return ConsistentData(
        activations=pd.concat(parts, ignore_index=True),
        truth=true_mapping,
        clean_envelopes=clean,
        target_angle_deg=targets,
    )


def make_independent_data(
    *,
    muscles: Sequence[str],
    n_trials: int = 2,
    cycles_per_trial: int = 3,
    seed: int = 0,
    dt_s: float = 0.005,
) -> pd.DataFrame:
    """Negative control: envelopes and angle drawn independently, as the committed synthetic cohort does.

    Per cycle, the envelopes are :func:`emgsim.synth.cohort.drive_profile` bursts (flexor concentric +
    eccentric bursts, triceps braking bursts, tonic level) with their own random amplitudes and timing,
    normalised to a maximum of 1 per muscle over the data set; the angle is
    :func:`emgsim.synth.cohort.angle_profile` with an independently drawn start, excursion and peak phase. No
    physics links the two.
    """
    from emgsim.synth.cohort import angle_profile, drive_profile

    rng = np.random.default_rng(seed)
    parts = []
    for trial in range(1, n_trials + 1):
        for cycle in range(1, cycles_per_trial + 1):
            duration = float(rng.uniform(2.3, 2.9))
            t = np.arange(int(np.floor(duration / dt_s + 1e-9)) + 1) * dt_s
            phase = t / duration
            params = {"peak_phase": float(rng.uniform(0.40, 0.55)), "eccentric_ratio": 0.35}
            for m in muscles:
                params[f"{m}_shift"] = float(rng.normal(0.0, 0.03))
                params[f"{m}_amp"] = float(rng.uniform(0.5, 1.0))
            part = pd.DataFrame(
                {"trial": f"trial{trial:02d}", "cycle": cycle, "time_s": t, "phase_pct": 100 * phase}
            )
            for m in muscles:
                part[m] = 0.03 + drive_profile(phase, muscle=m, params=params)
            part["angle_deg"] = angle_profile(
                phase,
                start_deg=float(rng.uniform(6.0, 10.0)),
                excursion_deg=float(rng.uniform(60.0, 95.0)),
                peak_phase=float(rng.uniform(0.40, 0.55)),
            )
            parts.append(part)
    table = pd.concat(parts, ignore_index=True)
    for m in muscles:
        table[m] = table[m] / table[m].max()
    return table
