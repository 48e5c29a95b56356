"""Hill-type muscle of OpenSim 4.6 ``DeGrooteFregly2016Muscle`` in CasADi (paper §2.3).

Equations and constants are those of OpenSim 4.6 (``OpenSim/Actuators/DeGrooteFregly2016Muscle.h/.cpp``;
De Groote, Kinney, Rao & Fregly 2016, Ann Biomed Eng 44:2922, with OpenSim's documented corrections):
active and passive fibre force-length, force-velocity (and its inverse), tendon force-length (and its
inverse), fixed-width pennation, activation dynamics with the tanh smoothing, and explicit compliant-tendon
dynamics with normalised tendon force as state. ``tests/test_opensim_validation.py`` checks every curve
against OpenSim's own functions.

Addition beyond OpenSim's explicit mode: the linear fibre damping ``fiber_damping`` (OpenSim applies it only
in implicit mode) enters the fibre-velocity equation; with damping > 0 the velocity is found by Newton's
method (CasADi ``rootfinder``), so the dynamics stay defined at zero activation (muscles without EMG).

All functions take and return CasADi ``SX``/``MX``/``DM`` or Python floats; keyword-only parameters.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from emgsim.biomech.model import MuscleParameters

# Active force-length (sum of three Gaussian-like curves), OpenSim 4.6 constants.
B1 = (0.8150671134243542, 0.433004984392647, 0.1)
B2 = (1.055033428970575, 0.716775413397760, 1.0)
B3 = (0.162384573599574, -0.029947116970696, 0.353553390593274)
B4 = (0.063303448465465, 0.200356847296188, 0.0)
#: Passive force-length exponential shape factor.
KPE = 4.0
#: Tendon force-length constants (OpenSim 4.6: c2 = 1.0 and c3 = 0.2, not De Groote's 0.995/0.25).
C1, C2, C3 = 0.200, 1.0, 0.200
#: Force-velocity constants (OpenSim 4.6: d1, d4 re-solved so the curve passes (-1, 0) and (0, 1)).
D1, D2, D3, D4 = -0.3211346127989808, -8.149, -0.374, 0.8825327733249912
#: Minimum normalised fibre length (passive curve passes through 0 here).
MIN_NORM_FIBER_LENGTH = 0.2


def active_force_length(norm_fiber_length: Any, *, width_scale: float = 1.0) -> Any:
    """Active force-length multiplier (dimensionless).

    Args:
        norm_fiber_length: fibre length / optimal fibre length.
        width_scale: ``active_force_width_scale`` (>= 1).

    Returns:
        The multiplier (1 at optimal length).
    """
    x = (norm_fiber_length - 1.0) / width_scale + 1.0
    total = 0
    for b1, b2, b3, b4 in zip(B1, B2, B3, B4, strict=True):
        total = total + b1 * ca.exp(-0.5 * (x - b2) ** 2 / (b3 + b4 * x) ** 2)
    return total


def passive_force_length(norm_fiber_length: Any, *, strain_at_one_norm_force: float = 0.6) -> Any:
    """Passive fibre force-length multiplier (dimensionless; 0 at length 0.2, 1 at 1 + strain).

    Args:
        norm_fiber_length: fibre length / optimal fibre length.
        strain_at_one_norm_force: ``passive_fiber_strain_at_one_norm_force``.

    Returns:
        The multiplier.
    """
    e0 = strain_at_one_norm_force
    offset = np.exp(KPE * (MIN_NORM_FIBER_LENGTH - 1.0) / e0)
    denom = np.exp(KPE) - offset
    return (ca.exp(KPE * (norm_fiber_length - 1.0) / e0) - offset) / denom


def force_velocity(norm_fiber_velocity: Any) -> Any:
    """Force-velocity multiplier; velocity normalised by max contraction velocity (lengthening > 0).

    Args:
        norm_fiber_velocity: fibre velocity / (vmax * optimal fibre length), domain [-1, 1].

    Returns:
        The multiplier (0 at -1, 1 at 0, 1.794 at 1).
    """
    temp = D2 * norm_fiber_velocity + D3
    return D1 * ca.log(temp + ca.sqrt(temp**2 + 1.0)) + D4


def force_velocity_inverse(multiplier: Any) -> Any:
    """Inverse of :func:`force_velocity`.

    Args:
        multiplier: force-velocity multiplier.

    Returns:
        Normalised fibre velocity.
    """
    return (ca.sinh((multiplier - D4) / D1) - D3) / D2


def tendon_stiffness_kt(*, strain_at_one_norm_force: float = 0.049) -> float:
    """Tendon curve shape ``kT = ln((1 + c3)/c1) / (1 + strain - c2)`` of OpenSim 4.6.

    Args:
        strain_at_one_norm_force: ``tendon_strain_at_one_norm_force``.

    Returns:
        kT (dimensionless).
    """
    return float(np.log((1.0 + C3) / C1) / (1.0 + strain_at_one_norm_force - C2))


def tendon_force_length(norm_tendon_length: Any, *, strain_at_one_norm_force: float = 0.049) -> Any:
    """Normalised tendon force versus tendon length / tendon slack length.

    Args:
        norm_tendon_length: tendon length / slack length.
        strain_at_one_norm_force: ``tendon_strain_at_one_norm_force``.

    Returns:
        Normalised tendon force.
    """
    kt = tendon_stiffness_kt(strain_at_one_norm_force=strain_at_one_norm_force)
    return C1 * ca.exp(kt * (norm_tendon_length - C2)) - C3


def tendon_force_length_inverse(norm_tendon_force: Any, *, strain_at_one_norm_force: float = 0.049) -> Any:
    """Inverse of :func:`tendon_force_length`: normalised tendon length from normalised force.

    Args:
        norm_tendon_force: tendon force / max isometric force (> -c3).
        strain_at_one_norm_force: ``tendon_strain_at_one_norm_force``.

    Returns:
        Tendon length / slack length.
    """
    kt = tendon_stiffness_kt(strain_at_one_norm_force=strain_at_one_norm_force)
    return ca.log((norm_tendon_force + C3) / C1) / kt + C2


def tendon_force_length_derivative(
    norm_tendon_length: Any, *, strain_at_one_norm_force: float = 0.049
) -> Any:
    """Derivative of :func:`tendon_force_length` with respect to normalised tendon length.

    Args:
        norm_tendon_length: tendon length / slack length.
        strain_at_one_norm_force: ``tendon_strain_at_one_norm_force``.

    Returns:
        d(normalised force)/d(normalised length).
    """
    kt = tendon_stiffness_kt(strain_at_one_norm_force=strain_at_one_norm_force)
    return C1 * kt * ca.exp(kt * (norm_tendon_length - C2))


def activation_derivative(
    excitation: Any, activation: Any, *, tau_act_s: float, tau_deact_s: float, smoothing: float = 0.1
) -> Any:
    """DeGrooteFregly2016Muscle activation dynamics (1/s).

    ``f = 0.5 tanh(b (e - a))``, ``z = 0.5 + 1.5 a``,
    ``da/dt = [(f + 0.5)/(tau_act z) + (0.5 - f) z / tau_deact] (e - a)``.

    Args:
        excitation: neural excitation in [0, 1].
        activation: activation.
        tau_act_s: activation time constant (s).
        tau_deact_s: deactivation time constant (s).
        smoothing: tanh steepness ``b``.

    Returns:
        Time derivative of activation (1/s).
    """
    z = 0.5 + 1.5 * activation
    f = 0.5 * ca.tanh(smoothing * (excitation - activation))
    rate = (f + 0.5) / (tau_act_s * z) + (0.5 - f) * z / tau_deact_s
    return rate * (excitation - activation)


def fiber_width_m(p: MuscleParameters) -> float:
    """Constant fibre width ``lopt sin(alpha_opt)`` of the fixed-width pennation model (m)."""
    return float(p.optimal_fiber_length_m * np.sin(p.pennation_at_optimal_rad))


def _fiber_geometry(p: MuscleParameters, fiber_length_along_tendon: Any) -> tuple[Any, Any]:
    """Fibre length (m) and cos(pennation) from the fibre length projected on the tendon."""
    w = fiber_width_m(p)
    fiber_length = ca.sqrt(fiber_length_along_tendon**2 + w**2)
    return fiber_length, fiber_length_along_tendon / fiber_length


def _velocity_rootfinder(damping: float) -> ca.Function:
    """Newton solver of ``afl (d1 s + d4) + fpe + beta v(s) = fnorm`` for ``s = asinh(d2 v + d3)``."""
    s = ca.SX.sym("s")
    afl = ca.SX.sym("afl")
    fpe = ca.SX.sym("fpe")
    fnorm = ca.SX.sym("fnorm")
    v = (ca.sinh(s) - D3) / D2
    residual = afl * (D1 * s + D4) + fpe + damping * v - fnorm
    return ca.rootfinder(
        "fiber_velocity_newton",
        "newton",
        {"x": s, "p": ca.vertcat(afl, fpe, fnorm), "g": residual},
        {"abstol": 1e-12, "max_iter": 50, "error_on_fail": True},
    )


def normalized_fiber_velocity(
    p: MuscleParameters, *, activation_x_fl: Any, passive_multiplier: Any, norm_fiber_force: Any
) -> Any:
    """Normalised fibre velocity from the fibre force balance ``F/Fmax = a fl fv(v) + fpe + beta v``.

    With ``fiber_damping == 0`` this is OpenSim's explicit closed form ``fv^-1((F - fpe)/(a fl))``;
    with damping > 0, Newton's method from the closed-form solution (clipped) as initial guess.

    Args:
        p: muscle parameters (uses ``fiber_damping``).
        activation_x_fl: activation times active force-length multiplier.
        passive_multiplier: passive force-length multiplier.
        norm_fiber_force: fibre force (along the fibre) / max isometric force.

    Returns:
        Normalised fibre velocity.
    """
    if p.fiber_damping == 0.0:
        return force_velocity_inverse((norm_fiber_force - passive_multiplier) / activation_x_fl)
    guess_mult = (norm_fiber_force - passive_multiplier) / (activation_x_fl + 1e-3)
    s0 = ca.fmin(ca.fmax((guess_mult - D4) / D1, -4.0), 4.0)
    rf = _velocity_rootfinder(p.fiber_damping)
    s = rf(s0, ca.vertcat(activation_x_fl, passive_multiplier, norm_fiber_force))
    return (ca.sinh(s) - D3) / D2


@dataclass(frozen=True)
class MuscleOutputs:
    """Muscle quantities at one instant (CasADi expressions or numbers)."""

    fiber_length_m: Any
    norm_fiber_velocity: Any
    tendon_force_n: Any
    norm_tendon_force_derivative: Any  # d(normalised tendon force)/dt (1/s); 0 for a rigid tendon
    #: Fibre force balance ``a fl fv(v) + fpe + beta v - F/Fmax`` at a prescribed fibre velocity (implicit
    #: form, :func:`compliant_muscle` with ``norm_fiber_velocity``); 0 when the velocity was solved for.
    fiber_velocity_residual: Any = 0.0


def compliant_muscle(
    p: MuscleParameters,
    *,
    mt_length_m: Any,
    mt_velocity_m_s: Any,
    activation: Any,
    norm_tendon_force: Any,
    norm_fiber_velocity: Any = None,
) -> MuscleOutputs:
    """Explicit compliant-tendon contraction dynamics (OpenSim ``tendon_compliance_dynamics_mode=explicit``).

    Args:
        p: muscle parameters.
        mt_length_m: musculotendon length (m).
        mt_velocity_m_s: musculotendon lengthening velocity (m/s).
        activation: activation.
        norm_tendon_force: state, tendon force / max isometric force.
        norm_fiber_velocity: ``None`` (default): the fibre velocity is solved from the force balance
            (:func:`normalized_fiber_velocity`). Given (implicit form, for direct collocation): this velocity
            is used and ``fiber_velocity_residual`` holds the force-balance residual, which a solver drives to
            zero; at its root the outputs equal the explicit ones.

    Returns:
        :class:`MuscleOutputs` with the state derivative ``norm_tendon_force_derivative``.
    """
    strain_t = p.tendon_strain_at_one_norm_force
    norm_tendon_length = tendon_force_length_inverse(norm_tendon_force, strain_at_one_norm_force=strain_t)
    tendon_length = p.tendon_slack_length_m * norm_tendon_length
    fiber_length, cos_penn = _fiber_geometry(p, mt_length_m - tendon_length)
    lm = fiber_length / p.optimal_fiber_length_m
    fpe = passive_force_length(lm, strain_at_one_norm_force=p.passive_fiber_strain_at_one_norm_force)
    fl = active_force_length(lm, width_scale=p.active_force_width_scale)
    residual: Any = 0.0
    if norm_fiber_velocity is None:
        vm = normalized_fiber_velocity(
            p,
            activation_x_fl=activation * fl,
            passive_multiplier=fpe,
            norm_fiber_force=norm_tendon_force / cos_penn,
        )
    else:
        vm = norm_fiber_velocity
        residual = (
            activation * fl * force_velocity(vm) + fpe + p.fiber_damping * vm - norm_tendon_force / cos_penn
        )
    vmax_m_s = p.max_contraction_velocity_lopt_per_s * p.optimal_fiber_length_m
    fiber_velocity_along_tendon = vm * vmax_m_s / cos_penn
    norm_tendon_velocity = (mt_velocity_m_s - fiber_velocity_along_tendon) / p.tendon_slack_length_m
    dft = norm_tendon_velocity * tendon_force_length_derivative(
        norm_tendon_length, strain_at_one_norm_force=strain_t
    )
    return MuscleOutputs(fiber_length, vm, p.max_isometric_force_n * norm_tendon_force, dft, residual)


def rigid_muscle(
    p: MuscleParameters, *, mt_length_m: Any, mt_velocity_m_s: Any, activation: Any
) -> MuscleOutputs:
    """Rigid-tendon muscle (OpenSim ``ignore_tendon_compliance=true``): tendon at slack length.

    Args:
        p: muscle parameters.
        mt_length_m: musculotendon length (m).
        mt_velocity_m_s: musculotendon lengthening velocity (m/s).
        activation: activation.

    Returns:
        :class:`MuscleOutputs` (``norm_tendon_force_derivative`` = 0).
    """
    fiber_length, cos_penn = _fiber_geometry(p, mt_length_m - p.tendon_slack_length_m)
    lm = fiber_length / p.optimal_fiber_length_m
    vmax_m_s = p.max_contraction_velocity_lopt_per_s * p.optimal_fiber_length_m
    vm = mt_velocity_m_s * cos_penn / vmax_m_s
    fpe = passive_force_length(lm, strain_at_one_norm_force=p.passive_fiber_strain_at_one_norm_force)
    fl = active_force_length(lm, width_scale=p.active_force_width_scale)
    norm_fiber_force = activation * fl * force_velocity(vm) + fpe + p.fiber_damping * vm
    return MuscleOutputs(fiber_length, vm, p.max_isometric_force_n * norm_fiber_force * cos_penn, 0.0)


def equilibrium_norm_tendon_force(p: MuscleParameters, *, mt_length_m: float, activation: float) -> float:
    """Normalised tendon force in static equilibrium (fibre velocity 0) at a musculotendon length.

    Solves ``fT = (a fl(lm) + fpe(lm)) cos(alpha)`` with ``lm`` from the tendon length ``lT(fT)`` (Brent's
    method, like OpenSim's ``computeInitialFiberEquilibrium`` with zero velocities).

    Args:
        p: muscle parameters.
        mt_length_m: musculotendon length (m).
        activation: activation in [0, 1].

    Returns:
        Normalised tendon force.

    Raises:
        ValueError: no equilibrium with a positive fibre length exists in [0, 5] (names the muscle).
    """
    strain_t = p.tendon_strain_at_one_norm_force

    def residual(ft: float) -> float:
        lt = p.tendon_slack_length_m * float(
            tendon_force_length_inverse(ft, strain_at_one_norm_force=strain_t)
        )
        along = mt_length_m - lt
        lf = float(np.sqrt(along**2 + fiber_width_m(p) ** 2))
        cos_penn = along / lf
        lm = lf / p.optimal_fiber_length_m
        fiber = activation * float(active_force_length(lm, width_scale=p.active_force_width_scale)) + float(
            passive_force_length(lm, strain_at_one_norm_force=p.passive_fiber_strain_at_one_norm_force)
        )
        return ft - fiber * cos_penn

    upper = 5.0
    # The fibre must stay longer than zero along the tendon: bound the tendon force accordingly.
    max_lt = mt_length_m - 1e-4
    if max_lt <= p.tendon_slack_length_m * float(
        tendon_force_length_inverse(0.0, strain_at_one_norm_force=strain_t)
    ):
        raise ValueError(
            f"muscle {p.name}: musculotendon length {mt_length_m:.4f} m is not longer than the tendon "
            "slack length"
        )
    max_ft = float(tendon_force_length(max_lt / p.tendon_slack_length_m, strain_at_one_norm_force=strain_t))
    upper = min(upper, max_ft)
    r0, r1 = residual(0.0), residual(upper)
    if not (r0 <= 0.0 <= r1):
        raise ValueError(
            f"muscle {p.name}: no static equilibrium at musculotendon length {mt_length_m:.4f} m and "
            f"activation "
            f"{activation:.3f} (residuals {r0:.3g}, {r1:.3g} at normalised tendon force 0 and {upper:.3g})"
        )
    if r0 == 0.0:
        return 0.0
    # imported here: scipy.optimize costs 0.6 s of every simulation job's start-up, and the rigid-tendon study
    # model never needs this equilibrium (issue 17)
    from scipy.optimize import brentq

    return float(brentq(residual, 0.0, upper, xtol=1e-15, rtol=1e-15, maxiter=200))


def curve_functions() -> dict[str, ca.Function]:
    """Named CasADi functions of every curve with default OpenSim parameters (for tests and plotting).

    Returns:
        ``{"active_force_length", "passive_force_length", "force_velocity", "force_velocity_inverse",
        "tendon_force_length", "tendon_force_length_inverse"}`` with named inputs and outputs.
    """
    x = ca.SX.sym("x")
    return {
        "active_force_length": ca.Function(
            "active_force_length", [x], [active_force_length(x)], ["norm_fiber_length"], ["multiplier"]
        ),
        "passive_force_length": ca.Function(
            "passive_force_length", [x], [passive_force_length(x)], ["norm_fiber_length"], ["multiplier"]
        ),
        "force_velocity": ca.Function(
            "force_velocity", [x], [force_velocity(x)], ["norm_fiber_velocity"], ["multiplier"]
        ),
        "force_velocity_inverse": ca.Function(
            "force_velocity_inverse",
            [x],
            [force_velocity_inverse(x)],
            ["multiplier"],
            ["norm_fiber_velocity"],
        ),
        "tendon_force_length": ca.Function(
            "tendon_force_length",
            [x],
            [tendon_force_length(x)],
            ["norm_tendon_length"],
            ["norm_tendon_force"],
        ),
        "tendon_force_length_inverse": ca.Function(
            "tendon_force_length_inverse",
            [x],
            [tendon_force_length_inverse(x)],
            ["norm_tendon_force"],
            ["norm_tendon_length"],
        ),
    }
