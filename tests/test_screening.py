"""Dataset screening (paper §3.1): criteria against analytic signals, defect injection, selection logic."""

from __future__ import annotations

import dataclasses
import doctest
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from emgsim import MUSCLES
from emgsim.config import config_block
from emgsim.emg import preprocess as pp
from emgsim.emg import quality, readers
from emgsim.errors import ConfigError
from emgsim.pipeline.preprocess import filter_spec, participants_table, segmentation_spec
from emgsim.report import screening as screening_report
from emgsim.study import screening as sc

FS = 2000.0
FILTERS = pp.FilterSpec.from_config(config_block({}, "preprocess"))


@pytest.mark.parametrize("module", [quality, sc])
def test_module_docstring_examples_run(module) -> None:
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert result.attempted >= 2 and result.failed == 0


# ----------------------------------------------------------------------------------------------------------
# Criteria on analytic signals
# ----------------------------------------------------------------------------------------------------------
def test_saturation_fraction_of_a_clipped_sine_is_the_analytic_time_share() -> None:
    t = np.arange(int(10 * FS)) / FS
    # an EMG-band frequency: its peaks are sharp at 2 kHz (a slow wave's smooth crest would count as flat)
    x = np.sin(2 * np.pi * 41.3 * t)  # incommensurate with FS: the sampling phase drifts over the crests
    assert quality.saturation_fraction(x, tolerance_frac=0.001, min_run_samples=5) == 0.0
    level = 0.6
    clipped = np.clip(x, -level, level)
    # share of time with |sin| >= level: 1 - (2/pi) arcsin(level)
    expected = 1.0 - 2.0 / np.pi * np.arcsin(level)
    got = quality.saturation_fraction(clipped, tolerance_frac=0.001, min_run_samples=5)
    assert got == pytest.approx(expected, abs=0.005)
    assert quality.saturation_fraction(np.full(100, 2.0), tolerance_frac=0.001, min_run_samples=5) == 1.0


def test_low_frequency_share_of_two_sines() -> None:
    t = np.arange(int(20 * FS)) / FS
    a_lo, a_hi = 0.5, 1.5
    x = a_lo * np.sin(2 * np.pi * 5.0 * t) + a_hi * np.sin(2 * np.pi * 100.0 * t)
    got = quality.low_frequency_power_fraction(x, sampling_rate_hz=FS, band_hz=(1.0, 20.0), segment_s=2.0)
    assert got == pytest.approx(a_lo**2 / (a_lo**2 + a_hi**2), rel=1e-3)
    # power below the band's lower edge (baseline drift) is not counted at all
    drift = 3.0 * np.sin(2 * np.pi * 0.1 * t)
    got_drift = quality.low_frequency_power_fraction(
        x + drift, sampling_rate_hz=FS, band_hz=(1.0, 20.0), segment_s=2.0
    )
    assert got_drift == pytest.approx(got, abs=0.01)


@pytest.mark.parametrize("f0", [50.0, 60.0])
def test_mains_fraction_recovers_the_line_power_and_frequency(f0: float) -> None:
    rng = np.random.default_rng(1)
    t = np.arange(int(30 * FS)) / FS
    noise = rng.standard_normal(t.size)
    amp = 0.4
    x = noise + amp * np.sin(2 * np.pi * f0 * t)
    frac, found = quality.mains_power_fraction(
        x,
        sampling_rate_hz=FS,
        mains_hz=(50.0, 60.0),
        emg_band_hz=(20.0, 450.0),
        halfwidth_hz=1.0,
        floor_hz=(3.0, 8.0),
        segment_s=2.0,
    )
    line = amp**2 / 2
    band = 1.0 * (450.0 - 20.0) / (FS / 2) + line  # white noise of unit variance: flat PSD 2/FS
    assert found == f0
    # the line x noise cross-term in the line bins scatters the estimate by ~5 % (29 Welch segments)
    assert frac == pytest.approx(line / band, rel=0.1)
    clean, _ = quality.mains_power_fraction(
        noise,
        sampling_rate_hz=FS,
        mains_hz=(50.0, 60.0),
        emg_band_hz=(20.0, 450.0),
        halfwidth_hz=1.0,
        floor_hz=(3.0, 8.0),
        segment_s=2.0,
    )
    assert clean < 0.005


def test_snr_of_noise_with_known_rms_ratio() -> None:
    rng = np.random.default_rng(2)
    n = int(20 * FS)
    active = np.zeros(n, dtype=bool)
    active[n // 4 : 3 * n // 4] = True
    x = rng.standard_normal(n) * np.where(active, 0.5, 0.05)
    rest = np.zeros(n, dtype=bool)
    rest[: n // 4 - 2000] = True
    rest[3 * n // 4 + 2000 :] = True
    got = quality.snr_db(x, sampling_rate_hz=FS, active=active, rest=rest, filters=FILTERS)
    assert got == pytest.approx(20.0, abs=0.3)
    assert math.isnan(
        quality.snr_db(x, sampling_rate_hz=FS, active=active, rest=np.zeros(n, bool), filters=FILTERS)
    )


def test_segment_masks_guard_and_bounds() -> None:
    cycles = pd.DataFrame({"cycle": [1], "start_sample": [1000], "end_sample": [2999]})
    active, rest = quality.segment_masks(5000, cycles, sampling_rate_hz=1000.0, guard_s=0.5)
    assert active.sum() == 2000 and not np.any(active & rest)
    assert rest.sum() == 5000 - 3000  # 500 samples of guard each side
    with pytest.raises(ValueError, match="outside the trial"):
        quality.segment_masks(2000, cycles, sampling_rate_hz=1000.0, guard_s=0.5)


def test_burst_onset_offset_of_a_raised_cosine() -> None:
    phase = np.linspace(0.0, 100.0, 2001)
    centre, width = 40.0, 30.0
    z = (phase - centre) / width
    env = 0.05 + np.where(np.abs(z) < 0.5, 0.5 * (1 + np.cos(2 * np.pi * z)), 0.0)
    # crossing of 30 % of the range: 0.5 (1 + cos 2 pi z) = 0.3
    half = np.arccos(2 * 0.3 - 1) / (2 * np.pi) * width
    on, off = quality.burst_onset_offset(env, phase, threshold_frac=0.3)
    assert on == pytest.approx(centre - half, abs=0.01)
    assert off == pytest.approx(centre + half, abs=0.01)


def test_movement_consistency_metrics() -> None:
    phase = np.linspace(0, 1, 50)
    traj = np.vstack([80 * np.sin(np.pi * phase) ** 2 * s for s in (0.9, 1.0, 1.1)])
    assert quality.angle_correlation_min(traj) == pytest.approx(1.0)  # scaling keeps the shape
    assert quality.duration_cv(np.array([2.0, 3.0, 4.0])) == pytest.approx(1.0 / 3.0)
    assert math.isnan(quality.duration_cv(np.array([2.5])))


# ----------------------------------------------------------------------------------------------------------
# The forward-dynamics criterion on constructed simulation tables
# ----------------------------------------------------------------------------------------------------------
FD = {"joint_range_deg": (0.0, 130.0), "pin_tolerance_deg": 1.0, "max_pinned_fraction": 0.05}


def _statuses(values: list[sc.CriterionValue]) -> dict[str, tuple[float, str]]:
    return {v.criterion: (v.value, v.status) for v in values}


def test_forward_dynamics_not_evaluated_without_a_simulation() -> None:
    got = _statuses(sc.check_forward_dynamics(None, **FD))
    assert {s for _, s in got.values()} == {"not_evaluated"}


def test_forward_dynamics_smooth_simulation_passes() -> None:
    t = np.linspace(0.0, 2.7, 541)
    sim = pd.DataFrame({"time_s": t, "angle_deg": 10 + 70 * np.sin(np.pi * t / 2.7) ** 2})
    got = _statuses(sc.check_forward_dynamics(sim, **FD))
    assert got["fd_integrator_success"] == (1.0, "pass")
    assert got["fd_range_excess_deg"] == (0.0, "pass")
    assert got["fd_pinned_fraction"] == (0.0, "pass")


def test_forward_dynamics_beyond_range_and_pinned() -> None:
    t = np.linspace(0.0, 10.0, 10001)
    angle = np.where(t < 2.0, 129.5, 60.0)  # pinned at the upper limit for the first 20 % of the time
    angle[-1] = 133.0  # one excursion 3 deg beyond the range
    got = _statuses(sc.check_forward_dynamics(pd.DataFrame({"time_s": t, "angle_deg": angle}), **FD))
    assert got["fd_range_excess_deg"][0] == pytest.approx(3.0)
    assert got["fd_range_excess_deg"][1] == "fail"
    assert got["fd_pinned_fraction"][0] == pytest.approx(0.2, abs=1e-3)
    assert got["fd_pinned_fraction"][1] == "fail"


@pytest.mark.parametrize(
    "table, error, why",
    [
        (None, "CVODES: too much work", "CVODES"),
        (pd.DataFrame({"time_s": [0.0, 0.1, 0.2], "angle_deg": [5.0, np.nan, 7.0]}), None, "non-finite"),
        (pd.DataFrame({"time_s": [0.0, 0.1]}), None, "angle_deg"),
        (pd.DataFrame({"time_s": [0.0, 0.2, 0.1], "angle_deg": [5.0, 6.0, 7.0]}), None, "increasing"),
    ],
)
def test_forward_dynamics_failed_integration(table, error, why) -> None:
    got = sc.check_forward_dynamics(table, error=error, **FD)
    assert all(v.status == "fail" for v in got)
    assert got[0].criterion == "fd_integrator_success" and got[0].value == 0.0 and why in got[0].note


# ----------------------------------------------------------------------------------------------------------
# The cohort and defect-injected copies
# ----------------------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def sheet(repo) -> pd.DataFrame:
    return participants_table(repo / "config" / "participants.tsv", root=repo)


@pytest.fixture(scope="module")
def spec(study_config) -> sc.ScreeningSpec:
    return sc.spec_from_config(config_block(study_config, "screening"), joint_range_deg=(0.0, 130.0))


def _preprocess(recordings, config) -> pp.ParticipantPreprocessing:
    return pp.preprocess_participant(
        recordings,
        filters=filter_spec(config),
        segmentation=segmentation_spec(config),
        segmentation_source="angle",
        dt_s=float(config["preprocess"]["resample_dt_s"]),
        muscles=MUSCLES,
    )


def _screen(recordings, config, spec) -> pd.DataFrame:
    result = _preprocess(recordings, config)
    return sc.screen_participant(
        recordings, result.activations, result.cycles, spec=spec, filters=filter_spec(config), muscles=MUSCLES
    )


@pytest.fixture(scope="module")
def cohort_tables(repo, sheet, study_config, spec) -> dict[str, pd.DataFrame]:
    tables = {}
    for pid in sheet["participant_id"]:
        row = sheet.loc[pid].to_dict()
        recs = readers.read_participant(row, root=repo, max_gap_samples=10, muscles=MUSCLES)
        tables[pid] = _screen(recs, study_config, spec)
    return tables


def test_every_clean_synthetic_participant_passes_every_signal_criterion(cohort_tables) -> None:
    """The per-trial criteria; the participant-level ones need a simulation or the model and are not
    evaluated here (the cohort fails dynamic consistency: tests/test_screening_consistency.py)."""
    participant_level = {"moment_corr", "fd_integrator_success", "fd_range_excess_deg", "fd_pinned_fraction"}
    for pid, table in cohort_tables.items():
        failed = table[table["status"] == "fail"]
        assert failed.empty, f"{pid}:\n{failed[['trial', 'muscle', 'criterion', 'value']]}"
        evaluated = table[table["status"] == "pass"]
        assert set(evaluated["criterion"]) == set(sc.CRITERIA) - participant_level
        later = table[table["trial"] == sc.ALL_TRIALS]
        assert set(later["criterion"]) == participant_level
        assert set(later["status"]) == {"not_evaluated"}  # never reported as passed


def test_unrecorded_muscle_is_not_applicable_not_passed(cohort_tables) -> None:
    bra = cohort_tables["P03"][cohort_tables["P03"]["muscle"] == "BRA"]  # P03 has no brachialis channel
    assert len(bra) > 0 and set(bra["status"]) == {"not_applicable"}


@pytest.fixture(scope="module")
def clean_trial(repo, sheet) -> readers.Recording:
    row = sheet.loc["P01"].to_dict()
    return readers.read_participant(row, root=repo, max_gap_samples=10, muscles=MUSCLES)[0]


def _with_emg(rec: readers.Recording, muscle: str, x: np.ndarray) -> readers.Recording:
    emg = dict(rec.emg_mv)
    emg[muscle] = x
    return dataclasses.replace(rec, emg_mv=emg)


def _clipped(rec: readers.Recording) -> readers.Recording:
    x = np.asarray(rec.emg_mv["BIClong"])
    level = 0.4 * float(np.max(np.abs(x)))  # amplifier range at 40 % of the peak
    return _with_emg(rec, "BIClong", np.clip(x, -level, level))


def _motion_burst(rec: readers.Recording) -> readers.Recording:
    x = np.array(rec.emg_mv["BRD"])
    t = np.arange(x.size) / rec.sampling_rate_hz
    t0, length = 8.0, 1.0  # a 1 s cable/skin artefact inside a movement cycle
    window = (t >= t0) & (t < t0 + length)
    x[window] += 1.0 * np.sin(2 * np.pi * 4.0 * (t[window] - t0)) * np.hanning(window.sum())
    return _with_emg(rec, "BRD", x)


def _drifting_baseline(rec: readers.Recording) -> readers.Recording:
    x = np.array(rec.emg_mv["TRIlong"])
    t = np.arange(x.size) / rec.sampling_rate_hz
    # slow wander that linear detrending cannot remove (electrode gel drying, sweat)
    return _with_emg(rec, "TRIlong", x + 0.6 * np.sin(2 * np.pi * 0.12 * t + 0.4))


def _mains_hum(rec: readers.Recording) -> readers.Recording:
    x = np.array(rec.emg_mv["BIClong"])
    t = np.arange(x.size) / rec.sampling_rate_hz
    hum = 0.15 * np.sin(2 * np.pi * 50.0 * t) + 0.05 * np.sin(2 * np.pi * 150.0 * t)  # an unearthed lead
    return _with_emg(rec, "BIClong", x + hum)


def _irregular_cycles(rec: readers.Recording, cycles: pd.DataFrame) -> readers.Recording:
    """Time-warp every channel so that each cycle's rise and return take a different, random time."""
    rng = np.random.default_rng(7)
    knots = [0]
    for c in cycles.itertuples(index=False):
        knots += [int(c.start_sample), int(c.peak_sample), int(c.end_sample)]
    knots.append(rec.n_samples - 1)
    knots_arr = np.array(knots, dtype=float)
    segment = np.diff(knots_arr)
    scale = np.ones_like(segment)
    for k in range(len(cycles)):
        scale[1 + 3 * k] = rng.uniform(0.5, 1.7)  # rise of cycle k
        scale[2 + 3 * k] = rng.uniform(0.5, 1.7)  # return of cycle k
    lengths = segment * scale
    new_knots = np.concatenate(([0.0], np.cumsum(lengths)))
    n_new = int(new_knots[-1]) + 1
    source = np.interp(np.arange(n_new), new_knots, knots_arr)
    base = np.arange(rec.n_samples)

    def warp(x: np.ndarray) -> np.ndarray:
        return np.interp(source, base, x)

    return dataclasses.replace(
        rec,
        emg_mv={m: warp(x) for m, x in rec.emg_mv.items()},
        angle_deg=warp(rec.angle_deg),
    )


# defect -> (injected muscle or "" for trial level, intended criterion, families that may also fail)
DEFECTS = {
    "clipped_channel": ("BIClong", "saturation_fraction", {"saturation"}),
    "motion_artefact_burst": ("BRD", "low_freq_power_frac", {"motion_artefact"}),
    "drifting_baseline": ("TRIlong", "baseline_drift_ratio", {"baseline"}),
    # hum raises the rest RMS in the EMG band as well: the SNR falls with it (physics, not a leak)
    "mains_hum": ("BIClong", "mains_power_frac", {"mains", "snr"}),
    # irregular movement moves the bursts too: timing jitter is part of the same defect
    "irregular_cycles": ("", "angle_corr_min", {"movement", "timing"}),
}


@pytest.fixture(scope="module")
def defect_tables(clean_trial, study_config, spec) -> dict[str, pd.DataFrame]:
    cycles = _preprocess([clean_trial], study_config).cycles
    copies = {
        "clean": clean_trial,
        "clipped_channel": _clipped(clean_trial),
        "motion_artefact_burst": _motion_burst(clean_trial),
        "drifting_baseline": _drifting_baseline(clean_trial),
        "mains_hum": _mains_hum(clean_trial),
        "irregular_cycles": _irregular_cycles(clean_trial, cycles),
    }
    return {name: _screen([rec], study_config, spec) for name, rec in copies.items()}


def test_clean_copy_passes(defect_tables) -> None:
    table = defect_tables["clean"]
    assert (table["status"] != "fail").all()


@pytest.mark.parametrize("defect", sorted(DEFECTS))
def test_each_defect_is_flagged_by_its_criterion(defect, defect_tables) -> None:
    muscle, criterion, allowed = DEFECTS[defect]
    table = defect_tables[defect]
    row = table[(table["criterion"] == criterion) & (table["muscle"] == muscle)]
    assert len(row) == 1 and row["status"].iloc[0] == "fail", table[table["criterion"] == criterion]
    failed = table[table["status"] == "fail"]
    assert set(failed["family"]) <= allowed, failed[["muscle", "criterion", "value", "threshold"]]
    if muscle:  # a per-channel defect fails only that channel
        assert set(failed["muscle"]) == {muscle}


def test_irregular_cycles_also_fail_duration_consistency(defect_tables) -> None:
    table = defect_tables["irregular_cycles"]
    cv = table[table["criterion"] == "duration_cv"]
    assert cv["status"].iloc[0] == "fail"


# ----------------------------------------------------------------------------------------------------------
# Selection logic
# ----------------------------------------------------------------------------------------------------------
def _summary(passed: dict[str, bool]) -> pd.DataFrame:
    return pd.DataFrame(
        {
            "participant_id": list(passed),
            "passed": list(passed.values()),
            "failed_criteria": ["" if ok else "snr_db (2)" for ok in passed.values()],
        }
    )


def test_distance_to_median_is_zero_for_the_median_participant() -> None:
    metrics = pd.DataFrame(
        {"a": [1.0, 2.0, 3.0, 4.0, 10.0], "b": [5.0, 4.0, 3.0, 2.0, 1.0], "flat": [0.0] * 5},
        index=["P1", "P2", "P3", "P4", "P5"],
    )
    dist, used, dropped = sc.distances_to_median(metrics)
    assert used == ["a", "b"] and dropped == ["flat"]
    assert dist["P3"] == 0.0
    # robust z of P5 on a: (10-3) / (1.4826 * 1); on b: (1-3) / (1.4826 * 1)
    assert dist["P5"] == pytest.approx(math.sqrt(((7 / 1.4826) ** 2 + (2 / 1.4826) ** 2) / 2))


def test_median_closest_passing_dataset_is_chosen_not_the_best() -> None:
    distances = pd.Series({"P1": 0.1, "P2": 0.5, "P3": 2.0})
    # P1 is closest to the median but fails: the closest passing one (P2) wins
    chosen = sc.select_representative(
        _summary({"P1": False, "P2": True, "P3": True}), distances, override=None, allow_flagged=False
    )
    assert (chosen.participant_id, chosen.reason, chosen.flagged) == ("P2", "median_closest", False)


def test_override_wins() -> None:
    distances = pd.Series({"P1": 0.1, "P2": 0.5, "P3": 2.0})
    summary = _summary({"P1": True, "P2": True, "P3": False})
    chosen = sc.select_representative(summary, distances, override="P3", allow_flagged=False)
    assert (chosen.participant_id, chosen.reason, chosen.flagged) == ("P3", "override", True)
    with pytest.raises(ConfigError, match="P9"):
        sc.select_representative(summary, distances, override="P9", allow_flagged=False)


def test_all_fail_is_a_clear_error_unless_flagged_data_are_allowed() -> None:
    distances = pd.Series({"P1": 0.9, "P2": 0.4})
    summary = _summary({"P1": False, "P2": False})
    with pytest.raises(sc.ScreeningError) as err:
        sc.select_representative(summary, distances, override=None, allow_flagged=False)
    message = str(err.value)
    assert "P1: snr_db (2)" in message and "P2: snr_db (2)" in message and "allow_flagged" in message
    chosen = sc.select_representative(summary, distances, override=None, allow_flagged=True)
    assert (chosen.participant_id, chosen.reason, chosen.flagged) == ("P2", "flagged_median_closest", True)


def test_typical_cycle_is_the_median_one() -> None:
    phase = np.linspace(0.0, 100.0, 61)
    parts = []
    for k, gain in enumerate([0.7, 1.3, 1.0, 0.8, 1.2], start=1):  # the median cycle is cycle 3
        shape = np.sin(np.pi * phase / 100) ** 2
        parts.append(
            pd.DataFrame(
                {
                    "trial": "t1",
                    "cycle": k,
                    "time_s": phase / 100 * 2.5,
                    "phase_pct": phase,
                    "BIClong": 0.5 * gain * shape,
                    "TRIlong": 0.2 * gain * shape,
                    "BRA": 0.0,
                    "BRD": 0.3 * gain * shape,
                    "angle_deg": 5.0 + k + 80 * gain * shape,
                }
            )
        )
    act = pd.concat(parts, ignore_index=True)
    row = sc.typical_cycle(act, muscles=MUSCLES, n_points=101)
    assert (row["trial"], row["cycle"]) == ("t1", 3)
    assert row["initial_angle_deg"] == pytest.approx(8.0)
    # restricted to eligible trials: no cycle is an error
    with pytest.raises(ValueError, match="eligible"):
        sc.typical_cycle(act, muscles=MUSCLES, n_points=101, eligible_trials=["t2"])


def test_initial_angle_is_the_recorded_angle_at_the_onset(clean_trial, study_config) -> None:
    result = _preprocess([clean_trial], study_config)
    row = sc.typical_cycle(result.activations, muscles=MUSCLES, n_points=101)
    cyc = result.cycles.set_index("cycle").loc[row["cycle"]]
    assert row["initial_angle_deg"] == clean_trial.angle_deg[int(cyc["start_sample"])]


def test_representative_text_round_trip(tmp_path: Path) -> None:
    chosen = sc.Selection("P02", "median_closest", False, "", 0.42)
    text = sc.representative_text(
        chosen,
        {"trial": "trial01", "cycle": 4, "initial_angle_deg": 7.25},
        not_evaluated="fd_pinned_fraction",
    )
    assert text.splitlines()[0] == "P02"
    path = tmp_path / "representative.txt"
    path.write_text(text)
    got = sc.read_representative(path)
    assert got["participant_id"] == "P02" and got["cycle"] == 4 and got["flagged"] is False
    assert got["initial_angle_deg"] == 7.25 and got["failing_criteria"] == ""
    path.write_text("P02\ntrial: trial01\n")
    with pytest.raises(ValueError, match="missing key"):
        sc.read_representative(path)


def test_spec_from_config_rejects_unknown_and_bad_values(study_config) -> None:
    cfg = config_block(study_config, "screening")
    rng = (0.0, 130.0)
    # the shipped config states the schema's defaults (allow_flagged aside, which is not part of the spec)
    defaults = sc.spec_from_config(config_block({}, "screening"), joint_range_deg=rng)
    assert sc.spec_from_config(cfg, joint_range_deg=rng) == defaults
    with pytest.raises(ConfigError, match="max_snr"):
        sc.spec_from_config({**cfg, "snr": {"max_snr": 3.0}}, joint_range_deg=rng)
    with pytest.raises(ConfigError, match="motion_band_hz"):
        sc.spec_from_config(
            {**cfg, "motion": {"motion_band_hz": [20.0, 1.0], "max_low_freq_power_frac": 0.1}},
            joint_range_deg=rng,
        )
    with pytest.raises(ConfigError, match="joint_range_deg"):
        sc.spec_from_config(cfg, joint_range_deg=(130.0, 0.0))
    with pytest.raises(ConfigError, match="missing key"):
        sc.spec_from_config({"snr": {"min_snr_db": 6.0}}, joint_range_deg=rng)


def test_heatmap_has_a_labelled_colour_bar(cohort_tables) -> None:
    fig = screening_report.heatmap_figure(pd.concat(cohort_tables.values(), ignore_index=True))
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert any("margin to threshold" in label for label in labels)
    main = fig.axes[0]
    assert [t.get_text() for t in main.get_yticklabels()] == ["P01", "P02", "P03", "P04", "P05"]
    import matplotlib.pyplot as plt

    plt.close(fig)


# ----------------------------------------------------------------------------------------------------------
# The step: outputs, determinism, all-fail error and flagged continuation
# ----------------------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def preprocessed_pair(repo, sheet, study_config, tmp_path_factory) -> dict[str, dict[str, Path]]:
    from emgsim.pipeline.preprocess import preprocess_step

    where = tmp_path_factory.mktemp("pre")
    out = {}
    for pid in ("P02", "P04"):
        paths = {
            k: where / pid / f
            for k, f in [
                ("activations", "activations.parquet"),
                ("cycles", "cycles.tsv"),
                ("report", "report.json"),
                ("metrics", "screening_metrics.tsv"),
            ]
        }
        preprocess_step(
            row=sheet.loc[pid].to_dict(), config=study_config, root=repo, qc=where / pid / "qc.png", **paths
        )
        out[pid] = paths
    return out


def _run_step(config, preprocessed, where: Path):
    from emgsim.pipeline.screening import screening_step

    names = {
        "table": "screening.tsv",
        "summary": "summary.tsv",
        "representative": "representative.txt",
        "selection": "selection.md",
        "heatmap": "heatmap.png",
        "selected_cycles": "selected_cycles.tsv",
    }
    paths = {k: where / v for k, v in names.items()}
    chosen = screening_step(config=config, preprocessed=preprocessed, **paths)
    return chosen, paths


def test_step_writes_deterministic_outputs(study_config, preprocessed_pair, tmp_path) -> None:
    chosen, first = _run_step(study_config, preprocessed_pair, tmp_path / "a")
    _, second = _run_step(study_config, preprocessed_pair, tmp_path / "b")
    for key in first:
        assert first[key].read_bytes() == second[key].read_bytes(), key
    rep = sc.read_representative(first["representative"])
    assert rep["participant_id"] == chosen.participant_id and rep["flagged"] is False
    cycles = pd.read_csv(first["selected_cycles"], sep="\t")
    assert cycles["participant_id"].tolist() == ["P02", "P04"]
    assert rep["cycle"] == int(cycles.set_index("participant_id").loc[chosen.participant_id, "cycle"])
    text = first["selection"].read_text()
    assert f"**{chosen.participant_id}** was chosen" in text and "not evaluated" in text


def test_step_all_fail_error_and_flagged_continuation(study_config, preprocessed_pair, tmp_path) -> None:
    strict = {
        **study_config,
        "screening": {**study_config["screening"], "snr": {"min_snr_db": 40.0}, "allow_flagged": False},
    }
    with pytest.raises(sc.ScreeningError, match=r"P02: snr_db \(\d+\)"):
        _run_step(strict, preprocessed_pair, tmp_path / "strict")
    flagged = {**strict, "screening": {**strict["screening"], "allow_flagged": True}}
    chosen, paths = _run_step(flagged, preprocessed_pair, tmp_path / "flagged")
    assert chosen.flagged and chosen.reason == "flagged_median_closest"
    rep = sc.read_representative(paths["representative"])
    assert rep["flagged"] is True and "snr_db" in rep["failing_criteria"]
    summary = pd.read_csv(paths["summary"], sep="\t")
    assert summary.loc[summary["selected"], "flagged"].tolist() == [True]
    assert "FLAGGED" in paths["selection"].read_text()


def test_metrics_file_gives_the_screening_of_the_raw_recordings(
    repo, sheet, study_config, spec, preprocessed_pair
):
    """screening_metrics.tsv (written by preprocessing) stands in for the raw data: the same table exactly."""
    from emgsim.datafiles import read_parquet
    from emgsim.pipeline.preprocess import read_cycles

    paths = preprocessed_pair["P02"]
    recordings = readers.read_participant(
        sheet.loc["P02"].to_dict(), root=repo, max_gap_samples=10, muscles=MUSCLES
    )
    direct = sc.screen_participant(
        recordings,
        read_parquet(paths["activations"])[0],
        read_cycles(paths["cycles"]),
        spec=spec,
        filters=filter_spec(study_config),
        muscles=MUSCLES,
    )
    metrics = sc.read_metrics(paths["metrics"])
    assert list(metrics.columns) == list(sc.METRIC_COLUMNS)
    assert set(metrics["status"]) <= {"measured", "not_applicable"}
    from_file = sc.screen_metrics(metrics, participant_id="P02", spec=spec)
    pd.testing.assert_frame_equal(from_file, direct, check_exact=True)


def test_measurement_settings_leave_out_the_thresholds(study_config) -> None:
    settings = sc.measurement_settings(study_config["screening"])
    assert set(settings) == set(sc.MEASUREMENT_FIELDS)
    assert not any(name.startswith(("max_", "min_")) for name in settings)
    thresholds = {f.name for f in dataclasses.fields(sc.ScreeningSpec)} - set(settings)
    assert all(
        name.startswith(("max_", "min_")) or name in ("joint_range_deg", "pin_tolerance_deg")
        for name in thresholds
    )
