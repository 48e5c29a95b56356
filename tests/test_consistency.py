"""Dynamic-consistency measurement (emgsim.study.consistency): consistent data pass the screening criterion
(emgsim.study.screening.check_dynamic_consistency), independent data fail.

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
from emgsim.config import config_block
from emgsim.study import calibration as cal
from emgsim.study import consistency as cs
from emgsim.study import screening as sc
from emgsim.synth.consistent import make_consistent_data, make_independent_data

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def model():
    return load_model(REPO / "config" / "model.yaml")


@pytest.fixture(scope="module")
def threshold() -> float:
    """The schema default of screening.consistency.min_moment_correlation (its one home)."""
    return float(config_block({}, "screening")["consistency"]["min_moment_correlation"])


@pytest.fixture(scope="module")
def consistent_activations(model):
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
        options=SimulationOptions.from_model(model),
    )
    return data.activations


@pytest.fixture(scope="module")
def consistent_cycles(model, consistent_activations):
    return cal.cycles_from_activations(consistent_activations, muscles=model.muscles)


@pytest.fixture(scope="module")
def independent_activations(model):
    return make_independent_data(muscles=model.muscles, n_trials=1, cycles_per_trial=4, seed=5)


@pytest.fixture(scope="module")
def independent_cycles(model, independent_activations):
    return cal.cycles_from_activations(independent_activations, muscles=model.muscles)


def test_consistent_data_pass(model, consistent_activations, threshold):
    r = cs.cycle_correlations(model, consistent_activations, label="C")
    assert list(r.columns) == list(sc.MOMENT_CORRELATION_COLUMNS) and len(r) == 4
    assert (r["moment_corr"] >= threshold + 0.2).all()  # a margin, not a knife edge
    cv = sc.check_dynamic_consistency(r, min_moment_correlation=threshold)
    assert cv.status == "pass" and cv.value == pytest.approx(np.median(r["moment_corr"]))


def test_independent_data_fail(model, independent_activations, threshold):
    r = cs.cycle_correlations(model, independent_activations, label="X")
    assert (r["moment_corr"] < threshold).all()
    cv = sc.check_dynamic_consistency(r, min_moment_correlation=threshold)
    assert cv.status == "fail" and cv.value < threshold - 0.2


def test_required_moment_follows_the_recorded_angle(model, consistent_cycles):
    """The required moment is mostly gravity: largest near peak flexion, where the angle is largest."""
    m = cs.cycle_moments(model, consistent_cycles[:1])[0]
    angle = consistent_cycles[0].angle_deg
    assert abs(int(np.argmax(m.required_moment_nm)) - int(np.argmax(angle))) < 0.15 * angle.size


def test_threshold_lives_in_screening_not_in_the_mapping(model):
    """One home: screening.consistency.min_moment_correlation; excitation_mapping has no such key."""
    with pytest.raises(cal.ConfigError, match="consistency"):
        cal.spec_from_config({"mode": "paper", "consistency": {}}, muscles=model.muscles)
    spec = sc.spec_from_config(
        config_block({"screening": {"consistency": {"min_moment_correlation": 0.7}}}, "screening"),
        joint_range_deg=(0.0, 130.0),
    )
    assert spec.min_moment_correlation == 0.7
    # margin in units of the headroom 1 - threshold, as the other correlation criterion's
    assert sc.margin(0.85, threshold=0.7, direction="min", scale=0.3) == pytest.approx(0.5)


def test_no_angle_is_not_applicable(model, independent_cycles, independent_activations):
    c = independent_cycles[0]
    bare = cal.Cycle(c.trial, c.cycle, c.time_s, c.envelopes, None)
    with pytest.raises(cal.NoAngleError, match="needs one"):
        cs.cycle_moments(model, [bare], label="P07")
    with pytest.raises(cal.NoAngleError) as err:
        cs.cycle_correlations(model, independent_activations.drop(columns="angle_deg"))
    assert str(err.value) == cs.NO_ANGLE_NOTE
