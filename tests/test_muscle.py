"""Tests of emgsim.biomech.muscle against analytic properties of the DeGrooteFregly2016Muscle curves."""

from __future__ import annotations

from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from emgsim.biomech import muscle as mus
from emgsim.biomech.model import load_model, with_muscle_parameters

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def model():
    return load_model(ROOT / "config" / "model.yaml")


def test_curve_key_points():
    assert float(mus.active_force_length(1.0)) == pytest.approx(1.0, abs=1e-12)
    assert float(mus.force_velocity(0.0)) == pytest.approx(1.0, abs=1e-12)
    assert float(mus.force_velocity(-1.0)) == pytest.approx(0.0, abs=1e-12)
    assert float(mus.passive_force_length(0.2)) == pytest.approx(0.0, abs=1e-15)
    assert float(mus.passive_force_length(1.6, strain_at_one_norm_force=0.6)) == pytest.approx(1.0, abs=1e-12)
    assert float(mus.tendon_force_length(1.049, strain_at_one_norm_force=0.049)) == pytest.approx(
        1.0, abs=1e-12
    )
    assert float(mus.tendon_force_length(1.0)) == pytest.approx(0.0, abs=1e-15)


def test_inverses_round_trip():
    v = np.linspace(-1, 1, 41)
    f = ca.Function("fv", [x := ca.SX.sym("x")], [mus.force_velocity(x)])
    fi = ca.Function("fvi", [x], [mus.force_velocity_inverse(x)])
    np.testing.assert_allclose(np.asarray(fi(f(v.reshape(1, -1)))).ravel(), v, atol=1e-12)
    ft = np.linspace(0.0, 2.0, 21)
    lt = np.array([float(mus.tendon_force_length_inverse(y)) for y in ft])
    np.testing.assert_allclose([float(mus.tendon_force_length(x)) for x in lt], ft, atol=1e-12)


def test_active_width_scale_widens_curve():
    assert float(mus.active_force_length(0.6, width_scale=2.0)) == pytest.approx(
        float(mus.active_force_length(0.8)), abs=1e-14
    )


def test_activation_derivative_limits():
    """Far from equilibrium tanh saturates: rise with tau_act*(0.5+1.5a), decay with tau_deact/(0.5+1.5a)."""
    tau_a, tau_d = 0.015, 0.060
    # Independent reimplementation of the published formula (De Groote et al. 2016, Eq. 1-2 of OpenSim).
    for e, a in [(1.0, 0.0), (0.0, 1.0), (0.3, 0.2), (0.2, 0.3)]:
        f = 0.5 * np.tanh(0.1 * (e - a))
        z = 0.5 + 1.5 * a
        expected = ((f + 0.5) / (tau_a * z) + (0.5 - f) * z / tau_d) * (e - a)
        got = float(mus.activation_derivative(e, a, tau_act_s=tau_a, tau_deact_s=tau_d, smoothing=0.1))
        assert got == pytest.approx(expected, rel=1e-14)
    assert float(mus.activation_derivative(0.4, 0.4, tau_act_s=tau_a, tau_deact_s=tau_d)) == 0.0


def test_damped_velocity_solves_force_balance(model):
    p = model.parameters["BIClong"]
    rng = np.random.default_rng(3)
    for _ in range(40):
        afl, fpe, fnorm = rng.uniform(0.0, 1.0), rng.uniform(0.0, 0.3), rng.uniform(0.0, 1.5)
        v = float(
            mus.normalized_fiber_velocity(
                p, activation_x_fl=afl, passive_multiplier=fpe, norm_fiber_force=fnorm
            )
        )
        balance = afl * float(mus.force_velocity(v)) + fpe + p.fiber_damping * v
        assert balance == pytest.approx(fnorm, abs=1e-10)


def test_undamped_velocity_is_opensim_closed_form(model):
    p = with_muscle_parameters(model, fiber_damping=0.0).parameters["BRA"]
    v = float(
        mus.normalized_fiber_velocity(p, activation_x_fl=0.5, passive_multiplier=0.1, norm_fiber_force=0.45)
    )
    assert v == pytest.approx(float(mus.force_velocity_inverse((0.45 - 0.1) / 0.5)), abs=1e-15)


def test_static_equilibrium_has_zero_tendon_force_rate(model):
    for name in model.muscles:
        p = model.parameters[name]
        length = p.tendon_slack_length_m + 1.05 * p.optimal_fiber_length_m * np.cos(
            p.pennation_at_optimal_rad
        )
        for a in (0.0, 0.3, 1.0):
            ft = mus.equilibrium_norm_tendon_force(p, mt_length_m=length, activation=a)
            out = mus.compliant_muscle(
                p, mt_length_m=length, mt_velocity_m_s=0.0, activation=a, norm_tendon_force=ft
            )
            assert abs(float(out.norm_tendon_force_derivative)) < 1e-8, (name, a)
            assert float(out.norm_fiber_velocity) == pytest.approx(0.0, abs=1e-10)
        # More activation -> more tendon force at the same length (near optimal length).
        f0 = mus.equilibrium_norm_tendon_force(p, mt_length_m=length, activation=0.0)
        f1 = mus.equilibrium_norm_tendon_force(p, mt_length_m=length, activation=1.0)
        assert f1 > f0 + 0.5


def test_equilibrium_rejects_impossible_length(model):
    p = model.parameters["BRA"]
    with pytest.raises(ValueError, match="BRA"):
        mus.equilibrium_norm_tendon_force(p, mt_length_m=0.5 * p.tendon_slack_length_m, activation=0.5)


def test_rigid_muscle_force(model):
    p = model.parameters["TRIlong"]  # pennated
    along = 1.1 * p.optimal_fiber_length_m
    out = mus.rigid_muscle(
        p, mt_length_m=p.tendon_slack_length_m + along, mt_velocity_m_s=0.0, activation=0.7
    )
    lf = np.hypot(along, p.optimal_fiber_length_m * np.sin(p.pennation_at_optimal_rad))
    lm = lf / p.optimal_fiber_length_m
    expected = (
        p.max_isometric_force_n
        * (0.7 * float(mus.active_force_length(lm)) + float(mus.passive_force_length(lm)))
        * along
        / lf
    )
    assert float(out.tendon_force_n) == pytest.approx(expected, rel=1e-12)
    assert float(out.fiber_length_m) == pytest.approx(lf, rel=1e-14)


def test_curve_functions_are_named():
    fns = mus.curve_functions()
    assert fns["force_velocity"].name_in() == ["norm_fiber_velocity"]
    assert fns["tendon_force_length_inverse"].name_out() == ["norm_tendon_length"]
