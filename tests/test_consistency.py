"""Dynamic-consistency criterion (emgsim.study.consistency): consistent data pass, independent data fail.

Consistent data: the study's engine driven by a known mapping of the envelopes, its angle taken as recorded
(emgsim.synth.consistent). Independent data: envelopes and angle drawn independently, as the committed
synthetic cohort draws them (emgsim.synth.cohort profiles).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from emgsim.biomech.model import load_model
from emgsim.biomech.simulate import SimulationOptions
from emgsim.study import calibration as cal
from emgsim.study import consistency as cs
from emgsim.synth.consistent import make_consistent_data, make_independent_data

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def model():
    return load_model(REPO / "config" / "model.yaml")


@pytest.fixture(scope="module")
def consistent_cycles(model):
    data = make_consistent_data(
        model,
        shape_a=-2.0,
        delay_s=0.03,
        triceps_scale=2.0,  # heavy co-contraction: the unit-gain EMG moment weighs the triceps most
        n_trials=1,
        cycles_per_trial=4,
        seed=3,
        envelope_noise=0.02,
        angle_noise_deg=0.3,
        options=SimulationOptions.from_model(model, rtol=1e-6, atol=1e-6),
    )
    return cal.cycles_from_activations(data.activations, muscles=model.muscles)


@pytest.fixture(scope="module")
def independent_cycles(model):
    act = make_independent_data(muscles=model.muscles, n_trials=1, cycles_per_trial=4, seed=5)
    return cal.cycles_from_activations(act, muscles=model.muscles)


def test_consistent_data_pass(model, consistent_cycles):
    table = cs.consistency_table(cs.cycle_moments(model, consistent_cycles), participant_id="C")
    cycles = table[table["trial"] != "*"]
    assert len(cycles) == 4
    assert (cycles["status"] == "pass").all()
    assert (cycles["value"] >= cs.DEFAULT_MIN_MOMENT_CORRELATION + 0.2).all()  # a margin, not a knife edge
    r, status = cs.participant_consistency(table)
    assert status == "pass" and r == pytest.approx(np.median(cycles["value"]))
    assert set(table.columns) == set(cs.COLUMNS)
    assert (table["direction"] == "min").all() and (table["criterion"] == "moment_corr").all()


def test_independent_data_fail(model, independent_cycles):
    table = cs.consistency_table(cs.cycle_moments(model, independent_cycles), participant_id="X")
    r, status = cs.participant_consistency(table)
    assert status == "fail"
    assert r < cs.DEFAULT_MIN_MOMENT_CORRELATION - 0.2
    assert (table["margin"] < 0).all()


def test_required_moment_follows_the_recorded_angle(model, consistent_cycles):
    """The required moment is mostly gravity: largest near peak flexion, where the angle is largest."""
    m = cs.cycle_moments(model, consistent_cycles[:1])[0]
    angle = consistent_cycles[0].angle_deg
    assert abs(int(np.argmax(m.required_moment_nm)) - int(np.argmax(angle))) < 0.15 * angle.size


def test_threshold_from_config_and_margin(model):
    spec = cal.spec_from_config(
        {"mode": "paper", "consistency": {"min_moment_correlation": 0.7}}, muscles=model.muscles
    )
    assert spec.min_moment_correlation == 0.7
    assert cs.margin(0.85, 0.7) == pytest.approx(0.5)
    assert cs.margin(0.4, 0.7) == pytest.approx(-1.0)
    with pytest.raises(cal.ConfigError, match="min_moment_correlation"):
        cal.spec_from_config({"consistency": {"min_moment_correlation": 1.5}}, muscles=model.muscles)


def test_no_angle_is_not_applicable(model, independent_cycles):
    c = independent_cycles[0]
    bare = cal.Cycle(c.trial, c.cycle, c.time_s, c.envelopes, None)
    with pytest.raises(cal.NoAngleError, match="needs one"):
        cs.cycle_moments(model, [bare], label="P07")
