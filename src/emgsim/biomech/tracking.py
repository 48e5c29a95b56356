"""Direct-collocation tracking of an elbow angle with the project's own EMG-driven elbow dynamics.

Like OpenSim Moco's ``MocoTrack``: find the muscle excitations ``u(t)`` that make the model follow a target
angle, by minimising

    J = w_q h sum_k (q_k - q*_k)^2  +  w_u integral sum_m u_m^2 dt  +  w_du integral sum_m (du_m/dt)^2 dt

subject to the dynamics of :func:`emgsim.biomech.simulate.simulate` (the model's tendon, compliant or rigid;
activation dynamics, Hill muscles, rigid-body elbow with the passive joint moment), excitations in
``[u_floor(t), 1]`` (a caller keeps ``u_floor`` >= the muscles' ``min_excitation``), activation and
(compliant) tendon-force states within bounds, a start at the static rest equilibrium (zero velocity) and,
optionally, an end at that same equilibrium. The target is sampled on the excitation grid (``q*_k``; Moco also
evaluates the tracking cost on its mesh).

Transcription:

* The excitation grid of :func:`emgsim.biomech.simulate.simulate` is the control mesh: the decision
  variables are the excitations at the grid samples and the excitation is linear in between, exactly what
  ``simulate`` feeds to CVODES, so an open-loop replay of the solution differs from the collocation only by
  the collocation error (checked by :func:`check_replay`).
* Inside each grid interval, the states are a polynomial of degree ``d`` (default 3) collocated at the
  Radau IIA (or Gauss-Legendre) points (CasADi ``collocation_points`` / ``collocation_coeff``).
* The right-hand side is :func:`emgsim.biomech.simulate.implicit_ode`: the same equations as ``simulate``'s
  ``"symbolic"`` engine, with each muscle's normalised fibre velocity an algebraic variable at every
  collocation point and its fibre force balance an equality constraint (De Groote et al. 2016, Ann Biomed Eng
  44:2922, use this implicit form); ``simulate`` solves that balance by Newton's method instead. With a rigid
  tendon the constraint ties the algebraic velocity to the kinematic one.
* The excitation-rate integral of a piecewise-linear excitation is ``sum (u_{k+1} - u_k)^2 / h`` and the
  effort integral ``h/3 sum (u_k^2 + u_k u_{k+1} + u_{k+1}^2)``, both exact.

The NLP is built with ``casadi.Opti`` and solved by IPOPT (MUMPS); a solve that does not converge raises
:class:`TrackingError` naming the problem's label and IPOPT's return status.
"""

from __future__ import annotations

import atexit
import gc
import os
import shutil
import tempfile
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np
from scipy.optimize import brentq

from emgsim.biomech.model import ElbowModel
from emgsim.biomech.simulate import SimulationOptions, implicit_ode, initial_state, simulate
from emgsim.errors import SimulationError


class TrackingError(SimulationError):
    """The tracking problem is ill-posed or IPOPT did not converge; the message names the problem."""


class ReplayError(SimulationError):
    """An open-loop replay of a tracking solution does not reproduce the collocation angle."""


@dataclass(frozen=True)
class TrackingWeights:
    """Cost weights (see the module docstring).

    Attributes:
        angle_per_deg2_s: ``w_q`` per squared degree of tracking error per second (1/(deg^2 s)).
        excitation_per_s: ``w_u`` of the excitation effort integral (1/s).
        excitation_rate_s: ``w_du`` of the excitation-rate integral (s).
    """

    angle_per_deg2_s: float
    excitation_per_s: float
    excitation_rate_s: float

    def __post_init__(self) -> None:
        for name in ("angle_per_deg2_s", "excitation_per_s", "excitation_rate_s"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0.0):
                raise ValueError(f"TrackingWeights.{name}: expected a finite value >= 0, got {value}")
        if self.angle_per_deg2_s == 0.0:
            raise ValueError("TrackingWeights.angle_per_deg2_s: must be > 0 (nothing would be tracked)")


@dataclass(frozen=True)
class TrackingBounds:
    """Box bounds of the states and algebraic variables (the excitation floor is part of the problem).

    Attributes:
        activation: (lower, upper) activation.
        norm_tendon_force: (lower, upper) normalised tendon force.
        norm_fiber_velocity: (lower, upper) normalised fibre velocity (fibre lengths per second / vmax).
        angle_deg: (lower, upper) elbow angle (deg); keep it inside the path surrogates' fit range.
    """

    activation: tuple[float, float] = (0.0, 1.0)
    norm_tendon_force: tuple[float, float] = (0.0, 2.0)
    norm_fiber_velocity: tuple[float, float] = (-1.0, 1.0)
    angle_deg: tuple[float, float] = (-10.0, 140.0)

    def __post_init__(self) -> None:
        for name in ("activation", "norm_tendon_force", "norm_fiber_velocity", "angle_deg"):
            lo, hi = getattr(self, name)
            if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
                raise ValueError(f"TrackingBounds.{name}: expected finite (lower, upper), lower < upper")


@dataclass(frozen=True)
class TrackingOptions:
    """Transcription and solver settings.

    Attributes:
        weights: cost weights.
        bounds: variable bounds.
        degree: collocation polynomial degree per grid interval.
        scheme: ``"radau"`` (Radau IIA) or ``"legendre"`` (Gauss-Legendre).
        ipopt_tol: IPOPT ``tol`` (overall NLP error).
        ipopt_constr_viol_tol: IPOPT ``constr_viol_tol`` (absolute constraint violation).
        ipopt_max_iter: IPOPT ``max_iter``.
        end_at_rest: constrain the final state and excitation to the rest equilibrium.
        jit: JIT-compile the dynamics and their derivatives with the system C compiler (CasADi
            ``compiler="shell"``; needs ``cc``): same equations, about 5x faster derivative evaluation.
        label: names the problem in error messages (e.g. ``"P01 trial01 cycle 3"``).
    """

    weights: TrackingWeights
    bounds: TrackingBounds = field(default_factory=TrackingBounds)
    degree: int = 3
    scheme: str = "radau"
    ipopt_tol: float = 1e-8
    ipopt_constr_viol_tol: float = 1e-10
    ipopt_max_iter: int = 500
    end_at_rest: bool = True
    jit: bool = False
    label: str = "tracking"

    def __post_init__(self) -> None:
        if self.scheme not in ("radau", "legendre"):
            raise ValueError(f"TrackingOptions.scheme: expected 'radau' or 'legendre', got {self.scheme!r}")
        if not 1 <= self.degree <= 9:
            raise ValueError(f"TrackingOptions.degree: expected 1..9, got {self.degree}")


@dataclass(frozen=True)
class RestEquilibrium:
    """Static rest equilibrium under a constant excitation: zero velocity, zero acceleration.

    Attributes:
        angle_deg: equilibrium elbow angle (deg).
        excitation: constant excitation per muscle (model order).
        state: state vector ``[q, 0, activations = excitation]`` and, with a compliant tendon, the
            equilibrium tendon forces.
    """

    angle_deg: float
    excitation: np.ndarray
    state: np.ndarray


@dataclass(frozen=True)
class TrackingSolution:
    """Solution of one tracking problem, on the excitation grid.

    Attributes:
        time_s: the excitation grid (s).
        muscles: model muscle names (row order of ``excitation`` and of the muscle states).
        excitation: excitation per muscle and grid sample, shape (muscles, samples).
        states: state at every grid sample, shape (2 + 2 muscles (compliant) or 2 + muscles, samples).
        angle_deg: collocation angle on the grid (deg).
        target_angle_deg: the target on the grid (deg).
        start_angle_deg: the angle of the initial (rest) state (deg).
        objective: the optimal cost.
        iterations: IPOPT iterations.
        solve_time_s: wall time of the IPOPT solve (s).
        return_status: IPOPT's return status.
    """

    time_s: np.ndarray
    muscles: tuple[str, ...]
    excitation: np.ndarray
    states: np.ndarray
    angle_deg: np.ndarray
    target_angle_deg: np.ndarray
    start_angle_deg: float
    objective: float
    iterations: int
    solve_time_s: float
    return_status: str

    @property
    def tracking_rms_deg(self) -> float:
        """RMS of collocation angle minus target over the grid (deg)."""
        return float(np.sqrt(np.mean((self.angle_deg - self.target_angle_deg) ** 2)))

    def excitation_dict(self) -> dict[str, np.ndarray]:
        """Excitation per muscle, clipped to [0, 1] against IPOPT's bound relaxation (~1e-8)."""
        return {m: np.clip(self.excitation[i], 0.0, 1.0) for i, m in enumerate(self.muscles)}


def _static_acceleration(
    model: ElbowModel, ode: ca.Function, angle_deg: float, excitation: np.ndarray
) -> tuple[float, np.ndarray]:
    """Elbow acceleration (rad/s^2) at zero velocity, activation = excitation, tendons in equilibrium."""
    tendon = str(model.simulation["tendon"])
    x = initial_state(model, initial_angle_deg=angle_deg, excitation0=excitation, tendon=tendon)
    xdot, _ = ode(x, excitation, np.zeros(len(model.muscles)))
    return float(xdot[1]), x


def rest_equilibrium(
    model: ElbowModel, excitation: Mapping[str, float], *, search_deg: tuple[float, float] = (-5.0, 60.0)
) -> RestEquilibrium:
    """The angle at which the elbow rests under constant excitations (Brent's method on the acceleration).

    At this angle, with zero velocity, activation equal to the excitation and every tendon in static
    equilibrium (:func:`emgsim.biomech.simulate.initial_state`), all state derivatives vanish, so a simulation
    started there under the same excitations stays there.

    Args:
        model: the elbow model.
        excitation: constant excitation per muscle; muscles not listed get 0.
        search_deg: bracket of the equilibrium angle (deg).

    Raises:
        TrackingError: no sign change of the acceleration within ``search_deg``.
    """
    unknown = sorted(set(excitation) - set(model.muscles))
    if unknown:
        raise TrackingError(f"rest_equilibrium: unknown muscle(s) {unknown}")
    e = np.array([float(excitation.get(m, 0.0)) for m in model.muscles])
    ode = implicit_ode(model)
    lo, hi = search_deg
    a_lo, a_hi = _static_acceleration(model, ode, lo, e)[0], _static_acceleration(model, ode, hi, e)[0]
    if not (a_lo > 0.0 > a_hi):
        raise TrackingError(
            f"rest_equilibrium: no stable rest angle in [{lo}, {hi}] deg for excitation "
            f"{dict(zip(model.muscles, e.round(4).tolist(), strict=True))} (static accelerations "
            f"{a_lo:.3g}, {a_hi:.3g} rad/s^2 at the bracket ends)"
        )
    angle = brentq(lambda q: _static_acceleration(model, ode, q, e)[0], lo, hi, xtol=1e-12, rtol=1e-14)
    return RestEquilibrium(float(angle), e, _static_acceleration(model, ode, angle, e)[1])


_COMPILED: dict[tuple[int, str], ca.Function] = {}
#: CasADi caches a function's derivatives only while something references them: the first NLPs built on a
#: compiled function are kept alive so that later NLPs reuse its compiled derivatives instead of recompiling.
_KEEP_ALIVE: dict[tuple[int, str], list[ca.Opti]] = {}
_KEEP_ALIVE_COUNT = 2


_JIT_FOLDER: list[Path] = []


def _jit_folder() -> Path:
    """A private temporary folder for the JIT sources and libraries (removed at interpreter exit)."""
    if not _JIT_FOLDER:
        folder = Path(tempfile.mkdtemp(prefix="emgsim_jit_"))
        atexit.register(_remove_jit_folder, folder)
        _JIT_FOLDER.append(folder)
    return _JIT_FOLDER[0]


def _remove_jit_folder(folder: Path) -> None:
    """Release the compiled functions (CasADi deletes its own files then), then remove the folder."""
    _KEEP_ALIVE.clear()
    _COMPILED.clear()
    gc.collect()
    shutil.rmtree(folder, ignore_errors=True)


def collocation_ode(model: ElbowModel, *, jit: bool) -> ca.Function:
    """:func:`emgsim.biomech.simulate.implicit_ode`, optionally JIT-compiled (with its derivatives) by the
    system C compiler; compiled once per model and process (the same arithmetic, 5x faster second
    derivatives)."""
    ode = implicit_ode(model)
    if not jit:
        return ode
    key = (id(model), model.source)
    if key not in _COMPILED:
        folder = _jit_folder()
        jit_opts = {
            "jit": True,
            "compiler": "shell",
            "jit_name": "elbow_jit",
            "jit_options": {"flags": ["-O1"], "verbose": False, "directory": f"{folder}{os.sep}"},
        }
        args = [ca.SX.sym(name, ode.size1_in(i)) for i, name in enumerate(ode.name_in())]
        _COMPILED[key] = ca.Function(  # type: ignore[call-overload]
            "elbow_implicit_ode_jit",
            args,
            ode(*args),
            ode.name_in(),
            ode.name_out(),
            {**jit_opts, "der_options": jit_opts},
        )
    return _COMPILED[key]


def _grid_step(time_s: np.ndarray, label: str) -> float:
    t = np.asarray(time_s, dtype=float)
    if t.ndim != 1 or t.size < 3:
        raise TrackingError(f"{label}: time_s must be a 1-D grid of at least 3 samples, got shape {t.shape}")
    steps = np.diff(t)
    h = float(np.mean(steps))
    if not (h > 0.0 and np.allclose(steps, h, rtol=1e-9, atol=1e-12)):
        raise TrackingError(f"{label}: time_s must be uniform and increasing (the excitation grid)")
    return h


def _floor_array(
    model: ElbowModel, floor: Mapping[str, np.ndarray | float], n_samples: int, label: str
) -> np.ndarray:
    """Excitation lower bounds, shape (muscles, samples)."""
    out = np.zeros((len(model.muscles), n_samples))
    unknown = sorted(set(floor) - set(model.muscles))
    if unknown:
        raise TrackingError(f"{label}: excitation floor for unknown muscle(s) {unknown}")
    for i, m in enumerate(model.muscles):
        values = np.broadcast_to(np.asarray(floor.get(m, 0.0), dtype=float), (n_samples,))
        if not (np.all(values >= 0.0) and np.all(values < 1.0)):
            raise TrackingError(f"{label}: excitation floor of {m} must lie in [0, 1)")
        out[i] = values
    return out


def _initial_guess(
    target_rad: np.ndarray, h: float, rest: RestEquilibrium, n_colloc: int, tau: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """States at nodes and collocation points: target angle and its slope, rest muscle states."""
    n_nodes = target_rad.size
    t_nodes = np.arange(n_nodes) * h
    t_coll = (t_nodes[:-1, None] + h * tau[None, :]).ravel()
    slope = np.gradient(target_rad, h)
    nodes = np.tile(rest.state[:, None], (1, n_nodes))
    nodes[0], nodes[1] = target_rad, slope
    coll = np.tile(rest.state[:, None], (1, n_colloc))
    coll[0], coll[1] = np.interp(t_coll, t_nodes, target_rad), np.interp(t_coll, t_nodes, slope)
    return nodes, coll


def solve_tracking(
    model: ElbowModel,
    *,
    time_s: np.ndarray,
    target_angle_deg: np.ndarray,
    rest: RestEquilibrium,
    excitation_floor: Mapping[str, np.ndarray | float],
    options: TrackingOptions,
) -> TrackingSolution:
    """Solve the tracking problem (module docstring) on the excitation grid ``time_s``.

    Args:
        model: the elbow model (its ``simulation.tendon``; the ``"symbolic"`` equations of ``simulate``).
        time_s: uniform excitation grid (s); the solution's excitations live on it.
        target_angle_deg: target elbow angle on ``time_s`` (deg).
        rest: start state (and end state when ``options.end_at_rest``); its excitation is the excitation at
            the first (and last) sample.
        excitation_floor: per muscle, the lower excitation bound (scalar or array on ``time_s``); missing
            muscles 0. The upper bound is 1.
        options: weights, bounds, transcription and IPOPT settings.

    Returns:
        The :class:`TrackingSolution`.

    Raises:
        TrackingError: invalid inputs, or IPOPT did not converge (names ``options.label`` and the status).
    """
    label = options.label
    t = np.asarray(time_s, dtype=float)
    h = _grid_step(t, label)
    target_deg = np.asarray(target_angle_deg, dtype=float)
    if target_deg.shape != t.shape or not np.all(np.isfinite(target_deg)):
        raise TrackingError(f"{label}: target_angle_deg must be finite with the shape of time_s {t.shape}")
    n_m, n_int = len(model.muscles), t.size - 1
    compliant = str(model.simulation["tendon"]) == "compliant"
    n_x = 2 + (2 if compliant else 1) * n_m
    if rest.state.size != n_x:
        raise TrackingError(
            f"{label}: the rest state has {rest.state.size} entries, the dynamics of the model's "
            f"{model.simulation['tendon']} tendon {n_x} (rest_equilibrium of another model?)"
        )
    floor = _floor_array(model, excitation_floor, t.size, label)
    if np.any(rest.excitation < floor[:, 0] - 1e-12) or (
        options.end_at_rest and np.any(rest.excitation < floor[:, -1] - 1e-12)
    ):
        raise TrackingError(f"{label}: the rest excitation lies below the excitation floor at an end point")
    d = options.degree
    tau = np.array(ca.collocation_points(d, options.scheme))
    coll_c, coll_d, _ = (np.array(a) for a in ca.collocation_coeff(tau.tolist()))
    f_map = collocation_ode(model, jit=options.jit).map(n_int, "serial")

    opti = ca.Opti()
    x_coll = [opti.variable(n_x, n_int) for _ in range(d)]  # x_coll[j][:, k]: point j of interval k
    radau = options.scheme == "radau"  # Radau's last point is the interval's end: the next node
    x_next = x_coll[-1] if radau else opti.variable(n_x, n_int)
    x_nodes = ca.horzcat(ca.DM(rest.state), x_next)
    v_coll = [opti.variable(n_m, n_int) for _ in range(d)]
    u = opti.variable(n_m, n_int + 1)
    u_a, u_b = u[:, :-1], u[:, 1:]
    x_start = x_nodes[:, :-1]
    for j in range(d):
        u_j = u_a + (u_b - u_a) * float(tau[j])  # linear between grid samples, as simulate
        xdot, residual = f_map(x_coll[j], u_j, v_coll[j])
        slope = coll_c[0, j] * x_start + sum(coll_c[r + 1, j] * x_coll[r] for r in range(d))
        opti.subject_to(ca.vec(slope - h * xdot) == 0)
        opti.subject_to(ca.vec(residual) == 0)
    if not radau:
        x_end = coll_d[0] * x_start + sum(coll_d[r + 1] * x_coll[r] for r in range(d))
        opti.subject_to(ca.vec(x_next - x_end) == 0)
    opti.subject_to(u[:, 0] == rest.excitation)
    if options.end_at_rest:
        opti.subject_to(x_nodes[:, -1] == rest.state)
        opti.subject_to(u[:, -1] == rest.excitation)

    b = options.bounds
    opti.subject_to(opti.bounded(floor, u, 1.0))
    lo_q, hi_q = np.deg2rad(b.angle_deg[0]), np.deg2rad(b.angle_deg[1])
    for xs in x_coll if radau else [x_next, *x_coll]:
        opti.subject_to(opti.bounded(lo_q, xs[0, :], hi_q))
        opti.subject_to(opti.bounded(b.activation[0], ca.vec(xs[2 : 2 + n_m, :]), b.activation[1]))
        if compliant:
            opti.subject_to(
                opti.bounded(b.norm_tendon_force[0], ca.vec(xs[2 + n_m :, :]), b.norm_tendon_force[1])
            )
    for vs in v_coll:
        opti.subject_to(opti.bounded(b.norm_fiber_velocity[0], ca.vec(vs), b.norm_fiber_velocity[1]))

    w = options.weights
    error_deg = (x_nodes[0, 1:] - np.deg2rad(target_deg[1:])[None, :]) * (180.0 / np.pi)
    cost = w.angle_per_deg2_s * h * ca.sumsqr(error_deg)
    cost += w.excitation_per_s * h / 3.0 * ca.sum1(ca.sum2(u_a**2 + u_a * u_b + u_b**2))
    cost += w.excitation_rate_s * ca.sumsqr(u_b - u_a) / h
    opti.minimize(cost)

    nodes0, coll0 = _initial_guess(np.deg2rad(target_deg), h, rest, d * n_int, tau)
    if not radau:
        opti.set_initial(x_next, nodes0[:, 1:])
    for j in range(d):
        opti.set_initial(x_coll[j], coll0[:, j::d])
        opti.set_initial(v_coll[j], 0.0)
    opti.set_initial(u, np.maximum(floor, rest.excitation[:, None]))
    opti.solver(
        "ipopt",
        {"print_time": False, "expand": False, "detect_simple_bounds": True},
        {
            "print_level": 0,
            "sb": "yes",
            "tol": options.ipopt_tol,
            "constr_viol_tol": options.ipopt_constr_viol_tol,
            "max_iter": options.ipopt_max_iter,
            "linear_solver": "mumps",
        },
    )
    if options.jit:
        kept = _KEEP_ALIVE.setdefault((id(model), model.source), [])
        if len(kept) < _KEEP_ALIVE_COUNT:
            kept.append(opti)
    start = time.perf_counter()
    try:
        sol = opti.solve()
    except RuntimeError as exc:
        stats = opti.stats()
        raise TrackingError(
            f"{label}: IPOPT did not converge (return status {stats.get('return_status')!r} after "
            f"{stats.get('iter_count')} iterations): {exc}"
        ) from exc
    elapsed = time.perf_counter() - start
    stats = sol.stats()
    states = np.asarray(sol.value(x_nodes)).reshape(n_x, n_int + 1)
    states[:, 0] = rest.state
    return TrackingSolution(
        time_s=t.copy(),
        muscles=tuple(model.muscles),
        excitation=np.asarray(sol.value(u)).reshape(n_m, n_int + 1),
        states=states,
        angle_deg=np.rad2deg(states[0]),
        target_angle_deg=target_deg.copy(),
        start_angle_deg=rest.angle_deg,
        objective=float(sol.value(cost)),
        iterations=int(stats["iter_count"]),
        solve_time_s=elapsed,
        return_status=str(stats["return_status"]),
    )


def replay_rms_deg(collocation_angle_deg: np.ndarray, replayed_angle_deg: np.ndarray) -> float:
    """RMS difference (deg) between the collocation angle and an open-loop replay on the same grid."""
    a, b = np.asarray(collocation_angle_deg, dtype=float), np.asarray(replayed_angle_deg, dtype=float)
    if a.shape != b.shape:
        raise ValueError(f"replay_rms_deg: shapes differ, {a.shape} vs {b.shape}")
    return float(np.sqrt(np.mean((a - b) ** 2)))


def check_replay(
    collocation_angle_deg: np.ndarray, replayed_angle_deg: np.ndarray, *, tolerance_deg: float, label: str
) -> float:
    """Raise :class:`ReplayError` unless the replay reproduces the collocation angle within ``tolerance_deg``
    RMS; returns the RMS (deg)."""
    rms = replay_rms_deg(collocation_angle_deg, replayed_angle_deg)
    if not rms < tolerance_deg:  # also catches NaN
        raise ReplayError(
            f"{label}: open-loop replay of the solved excitations through emgsim.biomech.simulate differs "
            f"from the collocation angle by {rms:.4g} deg RMS (tolerance {tolerance_deg:g} deg): the "
            "collocation does not represent the engine's dynamics (refine the grid or tighten the IPOPT "
            "tolerances)"
        )
    return rms


def replay(model: ElbowModel, solution: TrackingSolution, *, sim_options: SimulationOptions) -> Any:
    """Open-loop forward simulation of a solution's excitations from its start angle (``simulate`` table)."""
    return simulate(
        model,
        time_s=solution.time_s,
        excitation=solution.excitation_dict(),
        initial_angle_deg=solution.start_angle_deg,
        options=sim_options,
    )


def tracking_options_from_config(cfg: Mapping[str, Any], *, label: str = "tracking") -> TrackingOptions:
    """:class:`TrackingOptions` from the ``tracking`` block of ``config/twin.yaml`` (schema-validated)."""
    w, b, ip = cfg["weights"], cfg["bounds"], cfg["ipopt"]
    return TrackingOptions(
        weights=TrackingWeights(
            angle_per_deg2_s=float(w["angle_per_deg2_s"]),
            excitation_per_s=float(w["excitation_per_s"]),
            excitation_rate_s=float(w["excitation_rate_s"]),
        ),
        bounds=TrackingBounds(
            activation=_pair(b["activation"]),
            norm_tendon_force=_pair(b["norm_tendon_force"]),
            norm_fiber_velocity=_pair(b["norm_fiber_velocity"]),
            angle_deg=_pair(b["angle_deg"]),
        ),
        degree=int(cfg["collocation"]["degree"]),
        scheme=str(cfg["collocation"]["scheme"]),
        ipopt_tol=float(ip["tol"]),
        ipopt_constr_viol_tol=float(ip["constr_viol_tol"]),
        ipopt_max_iter=int(ip["max_iter"]),
        end_at_rest=True,
        jit=bool(cfg.get("jit", False)),
        label=label,
    )


def _pair(values: Sequence[float]) -> tuple[float, float]:
    return (float(values[0]), float(values[1]))
