"""Calibrated excitation mode (emgsim.study.calibration) against constructed ground truth.

The consistent data set is built by the study's own engine (emgsim.synth.consistent): feed-forward
flexor/triceps excitations for a smooth flexion, envelopes by the inverse of a known mapping (normalised to
max 1), the simulated angle as the recorded one, 1 % envelope noise and 0.3 deg goniometer noise. The
calibration sees only the envelopes and the angle of the first 3 cycles; everything is judged on the held-out
cycles against the truth.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from emgsim.biomech.model import dynamics_terms, load_model, passive_moment_nm
from emgsim.biomech.simulate import SimulationOptions, Simulator
from emgsim.study import calibration as cal
from emgsim.study.excitation import PAPER_MAPPING, ExcitationMapping, apply_mapping, shape_nonlinearity
from emgsim.synth.consistent import make_consistent_data, make_independent_data

REPO = Path(__file__).resolve().parents[1]
FLEXORS = ("BIClong", "BRA", "BRD")
TRUE_SHAPE_A = -1.0
TRUE_DELAY_S = 0.040


def make_spec(**changes) -> cal.CalibrationSpec:
    """The schema's default spec (src/emgsim/schemas/config.schema.yaml) with ``changes``."""
    return dataclasses.replace(cal.spec_from_config({}, muscles=(*FLEXORS, "TRIlong")), **changes)


@pytest.fixture(scope="module")
def model():
    return load_model(REPO / "config" / "model.yaml")


@pytest.fixture(scope="module")
def data(model):
    return make_consistent_data(
        model,
        shape_a=TRUE_SHAPE_A,
        delay_s=TRUE_DELAY_S,
        n_trials=2,
        cycles_per_trial=3,
        seed=0,
        envelope_noise=0.01,
        angle_noise_deg=0.3,
        options=SimulationOptions.from_model(model),
    )


@pytest.fixture(scope="module")
def cycles(model, data):
    return cal.cycles_from_activations(data.activations, muscles=model.muscles, source="constructed")


def _held_out_quality(model, cycles, mapping, calibration_keys):
    held = [c for c in cycles if c.key not in set(calibration_keys)]
    evals = cal.evaluate_cycles(model, held, mapping, spec=make_spec(mode="calibrated"))
    return cal.evaluation_table(evals)


def _mean_ratio(cycles, keys, data, fitted, members, quantity):
    """Held-out mean of a recovered group quantity / the truth's (on the clean envelopes)."""
    fun = cal.group_drive if quantity == "drive" else cal.group_excitation
    spec = make_spec(mode="calibrated")
    got, want = 0.0, 0.0
    for c in cycles:
        if c.key in keys:
            continue
        env = cal.simulation_envelopes(c, spec=spec)
        got += float(np.sum(fun(c.time_s, env, fitted, members)))
        want += float(np.sum(fun(c.time_s, data.clean_envelopes[c.key], data.truth, members)))
    return got / want


@pytest.fixture(scope="module")
def calibrated(model, cycles):
    return cal.calibrate(model, cycles, spec=make_spec(mode="calibrated"), label="constructed")


def test_constructed_truth_is_consistent(model, data):
    """The truth has one gain for the three flexors; every envelope peaks at 1 (as preprocessing leaves)."""
    g = {m: data.truth.gain(m) for m in model.muscles}
    assert g["BIClong"] == g["BRA"] == g["BRD"]
    assert 0.005 < g["TRIlong"] < g["BIClong"] < 1.0
    for m in model.muscles:
        assert data.activations[m].max() == pytest.approx(1.0)


def test_calibration_recovers_held_out_angle_and_excitation(model, data, cycles, calibrated):
    res = calibrated
    assert res.calibration_cycles == (("trial01", 1), ("trial01", 2), ("trial01", 3))
    assert len(res.held_out_cycles) == 3
    fitted = _held_out_quality(model, cycles, res.mapping, res.calibration_cycles)
    truth = _held_out_quality(model, cycles, data.truth, res.calibration_cycles)
    assert (fitted["error"] == "").all()
    for rms, rms_true in zip(fitted["rms_deg"], truth["rms_deg"], strict=True):
        assert rms <= max(3.0, 1.5 * rms_true)
    assert (fitted["r"] >= 0.99).all()
    # What the muscles receive: net flexor excitation within 5 %, triceps within 10 % (held-out cycles).
    keys = set(res.calibration_cycles)
    assert _mean_ratio(cycles, keys, data, res.mapping, FLEXORS, "excitation") == pytest.approx(1.0, abs=0.05)
    assert _mean_ratio(cycles, keys, data, res.mapping, ("TRIlong",), "excitation") == pytest.approx(
        1.0, abs=0.10
    )
    assert abs(res.delay_s - TRUE_DELAY_S) <= 0.015
    # A itself is only weakly identified at the few-per-cent excitations of an unloaded movement (f_A is
    # nearly linear there); it must stay within its bounds, and the excitation above is what it shapes.
    assert -3.0 <= res.shape_a <= 0.0


def test_calibration_with_known_shape_recovers_net_drive(model, data, cycles):
    """With A fixed at its true value the gains themselves are identifiable: net flexor drive within 5 %."""
    spec = make_spec(mode="calibrated", fit_shape=False, initial_shape_a=TRUE_SHAPE_A)
    res = cal.calibrate(model, cycles, spec=spec, label="constructed, A known")
    keys = set(res.calibration_cycles)
    assert _mean_ratio(cycles, keys, data, res.mapping, FLEXORS, "drive") == pytest.approx(1.0, abs=0.05)
    assert _mean_ratio(cycles, keys, data, res.mapping, ("TRIlong",), "excitation") == pytest.approx(
        1.0, abs=0.10
    )
    assert abs(res.delay_s - TRUE_DELAY_S) <= 0.015
    assert res.shape_a == TRUE_SHAPE_A


def test_inverse_moment_fit_is_a_usable_start(model, data, cycles):
    """The linear fit alone gets the delay within 20 ms and the flexors' peak excitation within a factor 2."""
    spec = make_spec(mode="calibrated")
    calib, _ = cal.split_cycles(cycles, spec)
    fit = cal.inverse_moment_fit(model, calib, spec=spec)
    assert fit.fitted_groups == ("flexors", "extensors")
    assert abs(fit.delay_s - TRUE_DELAY_S) <= 0.02
    assert (
        len(fit.delays_s) == 21
        and fit.rms_moment_error_nm.min() == fit.rms_moment_error_nm[list(fit.delays_s).index(fit.delay_s)]
    )
    # the linear fit's gain is the excitation the envelope maximum gives (A = 0): compare with the truth's
    true_peak = float(shape_nonlinearity(np.array(data.truth.gain("BIClong")), data.truth.shape_a))
    assert 0.5 < fit.group_gains["flexors"] / true_peak < 2.0


def test_required_moment_matches_the_engine(model):
    """Inverse dynamics along a simulated angle returns the engine's own net muscle moment."""
    t = np.arange(0, 1.5 + 1e-9, 0.005)
    exc = {"BIClong": 0.03 + 0.03 * np.sin(np.pi * t / 1.5) ** 2, "TRIlong": np.full(t.size, 0.01)}
    sim = Simulator(model, SimulationOptions.from_model(model)).run(
        time_s=t, excitation=exc, initial_angle_deg=20
    )
    mom = cal.moments_along_angle(model, t, sim["angle_deg"].to_numpy(), lowpass_hz=None)
    inner = slice(10, -10)  # central differences at the ends are one-sided
    err = mom.required_moment_nm[inner] - sim["net_muscle_moment_nm"].to_numpy()[inner]
    assert np.sqrt(np.mean(err**2)) < 0.02 * np.ptp(sim["net_muscle_moment_nm"]) + 0.01
    # and the pieces are the model's own terms
    q = np.deg2rad(mom.angle_deg)
    terms = dynamics_terms(model)
    gravity = terms.gravity_const_nm + terms.gravity_cos_nm * np.cos(q) + terms.gravity_sin_nm * np.sin(q)
    passive = passive_moment_nm(model, angle_rad=q, velocity_rad_s=mom.velocity_rad_s)
    assert np.allclose(
        mom.required_moment_nm, terms.inertia_kgm2 * mom.acceleration_rad_s2 + gravity - passive
    )
    # the activation dynamics the fit uses are the engine's
    act = cal.activation_response(model, t, exc)
    for m in exc:
        assert np.max(np.abs(act[m] - sim[f"{m}_activation"].to_numpy())) < 1e-5


def test_paper_mapping_is_byte_identical(cycles):
    spec = make_spec()
    env = cal.simulation_envelopes(cycles[0], spec=spec)
    unit = cal.mapping_from_parameters(
        {"flexors": 1.0, "extensors": 1.0}, spec=spec, shape_a=0.0, delay_s=0.0
    )
    assert unit.is_identity
    for mapping in (unit, PAPER_MAPPING):
        out = apply_mapping(cycles[0].time_s, env, mapping)
        for m, e in env.items():
            assert out[m].tobytes() == e.tobytes()
    # a non-trivial mapping does change them (the comparison above can fail)
    other = apply_mapping(cycles[0].time_s, env, ExcitationMapping(gains={"BIClong": 0.5}))
    assert other["BIClong"].tobytes() != env["BIClong"].tobytes()


def test_independent_envelopes_and_angle_cannot_be_calibrated(model):
    """Negative control (like the committed cohort): no mapping makes independent EMG explain the angle."""
    act = make_independent_data(muscles=model.muscles, seed=1)
    cycles = cal.cycles_from_activations(act, muscles=model.muscles)
    spec = make_spec(mode="calibrated", max_nfev=15)
    res = cal.calibrate(model, cycles, spec=spec, label="independent")
    table = _held_out_quality(model, cycles, res.mapping, res.calibration_cycles)
    assert (table["r"].fillna(-1.0) < 0.5).all()
    assert (table["rms_deg"].fillna(np.inf) > 10.0).all()


def test_no_angle_is_a_clear_error(model, data):
    act = data.activations.drop(columns=["angle_deg"])
    cycles = cal.cycles_from_activations(act, muscles=model.muscles, source="P09/activations.parquet")
    assert all(c.angle_deg is None for c in cycles)
    with pytest.raises(cal.NoAngleError, match=r"P09/activations.parquet.*no recorded elbow angle.*'paper'"):
        cal.calibrate(model, cycles, spec=make_spec(mode="calibrated"), label="P09/activations.parquet")


def test_unrecorded_muscle_rules(cycles):
    c = cycles[0]
    zero = cal.simulation_envelopes(c, spec=make_spec(), absent_muscles=("BRA",))
    assert "BRA" not in zero  # zero excitation: left to the simulator's default (paper §2.3)
    syn = cal.simulation_envelopes(
        c, spec=make_spec(unrecorded={"BRA": "synergist:BIClong"}), absent_muscles=("BRA",)
    )
    assert np.array_equal(syn["BRA"], syn["BIClong"])
    with pytest.raises(cal.CalibrationError, match="synergist 'BRA' is not recorded"):
        cal.simulation_envelopes(
            c, spec=make_spec(unrecorded={"BRD": "synergist:BRA"}), absent_muscles=("BRA", "BRD")
        )


def test_config_block_schema_and_spec(model):
    shipped = yaml.safe_load((REPO / "config" / "config.yaml").read_text())["excitation_mapping"]
    spec = cal.spec_from_config(shipped, muscles=model.muscles)
    assert spec.mode == "calibrated"
    assert spec.groups == (("flexors", ("BIClong", "BRA", "BRD")), ("extensors", ("TRIlong",)))
    # the bounds: g in [0.005, 1], A in [-3, 0), d in [0, 0.1] s; 3 calibration cycles of the
    # first trial
    assert spec.gain_bounds == (0.005, 1.0) and spec.shape_bounds == (-3.0, 0.0)
    assert spec.delay_bounds_s == (0.0, 0.1) and spec.calibration_n_cycles == 3
    assert spec.calibration_trial is None
    # the shipped block only restates the schema's defaults (one home per parameter)
    assert cal.spec_from_config({"mode": "calibrated"}, muscles=model.muscles) == spec
    per = cal.spec_from_config({"mode": "calibrated", "groups": "per_muscle"}, muscles=model.muscles)
    assert per.groups == tuple((m, (m,)) for m in model.muscles)
    with pytest.raises(cal.ConfigError, match=r"excitation_mapping.mode.*'fitted'"):
        cal.spec_from_config(dict(shipped, mode="fitted"), muscles=model.muscles)
    with pytest.raises(cal.ConfigError, match=r"excitation_mapping.bounds.gain"):
        cal.spec_from_config({"bounds": {"gain": [0.0, 1.0]}}, muscles=model.muscles)
    with pytest.raises(cal.ConfigError, match=r"excitation_mapping.bounds.delay_s: expected lower < upper"):
        cal.spec_from_config({"bounds": {"delay_s": [0.1, 0.0]}}, muscles=model.muscles)
    with pytest.raises(cal.ConfigError, match=r"missing \['TRIlong'\]"):
        cal.spec_from_config({"groups": {"flexors": list(FLEXORS)}}, muscles=model.muscles)
    with pytest.raises(cal.ConfigError, match=r"excitation_mapping: Additional properties"):
        cal.spec_from_config({"gains": 1.0}, muscles=model.muscles)


def test_split_cycles_errors(cycles):
    with pytest.raises(cal.CalibrationError, match="trial 'trial09' not in the data"):
        cal.split_cycles(cycles, make_spec(calibration_trial="trial09"))
    with pytest.raises(cal.CalibrationError, match="has 3 cycle"):
        cal.split_cycles(cycles, make_spec(calibration_n_cycles=4))
    calib, held = cal.split_cycles(cycles, make_spec(calibration_trial="trial02", calibration_n_cycles=2))
    assert [c.key for c in calib] == [("trial02", 1), ("trial02", 2)]
    assert len(held) == 4


def test_evaluation_metrics():
    rec = np.array([10.0, 50.0, 90.0, 50.0, 10.0])
    out = cal.angle_agreement(rec + 2.0, rec)
    assert out["rms_deg"] == pytest.approx(2.0) and out["r"] == pytest.approx(1.0)
    assert out["peak_error_deg"] == pytest.approx(2.0)
    assert np.isnan(cal.angle_agreement(np.full(5, 3.0), rec)["r"])
    assert isinstance(cal.summarise(pd.DataFrame(columns=list(cal.EVALUATION_COLUMNS)))["r_median"], float)


def test_calibration_figure_is_deterministic(tmp_path):
    from emgsim.report.calibration_figure import calibration_figure
    from emgsim.report.figures import save_figure

    t = np.arange(0, 2.0, 0.005)
    rec = 10 + 70 * np.sin(np.pi * t / 2.0) ** 2
    evals = [
        cal.CycleEvaluation(
            {
                "trial": "trial01",
                "cycle": k,
                "role": "calibration" if k <= 3 else "held_out",
                **cal.angle_agreement(rec + k, rec),
            },
            t,
            rec,
            rec + k,
        )
        for k in range(1, 6)
    ]
    paths = []
    for i in range(2):
        fig = calibration_figure(evals, title="P01: fitted", reference=evals, reference_label="truth")
        assert [ax.get_title().split("(")[1].split(")")[0] for ax in fig.axes[:5]] == [
            "calibration",
            "calibration",
            "calibration",
            "held out",
            "held out",
        ]
        paths.append(tmp_path / f"f{i}.png")
        save_figure(fig, paths[-1])
    assert paths[0].read_bytes() == paths[1].read_bytes()
    with pytest.raises(ValueError, match="reference cycles"):
        calibration_figure(evals, title="x", reference=evals[:2])
