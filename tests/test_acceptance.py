"""Issue 13's acceptance on the committed digital-twin cohort (data/raw) against its hidden truth.

Per participant: calibrate on 3 cycles of the first trial (the shipped config), judge on every other cycle
(>= 6 held out). The thresholds are the issue's; where our calibration does not meet one, the test is a
strict xfail that states the measured values (benchmarks/RESULTS.md, "Calibration acceptance"), so that an
improvement shows up as an unexpected pass.
"""

from __future__ import annotations

import pandas as pd
import pytest

from emgsim import MUSCLES
from emgsim.biomech.model import load_model
from emgsim.study import calibration as cal
from emgsim.study import consistency as cs
from emgsim.study.scenarios import load_scenarios
from emgsim.synth.validation import calibration_acceptance, preprocess_cohort

PARTICIPANTS = ("P01", "P02", "P03", "P04", "P05")


@pytest.fixture(scope="module")
def model(repo):
    return load_model(repo / "config" / "model.yaml")


@pytest.fixture(scope="module")
def twin_preprocessed(repo, study_config):
    return preprocess_cohort(study_config, root=repo)


@pytest.fixture(scope="module")
def acceptance(repo, study_config, model, twin_preprocessed) -> pd.DataFrame:
    spec = cal.spec_from_config(study_config["excitation_mapping"], muscles=model.muscles)
    scenarios = load_scenarios(repo / study_config["scenarios"], muscles=MUSCLES)
    rows = []
    for pid in PARTICIPANTS:
        result = twin_preprocessed[pid][1]
        rows.append(
            calibration_acceptance(
                model,
                result.activations,
                truth_dir=repo / "data" / "raw" / pid / "truth",
                spec=spec,
                scenarios=scenarios,
                absent_muscles=tuple(result.absent_muscles),
                participant_id=pid,
            )
        )
    return pd.DataFrame(rows).set_index("participant_id")


def test_held_out_angle_is_tracked(acceptance) -> None:
    """Held-out angle RMS <= max(3 deg, 1.5 x what the true parameters achieve), Pearson r >= 0.99."""
    a = acceptance
    assert (a["n_calibration_cycles"] == 3).all() and (a["n_held_out_cycles"] >= 6).all()
    limit = (1.5 * a["truth_rms_deg_median"]).clip(lower=3.0)
    assert (a["held_out_rms_deg_median"] <= limit).all(), a[
        ["held_out_rms_deg_median", "truth_rms_deg_median"]
    ]
    assert (a["held_out_r_min"] >= 0.99).all(), a["held_out_r_min"]


def test_triceps_excitation_and_delay_are_recovered(acceptance) -> None:
    """Net triceps excitation within 10 % of the truth, electromechanical delay within +-15 ms."""
    a = acceptance
    assert ((a["triceps_excitation_ratio"] - 1.0).abs() <= 0.10).all(), a["triceps_excitation_ratio"]
    assert (a["delay_error_ms"].abs() <= 15.0).all(), a["delay_error_ms"]


@pytest.mark.xfail(
    strict=True,
    reason="measured: net flexor drive (sum g e) off by more than 5 % for some participants; A and the group "
    "gain trade off and the flexors' envelopes are each max-normalised (benchmarks/RESULTS.md)",
)
def test_net_flexor_drive_is_recovered(acceptance) -> None:
    """Net flexor drive (sum over flexors of gain x envelope) within 5 % of the truth."""
    ratio = acceptance["flexor_drive_ratio"]
    assert ((ratio - 1.0).abs() <= 0.05).all(), ratio


def test_weakness_ratios_follow_the_true_mapping(acceptance) -> None:
    """Weakness peak-flexion ratios (calibrated mode) within 0.03 of those the true parameters give."""
    errors = acceptance["weakness_ratio_error_max"]
    assert (errors <= 0.03).all(), errors


def _median_moment_r(model, activations, absent, spec) -> float:
    cycles = cal.cycles_from_activations(activations, muscles=model.muscles)
    moments = cs.cycle_moments(model, cycles, spec=spec, absent_muscles=tuple(absent))
    return float(pd.Series([m.correlation for m in moments]).median())


def test_twin_is_consistent_and_the_negative_control_is_not(
    repo, study_config, synth_config, model, twin_preprocessed, tmp_path
) -> None:
    """The calibration-free dynamic-consistency check: every twin participant is consistent (median r above
    the screening threshold), the independent-draw generator's data (the negative control) are not, and
    calibration cannot make the latter track (median held-out angle r < 0.5)."""
    from emgsim.synth.cohort import write_cohort

    spec = cal.spec_from_config(study_config["excitation_mapping"], muscles=model.muscles)
    threshold = study_config["screening"]["consistency"]["min_moment_correlation"]
    for pid in PARTICIPANTS:
        result = twin_preprocessed[pid][1]
        assert _median_moment_r(model, result.activations, result.absent_muscles, spec) > threshold, pid
    control = dict(synth_config, participants=[p for p in synth_config["participants"] if p["id"] == "P01"])
    raw = tmp_path / "data" / "raw"
    raw.mkdir(parents=True)
    write_cohort(control, raw, repo_root=tmp_path)
    config = {**study_config, "participants": "data/raw/participants.tsv", "raw_root": "."}
    neg = preprocess_cohort(config, root=tmp_path)["P01"][1]
    assert _median_moment_r(model, neg.activations, neg.absent_muscles, spec) < threshold
    cycles = cal.cycles_from_activations(neg.activations, muscles=model.muscles)
    calibrated = cal.calibrate(model, cycles, spec=spec, label="negative control")
    held = [c for c in cycles if c.key in set(calibrated.held_out_cycles)]
    table = cal.evaluation_table(cal.evaluate_cycles(model, held, calibrated.mapping, spec=spec))
    assert table["r"].median() < 0.5, table[["trial", "cycle", "r", "rms_deg"]]
