"""EMG-driven forward dynamics of the elbow model (paper §2.3, §2.6): excitations in, motion and moments out.

No tracking, feedback or optimisation: prescribed excitations (linear between grid samples) drive
activation dynamics, Hill muscles (``emgsim.biomech.muscle``) and the elbow's rigid-body dynamics,
integrated on the excitation grid (``simulation.integrator`` in model.yaml): ``"dopri5"``, fixed-step
Dormand–Prince 5(4) landing on every sample (``emgsim.biomech.fixed_step``; steps no longer than
``max_step_s``), whose embedded error estimate is checked against ``max_local_error`` (a run that exceeds it
is repeated with its steps halved, and after four halvings with CVODES, which ``attrs["solver_stats"]``
records), or ``"cvodes"`` (BDF, ``rtol``/``atol``). The compliant tendon is stiff (hundreds of steps per
sample): it is always integrated with CVODES. Net elbow moment = sum of muscle moments + passive joint
moment. Every muscle is driven by ``max(excitation, min_excitation)`` (``muscle_defaults.min_excitation``),
absent muscles included (:func:`driving_excitation`); the OpenSim controls (:func:`controls_table`) carry the
same values.

Two engines compute the elbow acceleration:

* ``"symbolic"``: ``qdd = (tau - g(q)) / I`` with ``I`` and ``g(q) = g0 + gc cos q + gs sin q`` taken from
  Pinocchio's CRBA/RNEA (``emgsim.biomech.model.dynamics_terms``; exact for one revolute joint, tested against
  ``pin.aba``); the whole right-hand side is one compiled CasADi graph.
* ``"callback"``: ``pin.aba`` inside the graph as a ``casadi.Callback`` with the Jacobian from
  ``pin.computeABADerivatives`` (for models with more joints; slower, Python call per evaluation).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import casadi as ca
import numpy as np
import pinocchio as pin

from emgsim import errors
from emgsim.biomech import fixed_step
from emgsim.biomech import muscle as mus
from emgsim.biomech.columns import Columns
from emgsim.biomech.model import (
    ElbowModel,
    build_pinocchio_model,
    dynamics_terms,
    passive_moment_nm,
    surrogate_length_m,
)

if TYPE_CHECKING:
    # imported where a table is built (pandas is ~0.3 s of a fresh process: emgsim.biomech.columns)
    import pandas as pd


class SimulationError(errors.SimulationError):
    """A forward simulation failed; the message names the input and the simulated time of failure."""


@dataclass(frozen=True)
class SimulationOptions:
    """Integration options: the ``simulation`` block of ``config/model.yaml`` (:meth:`from_model`).

    Attributes:
        engine: ``"symbolic"`` or ``"callback"`` (see module docstring).
        tendon: ``"compliant"`` (state: normalised tendon force) or ``"rigid"``.
        rtol: CVODES relative tolerance.
        atol: CVODES absolute tolerance.
        max_num_steps: CVODES step limit.
        label: description of the input used in error messages (e.g. ``"P03 healthy"``).
        integrator: ``"cvodes"`` or ``"dopri5"`` (module docstring; a compliant tendon always uses CVODES).
        max_step_s: dopri5: the longest first-try step (s); each grid interval is split into equal steps.
        max_local_error: dopri5: the largest accepted local error estimate of one step (max over the states,
            in their units: rad, rad/s, activation); a run above it is repeated with steps halved, at most
            :data:`MAX_STEP_HALVINGS` times, then with CVODES.
        compile: dopri5: run the step and the outputs as compiled C
            (:func:`emgsim.biomech.fixed_step.compiled_dopri5`; the same results bit for bit, so not a model
            setting).
    """

    engine: str
    tendon: str
    rtol: float
    atol: float
    max_num_steps: int
    label: str = "simulation"
    integrator: str = "cvodes"
    max_step_s: float = 0.005
    max_local_error: float = 1e-6
    compile: bool = False

    def __post_init__(self) -> None:
        if self.engine not in ("symbolic", "callback"):
            raise ValueError(
                f"SimulationOptions.engine: expected 'symbolic' or 'callback', got {self.engine!r}"
            )
        if self.tendon not in ("compliant", "rigid"):
            raise ValueError(
                f"SimulationOptions.tendon: expected 'compliant' or 'rigid', got {self.tendon!r}"
            )
        if not (self.rtol > 0 and self.atol > 0):
            raise ValueError(f"SimulationOptions: rtol and atol must be > 0, got {self.rtol}, {self.atol}")
        if self.integrator not in ("cvodes", "dopri5"):
            raise ValueError(
                f"SimulationOptions.integrator: expected 'cvodes' or 'dopri5', got {self.integrator!r}"
            )
        if not (self.max_step_s > 0 and self.max_local_error > 0):
            raise ValueError(
                "SimulationOptions: max_step_s and max_local_error must be > 0, got "
                f"{self.max_step_s}, {self.max_local_error}"
            )

    @classmethod
    def from_model(cls, model: ElbowModel, **overrides: Any) -> SimulationOptions:
        """Options from ``model.simulation`` (the model.yaml block), with keyword overrides. The block's
        optional keys (``integrator``, ``max_step_s``, ``max_local_error``) default to the fields' defaults;
        ``compile`` is on when the environment sets ``EMGSIM_COMPILE=1``."""
        values = {k: model.simulation[k] for k in ("engine", "tendon", "rtol", "atol", "max_num_steps")}
        optional = ("integrator", "max_step_s", "max_local_error")
        values.update({k: model.simulation[k] for k in optional if k in model.simulation})
        values["compile"] = os.environ.get("EMGSIM_COMPILE", "") == "1"
        values.update(overrides)
        return cls(**values)


class PinocchioAbaCallback(ca.Callback):
    """``qdd = pin.aba(q, v, tau)`` as a CasADi callback with the analytical Jacobian of Pinocchio."""

    def __init__(self, name: str, pmodel: pin.Model, opts: dict | None = None) -> None:
        ca.Callback.__init__(self)
        self._pm = pmodel
        self._data = pmodel.createData()
        self._jac: ca.Callback | None = None
        self.n_eval = 0
        self.construct(name, opts or {})

    def get_n_in(self) -> int:
        return 3

    def get_n_out(self) -> int:
        return 1

    def get_name_in(self, i: int) -> str:
        return ("q", "v", "tau")[i]

    def get_name_out(self, i: int) -> str:
        return "qdd"

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(self._pm.nv, 1)

    def get_sparsity_out(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(self._pm.nv, 1)

    def eval(self, arg: list) -> list:
        self.n_eval += 1
        q, v, tau = (np.asarray(a, dtype=float).reshape(-1) for a in arg)
        return [pin.aba(self._pm, self._data, q, v, tau).copy()]

    def has_jacobian(self) -> bool:
        return True

    def get_jacobian(self, name: str, inames: list, onames: list, opts: dict) -> ca.Function:
        self._jac = _AbaJacobianCallback(name, self._pm, inames, onames, opts)
        return self._jac


class _AbaJacobianCallback(ca.Callback):
    """Jacobian of :class:`PinocchioAbaCallback` from ``pin.computeABADerivatives``."""

    def __init__(self, name: str, pmodel: pin.Model, inames: list, onames: list, opts: dict) -> None:
        ca.Callback.__init__(self)
        self._pm = pmodel
        self._data = pmodel.createData()
        self._inames = list(inames)
        self._onames = list(onames)
        self.construct(name, opts)

    def get_n_in(self) -> int:
        return 4  # q, v, tau, nominal output qdd

    def get_n_out(self) -> int:
        return 3  # d qdd / d q, d qdd / d v, d qdd / d tau

    def get_name_in(self, i: int) -> str:
        return self._inames[i]

    def get_name_out(self, i: int) -> str:
        return self._onames[i]

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(self._pm.nv, 1)

    def get_sparsity_out(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(self._pm.nv, self._pm.nv)

    def eval(self, arg: list) -> list:
        q, v, tau = (np.asarray(a, dtype=float).reshape(-1) for a in arg[:3])
        ddq_dq, ddq_dv, minv = pin.computeABADerivatives(self._pm, self._data, q, v, tau)
        return [np.asarray(ddq_dq).copy(), np.asarray(ddq_dv).copy(), np.asarray(minv).copy()]


def _surrogate_expr(model: ElbowModel, muscle: str, q: ca.SX) -> ca.SX:
    """Chebyshev surrogate of the musculotendon length as a CasADi expression (Clenshaw recurrence)."""
    s = model.surrogates[muscle]
    x = (2.0 * q - s.lo_rad - s.hi_rad) / (s.hi_rad - s.lo_rad)
    coef = s.coefficients
    b1: ca.SX | float = 0.0
    b2: ca.SX | float = 0.0
    for c in reversed(coef[1:]):
        b1, b2 = 2 * x * b1 - b2 + c, b1
    return x * b1 - b2 + coef[0]


@dataclass
class _Built:
    ode: ca.Function
    outputs: ca.Function
    n_state: int
    callback: PinocchioAbaCallback | None


@dataclass
class _MuscleTerms:
    moments: list
    forces: list
    fibers: list
    activation_derivatives: list
    tendon_force_derivatives: list
    fiber_velocity_residuals: list


def _muscle_terms(
    model: ElbowModel,
    *,
    q: ca.SX,
    qd: ca.SX,
    act: ca.SX,
    ftn: ca.SX,
    exc: ca.SX,
    compliant: bool,
    norm_fiber_velocity: ca.SX | None = None,
) -> _MuscleTerms:
    """Per-muscle moments, forces, fibre lengths and state derivatives (explicit or velocity-implicit)."""
    terms = _MuscleTerms([], [], [], [], [], [])
    for i, name in enumerate(model.muscles):
        p = model.parameters[name]
        length = _surrogate_expr(model, name, q)
        arm = -ca.jacobian(length, q)
        velocity = -arm * qd
        if compliant:
            extra = {} if norm_fiber_velocity is None else {"norm_fiber_velocity": norm_fiber_velocity[i]}
            out = mus.compliant_muscle(
                p,
                mt_length_m=length,
                mt_velocity_m_s=velocity,
                activation=act[i],
                norm_tendon_force=ftn[i],
                **extra,
            )
            terms.tendon_force_derivatives.append(out.norm_tendon_force_derivative)
            terms.fiber_velocity_residuals.append(out.fiber_velocity_residual)
        else:
            out = mus.rigid_muscle(p, mt_length_m=length, mt_velocity_m_s=velocity, activation=act[i])
            if norm_fiber_velocity is not None:
                # rigid tendon: the fibre velocity is kinematic; an algebraic one must equal it
                terms.fiber_velocity_residuals.append(norm_fiber_velocity[i] - out.norm_fiber_velocity)
        terms.activation_derivatives.append(
            mus.activation_derivative(
                exc[i],
                act[i],
                tau_act_s=p.activation_time_constant_s,
                tau_deact_s=p.deactivation_time_constant_s,
                smoothing=p.activation_smoothing,
            )
        )
        terms.forces.append(out.tendon_force_n)
        terms.fibers.append(out.fiber_length_m)
        terms.moments.append(out.tendon_force_n * arm)
    return terms


def _symbolic_acceleration(model: ElbowModel, *, q: ca.SX, tau: ca.SX) -> ca.SX:
    """``qdd = (tau - g(q)) / I`` with the Pinocchio-derived terms (module docstring, engine "symbolic")."""
    terms = dynamics_terms(model)
    gravity = terms.gravity_const_nm + terms.gravity_cos_nm * ca.cos(q) + terms.gravity_sin_nm * ca.sin(q)
    return (tau - gravity) / terms.inertia_kgm2


def implicit_ode(model: ElbowModel, *, tendon: str | None = None) -> ca.Function:
    """The right-hand side of :func:`simulate` in implicit form, for direct collocation.

    Same equations as the ``"symbolic"`` engine, except that the normalised fibre velocities are inputs: a
    collocation solver adds them as algebraic variables and drives ``fiber_velocity_residual`` to zero (De
    Groote et al. 2016 use the same implicit treatment). With a compliant tendon the residual is the fibre
    force balance, which ``simulate`` solves by Newton's method instead; with a rigid tendon the fibre
    velocity is kinematic and the residual is the difference to it. At a zero residual ``xdot`` equals the
    explicit ``xdot``. The excitation is used as given: a caller keeps it >= the muscles' ``min_excitation``
    (as the engine's :func:`driving_excitation` does).

    Args:
        model: the elbow model.
        tendon: ``"compliant"`` or ``"rigid"``; ``None``: ``model.simulation["tendon"]``.

    Returns:
        ``elbow_implicit_ode: (x[2+2n] (compliant) or x[2+n] (rigid), excitation[n], norm_fiber_velocity[n])
        -> (xdot, fiber_velocity_residual[n])``, an SX function (no callbacks, exact second derivatives).
    """
    tendon = str(model.simulation["tendon"]) if tendon is None else tendon
    if tendon not in ("compliant", "rigid"):
        raise ValueError(f"implicit_ode: tendon must be 'compliant' or 'rigid', got {tendon!r}")
    compliant = tendon == "compliant"
    n = len(model.muscles)
    q, qd = ca.SX.sym("q"), ca.SX.sym("qd")
    act = ca.SX.sym("activation", n)
    ftn = ca.SX.sym("norm_tendon_force", n if compliant else 0)
    exc = ca.SX.sym("excitation", n)
    vel = ca.SX.sym("norm_fiber_velocity", n)
    terms = _muscle_terms(
        model, q=q, qd=qd, act=act, ftn=ftn, exc=exc, compliant=compliant, norm_fiber_velocity=vel
    )
    tau = ca.sum1(ca.vertcat(*terms.moments)) + passive_moment_nm(model, angle_rad=q, velocity_rad_s=qd)
    qdd = _symbolic_acceleration(model, q=q, tau=tau)
    rhs = ca.vertcat(qd, qdd, *terms.activation_derivatives, *terms.tendon_force_derivatives)
    return ca.Function(
        "elbow_implicit_ode",
        [ca.vertcat(q, qd, act, ftn), exc, vel],
        [rhs, ca.vertcat(*terms.fiber_velocity_residuals)],
        ["x", "excitation", "norm_fiber_velocity"],
        ["xdot", "fiber_velocity_residual"],
    )


def _build(model: ElbowModel, options: SimulationOptions) -> _Built:
    """Symbolic right-hand side and output functions of the model."""
    n = len(model.muscles)
    compliant = options.tendon == "compliant"
    q = ca.SX.sym("q")
    qd = ca.SX.sym("qd")
    act = ca.SX.sym("activation", n)
    ftn = ca.SX.sym("norm_tendon_force", n) if compliant else ca.SX.sym("norm_tendon_force", 0)
    exc = ca.SX.sym("excitation", n)
    terms = _muscle_terms(model, q=q, qd=qd, act=act, ftn=ftn, exc=exc, compliant=compliant)
    moments, forces, fibers = terms.moments, terms.forces, terms.fibers
    dact, dft = terms.activation_derivatives, terms.tendon_force_derivatives
    muscle_moment = ca.sum1(ca.vertcat(*moments))
    passive = passive_moment_nm(model, angle_rad=q, velocity_rad_s=qd)
    tau = muscle_moment + passive
    callback = None
    if options.engine == "symbolic":
        qdd = _symbolic_acceleration(model, q=q, tau=tau)
    else:
        callback = PinocchioAbaCallback("pinocchio_aba", build_pinocchio_model(model))
        qm, qdm, taum = ca.MX.sym("q"), ca.MX.sym("qd"), ca.MX.sym("tau")
        aba = ca.Function("aba", [qm, qdm, taum], [callback(qm, qdm, taum)], ["q", "qd", "tau"], ["qdd"])
    x = ca.vertcat(q, qd, act, ftn)
    if callback is None:
        rhs = ca.vertcat(qd, qdd, *dact, *dft)
        ode = ca.Function("elbow_ode", [x, exc], [rhs], ["x", "excitation"], ["xdot"])
    else:
        # Muscle part stays SX; the callback enters through an MX wrapper.
        muscle_part = ca.Function(
            "muscle_part",
            [x, exc],
            [tau, ca.vertcat(*dact, *dft)],
            ["x", "excitation"],
            ["tau", "muscle_xdot"],
        )
        xm, em = ca.MX.sym("x", x.shape[0]), ca.MX.sym("excitation", n)
        taum_, mdot = muscle_part(xm, em)
        qdd_m = aba(xm[0], xm[1], taum_)
        ode = ca.Function(
            "elbow_ode", [xm, em], [ca.vertcat(xm[1], qdd_m, mdot)], ["x", "excitation"], ["xdot"]
        )
    outputs = ca.Function(
        "elbow_outputs",
        [x],
        [ca.vertcat(*fibers), ca.vertcat(*forces), ca.vertcat(*moments), passive, muscle_moment],
        ["x"],
        ["fiber_length_m", "force_n", "moment_nm", "passive_moment_nm", "net_muscle_moment_nm"],
    )
    return _Built(ode=ode, outputs=outputs, n_state=int(x.shape[0]), callback=callback)


def _validate_inputs(
    model: ElbowModel,
    time_s: np.ndarray,
    excitation: Mapping[str, np.ndarray],
    initial_angle_deg: float,
    label: str,
) -> tuple[np.ndarray, np.ndarray]:
    t = np.asarray(time_s, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"{label}: time_s must be a 1-D array with at least 2 samples, got shape {t.shape}")
    if not np.all(np.isfinite(t)) or not np.all(np.diff(t) > 0):
        raise ValueError(f"{label}: time_s must be finite and strictly increasing")
    unknown = sorted(set(excitation) - set(model.muscles))
    if unknown:
        raise ValueError(
            f"{label}: excitation for unknown muscle(s) {unknown}; model muscles {list(model.muscles)}"
        )
    e = np.zeros((len(model.muscles), t.size))
    for i, name in enumerate(model.muscles):
        if name not in excitation:
            continue  # no EMG: zero excitation, passive only (paper §2.3)
        values = np.asarray(excitation[name], dtype=float)
        if values.shape != t.shape:
            raise ValueError(f"{label}: excitation[{name!r}] has shape {values.shape}, time_s has {t.shape}")
        if not np.all(np.isfinite(values)):
            raise ValueError(f"{label}: excitation[{name!r}] contains non-finite values")
        if values.min() < 0.0 or values.max() > 1.0:
            raise ValueError(
                f"{label}: excitation[{name!r}] must lie in [0, 1], got range "
                f"[{values.min():.4g}, {values.max():.4g}]"
            )
        e[i] = values
    if not np.isfinite(initial_angle_deg):
        raise ValueError(f"{label}: initial_angle_deg must be finite, got {initial_angle_deg}")
    return t, e


def min_excitations(model: ElbowModel) -> np.ndarray:
    """Per muscle (model order), the lower bound of its driving excitation (model.yaml ``min_excitation``)."""
    return np.array([model.parameters[m].min_excitation for m in model.muscles], dtype=float)


def driving_excitation(model: ElbowModel, excitation: np.ndarray) -> tuple[np.ndarray, dict[str, float]]:
    """The excitations that drive the muscles: ``max(excitation, min_excitation)`` per muscle.

    Args:
        model: the elbow model.
        excitation: prescribed excitations, shape (muscles, samples), model order (absent muscles 0).

    Returns:
        The driving excitations (same shape) and, per muscle, the fraction of samples raised to the floor.
    """
    e = np.asarray(excitation, dtype=float)
    floor = min_excitations(model)[:, None]
    raised = e < floor
    return np.maximum(e, floor), {m: float(raised[i].mean()) for i, m in enumerate(model.muscles)}


def muscle_model_metadata(model: ElbowModel, *, tendon: str | None = None) -> dict[str, Any]:
    """What a simulation records of its muscle model beyond the model file's hash (the simulation parquet's
    ``muscle_model`` metadata): the tendon model (default: ``model.simulation["tendon"]``), the fibre damping
    and the excitation floor, per muscle."""
    return {
        "tendon": str(model.simulation["tendon"]) if tendon is None else tendon,
        "fiber_damping": {m: model.parameters[m].fiber_damping for m in model.muscles},
        "min_excitation": {m: model.parameters[m].min_excitation for m in model.muscles},
    }


def solver_metadata(df: pd.DataFrame) -> dict[str, Any]:
    """What a simulation records of how it was integrated (the simulation parquet's ``solver`` metadata): the
    integrator, its steps and, for dopri5, the steps per sample, the largest local error estimate and why
    CVODES took over if it did. Not whether the compiled step came from the cache (that depends on the
    machine, not on the inputs)."""
    stats = df.attrs["solver_stats"]
    keep = ("integrator", "n_steps", "steps_per_interval", "max_local_error", "fallback")
    return {k: stats[k] for k in keep if k in stats}


def initial_state(
    model: ElbowModel, *, initial_angle_deg: float, excitation0: np.ndarray, tendon: str
) -> np.ndarray:
    """Initial state: given angle, zero velocity, activation = excitation, muscles in static equilibrium.

    Args:
        model: the elbow model.
        initial_angle_deg: elbow angle at t0 (deg).
        excitation0: excitation of every muscle at t0 (model order).
        tendon: ``"compliant"`` or ``"rigid"``.

    Returns:
        State vector ``[q, qd, activations..., normalised tendon forces...]``.
    """
    q0 = np.deg2rad(initial_angle_deg)
    state = [q0, 0.0, *excitation0]
    if tendon == "compliant":
        for i, name in enumerate(model.muscles):
            length = float(surrogate_length_m(model, name, np.array(q0)))
            state.append(
                mus.equilibrium_norm_tendon_force(
                    model.parameters[name], mt_length_m=length, activation=float(excitation0[i])
                )
            )
    return np.array(state, dtype=float)


#: dopri5: how often a run's steps are halved before it is handed to CVODES (``max_step_s`` / 16)
MAX_STEP_HALVINGS = 4


class Simulator:
    """Reusable forward simulator: builds the CasADi graph once per (model, options)."""

    def __init__(self, model: ElbowModel, options: SimulationOptions) -> None:
        self.model = model
        self.options = options
        self._built = _build(model, options)
        n = len(model.muscles)
        x = ca.MX.sym("x", self._built.n_state)
        u = ca.MX.sym("u", 2 * n + 1)  # excitation at interval start, slope, interval start time
        t = ca.MX.sym("t")
        e = u[:n] + u[n : 2 * n] * (t - u[2 * n])
        self._dae = {"x": x, "u": u, "t": t, "ode": self._built.ode(x, e)}
        self._integrators: dict[bytes, ca.Function] = {}
        self._step: ca.Function | None = None
        self._output_function = self._built.outputs  # compiled with the dopri5 step when options.compile
        # dopri5: the step over n steps, and the outputs over n samples, by n; kept for every length a
        # simulator meets (a halved run needs two, a calibration's cycles several; each is a small graph)
        self._accumulators: dict[int, ca.Function] = {}
        self._output_maps: dict[int, ca.Function] = {}
        self.compile_status = ""
        self.last_stats: dict[str, Any] = {}

    def _dopri5_step(self) -> ca.Function:
        if self._step is None:
            sizes = {"n_state": self._built.n_state, "n_input": len(self.model.muscles)}
            if self.options.compile:
                self._step, self._output_function, self.compile_status = fixed_step.compiled_dopri5(
                    self._built.ode, self._built.outputs, **sizes
                )
            else:
                self._step = fixed_step.dopri5_step(self._built.ode, **sizes)
        return self._step

    def _accumulator(self, n_steps: int) -> ca.Function:
        if n_steps not in self._accumulators:
            self._accumulators[n_steps] = self._dopri5_step().mapaccum("emgsim_dopri5", n_steps)
        return self._accumulators[n_steps]

    def _outputs(self, n_samples: int) -> ca.Function:
        if n_samples not in self._output_maps:
            self._output_maps[n_samples] = self._output_function.map(n_samples)
        return self._output_maps[n_samples]

    def _integrator(self, t: np.ndarray) -> ca.Function:
        key = t.tobytes()
        if key not in self._integrators:
            opts = {
                "abstol": self.options.atol,
                "reltol": self.options.rtol,
                "max_num_steps": self.options.max_num_steps,
                "linear_multistep_method": "bdf",
                "newton_scheme": "direct",
            }
            self._integrators = {key: ca.integrator("cvodes", "cvodes", self._dae, float(t[0]), t[1:], opts)}
        return self._integrators[key]

    def _run_cvodes(self, t: np.ndarray, x0: np.ndarray, drive: np.ndarray, label: str) -> np.ndarray:
        """States on the grid (initial state first) from CVODES; ``last_stats`` from its counters."""
        slope = np.diff(drive, axis=1) / np.diff(t)
        u = np.vstack([drive[:, :-1], slope, t[None, :-1]])
        integ = self._integrator(t)
        try:
            xf = np.asarray(integ(x0=x0, u=u)["xf"])
        except RuntimeError as exc:
            stats = integ.stats()
            t_fail = stats.get("tcur", float("nan"))
            raise SimulationError(f"{label}: integration failed at t = {t_fail:.6g} s ({exc})") from exc
        stats = integ.stats()
        self.last_stats = {
            "integrator": "cvodes",
            "n_rhs": int(stats.get("nfevals", 0)),
            "n_steps": int(stats.get("nsteps", 0)),
            "n_jac": int(stats.get("n_call_jacF", 0)),
        }
        return np.hstack([x0[:, None], xf])

    def _run_dopri5(self, t: np.ndarray, x0: np.ndarray, drive: np.ndarray) -> tuple[np.ndarray | None, str]:
        """States on the grid from fixed-step Dormand–Prince, halving the steps while the largest local error
        estimate exceeds ``max_local_error`` (at most :data:`MAX_STEP_HALVINGS` times); ``None`` and why if
        that does not get it below."""
        k = fixed_step.substeps(t, self.options.max_step_s)
        self.last_stats = {}
        for _ in range(MAX_STEP_HALVINGS + 1):
            accumulate = self._accumulator((t.size - 1) * k)
            result = fixed_step.integrate(
                accumulate, self._built.ode, x0=x0, time_s=t, drive=drive, n_substeps=k
            )
            self.last_stats = {
                "integrator": "dopri5",
                "n_rhs": self.last_stats.get("n_rhs", 0) + 6 * result.n_steps + 1,
                "n_steps": result.n_steps,
                "steps_per_interval": k,
                "max_local_error": result.max_local_error,
                **({"compiled": self.compile_status} if self.compile_status else {}),
            }
            if result.max_local_error <= self.options.max_local_error:
                return result.states, ""
            k *= 2
        return None, (
            f"dopri5 local error estimate {result.max_local_error:.3g} > max_local_error "
            f"{self.options.max_local_error:.3g} at t = {result.argmax_time_s:.6g} s with "
            f"{result.n_steps // (t.size - 1)} steps per interval; repeated with CVODES"
        )

    def run(
        self,
        *,
        time_s: np.ndarray,
        excitation: Mapping[str, np.ndarray],
        initial_angle_deg: float,
        label: str | None = None,
    ) -> pd.DataFrame:
        """Simulate; see :func:`simulate`. ``label`` names this run in errors (default ``options.label``), so
        one simulator (its graph and integrator built once) can run several scenarios."""
        return self.run_columns(
            time_s=time_s, excitation=excitation, initial_angle_deg=initial_angle_deg, label=label
        ).to_frame()

    def run_columns(
        self,
        *,
        time_s: np.ndarray,
        excitation: Mapping[str, np.ndarray],
        initial_angle_deg: float,
        label: str | None = None,
    ) -> Columns:
        """:meth:`run` without pandas: the same columns, values and ``attrs`` (``run`` is this, as a
        DataFrame)."""
        label = self.options.label if label is None else label
        model = self.model
        t, e = _validate_inputs(model, time_s, excitation, initial_angle_deg, label)
        n = len(model.muscles)
        drive, raised = driving_excitation(model, e)
        x0 = initial_state(
            model, initial_angle_deg=initial_angle_deg, excitation0=drive[:, 0], tendon=self.options.tendon
        )
        # dopri5 is explicit: only for the rigid tendon (the compliant tendon is stiff; CVODES, BDF)
        explicit = self.options.integrator == "dopri5" and self.options.tendon == "rigid"
        states, fallback = self._run_dopri5(t, x0, drive) if explicit else (None, "")
        if states is None:
            states = self._run_cvodes(t, x0, drive, label)
            if fallback:
                self.last_stats["fallback"] = fallback
        bad = ~np.all(np.isfinite(states), axis=0)
        if bad.any():
            k = int(np.argmax(bad))
            raise SimulationError(f"{label}: non-finite state at t = {t[k]:.6g} s")
        sur = model.surrogates[model.muscles[0]]
        outside = (states[0] < sur.lo_rad) | (states[0] > sur.hi_rad)
        if outside.any():
            k = int(np.argmax(outside))
            lo_deg, hi_deg = np.rad2deg(sur.lo_rad), np.rad2deg(sur.hi_rad)
            raise SimulationError(
                f"{label}: elbow angle {np.rad2deg(states[0, k]):.1f} deg at t = {t[k]:.6g} s left the "
                f"validity range of the path surrogates [{lo_deg:.0f}, {hi_deg:.0f}] deg "
                "(surrogate.fit_range_deg in model.yaml)"
            )
        fib, force, moment, passive, net_muscle = fixed_step.call_dense(self._outputs(t.size), states)
        data: dict[str, np.ndarray] = {
            "time_s": t,
            "angle_deg": np.rad2deg(states[0]),
            "velocity_deg_s": np.rad2deg(states[1]),
        }
        for i, name in enumerate(model.muscles):
            data[f"{name}_excitation"] = e[i]
            data[f"{name}_activation"] = states[2 + i]
            data[f"{name}_fiber_length_m"] = fib[i]
            data[f"{name}_force_n"] = force[i]
            data[f"{name}_moment_nm"] = moment[i]
        data["passive_moment_nm"] = passive.reshape(-1)
        data["net_muscle_moment_nm"] = net_muscle.reshape(-1)
        data["net_moment_nm"] = data["net_muscle_moment_nm"] + data["passive_moment_nm"]
        # one float64 block (the columns are all float64): a fraction of a dict-of-columns frame's cost
        table = np.column_stack(list(data.values()))
        finite = np.isfinite(table).all(axis=1)
        if not finite.all():
            k = int(np.argmax(~finite))
            raise SimulationError(f"{label}: non-finite output at t = {t[k]:.6g} s")
        attrs: dict[str, Any] = {}
        if self.options.tendon == "compliant":
            attrs["norm_tendon_force"] = {m: states[2 + n + i].tolist() for i, m in enumerate(model.muscles)}
        attrs["solver_stats"] = dict(self.last_stats)
        attrs["min_excitation"] = {
            "value": {m: model.parameters[m].min_excitation for m in model.muscles},
            "raised_fraction": raised,
        }
        attrs["tendon"] = self.options.tendon
        return Columns(tuple(data), table, attrs)


def simulate(
    model: ElbowModel,
    *,
    time_s: np.ndarray,
    excitation: Mapping[str, np.ndarray],
    initial_angle_deg: float,
    options: SimulationOptions,
) -> pd.DataFrame:
    """Forward-simulate the elbow driven by prescribed excitations.

    Args:
        model: the elbow model.
        time_s: excitation grid (s), strictly increasing; the outputs are on this grid.
        excitation: per muscle, excitation in [0, 1] on ``time_s`` (linear in between). Muscles missing
            from the mapping get zero excitation (passive only, paper §2.3). Every muscle is driven by
            ``max(excitation, min_excitation)`` (:func:`driving_excitation`; ``min_excitation`` in model.yaml
            ``muscle_defaults``), absent muscles included.
        initial_angle_deg: elbow angle at ``time_s[0]`` (deg); velocity 0, activation = driving excitation,
            muscles in static equilibrium.
        options: integration options.

    Returns:
        Table with ``time_s, angle_deg, velocity_deg_s``, per muscle ``{m}_excitation, {m}_activation,
        {m}_fiber_length_m, {m}_force_n, {m}_moment_nm``, then ``passive_moment_nm, net_muscle_moment_nm,
        net_moment_nm`` (docs/DESIGN.md); ``{m}_excitation`` is the prescribed excitation (before the floor).
        ``attrs["solver_stats"]`` holds the integrator, RHS evaluations and steps (dopri5: also the largest
        local error estimate, and ``fallback`` when CVODES repeated the run), ``attrs["min_excitation"]`` the
        floor per muscle (``value``) and the fraction of samples it raised (``raised_fraction``),
        ``attrs["tendon"]`` the tendon model.

    Raises:
        ValueError: invalid inputs (names ``options.label`` and the field).
        SimulationError: integrator failure, non-finite state, or an angle outside the surrogates' fit range
            (names ``options.label`` and the time).
    """
    return Simulator(model, options).run(
        time_s=time_s, excitation=excitation, initial_angle_deg=initial_angle_deg
    )


def cycle_plausibility(
    df: pd.DataFrame, model: ElbowModel, *, limit_margin_deg: float = 2.0
) -> dict[str, float]:
    """Healthy-cycle plausibility figures (issue 4 §5) of one simulated flexion-extension cycle.

    Args:
        df: output of :func:`simulate` for one cycle.
        model: the model (for its range).
        limit_margin_deg: an angle within this distance of (or beyond) a range limit counts as "at the limit".

    Returns:
        ``peak_flexion_deg``, ``return_error_deg`` (|last - first| angle), ``fraction_at_limit`` (of the
        samples), ``min_angle_deg``.
    """
    angle = df["angle_deg"].to_numpy()
    lo, hi = model.range_deg
    at_limit = (angle <= lo + limit_margin_deg) | (angle >= hi - limit_margin_deg)
    return {
        "peak_flexion_deg": float(angle.max()),
        "min_angle_deg": float(angle.min()),
        "return_error_deg": float(abs(angle[-1] - angle[0])),
        "fraction_at_limit": float(at_limit.mean()),
    }


def states_table(df: pd.DataFrame, model: ElbowModel) -> pd.DataFrame:
    """OpenSim-style states table (angles in degrees) of a simulation: coordinate value/speed, activations.

    Column names follow OpenSim 4 state paths, e.g. ``/jointset/r_elbow/r_elbow_flex/value`` and
    ``/forceset/BRA/activation``.

    Args:
        df: output of :func:`simulate`.
        model: the model simulated.

    Returns:
        Table whose first column is ``time``.
    """
    import pandas as pd  # noqa: PLC0415 - see the TYPE_CHECKING import

    coord = f"/jointset/r_elbow/{model.elbow_name}"
    data = {
        "time": df["time_s"].to_numpy(),
        f"{coord}/value": df["angle_deg"].to_numpy(),
        f"{coord}/speed": df["velocity_deg_s"].to_numpy(),
    }
    for m in model.muscles:
        data[f"/forceset/{m}/activation"] = df[f"{m}_activation"].to_numpy()
    if "norm_tendon_force" in df.attrs:
        for m in model.muscles:
            data[f"/forceset/{m}/normalized_tendon_force"] = np.asarray(df.attrs["norm_tendon_force"][m])
    return pd.DataFrame(data)


def opensim_states_table(df: pd.DataFrame, model: ElbowModel, *, tendon: str) -> pd.DataFrame:
    """The states of a simulation in OpenSim 4.6's own convention (what its ``Manager`` writes).

    SI units (coordinate in rad, speed in rad/s; the file is written with ``inDegrees=no``) and exactly the
    state variables of the exported model (``emgsim.biomech.osim_export``): coordinate value and speed, every
    muscle's ``activation`` and, with a compliant tendon, its ``normalized_tendon_force`` (tendon force /
    max isometric force), so OpenSim's ``StatesTrajectory.createFromStatesTable`` accepts it as is.

    Args:
        df: output of :func:`simulate`, or the simulation table read back from its parquet file.
        model: the model simulated.
        tendon: the tendon model simulated (``"compliant"`` or ``"rigid"``).

    Returns:
        Table whose first column is ``time``.
    """
    if tendon not in ("compliant", "rigid"):
        raise ValueError(f"opensim_states_table: tendon must be 'compliant' or 'rigid', got {tendon!r}")
    import pandas as pd  # noqa: PLC0415 - see the TYPE_CHECKING import

    coord = f"/jointset/r_elbow/{model.elbow_name}"
    data = {
        "time": df["time_s"].to_numpy(),
        f"{coord}/value": np.deg2rad(df["angle_deg"].to_numpy()),
        f"{coord}/speed": np.deg2rad(df["velocity_deg_s"].to_numpy()),
    }
    for m in model.muscles:
        data[f"/forceset/{m}/activation"] = df[f"{m}_activation"].to_numpy()
    if tendon == "compliant":
        for m in model.muscles:
            force = df[f"{m}_force_n"].to_numpy() / model.parameters[m].max_isometric_force_n
            data[f"/forceset/{m}/normalized_tendon_force"] = force
    return pd.DataFrame(data)


def controls_table(df: pd.DataFrame, model: ElbowModel) -> pd.DataFrame:
    """OpenSim controls table of a simulation: per muscle the excitation that drives it.

    That is ``max({m}_excitation, min_excitation)`` (:func:`driving_excitation`), what the engine integrated,
    so that OpenSim driven by this table integrates the same model inputs.

    Args:
        df: output of :func:`simulate` (or any table with ``time_s`` and ``{m}_excitation`` columns).
        model: the model.

    Returns:
        Table with ``time`` and one column per muscle.
    """
    import pandas as pd  # noqa: PLC0415 - see the TYPE_CHECKING import

    prescribed = np.vstack([df[f"{m}_excitation"].to_numpy() for m in model.muscles])
    drive, _ = driving_excitation(model, prescribed)
    return pd.DataFrame(
        {"time": df["time_s"].to_numpy(), **{m: drive[i] for i, m in enumerate(model.muscles)}}
    )


def write_outputs(
    df: pd.DataFrame, model: ElbowModel, directory: Path | str, *, stem: str
) -> dict[str, Path]:
    """Write a simulation as ``{stem}.parquet``, ``{stem}_states.sto`` and ``{stem}_controls.sto``.

    Args:
        df: output of :func:`simulate`.
        model: the model simulated.
        directory: output directory (created).
        stem: file-name stem, e.g. ``"P03_healthy"``.

    Returns:
        ``{"table", "states", "controls"}`` paths.
    """
    import pandas as pd  # noqa: PLC0415 - see the TYPE_CHECKING import

    from emgsim.biomech.sto import write_sto

    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    table = directory / f"{stem}.parquet"
    plain = pd.DataFrame({c: df[c].to_numpy() for c in df.columns})  # attrs are not part of the table
    plain.to_parquet(table, index=False)
    states = write_sto(
        directory / f"{stem}_states.sto", states_table(df, model), name=f"{stem}_states", in_degrees=True
    )
    controls = write_sto(
        directory / f"{stem}_controls.sto",
        controls_table(df, model),
        name=f"{stem}_controls",
        in_degrees=False,
    )
    return {"table": table, "states": states, "controls": controls}
