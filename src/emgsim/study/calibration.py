"""Calibrated excitation mode: fit the EMG-to-excitation mapping to a participant's recorded elbow angle.

The paper drives each muscle with its max-normalised envelope directly (``mode: paper``). With the published
muscle strengths that offers ~60 N m of flexor moment where an unloaded flexion needs ~3 N m, so every
healthy simulation is thrown to a range limit. EMG-driven models instead calibrate the mapping to the
participant (Lloyd & Besier 2003, J Biomech 36:765; CEINMS, Pizzolato et al. 2015, J Biomech 48:3929):

    u_m(t) = f_A(g_G(m) * e_m(t - d)),    f_A(x) = (exp(A x) - 1) / (exp(A) - 1)

(:mod:`emgsim.study.excitation`), with one gain per muscle *group* (default: the flexors BIClong, BRA, BRD
share one gain, the triceps has its own), one shape factor ``A`` and one electromechanical delay ``d``.

Method (``mode: calibrated``), on the calibration cycles only (default: first 3 cycles of the first trial):

1. Initial guess by inverse moment fit (:func:`inverse_moment_fit`). Inverse dynamics along the recorded
   (low-passed) angle gives the active muscle moment the motion requires,
   ``M_req(t) = I q'' + G(q) - M_passive,joint(q, q') - sum_m M_passive,m(q, q')``; a rigid-tendon muscle
   along the same angle gives each muscle's moment per unit activation ``U_m(t)``. With ``A = 0`` the
   moment is linear in the group gains, ``M_req(t) ~ sum_G g_G sum_{m in G} a[e_m(. - d)](t) U_m(t)``
   (``a[.]`` = the engine's activation dynamics), so the gains are a bounded linear least-squares problem
   (:func:`scipy.optimize.lsq_linear`) per delay of a grid; the delay with the smallest moment residual wins.
2. Bounded nonlinear least squares (:func:`scipy.optimize.least_squares`, trust-region reflective) of the
   forward-simulated angle (the study's engine :class:`emgsim.biomech.simulate.Simulator`, each cycle from its
   initial recorded angle at rest, as the study's simulations start) against the recorded goniometer angle,
   over ``(ln u_peak,G, A, d)`` with ``u_peak,G = f_A(g_G)`` (see :meth:`_ForwardProblem.split`), started
   from the inverse fit's optimum. Residual = angle error in degrees,
   each cycle weighted by 1/sqrt(its samples) (every calibration cycle counts equally); stops when an
   iteration lowers the cost by < 1 % (``ftol``; = 0.5 % of the RMS angle error) or the step is < 0.1 %
   (``xtol``). The fit integrates at
   ``fit.rtol``/``fit.atol`` (default 1e-5: 1e-3 deg from the study's 1e-8 on a 2.4 s cycle, measured);
   the held-out evaluation uses the model's own options.

Held-out cycles (all others) are then simulated with the fitted mapping (:func:`evaluate_cycles`): angle RMS
(deg), Pearson r and peak-flexion error (deg) per cycle. A participant without an angle channel cannot be
calibrated (:class:`NoAngleError`): the workflow then runs paper mode only.

Pure functions (no file I/O); the only state is the Simulator objects a call builds and discards.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import casadi as ca
import numpy as np
import pandas as pd

from emgsim.biomech import muscle as mus
from emgsim.biomech.model import (
    ElbowModel,
    dynamics_terms,
    passive_moment_nm,
    surrogate_length_m,
    surrogate_moment_arm_m,
)
from emgsim.biomech.simulate import SimulationError, SimulationOptions, Simulator
from emgsim.config import config_block
from emgsim.errors import ConfigError, EmgsimError
from emgsim.study.excitation import (
    ExcitationMapping,
    apply_mapping,
    delayed,
    inverse_shape_nonlinearity,
    shape_nonlinearity,
)

Mode = Literal["paper", "calibrated"]

#: The domain of the shape factor A (-), Lloyd & Besier 2003: -3 < A < 0; A = 0 is the linear limit.
SHAPE_DOMAIN: tuple[float, float] = (-3.0, 0.0)
#: Unit of the delay inside the fit's parameter vector (s): 10 ms, so that all parameters are O(1).
DELAY_UNIT_S = 0.01
#: Penalty angle error (deg) per sample of a cycle whose forward simulation fails (leaves the model's range).
FAILED_SIMULATION_ERROR_DEG = 90.0


class CalibrationError(EmgsimError):
    """The excitation mapping cannot be calibrated on these data (the message names the data and field)."""


class NoAngleError(CalibrationError):
    """The participant has no recorded elbow angle: calibration is impossible; run paper mode only."""


# ---------------------------------------------------------------------------------------------------------
# Specification (the ``excitation_mapping`` block of config.yaml)
# ---------------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class CalibrationSpec:
    """The ``excitation_mapping`` block of ``config/config.yaml``; built by :func:`spec_from_config`, whose
    defaults, bounds and descriptions live in ``src/emgsim/schemas/config.schema.yaml`` (one home).

    Attributes:
        mode: the active mode, ``"paper"`` (envelope = excitation, paper §2.2-2.3) or ``"calibrated"``.
        groups: ordered ``(group name, muscles)`` pairs; every model muscle in exactly one group.
        gain_bounds: (lower, upper) gain g (-).
        shape_bounds: (lower, upper) shape factor A (-); A = 0 is the linear limit.
        delay_bounds_s: (lower, upper) electromechanical delay d (s).
        fit_shape: fit A (``True``) or keep it at ``initial_shape_a``.
        initial_shape_a: the A the forward fit starts from (or keeps when ``fit_shape`` is false).
        calibration_trial: trial whose cycles calibrate; ``None`` = the first trial of the table.
        calibration_n_cycles: the first this many cycles (by cycle number) of that trial calibrate; every
            other cycle is held out.
        unrecorded: muscle -> ``"zero"`` (paper §2.3: passive only) or ``"synergist:<muscle>"`` (share that
            recorded muscle's envelope); muscles not listed use ``"zero"``.
        delay_grid_step_s: step of the inverse-fit delay grid (s).
        angle_lowpass_hz: zero-lag low-pass of the recorded angle before differentiation (Hz).
        fit_integrator: the forward fit's integrator (``"cvodes"`` or ``"dopri5"``, as model.yaml's).
        fit_rtol, fit_atol: CVODES tolerances of the forward fit.
        max_nfev: cap on the forward fit's residual evaluations, not counting the finite-difference ones
            (``scipy.optimize.least_squares`` ``max_nfev``; each = one simulation per calibration cycle).
    """

    mode: Mode
    groups: tuple[tuple[str, tuple[str, ...]], ...]
    gain_bounds: tuple[float, float]
    shape_bounds: tuple[float, float]
    delay_bounds_s: tuple[float, float]
    fit_shape: bool
    initial_shape_a: float
    calibration_trial: str | None
    calibration_n_cycles: int
    unrecorded: Mapping[str, str]
    delay_grid_step_s: float
    angle_lowpass_hz: float
    fit_integrator: str
    fit_rtol: float
    fit_atol: float
    max_nfev: int

    def __post_init__(self) -> None:
        where = "excitation_mapping"
        for name, (lo, hi) in (
            ("bounds.gain", self.gain_bounds),
            ("bounds.shape_a", self.shape_bounds),
            ("bounds.delay_s", self.delay_bounds_s),
        ):
            if not lo < hi:
                raise ConfigError(f"{where}.{name}: expected lower < upper, got [{lo}, {hi}]")
        if not (self.shape_bounds[0] <= self.initial_shape_a <= self.shape_bounds[1]):
            raise ConfigError(
                f"{where}.fit.initial_shape_a: {self.initial_shape_a} is outside bounds.shape_a "
                f"{list(self.shape_bounds)}"
            )
        seen: dict[str, str] = {}
        for group, members in self.groups:
            for m in members:
                if m in seen:
                    raise ConfigError(f"{where}.groups: muscle {m!r} is in both {seen[m]!r} and {group!r}")
                seen[m] = group

    def group_of(self, muscle: str) -> str:
        """The group ``muscle`` belongs to."""
        for group, members in self.groups:
            if muscle in members:
                return group
        raise KeyError(muscle)

    def check_muscles(self, muscles: Sequence[str]) -> None:
        """Raise :class:`ConfigError` unless the groups cover exactly ``muscles`` (the model's)."""
        grouped = {m for _, members in self.groups for m in members}
        missing, unknown = sorted(set(muscles) - grouped), sorted(grouped - set(muscles))
        if missing or unknown:
            raise ConfigError(
                f"excitation_mapping.groups: every model muscle must be in exactly one group; "
                f"missing {missing}, unknown {unknown} (model muscles {list(muscles)})"
            )
        for m, rule in self.unrecorded.items():
            if m not in muscles:
                raise ConfigError(f"excitation_mapping.unrecorded_muscles: unknown muscle {m!r}")
            if rule.startswith("synergist:") and rule.split(":", 1)[1] not in muscles:
                raise ConfigError(
                    f"excitation_mapping.unrecorded_muscles.{m}: unknown synergist {rule.split(':', 1)[1]!r}"
                )

    def unrecorded_rule(self, muscle: str) -> str:
        """What drives ``muscle`` when it has no EMG: ``"zero"`` or ``"synergist:<muscle>"``."""
        return self.unrecorded.get(muscle, "zero")


def spec_from_config(
    block: Mapping[str, Any] | None, *, muscles: Sequence[str], source: str = "config"
) -> CalibrationSpec:
    """The :class:`CalibrationSpec` of an ``excitation_mapping`` block (``None`` or partial: the schema's
    defaults fill the rest; ``src/emgsim/schemas/config.schema.yaml``).

    Raises:
        ConfigError: an unknown key or invalid value (names ``source``, the key and the value).
    """
    cfg = config_block({"excitation_mapping": dict(block or {})}, "excitation_mapping", source=source)
    groups = cfg["groups"]
    group_pairs: tuple[tuple[str, tuple[str, ...]], ...]
    if groups == "per_muscle":
        group_pairs = tuple((m, (m,)) for m in muscles)
    else:
        group_pairs = tuple((str(g), tuple(str(m) for m in ms)) for g, ms in groups.items())
    unrec = cfg["unrecorded_muscles"]
    unrecorded = (
        {m: unrec for m in muscles} if isinstance(unrec, str) else {str(m): str(r) for m, r in unrec.items()}
    )
    bounds, fit, cyc = cfg["bounds"], cfg["fit"], cfg["calibration_cycles"]
    spec = CalibrationSpec(
        mode=cfg["mode"],
        groups=group_pairs,
        gain_bounds=(float(bounds["gain"][0]), float(bounds["gain"][1])),
        shape_bounds=(float(bounds["shape_a"][0]), float(bounds["shape_a"][1])),
        delay_bounds_s=(float(bounds["delay_s"][0]), float(bounds["delay_s"][1])),
        fit_shape=bool(cfg["fit_shape"]),
        initial_shape_a=float(fit["initial_shape_a"]),
        calibration_trial=None if cyc["trial"] is None else str(cyc["trial"]),
        calibration_n_cycles=int(cyc["n_cycles"]),
        unrecorded=unrecorded,
        delay_grid_step_s=float(fit["delay_grid_step_s"]),
        angle_lowpass_hz=float(fit["angle_lowpass_hz"]),
        fit_integrator=str(fit["integrator"]),
        fit_rtol=float(fit["rtol"]),
        fit_atol=float(fit["atol"]),
        max_nfev=int(fit["max_nfev"]),
    )
    spec.check_muscles(muscles)
    return spec


# ---------------------------------------------------------------------------------------------------------
# Cycles
# ---------------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Cycle:
    """One preprocessed movement cycle on the simulation grid (a trial/cycle of ``activations.parquet``).

    Attributes:
        trial, cycle: identifiers.
        time_s: grid from 0 (s).
        envelopes: normalised envelope of every model muscle (absent muscles: zeros, as preprocessing writes).
        angle_deg: recorded goniometer angle (deg) or ``None`` when no angle was recorded.
    """

    trial: str
    cycle: int
    time_s: np.ndarray
    envelopes: Mapping[str, np.ndarray]
    angle_deg: np.ndarray | None

    @property
    def key(self) -> tuple[str, int]:
        return (self.trial, self.cycle)

    @property
    def initial_angle_deg(self) -> float:
        if self.angle_deg is None:
            raise NoAngleError(f"trial {self.trial} cycle {self.cycle}: no recorded angle")
        return float(self.angle_deg[0])


def cycles_from_activations(
    activations: pd.DataFrame, *, muscles: Sequence[str], source: str = "activations"
) -> list[Cycle]:
    """Split an ``activations.parquet`` table into :class:`Cycle` objects, in table order.

    Raises:
        CalibrationError: a column is missing or a cycle's time does not start at 0 (names ``source``).
    """
    missing = [c for c in ("trial", "cycle", "time_s", *muscles) if c not in activations.columns]
    if missing:
        raise CalibrationError(f"{source}: missing column(s) {missing}")
    has_angle = "angle_deg" in activations.columns and activations["angle_deg"].notna().all()
    out = []
    for (trial, cycle), part in activations.groupby(["trial", "cycle"], sort=False):
        t = part["time_s"].to_numpy(dtype=float)
        if t.size < 2 or abs(t[0]) > 1e-9 or not np.all(np.diff(t) > 0):
            raise CalibrationError(
                f"{source}: trial {trial!r} cycle {cycle}: time_s must start at 0 and increase "
                f"(got {t.size} samples from {t[0] if t.size else float('nan')})"
            )
        out.append(
            Cycle(
                trial=str(trial),
                cycle=int(cycle),
                time_s=t,
                envelopes={m: part[m].to_numpy(dtype=float) for m in muscles},
                angle_deg=part["angle_deg"].to_numpy(dtype=float) if has_angle else None,
            )
        )
    return out


def split_cycles(cycles: Sequence[Cycle], spec: CalibrationSpec) -> tuple[list[Cycle], list[Cycle]]:
    """(calibration, held-out) cycles: the first ``n_cycles`` of the calibration trial, and all others.

    Raises:
        CalibrationError: the calibration trial is absent or has fewer cycles than asked for.
    """
    if not cycles:
        raise CalibrationError("no cycles to calibrate on")
    trial = spec.calibration_trial if spec.calibration_trial is not None else cycles[0].trial
    in_trial = sorted((c for c in cycles if c.trial == trial), key=lambda c: c.cycle)
    if not in_trial:
        raise CalibrationError(
            f"excitation_mapping.calibration_cycles.trial: trial {trial!r} not in the data "
            f"(trials {sorted({c.trial for c in cycles})})"
        )
    if len(in_trial) < spec.calibration_n_cycles:
        raise CalibrationError(
            f"excitation_mapping.calibration_cycles.n_cycles: trial {trial!r} has {len(in_trial)} cycle(s), "
            f"{spec.calibration_n_cycles} asked for"
        )
    calib = in_trial[: spec.calibration_n_cycles]
    keys = {c.key for c in calib}
    return calib, [c for c in cycles if c.key not in keys]


def simulation_envelopes(
    cycle: Cycle, *, spec: CalibrationSpec, absent_muscles: Sequence[str] = ()
) -> dict[str, np.ndarray]:
    """:func:`driving_envelopes` of a cycle's envelopes."""
    return driving_envelopes(cycle.envelopes, spec=spec, absent_muscles=absent_muscles)


def driving_envelopes(
    envelopes: Mapping[str, np.ndarray], *, spec: CalibrationSpec, absent_muscles: Sequence[str] = ()
) -> dict[str, np.ndarray]:
    """The envelopes that drive the simulation: recorded ones clipped to [0, 1] (as the scenario step clips),
    unrecorded ones by their rule (``zero``: left out, i.e. zero excitation; ``synergist:<m>``: a copy of
    ``m``'s envelope).

    Raises:
        CalibrationError: a synergist is itself unrecorded.
    """
    absent = set(absent_muscles)
    out: dict[str, np.ndarray] = {}
    for m, e in envelopes.items():
        if m not in absent:
            out[m] = np.clip(np.asarray(e, dtype=float), 0.0, 1.0)
    for m in envelopes:
        if m not in absent:
            continue
        rule = spec.unrecorded_rule(m)
        if rule == "zero":
            continue
        source = rule.split(":", 1)[1]
        if source in absent or source not in out:
            raise CalibrationError(
                f"excitation_mapping.unrecorded_muscles.{m}: synergist {source!r} is not recorded either"
            )
        out[m] = out[source].copy()
    return out


def mapping_from_parameters(
    group_gains: Mapping[str, float], *, spec: CalibrationSpec, shape_a: float, delay_s: float
) -> ExcitationMapping:
    """The per-muscle :class:`ExcitationMapping` of group gains (every muscle of a group gets its gain)."""
    gains = {m: float(group_gains[g]) for g, members in spec.groups for m in members if g in group_gains}
    return ExcitationMapping(gains=gains, shape_a=float(shape_a), delay_s=float(delay_s))


# ---------------------------------------------------------------------------------------------------------
# Activation dynamics and moments along a recorded angle (numpy, through the engine's CasADi expressions)
# ---------------------------------------------------------------------------------------------------------
def _activation_stepper(model: ElbowModel, dt_s: float, substeps: int) -> ca.Function:
    """One grid interval of the muscles' activation dynamics (RK4, ``substeps`` steps, excitation linear)."""
    n = len(model.muscles)
    a = ca.SX.sym("a", n)
    u = ca.SX.sym("u", n)

    def rate(act: ca.SX, exc: ca.SX) -> ca.SX:
        return ca.vertcat(
            *[
                mus.activation_derivative(
                    exc[i],
                    act[i],
                    tau_act_s=model.parameters[m].activation_time_constant_s,
                    tau_deact_s=model.parameters[m].deactivation_time_constant_s,
                    smoothing=model.parameters[m].activation_smoothing,
                )
                for i, m in enumerate(model.muscles)
            ]
        )

    f = ca.Function("rate", [a, u], [rate(a, u)])
    u0, u1 = ca.SX.sym("u0", n), ca.SX.sym("u1", n)
    h = dt_s / substeps
    x = a
    for k in range(substeps):
        ua = u0 + (u1 - u0) * (k / substeps)
        um = u0 + (u1 - u0) * ((k + 0.5) / substeps)
        ub = u0 + (u1 - u0) * ((k + 1) / substeps)
        k1 = f(x, ua)
        k2 = f(x + 0.5 * h * k1, um)
        k3 = f(x + 0.5 * h * k2, um)
        k4 = f(x + h * k3, ub)
        x = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return ca.Function("activation_step", [a, ca.vertcat(u0, u1)], [x])


class ActivationModel:
    """The engine's activation dynamics on a uniform grid, compiled once (RK4, ``substeps`` per interval,
    excitation linear within an interval, starting at activation = excitation as
    :func:`emgsim.biomech.simulate.initial_state` does). Reuse one instance for many excitations on one grid
    step.
    """

    def __init__(self, model: ElbowModel, dt_s: float, *, substeps: int = 5) -> None:
        self.muscles = tuple(model.muscles)
        self.dt_s = float(dt_s)
        self._step = _activation_stepper(model, self.dt_s, substeps)
        self._accum: dict[int, ca.Function] = {}

    def __call__(self, time_s: np.ndarray, excitation: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        """Activation of every muscle in ``excitation`` on ``time_s`` (uniform with step ``dt_s``)."""
        t = np.asarray(time_s, dtype=float)
        if t.size < 2 or not np.allclose(np.diff(t), self.dt_s, rtol=1e-6, atol=1e-12):
            raise ValueError(f"ActivationModel: time_s must be uniformly spaced by {self.dt_s} s")
        u = np.zeros((len(self.muscles), t.size))
        for i, m in enumerate(self.muscles):
            if m in excitation:
                u[i] = excitation[m]
        n = t.size - 1
        if n not in self._accum:
            self._accum[n] = self._step.mapaccum(n)
        a = np.asarray(self._accum[n](u[:, 0], np.vstack([u[:, :-1], u[:, 1:]])))
        acts = np.hstack([u[:, :1], a])
        return {m: acts[i] for i, m in enumerate(self.muscles) if m in excitation}


def activation_response(
    model: ElbowModel, time_s: np.ndarray, excitation: Mapping[str, np.ndarray], *, substeps: int = 5
) -> dict[str, np.ndarray]:
    """Activation of every muscle in ``excitation`` under the engine's activation dynamics (one-off use of
    :class:`ActivationModel`; ``time_s`` uniform)."""
    t = np.asarray(time_s, dtype=float)
    return ActivationModel(model, float(t[1] - t[0]), substeps=substeps)(t, excitation)


@dataclass(frozen=True)
class MomentsAlongAngle:
    """Inverse dynamics along a recorded angle (flexion positive, N m).

    Attributes:
        time_s: grid (s).
        angle_deg: the low-passed recorded angle (deg).
        velocity_rad_s, acceleration_rad_s2: its derivatives.
        required_moment_nm: ``I q'' + G(q) - M_passive,joint``: the net muscle moment the motion needs.
        passive_muscle_moment_nm: moment of the muscles at zero activation (fibre passive force + damping).
        unit_active_moment_nm: per muscle, active moment per unit activation (rigid tendon: force-length and
            force-velocity at the recorded kinematics, times the moment arm).
    """

    time_s: np.ndarray
    angle_deg: np.ndarray
    velocity_rad_s: np.ndarray
    acceleration_rad_s2: np.ndarray
    required_moment_nm: np.ndarray
    passive_muscle_moment_nm: np.ndarray
    unit_active_moment_nm: Mapping[str, np.ndarray]

    @property
    def required_active_moment_nm(self) -> np.ndarray:
        """The moment the muscles' activations must supply: required minus the muscles' passive moment."""
        return self.required_moment_nm - self.passive_muscle_moment_nm

    def active_moment_nm(self, activation: Mapping[str, np.ndarray]) -> np.ndarray:
        """Sum over muscles of activation x unit active moment (N m)."""
        total = np.zeros_like(self.time_s)
        for m, a in activation.items():
            total = total + np.asarray(a) * self.unit_active_moment_nm[m]
        return total


def _rigid_force_function(model: ElbowModel, muscle: str) -> ca.Function:
    p = model.parameters[muscle]
    lmt, vmt, a = ca.SX.sym("lmt"), ca.SX.sym("vmt"), ca.SX.sym("a")
    out = mus.rigid_muscle(p, mt_length_m=lmt, mt_velocity_m_s=vmt, activation=a)
    return ca.Function(f"{muscle}_rigid_force", [lmt, vmt, a], [out.tendon_force_n])


def moments_along_angle(
    model: ElbowModel, time_s: np.ndarray, angle_deg: np.ndarray, *, lowpass_hz: float | None = 6.0
) -> MomentsAlongAngle:
    """Inverse dynamics and per-muscle unit moments along a recorded angle (see :class:`MomentsAlongAngle`).

    The angle is low-passed (zero-lag 4th-order Butterworth at ``lowpass_hz``, as the segmentation does) and
    differentiated twice by central differences; ``lowpass_hz=None`` skips the filter (a smooth angle).
    """
    t = np.asarray(time_s, dtype=float)
    dt = float(t[1] - t[0])
    q_deg = np.asarray(angle_deg, dtype=float)
    if lowpass_hz is not None and q_deg.size >= 16:
        from emgsim.emg.preprocess import low_pass  # scipy.signal: only here (issue 17)

        q_deg = low_pass(q_deg, sampling_rate_hz=1.0 / dt, cutoff_hz=lowpass_hz, order=4)
    q = np.deg2rad(q_deg)
    qd = np.gradient(q, dt)
    qdd = np.gradient(qd, dt)
    terms = dynamics_terms(model)
    gravity = terms.gravity_const_nm + terms.gravity_cos_nm * np.cos(q) + terms.gravity_sin_nm * np.sin(q)
    passive_joint = np.asarray(passive_moment_nm(model, angle_rad=q, velocity_rad_s=qd), dtype=float)
    required = terms.inertia_kgm2 * qdd + gravity - passive_joint
    passive_muscle = np.zeros_like(t)
    unit: dict[str, np.ndarray] = {}
    for m in model.muscles:
        length = surrogate_length_m(model, m, q)
        arm = surrogate_moment_arm_m(model, m, q)
        f = _rigid_force_function(model, m).map(t.size)
        f0 = np.asarray(f(length[None, :], (-arm * qd)[None, :], np.zeros((1, t.size)))).ravel()
        f1 = np.asarray(f(length[None, :], (-arm * qd)[None, :], np.ones((1, t.size)))).ravel()
        passive_muscle += f0 * arm
        unit[m] = (f1 - f0) * arm
    return MomentsAlongAngle(t, q_deg, qd, qdd, required, passive_muscle, unit)


# ---------------------------------------------------------------------------------------------------------
# Step 1: inverse moment fit (initial guess)
# ---------------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class InverseFit:
    """Result of :func:`inverse_moment_fit`.

    Attributes:
        group_gains: gains of the best delay (A = 0).
        delay_s: the best delay of the grid (s).
        delays_s: the grid (s).
        rms_moment_error_nm: per grid delay, RMS moment residual over the calibration cycles (N m).
        gains_per_delay: per grid delay, the group gains.
        fitted_groups: groups with at least one driven muscle (the others cannot be fitted).
    """

    group_gains: Mapping[str, float]
    delay_s: float
    delays_s: np.ndarray
    rms_moment_error_nm: np.ndarray
    gains_per_delay: tuple[Mapping[str, float], ...]
    fitted_groups: tuple[str, ...]


def _require_angle(cycles: Sequence[Cycle], label: str) -> None:
    for c in cycles:
        if c.angle_deg is None or not np.all(np.isfinite(c.angle_deg)):
            raise NoAngleError(
                f"{label}: trial {c.trial!r} cycle {c.cycle} has no recorded elbow angle (column angle_deg): "
                "the excitation mapping cannot be calibrated; run excitation_mapping.mode 'paper' for this "
                "participant"
            )


def _fitted_groups(spec: CalibrationSpec, envelopes: Mapping[str, np.ndarray]) -> tuple[str, ...]:
    return tuple(g for g, members in spec.groups if any(m in envelopes for m in members))


def inverse_moment_fit(
    model: ElbowModel,
    cycles: Sequence[Cycle],
    *,
    spec: CalibrationSpec,
    absent_muscles: Sequence[str] = (),
    label: str = "calibration",
) -> InverseFit:
    """Group gains and delay from the moment balance along the recorded angle (A = 0; module docstring).

    For every delay of the grid: regressors ``sum_{m in G} a[g e_m(. - d)](t) U_m(t) / g`` (activation
    dynamics of the delayed envelope), bounded linear least squares for the gains; done twice, the second
    time with the activation computed at the first pass's gains (activation dynamics are not linear in the
    excitation's amplitude).

    Raises:
        NoAngleError: a cycle has no recorded angle.
    """
    _require_angle(cycles, label)
    lo_d, hi_d = spec.delay_bounds_s
    delays = np.arange(lo_d, hi_d + 1e-12, spec.delay_grid_step_s)
    data = []
    for c in cycles:
        env = simulation_envelopes(c, spec=spec, absent_muscles=absent_muscles)
        mom = moments_along_angle(model, c.time_s, c.angle_deg, lowpass_hz=spec.angle_lowpass_hz)
        data.append((c, env, mom))
    groups = _fitted_groups(spec, data[0][1])
    if not groups:
        raise CalibrationError(f"{label}: no recorded muscle drives any group; nothing to calibrate")
    members = dict(spec.groups)
    lo_g, hi_g = spec.gain_bounds
    activation = ActivationModel(model, float(cycles[0].time_s[1] - cycles[0].time_s[0]))

    def solve(d: float, scale: Mapping[str, float]) -> tuple[dict[str, float], float]:
        rows, rhs = [], []
        for c, env, mom in data:
            x = {m: scale[spec.group_of(m)] * delayed(c.time_s, e, d) for m, e in env.items()}
            act = activation(c.time_s, x)
            cols = []
            for g in groups:
                col = np.zeros_like(c.time_s)
                for m in members[g]:
                    if m in act:
                        col += act[m] / scale[g] * mom.unit_active_moment_nm[m]
                cols.append(col)
            w = 1.0 / math.sqrt(c.time_s.size)
            rows.append(np.column_stack(cols) * w)
            rhs.append(mom.required_active_moment_nm * w)
        a_mat, b = np.vstack(rows), np.concatenate(rhs)
        from scipy import optimize  # imported here: the simulation jobs import this module (issue 17)

        res = optimize.lsq_linear(a_mat, b, bounds=(lo_g, hi_g))
        rms = float(np.sqrt(np.sum((a_mat @ res.x - b) ** 2) / len(data)))
        return {g: float(v) for g, v in zip(groups, res.x, strict=True)}, rms

    gains_per, rms_per = [], []
    for d in delays:
        g1, _ = solve(float(d), {g: 1.0 for g, _ in spec.groups})
        g2, rms = solve(float(d), {g: g1.get(g, 1.0) for g, _ in spec.groups})
        gains_per.append(g2)
        rms_per.append(rms)
    best = int(np.argmin(rms_per))
    return InverseFit(
        group_gains=gains_per[best],
        delay_s=float(delays[best]),
        delays_s=delays,
        rms_moment_error_nm=np.asarray(rms_per),
        gains_per_delay=tuple(gains_per),
        fitted_groups=groups,
    )


# ---------------------------------------------------------------------------------------------------------
# Step 2: forward fit
# ---------------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class CalibrationResult:
    """Result of :func:`calibrate`.

    Attributes:
        mapping: the fitted per-muscle mapping.
        group_gains: fitted gain per group (groups without a driven muscle are absent).
        shape_a, delay_s: fitted shape factor and delay (s).
        calibration_cycles, held_out_cycles: (trial, cycle) keys.
        initial: the inverse moment fit.
        calibration_rms_deg: RMS angle error over the calibration cycles at the optimum (fit tolerance).
        n_simulations: forward simulations run by the fit (per cycle).
        wall_time_s: wall-clock time of the whole calibration (s).
        cpu_time_s: CPU time of this process during it (s; less sensitive to a shared machine's load).
        optimizer_status, optimizer_message: of :func:`scipy.optimize.least_squares`.
    """

    mapping: ExcitationMapping
    group_gains: Mapping[str, float]
    shape_a: float
    delay_s: float
    calibration_cycles: tuple[tuple[str, int], ...]
    held_out_cycles: tuple[tuple[str, int], ...]
    initial: InverseFit
    calibration_rms_deg: float
    n_simulations: int
    wall_time_s: float
    cpu_time_s: float
    optimizer_status: int
    optimizer_message: str


class _ForwardProblem:
    """Residuals of the simulated minus recorded angle on the calibration cycles, one Simulator per cycle
    (the Simulator caches one integrator per time grid, and cycles differ in length)."""

    def __init__(
        self,
        model: ElbowModel,
        cycles: Sequence[Cycle],
        *,
        spec: CalibrationSpec,
        absent_muscles: Sequence[str],
        groups: tuple[str, ...],
        label: str,
    ) -> None:
        self.spec = spec
        self.groups = groups
        self.cycles = list(cycles)
        self.envelopes = [simulation_envelopes(c, spec=spec, absent_muscles=absent_muscles) for c in cycles]
        self.simulators = [
            Simulator(
                model,
                SimulationOptions.from_model(
                    model,
                    integrator=spec.fit_integrator,
                    rtol=spec.fit_rtol,
                    atol=spec.fit_atol,
                    label=f"{label} {c.trial} cycle {c.cycle}",
                ),
            )
            for c in cycles
        ]
        self.n_simulations = 0

    def split(self, theta: np.ndarray) -> tuple[dict[str, float], float, float]:
        """``theta = [ln u_peak,G ..., (A), d / DELAY_UNIT_S]`` -> (group gains, A, d in s).

        A group is parameterised by ``u_peak,G = f_A(g_G)``, the excitation its envelope maximum produces:
        at the few-per-cent excitations of an unloaded movement ``f_A`` is nearly linear with slope
        ``A / (exp(A) - 1)``, so (g, A) form a long curved valley while (u_peak, A) are nearly orthogonal.
        The gain ``g = f_A^-1(u_peak)`` is kept within the gain bounds.
        """
        n = len(self.groups)
        shape = float(theta[n]) if self.spec.fit_shape else self.spec.initial_shape_a
        lo, hi = self.spec.gain_bounds
        gains = {}
        for g, v in zip(self.groups, theta[:n], strict=True):
            gain = float(inverse_shape_nonlinearity(np.array(math.exp(float(v))), shape))
            gains[g] = min(max(gain, lo), hi)
        return gains, shape, float(theta[-1]) * DELAY_UNIT_S

    def mapping(self, theta: np.ndarray) -> ExcitationMapping:
        gains, shape, delay = self.split(theta)
        return mapping_from_parameters(gains, spec=self.spec, shape_a=shape, delay_s=delay)

    def residuals(self, theta: np.ndarray) -> np.ndarray:
        mapping = self.mapping(theta)
        out = []
        for c, env, sim in zip(self.cycles, self.envelopes, self.simulators, strict=True):
            w = 1.0 / math.sqrt(c.time_s.size)
            self.n_simulations += 1
            try:
                df = sim.run(
                    time_s=c.time_s,
                    excitation=apply_mapping(c.time_s, env, mapping),
                    initial_angle_deg=c.initial_angle_deg,
                )
                out.append((df["angle_deg"].to_numpy() - c.angle_deg) * w)
            except SimulationError:
                out.append(np.full(c.time_s.size, FAILED_SIMULATION_ERROR_DEG * w))
        return np.concatenate(out)

    def cost(self, theta: np.ndarray) -> float:
        r = self.residuals(theta)
        return float(np.sum(r**2))


def calibrate(
    model: ElbowModel,
    cycles: Sequence[Cycle],
    *,
    spec: CalibrationSpec,
    absent_muscles: Sequence[str] = (),
    label: str = "calibration",
) -> CalibrationResult:
    """Calibrate the excitation mapping on the calibration cycles of ``cycles`` (module docstring).

    Runs whatever ``spec.mode`` says (the workflow calls it only in ``calibrated`` mode). One
    :class:`~emgsim.biomech.simulate.Simulator` per calibration cycle is built once and reused for every
    evaluation (a Simulator caches the integrator of one time grid, and the cycles' grids differ in length).

    Args:
        model: the elbow model.
        cycles: every cycle of the participant (:func:`cycles_from_activations`); :func:`split_cycles`
            picks the calibration cycles, the others are reported as held out.
        spec: the calibration spec.
        absent_muscles: muscles without EMG (the activations' ``absent_muscles`` metadata).
        label: participant / file for messages.

    Raises:
        NoAngleError: the calibration cycles have no recorded angle.
        CalibrationError: too few cycles, or no recorded muscle.
    """
    start, cpu_start = time.perf_counter(), time.process_time()
    spec.check_muscles(model.muscles)
    calib, held = split_cycles(cycles, spec)
    _require_angle(calib, label)
    initial = inverse_moment_fit(model, calib, spec=spec, absent_muscles=absent_muscles, label=label)
    groups = initial.fitted_groups
    problem = _ForwardProblem(
        model, calib, spec=spec, absent_muscles=absent_muscles, groups=groups, label=label
    )
    a0 = spec.initial_shape_a
    lo_g, hi_g = spec.gain_bounds
    lo_d, hi_d = spec.delay_bounds_s

    def theta_of(gains: Mapping[str, float], delay: float) -> np.ndarray:
        # the inverse fit is linear (A = 0): its gain is the peak excitation u_peak = f_0(g) = g
        lg = [math.log(min(max(gains[g], lo_g), hi_g)) for g in groups]
        return np.array([*lg, *([a0] if spec.fit_shape else []), min(max(delay, lo_d), hi_d) / DELAY_UNIT_S])

    # Start: the inverse fit's optimum (gains as peak excitations, A = initial_shape_a, its delay). The delay
    # enters theta in units of DELAY_UNIT_S so that every parameter has a scale of ~1 (xtol and the trust
    # region act on the whole vector).
    x0 = theta_of(initial.group_gains, initial.delay_s)
    lower = (
        [math.log(lo_g)] * len(groups)
        + ([spec.shape_bounds[0]] if spec.fit_shape else [])
        + [lo_d / DELAY_UNIT_S]
    )
    upper = (
        [math.log(hi_g)] * len(groups)
        + ([spec.shape_bounds[1]] if spec.fit_shape else [])
        + [hi_d / DELAY_UNIT_S]
    )
    # finite-difference steps (scipy: h = diff_step * max(1, |x|)): 0.2 % of a gain, 0.02 in A, >= 0.2 ms
    diff_step = [2e-3] * len(groups) + ([2e-2] if spec.fit_shape else []) + [2e-2]
    x0 = np.clip(x0, np.array(lower) + 1e-9, np.array(upper) - 1e-9)
    from scipy import optimize

    fit = optimize.least_squares(
        problem.residuals,
        x0,
        bounds=(lower, upper),
        method="trf",
        diff_step=diff_step,
        max_nfev=spec.max_nfev,
        xtol=1e-3,
        ftol=1e-2,
        gtol=1e-8,
    )
    gains, shape, delay = problem.split(fit.x)
    mapping = mapping_from_parameters(gains, spec=spec, shape_a=shape, delay_s=delay)
    return CalibrationResult(
        mapping=mapping,
        group_gains=gains,
        shape_a=shape,
        delay_s=delay,
        calibration_cycles=tuple(c.key for c in calib),
        held_out_cycles=tuple(c.key for c in held),
        initial=initial,
        calibration_rms_deg=float(np.sqrt(2.0 * fit.cost / len(calib))),
        n_simulations=problem.n_simulations,
        wall_time_s=time.perf_counter() - start,
        cpu_time_s=time.process_time() - cpu_start,
        optimizer_status=int(fit.status),
        optimizer_message=str(fit.message),
    )


# ---------------------------------------------------------------------------------------------------------
# Evaluation
# ---------------------------------------------------------------------------------------------------------
#: Columns of :func:`evaluate_cycles`.
EVALUATION_COLUMNS: tuple[str, ...] = (
    "trial",
    "cycle",
    "role",
    "rms_deg",
    "r",
    "peak_error_deg",
    "recorded_peak_deg",
    "simulated_peak_deg",
    "error",
)


@dataclass(frozen=True)
class CycleEvaluation:
    """One cycle simulated with a mapping: its table row and the simulated angle (``None`` if it failed)."""

    row: Mapping[str, Any]
    time_s: np.ndarray
    recorded_angle_deg: np.ndarray
    simulated_angle_deg: np.ndarray | None


def angle_agreement(simulated_deg: np.ndarray, recorded_deg: np.ndarray) -> dict[str, float]:
    """RMS (deg), Pearson r and peak-flexion error (simulated - recorded peak, deg) of two angle traces."""
    s, r = np.asarray(simulated_deg, dtype=float), np.asarray(recorded_deg, dtype=float)
    rms = float(np.sqrt(np.mean((s - r) ** 2)))
    corr = float(np.corrcoef(s, r)[0, 1]) if np.std(s) > 0 and np.std(r) > 0 else math.nan
    return {"rms_deg": rms, "r": corr, "peak_error_deg": float(s.max() - r.max())}


def evaluate_cycles(
    model: ElbowModel,
    cycles: Sequence[Cycle],
    mapping: ExcitationMapping,
    *,
    spec: CalibrationSpec,
    absent_muscles: Sequence[str] = (),
    calibration_keys: Sequence[tuple[str, int]] = (),
    options: SimulationOptions | None = None,
    label: str = "evaluation",
) -> list[CycleEvaluation]:
    """Simulate every cycle with ``mapping`` (the study's integrator options unless ``options``) and compare
    the simulated with the recorded angle; ``role`` is ``calibration`` for ``calibration_keys``, else
    ``held_out``. A failed simulation gives NaN figures and its message in ``error``.

    Raises:
        NoAngleError: a cycle has no recorded angle.
    """
    _require_angle(cycles, label)
    opts = options or SimulationOptions.from_model(model, label=label)
    sim = Simulator(model, opts)
    keys = set(calibration_keys)
    out = []
    for c in cycles:
        env = simulation_envelopes(c, spec=spec, absent_muscles=absent_muscles)
        row: dict[str, Any] = {
            "trial": c.trial,
            "cycle": c.cycle,
            "role": "calibration" if c.key in keys else "held_out",
            "recorded_peak_deg": float(np.max(c.angle_deg)),
        }
        try:
            df = sim.run(
                time_s=c.time_s,
                excitation=apply_mapping(c.time_s, env, mapping),
                initial_angle_deg=c.initial_angle_deg,
            )
        except SimulationError as err:
            row.update(
                rms_deg=math.nan,
                r=math.nan,
                peak_error_deg=math.nan,
                simulated_peak_deg=math.nan,
                error=str(err),
            )
            out.append(CycleEvaluation(row, c.time_s, c.angle_deg, None))
            continue
        angle = df["angle_deg"].to_numpy()
        row.update(angle_agreement(angle, c.angle_deg), simulated_peak_deg=float(angle.max()), error="")
        out.append(CycleEvaluation(row, c.time_s, c.angle_deg, angle))
    return out


def evaluation_table(evaluations: Sequence[CycleEvaluation]) -> pd.DataFrame:
    """The rows of :func:`evaluate_cycles` as a table (columns :data:`EVALUATION_COLUMNS`)."""
    return pd.DataFrame([dict(e.row) for e in evaluations], columns=list(EVALUATION_COLUMNS))


def summarise(table: pd.DataFrame, *, role: str = "held_out") -> dict[str, float]:
    """Median RMS, median and minimum r, median |peak error| of one role's cycles (NaN when none)."""
    part = table[table["role"] == role]
    if part.empty:
        return {
            "n_cycles": 0,
            "rms_deg_median": math.nan,
            "r_median": math.nan,
            "r_min": math.nan,
            "abs_peak_error_deg_median": math.nan,
            "n_failed": 0,
        }
    return {
        "n_cycles": int(len(part)),
        "rms_deg_median": float(part["rms_deg"].median()),
        "r_median": float(part["r"].median()),
        "r_min": float(part["r"].min()),
        "abs_peak_error_deg_median": float(part["peak_error_deg"].abs().median()),
        "n_failed": int((part["error"] != "").sum()),
    }


# ---------------------------------------------------------------------------------------------------------
# Derived quantities (for comparison with a known truth)
# ---------------------------------------------------------------------------------------------------------
def _gained_delayed(
    time_s: np.ndarray,
    envelopes: Mapping[str, np.ndarray],
    mapping: ExcitationMapping,
    members: Sequence[str],
) -> list[np.ndarray]:
    """``g_m e_m(t - d)`` of every recorded member."""
    d = mapping.delay_s
    return [mapping.gain(m) * delayed(time_s, envelopes[m], d) for m in members if m in envelopes]


def group_drive(
    time_s: np.ndarray,
    envelopes: Mapping[str, np.ndarray],
    mapping: ExcitationMapping,
    members: Sequence[str],
) -> np.ndarray:
    """Net drive ``sum_{m in members} g_m e_m(t - d)`` (before the shape non-linearity)."""
    total = np.zeros_like(np.asarray(time_s, dtype=float))
    for x in _gained_delayed(time_s, envelopes, mapping, members):
        total = total + x
    return total


def group_excitation(
    time_s: np.ndarray,
    envelopes: Mapping[str, np.ndarray],
    mapping: ExcitationMapping,
    members: Sequence[str],
) -> np.ndarray:
    """Net excitation ``sum_{m in members} f_A(g_m e_m(t - d))`` (what the muscles receive)."""
    total = np.zeros_like(np.asarray(time_s, dtype=float))
    for x in _gained_delayed(time_s, envelopes, mapping, members):
        total = total + shape_nonlinearity(x, mapping.shape_a)
    return total
