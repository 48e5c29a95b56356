"""Dataset screening (paper §3.1): criteria against analytic signals, defect injection, selection logic."""

from __future__ import annotations

import dataclasses
import doctest
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
from scipy import signal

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
# Per-trial criteria on constructed recordings: cycle plausibility, the goniometer's rail, the SNR's rest
# ----------------------------------------------------------------------------------------------------------
SPEC = sc.spec_from_config(config_block({}, "screening"), joint_range_deg=None)
SEGMENTATION = pp.SegmentationSpec.from_config(config_block({}, "segmentation"))


def _carrier(rng: np.random.Generator, n: int) -> np.ndarray:
    """Unit-RMS 30-250 Hz band-limited Gaussian noise (the interference pattern of surface EMG)."""
    sos = signal.butter(2, (30.0, 250.0), btype="bandpass", fs=FS, output="sos")
    x = signal.sosfiltfilt(sos, rng.standard_normal(n))
    return x / np.std(x)


def _burst(phase: np.ndarray, lo: float, hi: float) -> np.ndarray:
    z = (phase - lo) / (hi - lo)
    return np.where((z >= 0) & (z <= 1), np.sin(np.pi * np.clip(z, 0, 1)) ** 2, 0.0)


def _constructed_trial(
    durations: list[float],
    *,
    rest_s: float = 2.0,
    pause_s: float = 0.5,
    load_mv: float = 0.0,
    white_noise_mv: float = 0.0,
    rail_deg: float | None = None,
    angle: bool = True,
    seed: int = 0,
) -> tuple[SimpleNamespace, pd.DataFrame, pd.DataFrame]:
    """A recording with cycles of the given durations, its true cycles (flagged) and its activations.

    Angle: 10 deg + 70 deg sin^2 over each cycle plus 0.3 deg goniometer noise, clipped at ``rail_deg``.
    EMG (mV): a 30-250 Hz carrier times (0.02 tonic + a 1 mV burst per cycle: flexors 10-50 %, triceps
    50-85 % of the cycle) plus 4 uV white sensor noise; ``load_mv`` adds flexor activity outside the cycles
    (a held load), ``white_noise_mv`` white noise everywhere (a bad electrode contact).
    """
    rng = np.random.default_rng(seed)
    starts, t = [], rest_s
    for d in durations:
        starts.append(t)
        t += d + pause_s
    n = int(round((t - pause_s + rest_s) * FS))
    time = np.arange(n) / FS
    q = np.full(n, 10.0)
    drive = {"flexor": np.zeros(n), "TRIlong": np.zeros(n)}
    inside_any = np.zeros(n, dtype=bool)
    rows = []
    for k, (t0, d) in enumerate(zip(starts, durations, strict=True)):
        s0, s1 = int(round(t0 * FS)), int(round((t0 + d) * FS)) - 1
        phase = (time - t0) / d
        inside = (phase >= 0) & (phase <= 1)
        inside_any |= inside
        q[inside] = 10.0 + 70.0 * np.sin(np.pi * phase[inside]) ** 2
        drive["flexor"] += _burst(phase, 0.10, 0.50)
        drive["TRIlong"] += _burst(phase, 0.50, 0.85)
        rows.append((k + 1, s0, s1, (s0 + s1) // 2))
    cycles = pd.DataFrame(rows, columns=["cycle", "start_sample", "end_sample", "peak_sample"])
    cycles["start_s"] = cycles["start_sample"] / FS
    cycles["end_s"] = cycles["end_sample"] / FS
    cycles["duration_s"] = cycles["end_s"] - cycles["start_s"]
    cycles = pp.flag_implausible_cycles(cycles, spec=SEGMENTATION)
    held = np.where(inside_any, 0.0, load_mv)
    emg = {}
    for m in MUSCLES:
        level = drive["TRIlong" if m == "TRIlong" else "flexor"] + 0.02 + (0.0 if m == "TRIlong" else held)
        emg[m] = level * _carrier(rng, n) + (0.004 + white_noise_mv) * rng.standard_normal(n)
    q = q + 0.3 * rng.standard_normal(n)
    if rail_deg is not None:
        q = np.minimum(q, rail_deg)
    recording = SimpleNamespace(
        participant_id="X01",
        trial="t01",
        sampling_rate_hz=FS,
        emg_mv=emg,
        angle_deg=q if angle else None,
        n_samples=n,
    )
    act = []
    for c in cycles.itertuples(index=False):
        part = pp.resample_cycle(
            {"angle_deg": q} if angle else {},
            start_sample=c.start_sample,
            end_sample=c.end_sample,
            sampling_rate_hz=FS,
            dt_s=0.005,
        )
        part.insert(0, "cycle", c.cycle)
        part.insert(0, "trial", "t01")
        act.append(part)
    return recording, cycles, pd.concat(act, ignore_index=True)


def _measured(recording, cycles, activations, spec: sc.ScreeningSpec = SPEC) -> pd.DataFrame:
    rows = sc.screen_trial(recording, activations, cycles, spec=spec, filters=FILTERS, muscles=MUSCLES)
    return pd.DataFrame(rows).set_index(["criterion", "muscle"])


def test_a_trial_with_one_12_s_cycle_fails_cycle_plausibility_on_that_cycle() -> None:
    table = _measured(*_constructed_trial([2.5, 2.7, 2.6, 12.0]))
    row = table.loc[("implausible_cycle_frac", "")]
    assert row["value"] == 0.25 and row["status"] == "fail" and row["family"] == "movement"
    assert row["threshold"] == SPEC.max_implausible_cycle_frac
    assert row["note"].startswith("1 of 4 cycles implausible") and "cycle 4: duration 12" in row["note"]
    regular = _measured(*_constructed_trial([2.5, 2.7, 2.6, 2.8])).loc[("implausible_cycle_frac", "")]
    assert (regular["value"], regular["status"], regular["note"]) == (0.0, "pass", "")


def test_a_trial_without_a_plausible_cycle_fails_with_a_clear_note() -> None:
    row = _measured(*_constructed_trial([8.0, 12.0, 15.0])).loc[("implausible_cycle_frac", "")]
    assert row["value"] == 1.0 and row["status"] == "fail"
    assert row["note"].startswith("no plausible cycle: all 3 cycles implausible")


def test_the_cycles_table_must_carry_the_plausibility_flags() -> None:
    recording, cycles, act = _constructed_trial([2.5, 2.7])
    with pytest.raises(ValueError, match="plausible.*rerun preprocessing"):
        sc.measure_trial(
            recording, act, cycles.drop(columns=["plausible"]), spec=SPEC, filters=FILTERS, muscles=MUSCLES
        )


def test_a_goniometer_pinned_at_its_rail_fails_the_saturation_criterion() -> None:
    durations = [2.5, 2.7, 2.6, 2.8]
    clean = _measured(*_constructed_trial(durations)).loc[("angle_saturation_fraction", "")]
    assert (clean["value"], clean["status"], clean["family"]) == (0.0, "pass", "saturation")
    rail = 70.0  # the ADC rail, 10 deg below the 80 deg peaks
    recording, cycles, act = _constructed_trial(durations, rail_deg=rail)
    row = _measured(recording, cycles, act).loc[("angle_saturation_fraction", "")]
    assert row["status"] == "fail" and row["threshold"] == SPEC.max_saturation_fraction  # the EMG's threshold
    # independent expectation: the share of the cycles' time the clean angle (10 + 70 sin^2) lies above the
    # rail, (1 - (2/pi) arcsin(sqrt(60/70))); the rate is measured on the samples inside the cycles (the arm
    # resting between them is no flat top); noise only frays the edges of the flat runs
    expected = 1 - 2 / np.pi * np.arcsin(np.sqrt((rail - 10.0) / 70.0))
    assert row["value"] == pytest.approx(expected, rel=0.05)
    # the EMG channels and the movement criteria are not affected
    table = _measured(recording, cycles, act)
    assert set(table.loc["saturation_fraction", "status"]) == {"pass"}
    assert table.loc[("angle_corr_min", ""), "status"] == "pass"


def test_a_noise_free_quantised_goniometer_is_not_called_saturated() -> None:
    """A clean lab goniometer (no noise, 0.088 deg ADC steps, resting still between cycles): its smooth crests
    and its resting stretches are flat within the tolerance, but neither is a rail (issue 14: a 50 Hz
    goniometer in counts failed the criterion on its crests)."""
    durations = [2.5, 2.7, 2.6, 2.8]
    recording, cycles, act = _constructed_trial(durations)
    t = np.arange(recording.n_samples) / FS
    smooth = np.full(recording.n_samples, 10.0)
    for c in cycles.itertuples(index=False):
        inside = (t >= c.start_s) & (t <= c.end_s)
        smooth[inside] = 10.0 + 70.0 * np.sin(np.pi * (t[inside] - c.start_s) / c.duration_s) ** 2
    step = 1 / 11.38  # deg per ADC count
    recording.angle_deg = np.round(smooth / step) * step
    row = _measured(recording, cycles, act).loc[("angle_saturation_fraction", "")]
    assert (row["value"], row["status"]) == (0.0, "pass")
    # the EMG flat-top measure on the whole trial would have called it saturated
    from emgsim.emg.quality import saturation_fraction

    assert saturation_fraction(recording.angle_deg, tolerance_frac=0.001, min_run_samples=3) > 0.1


def test_without_an_angle_the_goniometer_saturation_does_not_apply() -> None:
    row = _measured(*_constructed_trial([2.5, 2.7], angle=False)).loc[("angle_saturation_fraction", "")]
    assert row["status"] == "not_applicable" and row["note"] == "no elbow angle recorded"


def test_snr_of_a_quiet_rest_is_evaluated() -> None:
    table = _measured(*_constructed_trial([2.5, 2.7, 2.6]))
    assert set(table.loc["snr_db", "status"]) == {"pass"}
    assert set(table.loc["baseline_drift_ratio", "status"]) == {"pass"}


def test_snr_is_not_evaluable_when_the_arm_starts_loaded() -> None:
    recording, cycles, act = _constructed_trial([2.5, 2.7, 2.6], load_mv=0.5)
    table = _measured(recording, cycles, act)
    for m in ("BIClong", "BRA", "BRD"):  # the loaded flexors
        row = table.loc[("snr_db", m)]
        assert row["status"] == "not_evaluated" and math.isnan(row["value"]), row
        assert "rest not quiet" in row["note"] and "of the trial's peak" in row["note"]
        # the number it replaces would fail the recording for its load, not for its noise
        active, rest = quality.segment_masks(recording.n_samples, cycles, sampling_rate_hz=FS, guard_s=0.3)
        x = recording.emg_mv[m]
        assert (
            quality.snr_db(x, sampling_rate_hz=FS, active=active, rest=rest, filters=FILTERS)
            < SPEC.min_snr_db
        )
    assert table.loc[("snr_db", "TRIlong"), "status"] == "pass"  # the unloaded extensor's rest is quiet
    assert set(table.loc["baseline_drift_ratio", "status"]) == {"pass"}  # the baseline is still measured
    assert not (table["status"] == "fail").any()


def test_a_noisy_rest_still_fails_the_snr() -> None:
    """Broadband sensor noise raises the rest as much as a load would, but it is not muscle activity: the SNR
    is evaluated (and fails) instead of being waved through as not evaluable."""
    table = _measured(*_constructed_trial([2.5, 2.7, 2.6], white_noise_mv=0.6))
    assert set(table.loc["snr_db", "status"]) == {"fail"}
    assert (table.loc["snr_db", "value"] < SPEC.min_snr_db).all()


@pytest.mark.parametrize("rest_s, evaluable", [(0.0, False), (0.7, False), (0.95, True)])
def test_snr_and_baseline_need_the_configured_rest(rest_s: float, evaluable: bool) -> None:
    """Back-to-back cycles: rest exists only before the first and after the last cycle, each side
    ``rest_s - rest_guard_s`` long; 0.7 s gives 0.8 s < 1 s (not evaluable), 0.95 s gives 1.3 s."""
    table = _measured(*_constructed_trial([2.5, 2.7, 2.6], rest_s=rest_s, pause_s=0.0))
    for criterion in ("snr_db", "baseline_drift_ratio"):
        status = set(table.loc[criterion, "status"])
        if evaluable:
            assert status == {"pass"}, table.loc[criterion]
        else:
            assert status == {"not_evaluated"}
            notes = table.loc[criterion, "note"]
            assert all("s of rest" in n and "1 s required" in n for n in notes), notes.tolist()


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


def _spike(rec: readers.Recording) -> readers.Recording:
    """One sample of 15 mV inside a cycle: below io.emg_plausible_max_mv (20 mV), so the reader accepts it."""
    x = np.array(rec.emg_mv["BRA"])
    x[int(8.5 * rec.sampling_rate_hz)] = 15.0
    return _with_emg(rec, "BRA", x)


def _motion_burst(rec: readers.Recording) -> readers.Recording:
    x = np.array(rec.emg_mv["BRD"])
    t = np.arange(x.size) / rec.sampling_rate_hz
    t0, length = 8.0, 1.0  # a 1 s cable/skin artefact inside a movement cycle
    window = (t >= t0) & (t < t0 + length)
    x[window] += 1.0 * np.sin(2 * np.pi * 4.0 * (t[window] - t0)) * np.hanning(window.sum())
    return _with_emg(rec, "BRD", x)


def _clipped_goniometer(rec: readers.Recording) -> readers.Recording:
    q = np.asarray(rec.angle_deg)
    rail = float(q.min() + 0.85 * np.ptp(q))  # the goniometer's ADC rail below the highest flexions
    return dataclasses.replace(rec, angle_deg=np.minimum(q, rail))


def _loaded_rest(rec: readers.Recording, cycles: pd.DataFrame) -> readers.Recording:
    """The arm holds a load before the first and after the last cycle: tonic flexor EMG there (30-250 Hz
    carrier, 0.15-0.25 mV RMS), faded in and out over ~0.2 s."""
    rng = np.random.default_rng(11)
    n, fs = rec.n_samples, rec.sampling_rate_hz
    hold = np.zeros(n)
    hold[: int(cycles["start_sample"].min())] = 1.0
    hold[int(cycles["end_sample"].max()) :] = 1.0
    hold = signal.sosfiltfilt(signal.butter(2, 2.0, fs=fs, output="sos"), hold)
    emg = dict(rec.emg_mv)
    for m, amp in (("BIClong", 0.25), ("BRA", 0.15), ("BRD", 0.2)):
        emg[m] = np.asarray(emg[m]) + amp * hold * _carrier(rng, n)
    return dataclasses.replace(rec, emg_mv=emg)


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
    # a goniometer pinned at its ADC rail: a flat top of the angle, the EMG's saturation threshold
    "clipped_goniometer": ("", "angle_saturation_fraction", {"saturation"}),
    # a single spike the reader lets through (issue 16)
    "spike": ("BRA", "outlier_ratio", {"outlier"}),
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
        "clipped_goniometer": _clipped_goniometer(clean_trial),
        "spike": _spike(clean_trial),
        "loaded_rest": _loaded_rest(clean_trial, cycles),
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


def test_a_load_held_at_rest_makes_the_flexor_snr_not_evaluable(defect_tables) -> None:
    table = defect_tables["loaded_rest"]
    snr = table[table["criterion"] == "snr_db"].set_index("muscle")
    assert set(snr.loc[["BIClong", "BRA", "BRD"], "status"]) == {"not_evaluated"}
    assert all("rest not quiet" in note for note in snr.loc[["BIClong", "BRA", "BRD"], "note"])
    assert snr.loc["TRIlong", "status"] == "pass"
    assert (table["status"] != "fail").all()
    # reported as not evaluated, never as passed
    summary = sc.participant_summary(table)
    assert "snr_db" in summary["not_evaluated"].iloc[0] and bool(summary["passed"].iloc[0])


# ----------------------------------------------------------------------------------------------------------
# Selection logic
# ----------------------------------------------------------------------------------------------------------
def _summary(
    passed: dict[str, bool],
    *,
    angle_range: dict[str, float] | None = None,
    passing_cycles: dict[str, int] | None = None,
) -> pd.DataFrame:
    """A constructed participant summary (every participant's angle moves 70 deg over 20 passing cycles
    unless given)."""
    return pd.DataFrame(
        {
            "participant_id": list(passed),
            "passed": list(passed.values()),
            "failed_criteria": ["" if ok else "snr_db (2)" for ok in passed.values()],
            "not_evaluated": "",
            "angle_range_deg": [(angle_range or {}).get(p, 70.0) for p in passed],
            "n_passing_cycles": [(passing_cycles or {}).get(p, 20) for p in passed],
        }
    )


MIN_RANGE = SEGMENTATION.min_excursion_deg  # 20 deg


def _select(summary: pd.DataFrame, distances: dict[str, float], **kwargs) -> sc.Selection:
    kwargs.setdefault("override", None)
    kwargs.setdefault("allow_flagged", False)
    return sc.select_representative(summary, pd.Series(distances), min_angle_range_deg=MIN_RANGE, **kwargs)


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
    distances = {"P1": 0.1, "P2": 0.5, "P3": 2.0}
    # P1 is closest to the median but fails: the closest passing one (P2) wins
    chosen = _select(_summary({"P1": False, "P2": True, "P3": True}), distances)
    assert (chosen.participant_id, chosen.reason, chosen.flagged) == ("P2", "median_closest", False)
    assert (chosen.tied_with, chosen.excluded_no_motion) == ((), ())


def test_override_wins() -> None:
    distances = {"P1": 0.1, "P2": 0.5, "P3": 2.0}
    summary = _summary({"P1": True, "P2": True, "P3": False}, angle_range={"P3": math.nan})
    chosen = _select(summary, distances, override="P3")  # wins even without an angle
    assert (chosen.participant_id, chosen.reason, chosen.flagged) == ("P3", "override", True)
    with pytest.raises(ConfigError, match="P9"):
        _select(summary, distances, override="P9")


def test_all_fail_is_a_clear_error_unless_flagged_data_are_allowed() -> None:
    distances = {"P1": 0.9, "P2": 0.4}
    summary = _summary({"P1": False, "P2": False})
    with pytest.raises(sc.ScreeningError) as err:
        _select(summary, distances)
    message = str(err.value)
    assert "P1: snr_db (2)" in message and "P2: snr_db (2)" in message and "allow_flagged" in message
    chosen = _select(summary, distances, allow_flagged=True)
    assert (chosen.participant_id, chosen.reason, chosen.flagged) == ("P2", "flagged_median_closest", True)


def test_a_participant_whose_angle_does_not_move_cannot_win_a_tie() -> None:
    """The failure this guards against: with few participants two distances tie, and the tie went to the
    lower id, a participant whose goniometer read a constant angle."""
    summary = _summary({"P01": True, "P02": True, "P03": True}, angle_range={"P01": 0.0, "P03": math.nan})
    chosen = _select(summary, {"P01": 0.5, "P02": 0.5, "P03": 0.1})  # P03 (no angle) is even closer
    assert chosen.participant_id == "P02"
    assert chosen.excluded_no_motion == ("P01", "P03") and chosen.tied_with == ()
    # a range just below segmentation.min_excursion_deg does not move, one at it does
    summary = _summary({"P01": True, "P02": True}, angle_range={"P01": MIN_RANGE - 0.01, "P02": MIN_RANGE})
    assert _select(summary, {"P01": 0.1, "P02": 0.9}).participant_id == "P02"


def test_ties_go_to_more_passing_cycles_then_to_the_participant_id() -> None:
    summary = _summary(
        {"P01": True, "P02": True, "P03": True}, passing_cycles={"P01": 17, "P02": 26, "P03": 26}
    )
    # distances equal up to rounding are a tie (sc.TIE_RTOL); P01 would win on distance by 1e-13 alone
    distances = {"P01": 0.5 - 1e-13, "P02": 0.5, "P03": 0.5 + 1e-13}
    chosen = _select(summary, distances)
    assert (chosen.participant_id, chosen.tied_with) == ("P02", ("P01", "P03"))
    # a clear difference in distance is not a tie
    chosen = _select(summary, {"P01": 0.49, "P02": 0.5, "P03": 0.5})
    assert (chosen.participant_id, chosen.tied_with) == ("P01", ())


def test_without_any_moving_angle_nobody_is_excluded() -> None:
    """An EMG-only cohort: no candidate can represent kinematics, so none is left out for it."""
    summary = _summary({"P01": True, "P02": True}, angle_range={"P01": math.nan, "P02": math.nan})
    chosen = _select(summary, {"P01": 0.3, "P02": 0.3})
    assert (chosen.participant_id, chosen.excluded_no_motion, chosen.tied_with) == ("P01", (), ("P02",))


def test_two_participants_are_always_equally_far_from_their_median() -> None:
    """With two participants every robust z-score is +-1/1.4826: the distances tie by construction."""
    metrics = pd.DataFrame({"a": [1.0, 3.7], "b": [0.2, 0.1]}, index=["P01", "P02"])
    dist, used, _ = sc.distances_to_median(metrics)
    assert used == ["a", "b"]
    assert dist["P01"] == pytest.approx(1 / 1.4826) and dist["P02"] == pytest.approx(1 / 1.4826)
    summary = _summary({"P01": True, "P02": True}, passing_cycles={"P01": 17, "P02": 18})
    chosen = sc.select_representative(
        summary, dist, override=None, allow_flagged=False, min_angle_range_deg=MIN_RANGE
    )
    assert (chosen.participant_id, chosen.tied_with) == ("P02", ("P01",))


def test_selection_needs_the_kinematic_columns() -> None:
    summary = _summary({"P01": True}).drop(columns=["angle_range_deg"])
    with pytest.raises(ValueError, match="angle_range_deg"):
        _select(summary, {"P01": 0.0})


def test_selection_markdown_states_the_tie_and_the_exclusion() -> None:
    summary = _summary(
        {"P01": True, "P02": True, "P03": True},
        angle_range={"P01": 0.0},
        passing_cycles={"P02": 26, "P03": 17},
    )
    distances = {"P01": 0.5, "P02": 0.5, "P03": 0.5}
    chosen = _select(summary, distances)
    assert (chosen.participant_id, chosen.tied_with, chosen.excluded_no_motion) == ("P02", ("P03",), ("P01",))
    metrics = pd.DataFrame({"snr_db": [10.0, 12.0, 14.0]}, index=["P01", "P02", "P03"])
    text = screening_report.selection_markdown(
        selection=chosen,
        summary=summary.assign(n_trials=1, n_evaluated=1, n_failed=0),
        metrics=metrics,
        used=["snr_db"],
        dropped=[],
        selected_cycles=pd.DataFrame(
            {
                "participant_id": ["P02"],
                "trial": ["t1"],
                "cycle": [1],
                "initial_angle_deg": [10.0],
                "distance_to_median": [0.1],
            }
        ),
        spec=SPEC,
    )
    assert "- tie: P03 is as close to the cohort median as P02; broken by the tie rule:" in text
    assert sc.TIE_RULE in text
    assert "left out of the automatic choice: P01 (angle range 0 deg: the angle does not move)" in text
    assert "| angle range (deg) | passing cycles |" in text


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
    # an implausible cycle is never the typical one, nor part of the median: without cycle 3 the pointwise
    # median has gain 1.0 (of 0.7, 0.8, 1.2, 1.3) and start angle 8 deg (of 6, 7, 9, 10): cycles 4 and 5 are
    # equally far in gain, and cycle 4 (9 deg) is closer in start angle than cycle 5 (10 deg)
    row = sc.typical_cycle(act, muscles=MUSCLES, n_points=101, excluded_cycles=[("t1", 3)])
    assert (row["trial"], row["cycle"]) == ("t1", 4)
    with pytest.raises(ValueError, match="no plausible cycle: all 5 cycles"):
        sc.typical_cycle(act, muscles=MUSCLES, n_points=101, excluded_cycles=[("t1", k) for k in range(1, 6)])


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


def test_implausible_cycles_are_flagged_reported_and_never_selected(
    repo, sheet, study_config, preprocessed_pair, tmp_path, caplog
) -> None:
    """P02 preprocessed with a longest plausible cycle of 2.5 s: its trial01 cycles last 2.51-2.70 s (none
    plausible), trial02's 2.40-2.76 s (some). Flagged in cycles.tsv, counted in report.json and the log,
    failed by implausible_cycle_frac, never the typical cycle; P04 (2.17-2.42 s) is untouched."""
    import json
    import logging

    from emgsim.datafiles import read_parquet
    from emgsim.pipeline.preprocess import preprocess_step, read_cycles

    config = {
        **study_config,
        "segmentation": {**study_config["segmentation"], "cycle_duration_s": [1.0, 2.5]},
    }
    where = tmp_path / "P02"
    paths = {
        k: where / f
        for k, f in [
            ("activations", "activations.parquet"),
            ("cycles", "cycles.tsv"),
            ("report", "report.json"),
            ("metrics", "screening_metrics.tsv"),
        ]
    }
    with caplog.at_level(logging.WARNING, logger="emgsim"):
        preprocess_step(
            row=sheet.loc["P02"].to_dict(), config=config, root=repo, qc=where / "qc.png", **paths
        )
    cycles = read_cycles(paths["cycles"])
    expected = cycles["duration_s"] > 2.5  # the independent expectation: the duration bound alone
    assert expected.groupby(cycles["trial"]).all().to_dict() == {"trial01": True, "trial02": False}
    assert (~cycles["plausible"] == expected).all()
    assert all("outside [1, 2.5] s" in r for r in cycles.loc[expected, "implausible_reason"])
    report = json.loads(paths["report"].read_text())
    assert report["n_implausible_cycles"] == int(expected.sum()) and report["n_cycles"] == len(cycles)
    assert {t["trial"]: t["n_implausible_cycles"] for t in report["trials"]} == (
        expected.groupby(cycles["trial"]).sum().to_dict()
    )
    warnings = [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]
    assert any(
        "trial01" in w and f"{int(expected[cycles.trial == 'trial01'].sum())} of" in w for w in warnings
    )
    meta = read_parquet(paths["activations"])[1]
    bad = {(t, c) for t, c in meta["implausible_cycles"]}
    assert bad == {(r.trial, r.cycle) for r in cycles[expected].itertuples()}

    preprocessed = {"P02": paths, "P04": preprocessed_pair["P04"]}
    chosen, out = _run_step(study_config, preprocessed, tmp_path / "screen")
    table = pd.read_csv(out["table"], sep="\t", keep_default_na=False)
    rows = table[table["criterion"] == "implausible_cycle_frac"].set_index(["participant_id", "trial"])
    assert rows.loc[("P02", "trial01"), "status"] == "fail"
    assert rows.loc[("P02", "trial01"), "note"].startswith("no plausible cycle")
    assert rows.loc[("P02", "trial02"), "status"] == "fail"
    assert set(rows.loc["P04", "status"]) == {"pass"}
    assert chosen.participant_id == "P04"
    selected = pd.read_csv(out["selected_cycles"], sep="\t", dtype={"trial": str}).set_index("participant_id")
    assert (selected.loc["P02", "trial"], int(selected.loc["P02", "cycle"])) not in bad
    summary = pd.read_csv(out["summary"], sep="\t").set_index("participant_id")
    assert summary.loc["P02", "n_passing_cycles"] == 0 and summary.loc["P04", "n_passing_cycles"] > 0
    text = out["selection"].read_text()
    assert (
        "## Cycle plausibility (`implausible_cycle_frac`)" in text and "| P02 | trial01 | 1 | fail |" in text
    )


def test_stale_activations_without_the_plausibility_list_are_an_error() -> None:
    from emgsim.pipeline.screening import implausible_cycle_keys

    assert implausible_cycle_keys({"implausible_cycles": [["t1", 3]]}, source="a") == [("t1", 3)]
    with pytest.raises(ValueError, match="stale preprocessing"):
        implausible_cycle_keys({}, source="results/preprocessed/P01/activations.parquet")
