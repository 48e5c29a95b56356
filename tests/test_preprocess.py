"""Preprocessing (paper §2.2) against analytic filter responses and the synthetic cohort's ground truth."""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
import pytest
from scipy import signal

from emgsim import MUSCLES
from emgsim.config import config_block
from emgsim.emg import preprocess as pp

FS = 2000.0
FILTERS = pp.FilterSpec.from_config(config_block({}, "preprocess"))
SEGMENTATION = pp.SegmentationSpec.from_config(config_block({}, "segmentation"))
MINUS_3DB = 20 * np.log10(2**-0.5)  # -3.0103 dB
MINUS_6DB = 2 * MINUS_3DB


def zero_lag_gain_db(filt, f_hz: float) -> float:
    """Gain of a zero-lag filter at f, measured by filtering a long sinusoid (steady-state middle part)."""
    t = np.arange(int(20 * FS)) / FS
    x = np.sin(2 * np.pi * f_hz * t)
    y = filt(x)
    mid = slice(len(t) // 4, 3 * len(t) // 4)
    return 20 * np.log10(np.std(y[mid]) / np.std(x[mid]))


@pytest.mark.parametrize("convention, expected", [("per_pass", MINUS_6DB), ("effective", MINUS_3DB)])
def test_bandpass_cutoff_points(convention: str, expected: float) -> None:
    spec = dataclasses.replace(FILTERS, cutoff_convention=convention)
    for f in (spec.bandpass_low_hz, spec.bandpass_high_hz):
        gain = zero_lag_gain_db(lambda x: pp.band_pass(x, sampling_rate_hz=FS, spec=spec), f)
        assert gain == pytest.approx(expected, abs=0.05)
    # pass band is flat
    mid = zero_lag_gain_db(lambda x: pp.band_pass(x, sampling_rate_hz=FS, spec=spec), 100.0)
    assert mid == pytest.approx(0.0, abs=0.01)


def test_bandpass_design_is_minus_3db_per_pass_at_cutoffs() -> None:
    sos = pp.bandpass_sos(sampling_rate_hz=FS, spec=FILTERS)
    _, h = signal.sosfreqz(sos, worN=[20.0, 450.0], fs=FS)
    np.testing.assert_allclose(20 * np.log10(np.abs(h)), MINUS_3DB, atol=1e-6)


@pytest.mark.parametrize("convention, expected", [("per_pass", MINUS_6DB), ("effective", MINUS_3DB)])
def test_envelope_lowpass_cutoff_point(convention: str, expected: float) -> None:
    gain = zero_lag_gain_db(
        lambda x: pp.low_pass(x, sampling_rate_hz=FS, cutoff_hz=5.0, order=4, convention=convention), 5.0
    )
    assert gain == pytest.approx(expected, abs=0.05)


def test_zero_lag_keeps_a_peak_in_place() -> None:
    t = np.arange(int(4 * FS)) / FS
    pulse = np.exp(-0.5 * ((t - 1.7) / 0.15) ** 2)
    smoothed = pp.low_pass(pulse, sampling_rate_hz=FS, cutoff_hz=5.0, order=4)
    assert np.argmax(smoothed) == np.argmax(pulse)
    burst = pulse * np.sin(2 * np.pi * 100 * (t - 1.7))  # odd-symmetric about the centre
    filtered = pp.band_pass(burst, sampling_rate_hz=FS, spec=FILTERS)
    # a zero-phase filter preserves the odd symmetry about the centre sample
    c = int(1.7 * FS)
    np.testing.assert_allclose(filtered[c - 400 : c], -filtered[c + 400 : c : -1], atol=1e-6)


def test_too_low_sampling_rate_is_a_clear_error() -> None:
    with pytest.raises(pp.PreprocessingError, match="Nyquist"):
        pp.band_pass(np.zeros(1000), sampling_rate_hz=800.0, spec=FILTERS)


def test_normalisation_makes_the_participant_maximum_exactly_one() -> None:
    rng = np.random.default_rng(1)
    trials = [
        {"BIClong": rng.uniform(0, s, 500), "TRIlong": rng.uniform(0, 2 * s, 500)} for s in (1.0, 3.0, 2.0)
    ]
    norms = pp.normalisers(trials)
    for m in ("BIClong", "TRIlong"):
        assert max(np.max(pp.normalise(t[m], norms[m])) for t in trials) == 1.0


def test_flat_channel_cannot_be_normalised() -> None:
    with pytest.raises(pp.PreprocessingError, match="BRA"):
        pp.normalisers([{"BRA": np.zeros(10)}])


def test_resample_cycle_grid_and_phase() -> None:
    x = np.linspace(0.0, 1.0, 2001)  # 1 s ramp
    out = pp.resample_cycle(
        {"BIClong": x}, start_sample=500, end_sample=1500, sampling_rate_hz=1000.0, dt_s=0.01
    )
    assert len(out) == 101
    np.testing.assert_allclose(out["time_s"], np.arange(101) * 0.01)
    assert out["phase_pct"].iloc[0] == 0.0 and out["phase_pct"].iloc[-1] == pytest.approx(100.0)
    np.testing.assert_allclose(out["BIClong"], x[500:1501:10], atol=1e-12)


def _angle_train(
    durations: list[float], *, pause_s: float = 0.3, rest_s: float = 1.0
) -> tuple[np.ndarray, list]:
    parts, bounds, t = [np.full(int(rest_s * FS), 10.0)], [], rest_s
    for d in durations:
        ph = np.arange(int(d * FS)) / (d * FS)
        parts.append(10.0 + 70.0 * np.sin(np.pi * ph) ** 2)
        bounds.append((t, t + d))
        t += d
        parts.append(np.full(int(pause_s * FS), 10.0))
        t += pause_s
    parts.append(np.full(int(rest_s * FS), 10.0))
    return np.concatenate(parts), bounds


def test_angle_segmentation_on_an_analytic_train() -> None:
    durations = [2.5, 2.8, 2.6, 3.0, 2.7]
    angle, bounds = _angle_train(durations)
    cycles = pp.segment_cycles_from_angle(angle, sampling_rate_hz=FS, spec=SEGMENTATION)
    assert len(cycles) == len(durations)
    # sin^2 reaches 1 deg above rest (of 70) at 3.8 % of the cycle, and the 6 Hz smoothing spreads the slow
    # start, so threshold-based onsets/ends sit 0.1-0.2 s inside the true (zero-velocity) bounds
    np.testing.assert_allclose(cycles["start_s"], [b[0] for b in bounds], atol=0.2)
    np.testing.assert_allclose(cycles["end_s"], [b[1] for b in bounds], atol=0.2)


def test_emg_segmentation_counts_bursts() -> None:
    t = np.arange(int(20 * FS)) / FS
    env = 0.05 + sum(np.exp(-0.5 * ((t - c) / 0.25) ** 2) for c in (2.0, 5.0, 8.2, 11.0, 14.1, 17.0))
    cycles = pp.segment_cycles_from_emg(env, sampling_rate_hz=FS, spec=SEGMENTATION)
    assert len(cycles) == 6
    assert (cycles["duration_s"] > 2.0).all()


# --- the synthetic cohort: envelope recovery against the hidden drive -----------------------------------


def test_envelopes_recover_the_hidden_drive(repo, cohort_results) -> None:
    from emgsim.synth.validation import envelope_recovery

    table = envelope_recovery(cohort_results, truth_root=repo / "data" / "raw")
    assert len(table) == sum(len(MUSCLES) - len(r.absent_muscles) for _, r in cohort_results.values())
    assert (table["pearson_r"] >= 0.95).all(), table


def test_each_muscle_maximum_across_trials_is_one(cohort_results) -> None:
    for _, result in cohort_results.values():
        for m in result.normalisers_mv:
            assert max(float(np.max(t.normalised[m])) for t in result.trials) == 1.0


def test_cycle_detection_finds_the_generated_cycles(repo, cohort_results) -> None:
    for pid, (_, result) in cohort_results.items():
        truth = pd.read_csv(repo / "data" / "raw" / pid / "truth" / "cycles.tsv", sep="\t")
        for trial, expected in truth.groupby("trial"):
            found = result.cycles[result.cycles["trial"] == trial]
            assert len(found) == len(expected), (pid, trial)
            np.testing.assert_allclose(found["start_s"], expected["start_s"], atol=0.2)
            np.testing.assert_allclose(found["end_s"], expected["end_s"], atol=0.2)


def test_activations_table_follows_the_contract(cohort_results, study_config) -> None:
    dt = study_config["preprocess"]["resample_dt_s"]
    for _, result in cohort_results.values():
        act = result.activations
        assert list(act.columns[:4]) == ["trial", "cycle", "time_s", "phase_pct"]
        assert set(MUSCLES) <= set(act.columns)
        for m in result.absent_muscles:
            assert (act[m] == 0.0).all()
        for _, cyc in act.groupby(["trial", "cycle"]):
            np.testing.assert_allclose(np.diff(cyc["time_s"]), dt, atol=1e-12)
            assert cyc["phase_pct"].iloc[0] == 0.0 and 99.0 < cyc["phase_pct"].iloc[-1] <= 100.0


# --- cycle plausibility (issue 14) ------------------------------------------------------------------------


def _durations(*durations: float) -> pd.DataFrame:
    return pd.DataFrame({"cycle": range(1, len(durations) + 1), "duration_s": durations})


def test_three_regular_cycles_and_one_12_s_cycle_flag_exactly_that_one() -> None:
    angle, bounds = _angle_train([2.5, 2.8, 2.6, 12.0])
    cycles = pp.segment_cycles_from_angle(angle, sampling_rate_hz=FS, spec=SEGMENTATION)
    assert len(cycles) == 4  # the segmentation finds all four; plausibility is a separate, recorded judgement
    flagged = pp.flag_implausible_cycles(cycles, spec=SEGMENTATION)
    assert flagged["plausible"].tolist() == [True, True, True, False]
    assert flagged["implausible_reason"].iloc[:3].tolist() == ["", "", ""]
    reason = flagged["implausible_reason"].iloc[3]
    assert "outside [1.5, 4] s" in reason and "from the trial median" in reason
    # nothing is dropped and the segmentation's columns are untouched
    pd.testing.assert_frame_equal(flagged[list(cycles.columns)], cycles)


def test_irregular_cycle_within_the_duration_range_is_flagged_by_its_deviation() -> None:
    # median 2.7 s: 3.5 s deviates 29.6 % (kept), 4.0 s 48 % (> 35 %: irregular)
    flagged = pp.flag_implausible_cycles(_durations(2.5, 2.6, 2.7, 3.5, 4.0), spec=SEGMENTATION)
    assert flagged["plausible"].tolist() == [True, True, True, True, False]
    reason = flagged["implausible_reason"].iloc[4]
    assert "deviates 48 % from the trial median 2.7 s (max 35 %)" in reason and "outside" not in reason


def test_the_median_is_over_the_cycles_within_the_duration_range() -> None:
    # four absurd "cycles" (a recording that is not a cyclic task) must not make the three real ones irregular
    flagged = pp.flag_implausible_cycles(_durations(2.5, 2.6, 2.4, 15.0, 14.0, 13.0, 12.5), spec=SEGMENTATION)
    assert flagged["plausible"].tolist() == [True, True, True, False, False, False, False]
    # none within the range: every cycle is flagged for its duration alone
    none = pp.flag_implausible_cycles(_durations(0.4, 8.0, 15.0), spec=SEGMENTATION)
    assert not none["plausible"].any()
    assert all("outside" in r and "median" not in r for r in none["implausible_reason"])


def test_segmentation_spec_rejects_bad_plausibility_bounds() -> None:
    with pytest.raises(pp.PreprocessingError, match="cycle_duration_s"):
        dataclasses.replace(SEGMENTATION, cycle_duration_s=(6.0, 1.0))
    with pytest.raises(pp.PreprocessingError, match="max_cycle_deviation"):
        dataclasses.replace(SEGMENTATION, max_cycle_deviation=0.0)


def test_every_cycle_of_the_committed_cohort_is_plausible(cohort_results) -> None:
    cycles = pd.concat([r.cycles for _, r in cohort_results.values()], ignore_index=True)
    assert len(cycles) == 104 and cycles["plausible"].all()
    assert (cycles["implausible_reason"] == "").all()
    # the measured ranges quoted in config/config.yaml and docs/notes/screening.md
    assert 2.0 < cycles["duration_s"].min() and cycles["duration_s"].max() < 2.9
    for (_, _trial), c in cycles.groupby(["participant_id", "trial"]):
        d = c["duration_s"].to_numpy()
        assert np.max(np.abs(d - np.median(d)) / np.median(d)) < 0.09


def test_module_docstring_examples_run() -> None:
    import doctest

    result = doctest.testmod(pp, optionflags=doctest.ELLIPSIS)
    assert result.attempted >= 2 and result.failed == 0
