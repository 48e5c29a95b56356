"""Tests of emgsim.biomech.fixed_step and the ``dopri5`` integrator of the Simulator.

Independent expectations: the closed-form solution of a linear ODE driven by a piecewise-linear input (the
order of the method), CVODES at 1e-12 on the study's model, and CasADi's own virtual machine (the compiled
step must give the same bits).
"""

from __future__ import annotations

import shutil
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from emgsim.biomech import fixed_step
from emgsim.biomech import simulate as sim
from emgsim.biomech.model import load_model

ROOT = Path(__file__).resolve().parents[1]
TAU_S = 0.03


@pytest.fixture(scope="module")
def model():
    return load_model(ROOT / "config" / "model.yaml")


@pytest.fixture(scope="module")
def pattern():
    # a flexion-extension cycle on the study's 5 ms grid, with a 6 Hz tremor-like ripple on the flexors
    t = np.round(np.arange(0.0, 1.5 + 1e-9, 0.005), 10)
    flex = 0.05 + 0.4 * np.sin(np.pi * np.clip(t / 0.8, 0, 1)) ** 2 + 0.05 * np.sin(2 * np.pi * 6 * t) ** 2
    tri = 0.05 + 0.3 * np.exp(-(((t - 0.9) / 0.2) ** 2))
    return t, {"BIClong": flex, "BRA": flex, "BRD": flex, "TRIlong": tri}


def _linear_ode() -> ca.Function:
    x, e = ca.SX.sym("x", 1), ca.SX.sym("e", 1)
    return ca.Function("lin", [x, e], [(e - x) / TAU_S])


def _linear_exact(t: np.ndarray, e: np.ndarray, x0: float) -> np.ndarray:
    """x' = (e - x)/tau with e linear on each interval: x(t) = e(t) - tau e' + C exp(-t/tau) per interval."""
    x = [x0]
    for i in range(t.size - 1):
        h = t[i + 1] - t[i]
        slope = (e[i + 1] - e[i]) / h
        particular0 = e[i] - TAU_S * slope
        particular1 = e[i + 1] - TAU_S * slope
        x.append(particular1 + (x[-1] - particular0) * np.exp(-h / TAU_S))
    return np.array(x)


def test_dopri5_is_fifth_order_on_a_piecewise_linear_input():
    """Halving the step divides the global error by about 2**5 (order 5; the kinks at the samples cost no
    order because every step lands on them)."""
    ode = _linear_ode()
    step = fixed_step.dopri5_step(ode, n_state=1, n_input=1)
    t = np.linspace(0.0, 0.5, 51)  # 10 ms intervals
    e = np.abs(np.sin(2 * np.pi * 3 * t))[None, :]
    exact = _linear_exact(t, e[0], 0.2)
    errors = []
    for k in (1, 2, 4):
        acc = step.mapaccum(50 * k)
        out = fixed_step.integrate(acc, ode, x0=np.array([0.2]), time_s=t, drive=e, n_substeps=k)
        errors.append(np.abs(out.states[0] - exact).max())
        assert out.n_steps == 50 * k
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders > 4.5), (errors, orders)
    assert errors[0] < 1e-6


def test_local_error_estimate_tracks_the_error():
    ode = _linear_ode()
    step = fixed_step.dopri5_step(ode, n_state=1, n_input=1)
    t = np.linspace(0.0, 0.5, 51)
    e = np.abs(np.sin(2 * np.pi * 3 * t))[None, :]
    coarse = fixed_step.integrate(step.mapaccum(50), ode, x0=np.array([0.2]), time_s=t, drive=e, n_substeps=1)
    fine = fixed_step.integrate(step.mapaccum(100), ode, x0=np.array([0.2]), time_s=t, drive=e, n_substeps=2)
    with pytest.raises(ValueError, match="accumulate must take 100 steps, takes 50"):
        fixed_step.integrate(step.mapaccum(50), ode, x0=np.array([0.2]), time_s=t, drive=e, n_substeps=2)
    assert 0 < fine.max_local_error < coarse.max_local_error / 10
    assert t[0] < coarse.argmax_time_s <= t[-1]


def test_call_dense_equals_casadi_call():
    x, y = ca.SX.sym("x", 3), ca.SX.sym("y", 2)
    f = ca.Function("f", [x, y], [ca.vertcat(x * y[0], y[1]), ca.sin(x).T])
    m = f.map(4)
    a, b = np.arange(12.0).reshape(3, 4) / 7, np.arange(8.0).reshape(2, 4) / 3
    for got, want in zip(fixed_step.call_dense(m, a, b), m(a, b), strict=True):
        np.testing.assert_array_equal(got, want.full())
    with pytest.raises(ValueError, match="input 1 of map4_f has 6 values, expects 8"):
        fixed_step.call_dense(m, a, b[:, :3])


def test_substeps_cover_the_longest_interval():
    assert fixed_step.substeps(np.array([0.0, 0.005, 0.01]), 0.005) == 1
    assert fixed_step.substeps(np.array([0.0, 0.005, 0.0175]), 0.005) == 3
    assert fixed_step.substeps(np.array([0.0, 0.001]), 0.005) == 1


def test_study_model_matches_cvodes_at_1e_12(model, pattern):
    """The study's settings (model.yaml: dopri5, 5 ms, max_local_error 1e-7) against CVODES at 1e-12: within
    1e-6 deg, and more accurate than CVODES at the study's former 1e-8."""
    t, exc = pattern
    opts = sim.SimulationOptions.from_model(model)
    assert opts.integrator == "dopri5"
    run = {"time_s": t, "excitation": exc, "initial_angle_deg": 20.0}
    ref = sim.simulate(
        model,
        **run,
        options=sim.SimulationOptions.from_model(model, integrator="cvodes", rtol=1e-12, atol=1e-12),
    )
    cv8 = sim.simulate(model, **run, options=sim.SimulationOptions.from_model(model, integrator="cvodes"))
    df = sim.simulate(model, **run, options=opts)
    err = np.abs(df["angle_deg"] - ref["angle_deg"]).max()
    assert err < 1e-6
    assert err < np.abs(cv8["angle_deg"] - ref["angle_deg"]).max()
    for m in ("BIClong", "TRIlong"):
        np.testing.assert_allclose(df[f"{m}_force_n"], ref[f"{m}_force_n"], rtol=0, atol=1e-6)
    stats = df.attrs["solver_stats"]
    assert stats["integrator"] == "dopri5"
    assert stats["max_local_error"] <= opts.max_local_error
    assert stats["n_steps"] == stats["steps_per_interval"] * (t.size - 1)


def test_steps_are_halved_then_cvodes_takes_over(model, pattern):
    t, exc = pattern
    run = {"time_s": t, "excitation": exc, "initial_angle_deg": 20.0}
    first = sim.Simulator(model, sim.SimulationOptions.from_model(model, max_local_error=1.0))
    first.run(**run)
    estimate = first.last_stats["max_local_error"]
    halved = sim.Simulator(model, sim.SimulationOptions.from_model(model, max_local_error=estimate / 2))
    halved.run(**run)
    assert halved.last_stats["steps_per_interval"] >= 2
    assert halved.last_stats["max_local_error"] <= estimate / 2
    assert halved.last_stats["n_rhs"] > 6 * (t.size - 1) * 3  # the first try and the halved one
    never = sim.Simulator(model, sim.SimulationOptions.from_model(model, max_local_error=1e-14))
    df = never.run(**run)
    stats = df.attrs["solver_stats"]
    assert stats["integrator"] == "cvodes"
    assert "dopri5 local error estimate" in stats["fallback"] and "repeated with CVODES" in stats["fallback"]
    cv = sim.simulate(model, **run, options=sim.SimulationOptions.from_model(model, integrator="cvodes"))
    np.testing.assert_array_equal(df["angle_deg"], cv["angle_deg"])


def test_options_reject_unknown_integrator(model):
    with pytest.raises(ValueError, match="integrator: expected 'cvodes' or 'dopri5'"):
        sim.SimulationOptions.from_model(model, integrator="euler")
    with pytest.raises(ValueError, match="max_step_s and max_local_error must be > 0"):
        sim.SimulationOptions.from_model(model, max_step_s=0.0)


@pytest.mark.skipif(not (shutil.which("cc") or shutil.which("gcc")), reason="no C compiler")
def test_compiled_step_gives_the_same_bits_and_is_cached(model, pattern, tmp_path, monkeypatch):
    monkeypatch.setenv("EMGSIM_CACHE_DIR", str(tmp_path / "cache"))
    t, exc = pattern
    run = {"time_s": t, "excitation": exc, "initial_angle_deg": 20.0}
    vm = sim.simulate(model, **run, options=sim.SimulationOptions.from_model(model))
    monkeypatch.setenv("EMGSIM_COMPILE", "1")
    first = sim.Simulator(model, sim.SimulationOptions.from_model(model))
    df = first.run(**run)
    assert first.compile_status == "compiled"
    assert df.attrs["solver_stats"]["compiled"] == "compiled"
    np.testing.assert_array_equal(df.to_numpy(), vm.to_numpy())
    libraries = list((tmp_path / "cache").glob("emgsim_elbow_*.so"))
    assert len(libraries) == 1
    again = sim.Simulator(model, sim.SimulationOptions.from_model(model))
    again.run(**run)
    assert again.compile_status == "cached"
    assert list((tmp_path / "cache").iterdir()) == libraries  # no temporary files left behind


def test_compile_without_a_compiler_falls_back(tmp_path, monkeypatch):
    monkeypatch.setenv("EMGSIM_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv("CC", str(tmp_path / "no-such-compiler"))
    ode = _linear_ode()
    outputs = ca.Function("lin_outputs", [ca.SX.sym("x", 1)], [ca.SX.sym("x", 1) * 0])
    step, out, status = fixed_step.compiled_dopri5(ode, outputs, n_state=1, n_input=1)
    assert status.startswith("not compiled:")
    assert step.is_a("SXFunction") and out is outputs  # the virtual machine's functions
    assert list(tmp_path.iterdir()) == []


def test_callback_engine_runs_dopri5_uncompiled(model, pattern, monkeypatch):
    """The callback engine calls pin.aba in Python: it cannot be compiled, and says so, but integrates."""
    monkeypatch.setenv("EMGSIM_COMPILE", "1")
    t, exc = pattern
    short = {m: v[:41] for m, v in exc.items()}
    s = sim.Simulator(model, sim.SimulationOptions.from_model(model, engine="callback"))
    df = s.run(time_s=t[:41], excitation=short, initial_angle_deg=20.0)
    assert s.compile_status == "not compiled: the right-hand side calls Python (engine 'callback')"
    sym = sim.simulate(
        model,
        time_s=t[:41],
        excitation=short,
        initial_angle_deg=20.0,
        options=sim.SimulationOptions.from_model(model),
    )
    np.testing.assert_allclose(df["angle_deg"], sym["angle_deg"], rtol=0, atol=1e-6)


def test_compliant_tendon_is_integrated_with_cvodes(model, pattern):
    t, exc = pattern
    opts = sim.SimulationOptions.from_model(model, tendon="compliant")
    assert opts.integrator == "dopri5"
    short = {m: v[:41] for m, v in exc.items()}
    df = sim.simulate(model, time_s=t[:41], excitation=short, initial_angle_deg=20.0, options=opts)
    assert df.attrs["solver_stats"]["integrator"] == "cvodes"
