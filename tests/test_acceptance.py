"""Issue 13's acceptance on the committed digital-twin cohort (data/raw) against its hidden truth.

Per participant: calibrate on 3 cycles of the first trial (the shipped config), judge on every other cycle
(>= 6 held out). The thresholds are the issue's; where our calibration does not meet one for a participant,
that case is a strict xfail stating the measured value (benchmarks/RESULTS.md, "Calibration acceptance"), so
that an improvement shows up as an unexpected pass.
"""

from __future__ import annotations

import pandas as pd
import pytest

from emgsim.biomech.model import load_model
from emgsim.study import calibration as cal
from emgsim.study import consistency as cs
from emgsim.synth.validation import cohort_acceptance, preprocess_cohort

PARTICIPANTS = ("P01", "P02", "P03", "P04", "P05")


@pytest.fixture(scope="module")
def model(repo):
    return load_model(repo / "config" / "model.yaml")


@pytest.fixture(scope="module")
def acceptance(repo, study_config, cohort_results) -> pd.DataFrame:
    return cohort_acceptance(study_config, root=repo, preprocessed=cohort_results)


#: (participant, criterion) pairs measured to miss the issue's threshold on the committed twin, with the
#: measured value; each is a strict xfail, so that a change that meets it shows up (benchmarks/RESULTS.md).
MISSED: dict[tuple[str, str], str] = {
    # Measured on the twin regenerated with the study's model (rigid tendon, fibre damping 0.1, floor 0.01):
    # the angle holds for all five; what misses is what one joint angle cannot identify (the co-contraction
    # level, the shape factor A) and P03's unrecorded brachialis (docs/notes/calibration.md).
    ("P01", "weakness"): "weakness ratios up to 0.036 from the twin's (A fitted -2.21, true -1.57)",
    ("P02", "net_flexor_drive"): "net flexor drive 0.928x the truth (A fitted -2.90, true -2.09)",
    ("P02", "triceps_excitation"): "net triceps excitation 1.128x the truth",
    ("P03", "net_flexor_drive"): "net flexor drive 1.87x the truth (BRA not recorded)",
    ("P03", "triceps_excitation"): "net triceps excitation 1.121x the truth (BRA not recorded)",
    ("P03", "delay"): "delay -48.6 ms from the truth (BRA not recorded: the other flexors stand in)",
    ("P05", "weakness"): "weakness ratios up to 0.044 from the twin's (A fitted -2.95, true -1.91)",
}
CRITERIA = ("angle", "net_flexor_drive", "triceps_excitation", "delay", "weakness")


def _cases():
    for pid in PARTICIPANTS:
        for criterion in CRITERIA:
            reason = MISSED.get((pid, criterion))
            marks = [pytest.mark.xfail(strict=True, reason=f"measured: {reason}")] if reason else []
            yield pytest.param(pid, criterion, marks=marks, id=f"{pid}-{criterion}")


@pytest.mark.parametrize(("pid", "criterion"), list(_cases()))
def test_acceptance_threshold(acceptance, pid, criterion) -> None:
    """Issue 13, per participant, on held-out cycles: angle RMS <= max(3 deg, 1.5 x what the true parameters
    achieve on the same envelopes) and median Pearson r >= 0.99; net flexor drive (sum of gain x envelope)
    within 5 % of the truth; net triceps excitation within 10 %; delay within +-15 ms; weakness peak-flexion
    ratios (calibrated mode) within 0.03 of those the twin itself gives."""
    a = acceptance.loc[pid]
    assert a["n_calibration_cycles"] == 3 and a["n_held_out_cycles"] >= 6
    if criterion == "angle":
        assert a["held_out_rms_deg_median"] <= max(3.0, 1.5 * a["truth_rms_deg_median"])
        assert a["held_out_r_median"] >= 0.99
    elif criterion == "net_flexor_drive":
        assert abs(a["flexor_drive_ratio"] - 1.0) <= 0.05, a["flexor_drive_ratio"]
    elif criterion == "triceps_excitation":
        assert abs(a["triceps_excitation_ratio"] - 1.0) <= 0.10, a["triceps_excitation_ratio"]
    elif criterion == "delay":
        assert abs(a["delay_error_ms"]) <= 15.0, a["delay_error_ms"]
    else:
        assert a["weakness_ratio_error_max"] <= 0.03, a["weakness_ratio_error_max"]


def _median_moment_r(model, activations, absent, spec) -> float:
    cycles = cal.cycles_from_activations(activations, muscles=model.muscles)
    moments = cs.cycle_moments(model, cycles, spec=spec, absent_muscles=tuple(absent))
    return float(pd.Series([m.correlation for m in moments]).median())


def test_twin_is_consistent_and_the_negative_control_is_not(
    repo, study_config, synth_config, model, cohort_results, tmp_path
) -> None:
    """The calibration-free dynamic-consistency check: every twin participant is consistent (median r above
    the screening threshold), the independent-draw generator's data (the negative control) are not, and
    calibration cannot make the latter track (median held-out angle r < 0.5)."""
    from emgsim.synth.cohort import write_cohort

    spec = cal.spec_from_config(study_config["excitation_mapping"], muscles=model.muscles)
    threshold = study_config["screening"]["consistency"]["min_moment_correlation"]
    for pid in PARTICIPANTS:
        result = cohort_results[pid][1]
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
