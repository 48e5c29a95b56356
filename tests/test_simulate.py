"""Tests of emgsim.biomech.simulate: output contract, physics checks, engines, determinism and errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import emgsim
from emgsim.biomech import simulate as sim
from emgsim.biomech.model import dynamics_terms, load_model, with_muscle_parameters

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def model():
    return load_model(ROOT / "config" / "model.yaml")


@pytest.fixture(scope="module")
def pattern():
    t = np.round(np.arange(0.0, 1.5 + 1e-9, 0.01), 10)
    flex = 0.05 + 0.4 * np.sin(np.pi * np.clip(t / 0.8, 0, 1)) ** 2
    tri = 0.05 + 0.3 * np.exp(-(((t - 0.9) / 0.2) ** 2))
    return t, {"BIClong": flex, "BRA": flex, "BRD": flex, "TRIlong": tri}


def _columns(muscles):
    cols = ["time_s", "angle_deg", "velocity_deg_s"]
    for m in muscles:
        cols += [
            f"{m}_excitation",
            f"{m}_activation",
            f"{m}_fiber_length_m",
            f"{m}_force_n",
            f"{m}_moment_nm",
        ]
    return cols + ["passive_moment_nm", "net_muscle_moment_nm", "net_moment_nm"]


def test_output_contract(model, pattern):
    t, exc = pattern
    df = sim.simulate(
        model,
        time_s=t,
        excitation=exc,
        initial_angle_deg=20.0,
        options=sim.SimulationOptions.from_model(model),
    )
    assert list(df.columns) == _columns(emgsim.MUSCLES)
    np.testing.assert_array_equal(df["time_s"], t)
    assert df["angle_deg"].iloc[0] == pytest.approx(20.0, abs=1e-12)
    np.testing.assert_allclose(df["net_moment_nm"], df["net_muscle_moment_nm"] + df["passive_moment_nm"])
    moments = sum(df[f"{m}_moment_nm"] for m in emgsim.MUSCLES)
    np.testing.assert_allclose(df["net_muscle_moment_nm"], moments, atol=1e-9)
    # Flexor drive flexes the elbow.
    assert df["angle_deg"].max() > 40.0
    assert df.attrs["solver_stats"]["n_steps"] > 0


def test_equation_of_motion_holds(model, pattern):
    """Independent check: I * d(omega)/dt (finite differences of the output) = net moment - gravity(q)."""
    t, exc = pattern
    df = sim.simulate(
        model,
        time_s=t,
        excitation=exc,
        initial_angle_deg=20.0,
        options=sim.SimulationOptions.from_model(model, rtol=1e-10, atol=1e-10),
    )
    terms = dynamics_terms(model)
    q = np.deg2rad(df["angle_deg"].to_numpy())
    w = np.deg2rad(df["velocity_deg_s"].to_numpy())
    acc = np.gradient(w, t)
    g = terms.gravity_const_nm + terms.gravity_cos_nm * np.cos(q) + terms.gravity_sin_nm * np.sin(q)
    residual = terms.inertia_kgm2 * acc - (df["net_moment_nm"].to_numpy() - g)
    inner = slice(5, -5)
    scale = np.abs(df["net_moment_nm"]).max()
    print(
        "EoM residual rms/max (N m):", np.sqrt(np.mean(residual[inner] ** 2)), np.abs(residual[inner]).max()
    )
    assert np.sqrt(np.mean(residual[inner] ** 2)) < 0.01 * scale
    # A 10 % error in the inertia would be visible: the residual is far below 10 % of I*acc.
    assert np.sqrt(np.mean(residual[inner] ** 2)) < 0.1 * np.sqrt(
        np.mean((terms.inertia_kgm2 * acc[inner]) ** 2)
    )
    # Kinematic consistency: velocity is the derivative of the angle.
    np.testing.assert_allclose(
        np.gradient(df["angle_deg"], t)[inner],
        df["velocity_deg_s"][inner],
        atol=0.02 * np.abs(df["velocity_deg_s"]).max(),
    )


def test_passive_arm_settles_in_static_equilibrium(model):
    """No excitation: the forearm falls from 90 deg and rests where passive moments balance gravity."""
    t = np.linspace(0.0, 4.0, 201)
    df = sim.simulate(
        model,
        time_s=t,
        excitation={},
        initial_angle_deg=90.0,
        options=sim.SimulationOptions.from_model(model),
    )
    for m in emgsim.MUSCLES:
        assert np.all(df[f"{m}_excitation"] == 0.0)
    end = df.iloc[-1]
    assert abs(end["velocity_deg_s"]) < 2.0
    terms = dynamics_terms(model)
    q = np.deg2rad(end["angle_deg"])
    gravity = terms.gravity_const_nm + terms.gravity_cos_nm * np.cos(q) + terms.gravity_sin_nm * np.sin(q)
    assert end["net_moment_nm"] == pytest.approx(gravity, abs=0.05)
    assert end["angle_deg"] < 30.0  # hangs near extension


def test_engines_agree(model, pattern):
    t, exc = pattern
    out = {}
    for engine in ("symbolic", "callback"):
        out[engine] = sim.simulate(
            model,
            time_s=t,
            excitation=exc,
            initial_angle_deg=20.0,
            options=sim.SimulationOptions.from_model(model, engine=engine),
        )
    np.testing.assert_allclose(out["symbolic"]["angle_deg"], out["callback"]["angle_deg"], atol=1e-4)


def test_rigid_and_compliant_tendon_agree_roughly(model, pattern):
    t, exc = pattern
    res = {}
    for tendon in ("compliant", "rigid"):
        res[tendon] = sim.simulate(
            model,
            time_s=t,
            excitation=exc,
            initial_angle_deg=20.0,
            options=sim.SimulationOptions.from_model(model, tendon=tendon),
        )
    diff = np.abs(res["compliant"]["angle_deg"] - res["rigid"]["angle_deg"]).max()
    assert 0.0 < diff < 15.0


def test_deterministic(model, pattern):
    t, exc = pattern
    opts = sim.SimulationOptions.from_model(model)
    a = sim.simulate(model, time_s=t, excitation=exc, initial_angle_deg=20.0, options=opts)
    b = sim.simulate(model, time_s=t, excitation=exc, initial_angle_deg=20.0, options=opts)
    assert a.to_numpy().tobytes() == b.to_numpy().tobytes()


def test_zero_activation_without_damping_is_singular_and_reported(model):
    """OpenSim's explicit compliant formulation divides by activation; with zero damping, zero excitation and
    no excitation floor the simulation must fail loudly (never NaN), naming the input and a time."""
    m0 = with_muscle_parameters(model, fiber_damping=0.0, min_excitation=0.0)
    t = np.linspace(0.0, 0.5, 51)
    with pytest.raises(sim.SimulationError, match=r"zero-drive.*t = "):
        sim.simulate(
            m0,
            time_s=t,
            excitation={},
            initial_angle_deg=30.0,
            options=sim.SimulationOptions.from_model(m0, tendon="compliant", label="zero-drive"),
        )
    # the excitation floor keeps it defined; the rigid tendon needs none
    floored = with_muscle_parameters(m0, min_excitation=0.01)
    compliant = sim.simulate(
        floored,
        time_s=t,
        excitation={},
        initial_angle_deg=30.0,
        options=sim.SimulationOptions.from_model(floored, tendon="compliant"),
    )
    assert np.all(np.isfinite(compliant["angle_deg"]))
    rigid = sim.simulate(
        m0,
        time_s=t,
        excitation={},
        initial_angle_deg=30.0,
        options=sim.SimulationOptions.from_model(m0, tendon="rigid"),
    )
    assert np.all(np.isfinite(rigid["angle_deg"]))


def test_min_excitation_drives_every_muscle_and_is_recorded(model, pattern):
    """Every muscle, an absent one included, is driven by max(excitation, min_excitation); the table keeps the
    prescribed excitation, attrs the floor and its share, the controls table the driving value."""
    t, exc = pattern
    floor = model.parameters["BRA"].min_excitation
    assert floor == 0.01  # config/model.yaml muscle_defaults.min_excitation
    low = {**exc, "TRIlong": np.where(t < 0.5, 0.002, exc["TRIlong"])}
    del low["BRA"]  # not recorded: excitation 0
    df = sim.simulate(
        model,
        time_s=t,
        excitation=low,
        initial_angle_deg=20.0,
        options=sim.SimulationOptions.from_model(model),
    )
    np.testing.assert_array_equal(df["BRA_excitation"], 0.0)
    np.testing.assert_array_equal(df["TRIlong_excitation"], low["TRIlong"])
    assert df["BRA_activation"].min() >= floor - 1e-12
    assert df["TRIlong_activation"].min() >= floor - 1e-12
    raised = df.attrs["min_excitation"]["raised_fraction"]
    assert raised["BRA"] == 1.0 and raised["BIClong"] == 0.0
    assert raised["TRIlong"] == pytest.approx(np.mean(low["TRIlong"] < floor))
    assert df.attrs["min_excitation"]["value"] == dict.fromkeys(model.muscles, floor)
    controls = sim.controls_table(df, model)
    np.testing.assert_array_equal(controls["BRA"], floor)
    np.testing.assert_array_equal(controls["TRIlong"], np.maximum(low["TRIlong"], floor))
    # the same as prescribing the floored excitations
    again = sim.simulate(
        model,
        time_s=t,
        excitation={m: controls[m].to_numpy() for m in model.muscles},
        initial_angle_deg=20.0,
        options=sim.SimulationOptions.from_model(model),
    )
    np.testing.assert_array_equal(again["angle_deg"], df["angle_deg"])


def test_opensim_states_table_is_si_with_the_model_states(model, pattern):
    t, exc = pattern
    df = sim.simulate(
        model,
        time_s=t,
        excitation=exc,
        initial_angle_deg=20.0,
        options=sim.SimulationOptions.from_model(model),
    )
    rigid = sim.opensim_states_table(df, model, tendon="rigid")
    coord = "/jointset/r_elbow/r_elbow_flex"
    assert list(rigid.columns) == [
        "time",
        f"{coord}/value",
        f"{coord}/speed",
        *[f"/forceset/{m}/activation" for m in model.muscles],
    ]
    np.testing.assert_allclose(rigid[f"{coord}/value"], np.deg2rad(df["angle_deg"]))
    compliant = sim.opensim_states_table(df, model, tendon="compliant")
    bic = model.parameters["BIClong"].max_isometric_force_n
    np.testing.assert_allclose(
        compliant["/forceset/BIClong/normalized_tendon_force"], df["BIClong_force_n"] / bic
    )
    with pytest.raises(ValueError, match="tendon"):
        sim.opensim_states_table(df, model, tendon="elastic")


def test_input_errors(model, pattern):
    t, exc = pattern
    opts = sim.SimulationOptions.from_model(model, label="P01 healthy")
    with pytest.raises(ValueError, match=r"P01 healthy.*\[0, 1\]"):
        sim.simulate(
            model, time_s=t, excitation={**exc, "BRA": exc["BRA"] + 1.0}, initial_angle_deg=0.0, options=opts
        )
    with pytest.raises(ValueError, match="unknown muscle"):
        sim.simulate(model, time_s=t, excitation={"DELT1": exc["BRA"]}, initial_angle_deg=0.0, options=opts)
    with pytest.raises(ValueError, match="strictly increasing"):
        sim.simulate(model, time_s=t[::-1], excitation=exc, initial_angle_deg=0.0, options=opts)
    with pytest.raises(ValueError, match="shape"):
        sim.simulate(
            model, time_s=t, excitation={"BRA": exc["BRA"][:-1]}, initial_angle_deg=0.0, options=opts
        )
    with pytest.raises(ValueError, match="engine"):
        sim.SimulationOptions.from_model(model, engine="rk4")


def test_integrator_failure_names_input_and_time(model, pattern):
    t, exc = pattern
    opts = sim.SimulationOptions.from_model(model, integrator="cvodes", max_num_steps=2, label="tiny-steps")
    with pytest.raises(sim.SimulationError, match=r"tiny-steps.*t = "):
        sim.simulate(model, time_s=t, excitation=exc, initial_angle_deg=20.0, options=opts)


def test_cycle_plausibility_metrics(model):
    t = np.linspace(0, 1, 11)
    angle = np.array([10, 40, 80, 129, 130, 131, 100, 60, 30, 15, 12.0])
    df = pd.DataFrame({"time_s": t, "angle_deg": angle})
    r = sim.cycle_plausibility(df, model)
    assert r["peak_flexion_deg"] == 131.0
    assert r["return_error_deg"] == pytest.approx(2.0)
    assert r["fraction_at_limit"] == pytest.approx(3 / 11)


def test_sto_round_trip_and_determinism(model, pattern, tmp_path):
    from emgsim.biomech.sto import StoFormatError, read_sto, write_sto

    t, exc = pattern
    df = sim.simulate(
        model,
        time_s=t,
        excitation=exc,
        initial_angle_deg=20.0,
        options=sim.SimulationOptions.from_model(model),
    )
    p1 = sim.write_outputs(df, model, tmp_path / "a", stem="x")
    p2 = sim.write_outputs(df, model, tmp_path / "b", stem="x")
    for key in ("table", "states", "controls"):
        assert p1[key].read_bytes() == p2[key].read_bytes(), key
    back = read_sto(p1["states"])
    assert back.attrs["in_degrees"] is True
    np.testing.assert_array_equal(back["/jointset/r_elbow/r_elbow_flex/value"], df["angle_deg"])
    table = pd.read_parquet(p1["table"])
    assert list(table.columns) == list(df.columns)
    np.testing.assert_array_equal(table.to_numpy(), df.to_numpy())
    with pytest.raises(StoFormatError, match="time"):
        write_sto(tmp_path / "bad.sto", pd.DataFrame({"x": [1.0]}), name="bad", in_degrees=False)
    with pytest.raises(StoFormatError, match="strictly increasing"):
        write_sto(tmp_path / "bad.sto", pd.DataFrame({"time": [0.0, 0.0]}), name="bad", in_degrees=False)
    broken = tmp_path / "broken.sto"
    broken.write_text("x\nversion=1\nnRows=2\nendheader\ntime\ta\n0\t1\n", encoding="utf-8")
    mismatched = read_sto(broken)  # a wrong nRows is recorded, not fatal (OpenSim writes such files)
    assert mismatched.shape == (1, 2)
    assert any("nRows=2" in w for w in mismatched.attrs["header_warnings"])


def test_callback_jacobian_is_pinocchio_analytical(model):
    """The callback's Jacobian (computeABADerivatives) equals central differences of pin.aba."""
    import casadi as ca
    import pinocchio as pin

    from emgsim.biomech.model import build_pinocchio_model

    pm = build_pinocchio_model(model)
    cb = sim.PinocchioAbaCallback("aba_test", pm)
    q, v, tau = ca.MX.sym("q"), ca.MX.sym("v"), ca.MX.sym("tau")
    jac = ca.Function("j", [q, v, tau], [ca.jacobian(cb(q, v, tau), ca.vertcat(q, v, tau))])
    data = pm.createData()
    for x in ([0.3, 1.0, 2.0], [1.7, -4.0, -10.0]):
        got = np.asarray(jac(*x)).ravel()
        fd = []
        for k in range(3):
            h = np.zeros(3)
            h[k] = 1e-6
            plus = pin.aba(
                pm, data, np.array([x[0] + h[0]]), np.array([x[1] + h[1]]), np.array([x[2] + h[2]])
            )[0]
            minus = pin.aba(
                pm, data, np.array([x[0] - h[0]]), np.array([x[1] - h[1]]), np.array([x[2] - h[2]])
            )[0]
            fd.append((plus - minus) / 2e-6)
        np.testing.assert_allclose(got, fd, rtol=1e-6, atol=1e-8)


def test_leaving_the_surrogate_range_is_an_error(model):
    """Without range-limit torques a full flexor drive carries the arm past the fitted path range."""
    import dataclasses

    free = dataclasses.replace(model, passive=dataclasses.replace(model.passive, limit_stiffness_nm=0.0))
    t = np.linspace(0.0, 1.0, 101)
    full = np.ones_like(t)
    with pytest.raises(sim.SimulationError, match=r"free-arm: elbow angle .* left the validity range"):
        sim.simulate(
            free,
            time_s=t,
            excitation={"BIClong": full, "BRA": full, "BRD": full},
            initial_angle_deg=30.0,
            options=sim.SimulationOptions.from_model(free, label="free-arm"),
        )
