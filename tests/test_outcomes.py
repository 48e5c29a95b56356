"""Outcome measures on analytic signals whose answers are known in closed form."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from emgsim.study.outcomes import (
    OUTCOME_COLUMNS,
    OutcomeParams,
    ScenarioRun,
    SimulationTableError,
    cycle_outcomes,
    oscillation_index,
    outcomes_table,
    outcomes_wide,
    similarity_to_baseline,
)

FS_HZ = 500.0
DURATION_S = 2.6
PARAMS = OutcomeParams.from_mapping({})


def _cycle(
    *,
    rom_deg: float = 80.0,
    offset_deg: float = 5.0,
    moment_peak_nm: float = 70.0,
    tremor_amp_nm: float = 0.0,
    tremor_hz: float = 7.0,
    windows: tuple[tuple[float, float], ...] = ((20.0, 60.0), (60.0, 85.0)),
    duration_s: float = DURATION_S,
    noise_nm: float = 0.0,
    seed: int = 0,
) -> pd.DataFrame:
    """Analytic cycle: angle = offset + ROM sin^2(pi t/T) (peak at T/2), moment = P sin(2 pi t/T) + tremor."""
    t = np.arange(0.0, duration_s + 0.5 / FS_HZ, 1.0 / FS_HZ)
    angle = offset_deg + rom_deg * np.sin(np.pi * t / duration_s) ** 2
    moment = moment_peak_nm * np.sin(2.0 * np.pi * t / duration_s)
    phase = 100.0 * t / t[-1]
    on = np.zeros_like(t, dtype=bool)
    for lo, hi in windows:
        on |= (phase >= lo) & (phase < hi)
    moment = moment + np.where(on, tremor_amp_nm * np.sin(2.0 * np.pi * tremor_hz * t + 0.4), 0.0)
    if noise_nm:
        moment = moment + np.random.default_rng(seed).normal(0.0, noise_nm, t.size)
    return pd.DataFrame({"time_s": t, "angle_deg": angle, "net_moment_nm": moment})


def test_known_rom_peak_and_timing() -> None:
    out = cycle_outcomes(_cycle(rom_deg=62.0, offset_deg=3.0), params=PARAMS)
    assert out["rom_deg"] == pytest.approx(62.0, abs=1e-9)
    assert out["peak_flexion_deg"] == pytest.approx(65.0, abs=1e-9)
    assert out["time_to_peak_flexion_s"] == pytest.approx(DURATION_S / 2, abs=1e-6)
    assert out["peak_flexion_phase_pct"] == pytest.approx(50.0, abs=1e-4)
    # moment P sin(2 pi t / T) peaks at T/4 with value P; its minimum is -P
    assert out["peak_moment_nm"] == pytest.approx(70.0, abs=1e-3)
    assert out["time_to_peak_moment_s"] == pytest.approx(DURATION_S / 4, abs=1e-4)
    assert out["min_moment_nm"] == pytest.approx(-70.0, abs=1e-3)
    assert out["return_error_deg"] == pytest.approx(0.0, abs=1e-9)
    assert math.isnan(out["tremor_moment_frequency_hz"])


def test_peak_time_is_refined_between_grid_points() -> None:
    # a parabola peaking off-grid: t* = 1.0013 s, between the 2 ms samples 1.000 and 1.002 s
    t = np.arange(0.0, 2.0 + 1e-9, 0.002)
    angle = 50.0 - 30.0 * (t - 1.0013) ** 2
    sim = pd.DataFrame({"time_s": t, "angle_deg": angle, "net_moment_nm": angle})
    out = cycle_outcomes(sim, params=PARAMS)
    assert out["time_to_peak_flexion_s"] == pytest.approx(1.0013, abs=1e-9)
    assert out["peak_flexion_deg"] == pytest.approx(50.0, abs=1e-9)


def test_return_error_when_the_cycle_does_not_return() -> None:
    sim = _cycle()
    sim["angle_deg"] = sim["angle_deg"] + 12.0 * sim["time_s"] / DURATION_S
    assert cycle_outcomes(sim, params=PARAMS)["return_error_deg"] == pytest.approx(12.0, abs=1e-9)


@pytest.mark.parametrize("tremor_hz", [4.0, 6.5, 9.0, 12.0])
def test_tremor_frequency_and_amplitude_recovered(tremor_hz: float) -> None:
    sim = _cycle(tremor_amp_nm=5.0, tremor_hz=tremor_hz, noise_nm=0.5, seed=int(tremor_hz * 10))
    out = cycle_outcomes(
        sim, tremor_windows_pct=[(20, 60), (60, 85)], tremor_frequency_hz=tremor_hz, params=PARAMS
    )
    assert out["tremor_moment_frequency_hz"] == pytest.approx(tremor_hz, abs=0.02)
    assert abs(out["tremor_frequency_error_hz"]) < 0.02
    assert out["tremor_moment_amplitude_nm"] == pytest.approx(5.0, rel=0.03)


def test_tremor_estimator_does_not_use_configured_frequency() -> None:
    sim = _cycle(tremor_amp_nm=5.0, tremor_hz=8.0)
    out = cycle_outcomes(sim, tremor_windows_pct=[(20, 60), (60, 85)], tremor_frequency_hz=5.0, params=PARAMS)
    # the estimate follows the signal (8 Hz), and the error against the (wrong) configured 5 Hz is reported
    assert out["tremor_moment_frequency_hz"] == pytest.approx(8.0, abs=0.01)
    assert out["tremor_frequency_error_hz"] == pytest.approx(3.0, abs=0.01)


def test_tremor_confined_to_windows() -> None:
    # tremor only in 20-60 %: the amplitude measured in a disjoint window (70-95 %) is near zero
    sim = _cycle(tremor_amp_nm=5.0, tremor_hz=7.0, windows=((20.0, 60.0),))
    inside = cycle_outcomes(sim, tremor_windows_pct=[(20, 60)], params=PARAMS)
    outside = cycle_outcomes(sim, tremor_windows_pct=[(70, 95)], params=PARAMS)
    assert inside["tremor_moment_amplitude_nm"] == pytest.approx(5.0, rel=0.02)
    assert outside["tremor_moment_amplitude_nm"] < 0.1


def test_oscillation_index_analytic() -> None:
    # smooth moment: OI ~ 0; tremor of amplitude A over the whole cycle on a trend of peak P: A / (sqrt 2 P)
    smooth = _cycle()
    assert cycle_outcomes(smooth, params=PARAMS)["oscillation_index"] < 1e-3
    shaky = _cycle(tremor_amp_nm=7.0, tremor_hz=8.0, windows=((0.0, 101.0),))
    expected = 7.0 / (math.sqrt(2.0) * 70.0)
    assert cycle_outcomes(shaky, params=PARAMS)["oscillation_index"] == pytest.approx(expected, rel=0.02)
    # scale invariance: multiplying the moment by a constant leaves the index unchanged
    m = shaky["net_moment_nm"].to_numpy()
    kw = {"sampling_rate_hz": FS_HZ, "trend_cutoff_hz": 2.0, "trend_filter_order": 4}
    assert oscillation_index(3.0 * m, **kw) == pytest.approx(oscillation_index(m, **kw), rel=1e-9)


def test_oscillation_index_increases_with_tremor_amplitude() -> None:
    values = [cycle_outcomes(_cycle(tremor_amp_nm=a), params=PARAMS)["oscillation_index"] for a in (1, 3, 6)]
    assert values[0] < values[1] < values[2]


def test_similarity_identical_scaled_and_shifted() -> None:
    base = _cycle()
    same = similarity_to_baseline(base, base)
    assert same["angle_correlation"] == pytest.approx(1.0)
    assert same["angle_rmse_deg"] == 0.0 and same["moment_rmse_nm"] == 0.0
    # a cycle of different duration with the same shape is identical after time normalisation
    slow = _cycle(duration_s=3.1)
    s = similarity_to_baseline(slow, base)
    assert s["angle_rmse_deg"] < 1e-2 and s["moment_correlation"] == pytest.approx(1.0, abs=1e-6)
    # a constant offset of 4 deg gives r = 1 and RMSE = 4 deg
    shifted = base.assign(angle_deg=base["angle_deg"] + 4.0)
    s = similarity_to_baseline(shifted, base)
    assert s["angle_correlation"] == pytest.approx(1.0) and s["angle_rmse_deg"] == pytest.approx(4.0)
    # a time-reversed moment (sin -> -sin) has r = -1
    flipped = base.assign(net_moment_nm=-base["net_moment_nm"])
    assert similarity_to_baseline(flipped, base)["moment_correlation"] == pytest.approx(-1.0)


def test_bad_tables_raise_naming_the_field() -> None:
    base = _cycle()
    with pytest.raises(SimulationTableError, match="net_moment_nm"):
        cycle_outcomes(base.drop(columns="net_moment_nm"), params=PARAMS, name="P01/healthy")
    with pytest.raises(SimulationTableError, match="start at 0"):
        cycle_outcomes(base.assign(time_s=base["time_s"] + 1.0), params=PARAMS)
    bad = base.copy()
    bad.loc[10, "angle_deg"] = np.nan
    with pytest.raises(SimulationTableError, match="angle_deg.*non-finite"):
        cycle_outcomes(bad, params=PARAMS)
    uneven = base.drop(index=[5, 6]).reset_index(drop=True)
    with pytest.raises(SimulationTableError, match="uniformly"):
        cycle_outcomes(uneven, params=PARAMS)
    with pytest.raises(ValueError, match="0 <= start < end <= 100"):
        cycle_outcomes(base, tremor_windows_pct=[(60, 20)], params=PARAMS)
    with pytest.raises(ValueError, match="samples"):
        cycle_outcomes(base, tremor_windows_pct=[(20, 21)], params=PARAMS)
    with pytest.raises(ValueError, match="below the tremor band"):
        OutcomeParams.from_mapping({"trend_cutoff_hz": 5.0})


def test_outcomes_table_relative_to_own_baseline_and_deterministic() -> None:
    runs = [
        ScenarioRun("P02", "healthy", "baseline", _cycle(rom_deg=70.0)),
        ScenarioRun("P02", "weakness_20", "weakness", _cycle(rom_deg=56.0)),
        ScenarioRun("P01", "healthy", "baseline", _cycle(rom_deg=80.0)),
        ScenarioRun("P01", "weakness_20", "weakness", _cycle(rom_deg=60.0)),
        ScenarioRun(
            "P01",
            "tremor_20",
            "tremor",
            _cycle(tremor_amp_nm=2.0, tremor_hz=6.0),
            tremor_windows_pct=((20.0, 60.0), (60.0, 85.0)),
            tremor_frequency_hz=6.0,
        ),
    ]
    table = outcomes_table(runs, params=PARAMS)
    assert tuple(table.columns) == OUTCOME_COLUMNS
    rom = table[table["measure"] == "rom_deg"].set_index(["participant_id", "scenario"])
    assert rom.loc[("P01", "weakness_20"), "ratio"] == pytest.approx(0.75)
    assert rom.loc[("P02", "weakness_20"), "ratio"] == pytest.approx(0.8)  # own baseline, not P01's
    assert rom.loc[("P01", "weakness_20"), "difference"] == pytest.approx(-20.0)
    assert list(dict.fromkeys(table["participant_id"])) == ["P01", "P02"]
    wide = outcomes_wide(table).set_index(["participant_id", "scenario"])
    assert wide.loc[("P01", "tremor_20"), "tremor_moment_frequency_hz"] == pytest.approx(6.0, abs=0.02)
    assert math.isnan(wide.loc[("P01", "weakness_20"), "tremor_moment_frequency_hz"])
    assert wide.loc[("P01", "weakness_20"), "angle_correlation"] == pytest.approx(1.0)
    again = outcomes_table(runs, params=PARAMS)
    assert table.to_csv(index=False) == again.to_csv(index=False)


def test_outcomes_table_rejects_missing_baseline_and_duplicates() -> None:
    with pytest.raises(ValueError, match="no baseline"):
        outcomes_table([ScenarioRun("P01", "weakness_20", "weakness", _cycle())], params=PARAMS)
    with pytest.raises(ValueError, match="duplicate"):
        outcomes_table([ScenarioRun("P01", "healthy", "baseline", _cycle())] * 2, params=PARAMS)


def test_excitation_and_half_peak_measures() -> None:
    sim = _cycle(moment_peak_nm=50.0)
    t = sim["time_s"].to_numpy()
    # P sin(2 pi t / T) >= P / 2 for t in [T/12, 5T/12]: a duration of T / 3
    out = cycle_outcomes(sim, params=PARAMS)
    assert out["half_peak_moment_duration_s"] == pytest.approx(DURATION_S / 3, abs=2.0 / FS_HZ)
    assert math.isnan(out["BIClong_peak_excitation"])  # no excitation columns: NaN, not dropped
    sim["BIClong_excitation"] = 0.3 + 0.5 * np.sin(np.pi * t / DURATION_S) ** 8  # peak 0.8 at mid-cycle
    sim["TRIlong_excitation"] = 0.2
    sim["BRA_excitation"] = 0.0  # an absent (not driven) muscle
    out = cycle_outcomes(sim, params=PARAMS)
    assert out["BIClong_peak_excitation"] == pytest.approx(0.8)
    assert out["BIClong_peak_excitation_phase_pct"] == pytest.approx(50.0, abs=0.1)
    # mean of sin^8 over a half period is 35/128
    assert out["BIClong_mean_excitation"] == pytest.approx(0.3 + 0.5 * 35 / 128, abs=1e-3)
    assert out["TRIlong_mean_excitation"] == pytest.approx(0.2)
    assert out["BRA_peak_excitation"] == 0.0
    assert math.isnan(out["BRD_mean_excitation"])


def test_angle_deviation_location() -> None:
    base = _cycle()
    t = base["time_s"].to_numpy()
    # a Gaussian bump of 6 deg centred at 30 % of the cycle
    bumped = base.assign(
        angle_deg=base["angle_deg"] + 6.0 * np.exp(-((((t / DURATION_S) - 0.3) / 0.05) ** 2))
    )
    s = similarity_to_baseline(bumped, base)
    assert s["angle_max_deviation_deg"] == pytest.approx(6.0, abs=0.01)
    assert s["angle_max_deviation_phase_pct"] == pytest.approx(30.0, abs=0.5)
    assert s["angle_end_deviation_deg"] < 1e-6


def test_params_from_config_mapping() -> None:
    p = OutcomeParams.from_mapping({"trend_cutoff_hz": 1.5, "tremor_band_hz": [3, 14]})
    assert p.trend_cutoff_hz == 1.5 and p.tremor_band_hz == (3.0, 14.0)
    with pytest.raises(ValueError, match="unknown key.*cutoff"):
        OutcomeParams.from_mapping({"cutoff": 2.0})
    with pytest.raises(ValueError, match="tremor_band_hz"):
        OutcomeParams.from_mapping({"tremor_band_hz": 4.0})


def test_tremor_frequency_under_amplitude_modulation_and_harmonics() -> None:
    # tremor scaled by the movement envelope (modulation relative to baseline activation, §2.4.4) plus a
    # second harmonic: the dominant (fundamental) frequency must still be recovered
    base = _cycle()
    t = base["time_s"].to_numpy()
    envelope = np.sin(np.pi * t / DURATION_S) ** 2
    tremor = 6.0 * envelope * (np.sin(2 * np.pi * 7.5 * t) + 0.4 * np.sin(2 * np.pi * 15.0 * t + 1.0))
    phase = 100.0 * t / t[-1]
    on = (phase >= 20.0) & (phase < 85.0)
    sim = base.assign(net_moment_nm=base["net_moment_nm"] + np.where(on, tremor, 0.0))
    out = cycle_outcomes(sim, tremor_windows_pct=[(20, 60), (60, 85)], tremor_frequency_hz=7.5, params=PARAMS)
    assert abs(out["tremor_frequency_error_hz"]) < 0.05
    # the amplitude lies between the envelope's smallest and largest value inside the windows, times 6
    inside = envelope[on]
    assert 6.0 * inside.min() < out["tremor_moment_amplitude_nm"] < 6.0 * inside.max()
