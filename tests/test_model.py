"""Tests of emgsim.biomech.model: configuration, Pinocchio geometry, surrogates, equation-of-motion terms."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pinocchio as pin
import pytest
import yaml

import emgsim
from emgsim.biomech import model as mdl
from emgsim.resources import reference_path

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config" / "model.yaml"
REFERENCE = reference_path("elbow_moment_arms_cm.csv")


@pytest.fixture(scope="module")
def model() -> mdl.ElbowModel:
    return mdl.load_model(CONFIG)


def _write(tmp_path: Path, config: dict) -> Path:
    path = tmp_path / "model.yaml"
    path.write_text(yaml.safe_dump(config), encoding="utf-8")
    return path


def test_default_model_muscles_and_parameters(model):
    assert model.muscles == emgsim.MUSCLES
    # Values from the bundled reference muscle_parameters.csv (independent copy of the published table).
    table = pd.read_csv(reference_path("muscle_parameters.csv"), comment="#")
    for _, row in table.iterrows():
        p = model.parameters[row["muscle"]]
        assert p.max_isometric_force_n == row["max_isometric_force_n"]
        assert p.optimal_fiber_length_m == row["optimal_fiber_length_m"]
        assert p.tendon_slack_length_m == row["tendon_slack_length_m"]
        assert p.pennation_at_optimal_rad == row["pennation_at_optimal_rad"]
    assert model.range_deg == (0.0, 130.0)
    assert np.isclose(np.linalg.norm(model.elbow_axis), 1.0)


def test_schema_error_names_the_key(tmp_path):
    config = yaml.safe_load(CONFIG.read_text())
    del config["muscles"]["BRA"]["tendon_slack_length_m"]
    with pytest.raises(mdl.ModelConfigError, match=r"muscles\.BRA.*tendon_slack_length_m"):
        mdl.load_model(_write(tmp_path, config))
    config = yaml.safe_load(CONFIG.read_text())
    config["muscles"]["BIClong"]["max_isometric_force_n"] = -1.0
    with pytest.raises(mdl.ModelConfigError, match=r"muscles\.BIClong\.max_isometric_force_n"):
        mdl.load_model(_write(tmp_path, config))
    config = yaml.safe_load(CONFIG.read_text())
    config["simulation"]["engine"] = "euler"
    with pytest.raises(mdl.ModelConfigError, match=r"simulation\.engine"):
        mdl.load_model(_write(tmp_path, config))
    # the excitation floor is required and lies in [0, 1)
    config = yaml.safe_load(CONFIG.read_text())
    del config["muscle_defaults"]["min_excitation"]
    with pytest.raises(mdl.ModelConfigError, match=r"muscle_defaults.*min_excitation"):
        mdl.load_model(_write(tmp_path, config))
    for bad in (-0.01, 1.0):
        config = yaml.safe_load(CONFIG.read_text())
        config["muscle_defaults"]["min_excitation"] = bad
        with pytest.raises(mdl.ModelConfigError, match=r"muscle_defaults\.min_excitation"):
            mdl.load_model(_write(tmp_path, config))


def test_semantic_errors(tmp_path):
    config = yaml.safe_load(CONFIG.read_text())
    config["elbow"]["range_deg"] = [130.0, 0.0]
    with pytest.raises(mdl.ModelConfigError, match=r"elbow\.range_deg"):
        mdl.load_model(_write(tmp_path, config))
    config = yaml.safe_load(CONFIG.read_text())
    config["muscles"]["BRA"]["path"] = [
        p for p in config["muscles"]["BRA"]["path"] if p["frame"] == "humerus"
    ]
    with pytest.raises(mdl.ModelConfigError, match=r"muscles\.BRA\.path"):
        mdl.load_model(_write(tmp_path, config))
    with pytest.raises(mdl.ModelConfigError, match="not found"):
        mdl.load_model(tmp_path / "nope.yaml")


def test_moment_arm_is_minus_length_derivative(model):
    """Jacobian-based moment arms agree with central differences of the FK path length."""
    angles = np.array([3.0, 37.0, 71.0, 104.0, 127.0])
    h = 1e-4
    lp = mdl.musculotendon_length_m(model, angles + h)
    lm = mdl.musculotendon_length_m(model, angles - h)
    arms = mdl.moment_arm_m(model, angles)
    for m in model.muscles:
        fd = -(lp[m] - lm[m]) / np.deg2rad(2 * h)
        np.testing.assert_allclose(arms[m], fd, atol=1e-9)


def test_path_lengths_equal_those_computed_with_the_jacobians_bit_for_bit(model):
    """The lengths-only path (the surrogate fits, musculotendon_length_m, segment scaling) gives exactly the
    lengths of the path that also computes the Jacobians, one angle at a time with fresh Pinocchio data, on
    the fit grid and on a scaled model."""
    for m_ in (model, mdl.with_segment_scaling(model, humerus_scale=1.1, forearm_scale=0.9)):
        lo, hi, _degree, n_points = m_.surrogate_fit
        q = np.linspace(np.deg2rad(lo), np.deg2rad(hi), n_points)
        fast = mdl._path_lengths(m_, q)
        reference = mdl._length_and_derivative(m_, q)[0]
        for muscle in m_.muscles:
            assert np.array_equal(fast[muscle], reference[muscle]), muscle
        ref_surrogates = {}
        x = (2.0 * q - q[0] - q[-1]) / (q[-1] - q[0])
        for muscle in m_.muscles:
            coef = np.polynomial.chebyshev.chebfit(x, reference[muscle], m_.surrogate_fit[2])
            ref_surrogates[muscle] = tuple(float(c) for c in coef)
        assert {k: v.coefficients for k, v in m_.surrogates.items()} == ref_surrogates


def test_geometry_matches_opensim_arm26_where_no_wrap_is_active(model):
    """Reference moment arms were computed by OpenSim 4.6 on arm26.osim (and MoBL-ARMS for BRD)."""
    table = mdl.moment_arm_comparison(model, REFERENCE)
    a = table["angle_deg"]
    # BIClong: its only wrap is at the shoulder (constant length offset), so the moment arm is exact.
    np.testing.assert_allclose(table["BIClong_model_cm"], table["BIClong_reference_cm"], atol=1e-3)
    # TRIlong: elbow wrap inactive below 75 deg.
    sel = a <= 70
    np.testing.assert_allclose(table["TRIlong_model_cm"][sel], table["TRIlong_reference_cm"][sel], atol=1e-3)
    # BRD (MoBL-ARMS points): its wrap is inactive from 20 deg.
    sel = a >= 20
    np.testing.assert_allclose(table["BRD_model_cm"][sel], table["BRD_reference_cm"][sel], atol=1e-3)


def test_moment_arm_plausibility_and_figure(model, tmp_path):
    table = mdl.moment_arm_comparison(model, REFERENCE)
    result = mdl.moment_arm_plausibility(table)
    for m, r in result.items():
        assert r["sign_ok"], m
        assert abs(r["peak_error_pct"]) <= 25.0, (m, r)
    # The check itself can fail: a flipped BRA moment arm is caught.
    bad = table.copy()
    bad.loc[0, "BRA_model_cm"] = -0.2
    assert not mdl.moment_arm_plausibility(bad)["BRA"]["passes"]
    out = mdl.plot_moment_arm_comparison(table, tmp_path / "moment_arms.png")
    assert out.stat().st_size > 1000


def test_surrogate_accuracy(model):
    errors = mdl.surrogate_errors(model)
    for m, e in errors.items():
        assert e["length_mm"] < 0.01, (m, e)
        assert e["moment_arm_mm"] < 0.1, (m, e)
        assert e["moment_arm_pct"] < 0.5, (m, e)


def test_dynamics_terms_match_pinocchio_aba(model):
    terms = mdl.dynamics_terms(model)
    pm = mdl.build_pinocchio_model(model)
    data = pm.createData()
    rng = np.random.default_rng(1)
    for _ in range(50):
        q, v, tau = rng.uniform(-1, 3), rng.uniform(-10, 10), rng.uniform(-30, 30)
        expected = pin.aba(pm, data, np.array([q]), np.array([v]), np.array([tau]))[0]
        g = terms.gravity_const_nm + terms.gravity_cos_nm * np.cos(q) + terms.gravity_sin_nm * np.sin(q)
        assert abs((tau - g) / terms.inertia_kgm2 - expected) <= 1e-12 * max(1.0, abs(expected))


def test_dynamics_terms_analytic(model):
    """Independent rigid-body expectation: I = I_axis(COM) + m d^2, gravity torque = m g x r_perp."""
    fa = model.forearm
    axis = np.asarray(model.elbow_axis)
    com = np.asarray(fa.com_m)
    r_perp = com - axis * (axis @ com)
    inertia = axis @ np.diag(fa.inertia_kgm2) @ axis + fa.mass_kg * (r_perp @ r_perp)
    terms = mdl.dynamics_terms(model)
    assert terms.inertia_kgm2 == pytest.approx(inertia, rel=1e-12)
    # At 90 deg flexion the forearm is horizontal: holding torque = m g |horizontal COM distance|.
    g_90 = terms.gravity_const_nm + terms.gravity_sin_nm
    assert g_90 == pytest.approx(fa.mass_kg * 9.80665 * abs(com[1]) * axis[2], rel=2e-3)


def test_passive_moment(model):
    lo, hi = np.deg2rad(model.range_deg)
    k = model.passive.limit_stiffness_nm
    mid = 0.5 * (lo + hi)
    assert abs(mdl.passive_moment_nm(model, angle_rad=mid, velocity_rad_s=0.0)) < 1e-5
    # At the lower limit it pushes into flexion with k (+ the negligible upper term), and vice versa.
    assert mdl.passive_moment_nm(model, angle_rad=lo, velocity_rad_s=0.0) == pytest.approx(k, rel=1e-6)
    assert mdl.passive_moment_nm(model, angle_rad=hi, velocity_rad_s=0.0) == pytest.approx(-k, rel=1e-6)
    c = model.passive.damping_nm_s_per_rad
    assert mdl.passive_moment_nm(model, angle_rad=mid, velocity_rad_s=2.0) == pytest.approx(-2 * c, abs=1e-5)


def test_with_muscle_parameters(model):
    m2 = mdl.with_muscle_parameters(model, fiber_damping=0.0)
    assert all(p.fiber_damping == 0.0 for p in m2.parameters.values())
    assert model.parameters["BRA"].fiber_damping == 0.1
    with pytest.raises(ValueError, match="path"):
        mdl.with_muscle_parameters(model, path=())


def test_model_is_immutable(model):
    import dataclasses

    with pytest.raises(TypeError):
        model.parameters["BRA"] = model.parameters["BIClong"]
    with pytest.raises(dataclasses.FrozenInstanceError):
        model.range_deg = (0.0, 150.0)


def _point_mass_terms(model, mass_kg, distance_m):
    """Inertia about the elbow axis and generalised gravity at q = 0, pi/2 of a point mass on the forearm's
    -y axis, from the rotation of the point about the axis (independent of Pinocchio and of combined_body)."""
    from scipy.spatial.transform import Rotation

    axis = np.asarray(model.elbow_axis)
    r0 = np.array([0.0, -distance_m, 0.0])
    inertia = mass_kg * float(np.sum(np.cross(r0, axis) ** 2))
    g = np.asarray(model.gravity_m_s2)
    # torque the joint must supply to hold the mass still = -(gravity torque about the axis)
    hold = [
        -float(axis @ np.cross(Rotation.from_rotvec(q * axis).apply(r0), mass_kg * g))
        for q in (0.0, np.pi / 2)
    ]
    return inertia, hold


def test_hand_load_adds_a_point_mass_on_the_forearm(model):
    loaded = mdl.with_hand_load(model, mass_kg=2.0, distance_m=0.33)
    assert loaded.hand_load == mdl.HandLoad(2.0, 0.33)
    assert loaded.forearm.mass_kg == pytest.approx(model.forearm.mass_kg + 2.0)
    base, with_load = mdl.dynamics_terms(model), mdl.dynamics_terms(loaded)
    inertia, hold = _point_mass_terms(model, 2.0, 0.33)
    assert with_load.inertia_kgm2 - base.inertia_kgm2 == pytest.approx(inertia, rel=1e-9)

    def gravity(t, q):
        return t.gravity_const_nm + t.gravity_cos_nm * np.cos(q) + t.gravity_sin_nm * np.sin(q)

    for q, expected in zip((0.0, np.pi / 2), hold, strict=True):
        assert gravity(with_load, q) - gravity(base, q) == pytest.approx(expected, rel=1e-9, abs=1e-12)
    # a 2 kg load 0.33 m from the elbow at 90 deg flexion: m g d ~ 6.5 N m on top of the forearm's ~2.7 N m
    assert gravity(with_load, np.pi / 2) - gravity(base, np.pi / 2) == pytest.approx(
        2.0 * 9.80665 * 0.33, rel=0.01
    )


def test_hand_load_refuses_bad_values(model):
    assert mdl.with_hand_load(model, mass_kg=0.0, distance_m=0.3) is model
    for mass, distance in ((-1.0, 0.3), (float("nan"), 0.3), (1.0, 0.0), (1.0, float("inf"))):
        with pytest.raises(ValueError):
            mdl.with_hand_load(model, mass_kg=mass, distance_m=distance)
    with pytest.raises(ValueError, match="already holds"):
        mdl.with_hand_load(
            mdl.with_hand_load(model, mass_kg=1.0, distance_m=0.3), mass_kg=1.0, distance_m=0.3
        )


def test_segment_scaling_of_similar_segments_is_a_similarity(model):
    """Both segments by s and the scapula points excluded from the check: a muscle between humerus and
    forearm (BRA, BRD) is the same path magnified, so its length and moment arm scale by s, and so do its
    optimal fibre and tendon slack lengths; the forearm's mass scales by s^3, its inertia by s^5, the gravity
    moment of the forearm by s^4 (mass s^3 times lever s)."""
    s = 1.12
    scaled = mdl.with_segment_scaling(model, humerus_scale=s, forearm_scale=s)
    assert scaled.scaling == mdl.SegmentScaling(s, s, None, 0.0)
    angles = np.array([0.0, 40.0, 90.0, 130.0])
    lengths, lengths_s = mdl.musculotendon_length_m(model, angles), mdl.musculotendon_length_m(scaled, angles)
    arms, arms_s = mdl.moment_arm_m(model, angles), mdl.moment_arm_m(scaled, angles)
    for m in ("BRA", "BRD"):
        np.testing.assert_allclose(lengths_s[m], s * lengths[m], rtol=1e-6)
        np.testing.assert_allclose(arms_s[m], s * arms[m], rtol=1e-5)
        for field in ("optimal_fiber_length_m", "tendon_slack_length_m"):
            assert getattr(scaled.parameters[m], field) == pytest.approx(
                s * getattr(model.parameters[m], field)
            )
        assert scaled.parameters[m].max_isometric_force_n == model.parameters[m].max_isometric_force_n
    assert scaled.forearm.mass_kg == pytest.approx(s**3 * model.forearm.mass_kg)
    np.testing.assert_allclose(scaled.forearm.inertia_kgm2, np.asarray(model.forearm.inertia_kgm2) * s**5)
    base, big = mdl.dynamics_terms(model), mdl.dynamics_terms(scaled)
    assert big.gravity_sin_nm == pytest.approx(s**4 * base.gravity_sin_nm, rel=1e-9)


def test_segment_scaling_keeps_scapula_points_and_records_itself(model):
    scaled = mdl.with_segment_scaling(model, humerus_scale=1.1, forearm_scale=0.95, forearm_mass_kg=1.2)
    for m in ("BIClong", "TRIlong"):
        for before, after in zip(model.parameters[m].path, scaled.parameters[m].path, strict=True):
            factor = {"base": 1.0, "humerus": 1.1, "forearm": 0.95}[before.body]
            np.testing.assert_allclose(after.location_m, np.asarray(before.location_m) * factor)
    assert scaled.forearm.mass_kg == 1.2
    # the fibre keeps its share of the musculotendon length at the reference angle (0 deg)
    ref = np.array([model.scaling_reference_angle_deg])
    for m in model.muscles:
        share = model.parameters[m].optimal_fiber_length_m / mdl.musculotendon_length_m(model, ref)[m]
        share_s = scaled.parameters[m].optimal_fiber_length_m / mdl.musculotendon_length_m(scaled, ref)[m]
        assert share_s == pytest.approx(share, rel=1e-12)
    # the surrogates were refitted on the new geometry
    errors = mdl.surrogate_errors(scaled)
    assert max(e["length_mm"] for e in errors.values()) < 1e-3
    assert max(e["moment_arm_pct"] for e in errors.values()) < 0.05
    assert (
        mdl.with_overrides(model, {"humerus_scale": 1.1, "forearm_scale": 0.95, "forearm_mass_kg": 1.2})
        == scaled
    )


def test_segment_scaling_then_load_and_refusals(model):
    assert mdl.with_segment_scaling(model) is model
    both = mdl.with_overrides(model, {"forearm_scale": 0.9, "hand_load_kg": 2.0, "hand_load_distance_m": 0.3})
    assert both.scaling is not None and both.hand_load == mdl.HandLoad(2.0, 0.3)
    scaled_only = mdl.with_segment_scaling(model, forearm_scale=0.9)
    assert both.forearm.mass_kg == pytest.approx(scaled_only.forearm.mass_kg + 2.0)
    for kwargs in ({"humerus_scale": 0.0}, {"forearm_scale": float("nan")}, {"forearm_mass_kg": -1.0}):
        with pytest.raises(ValueError):
            mdl.with_segment_scaling(model, **kwargs)
    with pytest.raises(ValueError, match="before any scaling or hand load"):
        mdl.with_segment_scaling(mdl.with_hand_load(model, mass_kg=1.0, distance_m=0.3), forearm_scale=0.9)
