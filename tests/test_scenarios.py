"""Tests of emgsim.study.scenarios against independent expectations.

Expectations come from the paper (§2.4 levels and muscles, Table 4 condition names, §3.4 "mean activation
level remained similar"), from closed-form results of the operator definitions on constructed signals, and
from signal theory (spectral peak and phase of a windowed sinusoid).
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Iterator
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, ClassVar, Self

import jsonschema
import numpy as np
import pandas as pd
import pytest
import yaml

import emgsim
from emgsim.resources import schema_path
from emgsim.study import scenarios as sc

REPO = Path(__file__).resolve().parents[1]
CONFIG = REPO / "config" / "scenarios.yaml"
SCHEMA = schema_path("scenarios")

DT_S = 0.005  # 200 Hz grid: 33 samples per period at 6 Hz
CYCLE_S = 3.0


def _bump(phase_pct: np.ndarray, *, centre_pct: float, width_pct: float) -> np.ndarray:
    return np.exp(-0.5 * ((phase_pct - centre_pct) / width_pct) ** 2)


def make_cycle(*, dt_s: float = DT_S, cycle_s: float = CYCLE_S, peak: float = 0.6) -> pd.DataFrame:
    """A smooth synthetic flexion-extension cycle: flexor bursts mid-flexion, triceps burst in extension."""
    time_s = np.arange(round(cycle_s / dt_s) + 1) * dt_s
    phase_pct = 100.0 * time_s / time_s[-1]
    floor = 0.03
    return pd.DataFrame(
        {
            "trial": "trial01",
            "time_s": time_s,
            "phase_pct": phase_pct,
            "BIClong": floor + (peak - floor) * _bump(phase_pct, centre_pct=35.0, width_pct=12.0),
            "TRIlong": floor + 0.8 * (peak - floor) * _bump(phase_pct, centre_pct=75.0, width_pct=10.0),
            "BRA": floor + 0.9 * (peak - floor) * _bump(phase_pct, centre_pct=38.0, width_pct=14.0),
            "BRD": floor + 0.7 * (peak - floor) * _bump(phase_pct, centre_pct=32.0, width_pct=10.0),
        }
    )


@pytest.fixture(scope="module")
def paper() -> sc.ScenarioSet:
    return sc.load_scenarios(CONFIG)


@pytest.fixture(scope="module")
def cycle() -> pd.DataFrame:
    return make_cycle()


# ---------------------------------------------------------------------------------------------------------
# The paper's scenarios (§2.4) as configured
# ---------------------------------------------------------------------------------------------------------


def test_paper_config_has_the_13_distinct_scenarios_healthy_first(paper: sc.ScenarioSet) -> None:
    assert len(paper) == 13 and len(set(paper.names)) == 13
    assert paper.baseline.name == "healthy" and paper.names[0] == "healthy" and paper.baseline.is_baseline
    assert paper.baseline.operators == ()
    assert list(paper.families) == ["weakness", "coactivation", "spasticity", "tremor"]
    for family, names in paper.families.items():
        assert names[0] == "healthy" and len(names) == 4
        assert all(paper[n].family == family for n in names[1:])
    # Paper Table 4 'condition' column, family by family.
    expected_conditions = {
        "weakness": ["healthy", "weakness_20", "weakness_40", "weakness_60"],
        "coactivation": ["healthy", "coactivation_1", "coactivation_2", "coactivation_3"],
        "spasticity": ["healthy", "mild", "moderate", "severe"],
        "tremor": ["healthy", "tremor_20", "tremor_40", "tremor_60"],
    }
    for family, conditions in expected_conditions.items():
        assert [s.paper_condition for s in paper.family(family)] == conditions


def test_paper_config_levels_match_section_2_4(paper: sc.ScenarioSet) -> None:
    weakness = [s.operators for s in paper.family("weakness")[1:]]
    assert weakness == [(sc.Scale(muscles=emgsim.FLEXORS, factor=f),) for f in (0.8, 0.6, 0.4)]  # §2.4.1
    coactivation = [s.operators for s in paper.family("coactivation")[1:]]
    assert coactivation == [(sc.Scale(muscles=("TRIlong",), factor=f),) for f in (1.2, 1.4, 1.6)]  # §2.4.2
    tremors = [s.operators[0] for s in paper.family("tremor")[1:]]
    assert [t.amplitude for t in tremors] == [0.2, 0.4, 0.6]  # §2.4.4
    for t in tremors:
        phases = dict(t.phase_deg)
        assert set(phases) == {"BIClong", "BRD", "TRIlong"}
        assert (phases["TRIlong"] - phases["BIClong"]) % 360 == 180 and phases["BRD"] == phases["BIClong"]
        assert 4.0 <= t.frequency_hz <= 12.0
        assert t.windows_pct == ((20.0, 60.0), (60.0, 85.0))
    spastic = [s.operators[0] for s in paper.family("spasticity")[1:]]
    assert all(isinstance(op, sc.Spasticity) and op.muscles == emgsim.FLEXORS for op in spastic)


def test_schema_is_valid_and_agrees_with_the_registry_and_the_model() -> None:
    schema = yaml.safe_load(SCHEMA.read_text())
    jsonschema.Draft202012Validator.check_schema(schema)
    assert schema["$defs"]["operator"]["properties"]["op"]["enum"] == list(sc.OPERATORS)
    assert tuple(schema["$defs"]["muscle"]["enum"]) == emgsim.MUSCLES
    for name in sc.OPERATORS:
        assert schema["$defs"][name]["properties"]["op"] == {"const": name}


def test_baseline_passes_the_activations_through(paper: sc.ScenarioSet, cycle: pd.DataFrame) -> None:
    excitations, meta = sc.apply_scenario(cycle, paper["healthy"])
    pd.testing.assert_frame_equal(excitations, cycle)
    assert meta["operators"] == [] and meta["family"] is None
    assert all(v == {"below_0": 0.0, "above_1": 0.0} for v in meta["clipped_fraction"].values())


# ---------------------------------------------------------------------------------------------------------
# scale
# ---------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["weakness_20", "weakness_40", "weakness_60", "coactivation_60"])
def test_scale_changes_only_the_listed_muscles_by_the_factor(
    paper: sc.ScenarioSet, cycle: pd.DataFrame, name: str
) -> None:
    (op,) = paper[name].operators
    excitations, meta = sc.apply_scenario(cycle, paper[name])
    assert list(excitations.columns) == list(cycle.columns)
    for column in cycle.columns:
        if column in op.muscles:
            ratio = excitations[column].to_numpy() / cycle[column].to_numpy()
            np.testing.assert_allclose(ratio, op.factor, rtol=1e-14, atol=0)
            assert excitations[column].idxmax() == cycle[column].idxmax()  # timing unchanged (§3.1)
        else:
            pd.testing.assert_series_equal(excitations[column], cycle[column])
    assert meta["operators"] == [{"op": "scale", "muscles": list(op.muscles), "factor": op.factor}]


# ---------------------------------------------------------------------------------------------------------
# tremor
# ---------------------------------------------------------------------------------------------------------


def _tremor_component(cycle: pd.DataFrame, scenario: sc.Scenario) -> dict[str, np.ndarray]:
    excitations, meta = sc.apply_scenario(cycle, scenario)
    assert all(v["above_1"] == 0.0 for v in meta["clipped_fraction"].values())  # baseline chosen to not clip
    return {m: excitations[m].to_numpy() - cycle[m].to_numpy() for m in emgsim.MUSCLES}


def _fourier_at(x: np.ndarray, *, time_s: np.ndarray, frequency_hz: float) -> complex:
    return complex(np.sum(x * np.exp(-2j * np.pi * frequency_hz * time_s)))


def _peak_frequency_hz(x: np.ndarray, *, dt_s: float) -> float:
    n_fft = 1 << 18  # zero padding: 0.004 Hz bins
    spectrum = np.abs(np.fft.rfft(x, n=n_fft))
    return float(np.fft.rfftfreq(n_fft, d=dt_s)[np.argmax(spectrum)])


def test_tremor_component_peaks_at_the_configured_frequency(
    paper: sc.ScenarioSet, cycle: pd.DataFrame
) -> None:
    (op,) = paper["tremor_40"].operators
    added = _tremor_component(cycle, paper["tremor_40"])
    for m in op.muscles:
        assert _peak_frequency_hz(added[m], dt_s=DT_S) == pytest.approx(op.frequency_hz, abs=0.05)
    for m in set(emgsim.MUSCLES) - set(op.muscles):
        assert not np.any(added[m])
    # another frequency in the 4-12 Hz band: the peak follows the parameter
    other = sc.Scenario(
        name="t9", family="tremor", level_label="9 Hz", operators=(replace(op, frequency_hz=9.0),)
    )
    assert _peak_frequency_hz(_tremor_component(cycle, other)["BIClong"], dt_s=DT_S) == pytest.approx(
        9.0, abs=0.05
    )


def test_tremor_is_zero_outside_the_episodes(paper: sc.ScenarioSet, cycle: pd.DataFrame) -> None:
    added = _tremor_component(cycle, paper["tremor_60"])
    phase = cycle["phase_pct"].to_numpy()
    outside = (phase <= 20.0) | (phase >= 85.0)
    for m in ("BIClong", "BRD", "TRIlong"):
        assert np.all(added[m][outside] == 0.0)
        assert np.max(np.abs(added[m][(phase > 30.0) & (phase < 75.0)])) > 0.0


def test_tremor_antagonist_is_180_degrees_from_the_agonists(
    paper: sc.ScenarioSet, cycle: pd.DataFrame
) -> None:
    (op,) = paper["tremor_20"].operators
    added = _tremor_component(cycle, paper["tremor_20"])
    time_s = cycle["time_s"].to_numpy()
    phase = {
        m: np.angle(_fourier_at(added[m], time_s=time_s, frequency_hz=op.frequency_hz), deg=True)
        for m in added
    }
    difference = (phase["TRIlong"] - phase["BIClong"]) % 360.0
    assert difference == pytest.approx(180.0, abs=1.0)
    assert (phase["BRD"] - phase["BIClong"] + 180.0) % 360.0 - 180.0 == pytest.approx(0.0, abs=1.0)
    # same envelope on both muscles: the components cancel sample by sample (cross-correlation -1 at lag 0)
    same = cycle.assign(TRIlong=cycle["BIClong"])
    both = _tremor_component(same, paper["tremor_20"])
    assert np.corrcoef(both["BIClong"], both["TRIlong"])[0, 1] == pytest.approx(-1.0, abs=1e-12)


def test_tremor_amplitude_scales_with_the_level(paper: sc.ScenarioSet, cycle: pd.DataFrame) -> None:
    rms = {
        level: {m: float(np.sqrt(np.mean(x**2))) for m, x in _tremor_component(cycle, paper[level]).items()}
        for level in ("tremor_20", "tremor_40", "tremor_60")
    }
    for m in ("BIClong", "BRD", "TRIlong"):
        assert rms["tremor_40"][m] / rms["tremor_20"][m] == pytest.approx(2.0, rel=1e-12)
        assert rms["tremor_60"][m] / rms["tremor_20"][m] == pytest.approx(3.0, rel=1e-12)


def test_tremor_keeps_the_mean_activation(paper: sc.ScenarioSet, cycle: pd.DataFrame) -> None:
    # §3.4: "The mean activation level remained similar in all conditions."
    excitations, _ = sc.apply_scenario(cycle, paper["tremor_60"])
    for m in ("BIClong", "BRD", "TRIlong"):
        assert excitations[m].mean() == pytest.approx(cycle[m].mean(), rel=0.01)


def test_episode_window_edges_and_the_shared_edge_at_60_percent() -> None:
    phase = np.linspace(0.0, 100.0, 10001)
    w = sc.episode_window(phase, windows_pct=[[20, 60], [60, 85]], edge_width_pct=5.0)
    at = dict(zip(np.round(phase, 2), w, strict=True))
    assert (
        at[20.0] == 0.0
        and at[85.0] == 0.0
        and at[22.5] == pytest.approx(0.5)
        and at[82.5] == pytest.approx(0.5)
    )
    assert np.all(w[(phase >= 25.0) & (phase <= 80.0)] == 1.0)  # touching episodes merged: no dip at 60 %
    assert np.all(w[(phase <= 20.0) | (phase >= 85.0)] == 0.0)
    assert np.all(np.diff(w[phase <= 25.0]) >= 0.0) and np.all(np.diff(w[phase >= 80.0]) <= 0.0)
    apart = sc.episode_window(phase, windows_pct=[[20, 58], [62, 85]], edge_width_pct=5.0)
    assert np.all(apart[(phase >= 58.0) & (phase <= 62.0)] == 0.0)
    assert sc.merge_windows([[60, 85], [20, 60], [30, 40]]) == ((20.0, 85.0),)


def test_tremor_rejects_a_grid_too_coarse_for_its_frequency(paper: sc.ScenarioSet) -> None:
    coarse = make_cycle(dt_s=0.05)  # 20 Hz grid: 3.3 samples per period at 6 Hz
    with pytest.raises(ValueError, match="samples per period"):
        sc.apply_scenario(coarse, paper["tremor_20"])


# ---------------------------------------------------------------------------------------------------------
# spasticity
# ---------------------------------------------------------------------------------------------------------


def _random_smooth_cycle(seed: int) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    cycle = make_cycle()
    phase = cycle["phase_pct"].to_numpy()
    for m in emgsim.MUSCLES:
        centres, widths, heights = rng.uniform(10, 90, 3), rng.uniform(4, 20, 3), rng.uniform(0.05, 0.5, 3)
        cycle[m] = rng.uniform(0.0, 0.1) + sum(
            h * _bump(phase, centre_pct=c, width_pct=w)
            for c, w, h in zip(centres, widths, heights, strict=True)
        )
    return cycle


def test_spasticity_matches_its_closed_form(paper: sc.ScenarioSet, cycle: pd.DataFrame) -> None:
    for name in ("spasticity_mild", "spasticity_moderate", "spasticity_severe"):
        (op,) = paper[name].operators
        t, g, d = op.tonic_level, op.phasic_gain, op.modulation_depth
        excitations, meta = sc.apply_scenario(cycle, paper[name])
        for m in op.muscles:
            a = cycle[m].to_numpy()
            out = excitations[m].to_numpy()
            assert out.min() == pytest.approx(t + (1 - t) * g * ((1 - d) * a.mean() + d * a.min()), rel=1e-12)
            assert np.ptp(out) == pytest.approx((1 - t) * g * d * np.ptp(a), rel=1e-12)
            assert out.mean() == pytest.approx(t + (1 - t) * g * a.mean(), rel=1e-12)
            assert meta["parameters"][0]["cycle_mean"][m] == pytest.approx(a.mean(), rel=1e-15)
        pd.testing.assert_series_equal(excitations["TRIlong"], cycle["TRIlong"])


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_spasticity_min_rises_and_modulation_falls_mild_to_severe(paper: sc.ScenarioSet, seed: int) -> None:
    cycle = make_cycle() if seed == 0 else _random_smooth_cycle(seed)
    levels = ["healthy", "spasticity_mild", "spasticity_moderate", "spasticity_severe"]
    outputs = [sc.apply_scenario(cycle, paper[n])[0] for n in levels]
    for m in emgsim.FLEXORS:
        minimum = [o[m].min() for o in outputs]
        depth = [np.ptp(o[m].to_numpy()) for o in outputs]
        spread = [o[m].std() for o in outputs]
        mean = [o[m].mean() for o in outputs]
        assert all(np.diff(minimum) > 0), minimum
        assert all(np.diff(depth) < 0), depth
        assert all(np.diff(spread) < 0), spread
        assert all(np.diff(mean) > 0), mean  # activation stays elevated (§2.4.3)


def test_spasticity_leaves_muscles_without_emg_at_zero(paper: sc.ScenarioSet, cycle: pd.DataFrame) -> None:
    no_bra = cycle.assign(BRA=0.0)
    excitations, meta = sc.apply_scenario(no_bra, paper["spasticity_severe"], absent_muscles=["BRA"])
    assert np.all(excitations["BRA"].to_numpy() == 0.0)
    assert meta["parameters"][0]["skipped_absent"] == ["BRA"] and meta["absent_muscles"] == ["BRA"]
    assert excitations["BIClong"].min() > cycle["BIClong"].min()
    with pytest.raises(ValueError, match="'BIClong' is listed in absent_muscles"):
        sc.apply_scenario(cycle, paper["spasticity_severe"], absent_muscles=["BIClong"])


# ---------------------------------------------------------------------------------------------------------
# composition and clipping
# ---------------------------------------------------------------------------------------------------------


def _ramp_cycle(n: int = 101) -> pd.DataFrame:
    time_s = np.arange(n) * 0.01
    ramp = np.linspace(0.0, 1.0, n)
    return pd.DataFrame(
        {
            "time_s": time_s,
            "phase_pct": np.linspace(0, 100, n),
            "BIClong": ramp,
            "TRIlong": 0.5,
            "BRA": 0.2,
            "BRD": 0.0,
        }
    )


def test_clipping_is_recorded_exactly() -> None:
    cycle = _ramp_cycle()
    over = sc.Scenario(
        name="x", family="f", level_label="x", operators=(sc.Scale(muscles=("BIClong",), factor=1.3),)
    )
    excitations, meta = sc.apply_scenario(cycle, over)
    # 1.3 * a > 1  <=>  a > 0.769...: samples 0.77 ... 1.00, i.e. 24 of 101
    assert meta["clipped_fraction"]["BIClong"] == {"below_0": 0.0, "above_1": 24 / 101}
    assert meta["clipped_fraction"]["TRIlong"] == {"below_0": 0.0, "above_1": 0.0}
    out = excitations["BIClong"].to_numpy()
    assert np.all(out[77:] == 1.0)
    np.testing.assert_allclose(out[:77], 1.3 * cycle["BIClong"].to_numpy()[:77], rtol=1e-15)


def test_clipping_happens_once_after_all_operators() -> None:
    cycle = _ramp_cycle()
    up_down = sc.Scenario(
        name="x",
        family="f",
        level_label="x",
        operators=(sc.Scale(muscles=("BIClong",), factor=2.0), sc.Scale(muscles=("BIClong",), factor=0.5)),
    )
    excitations, meta = sc.apply_scenario(cycle, up_down)
    np.testing.assert_allclose(excitations["BIClong"], cycle["BIClong"], rtol=1e-15)  # not clipped in between
    assert meta["clipped_fraction"]["BIClong"] == {"below_0": 0.0, "above_1": 0.0}
    assert [o["factor"] for o in meta["operators"]] == [2.0, 0.5]


def test_operators_compose_in_order(cycle: pd.DataFrame) -> None:
    spastic = sc.Spasticity(muscles=("BIClong",), tonic_level=0.1, phasic_gain=1.2, modulation_depth=0.5)
    half = sc.Scale(muscles=("BIClong",), factor=0.5)
    a = cycle["BIClong"].to_numpy()
    first_scale = sc.apply_scenario(cycle, sc.Scenario("x", "f", "x", (half, spastic)))[0]["BIClong"]
    first_spastic = sc.apply_scenario(cycle, sc.Scenario("x", "f", "x", (spastic, half)))[0]["BIClong"]
    b = 0.5 * a
    np.testing.assert_allclose(first_scale, 0.1 + 0.9 * 1.2 * (b.mean() + 0.5 * (b - b.mean())), rtol=1e-14)
    np.testing.assert_allclose(
        first_spastic, 0.5 * (0.1 + 0.9 * 1.2 * (a.mean() + 0.5 * (a - a.mean()))), rtol=1e-14
    )


@dataclass(frozen=True)
class _Offset:
    """Test-only operator: a_out = a + offset (can go below 0)."""

    op: ClassVar[str] = "offset"
    muscles: tuple[str, ...]
    offset: float

    @classmethod
    def from_config(cls, params: dict[str, Any]) -> Self:
        return cls(muscles=tuple(params["muscles"]), offset=float(params["offset"]))

    def to_config(self) -> dict[str, Any]:
        return {"op": self.op, "muscles": list(self.muscles), "offset": self.offset}


def _apply_offset(signals: dict[str, np.ndarray], op: _Offset, *, grid: sc.CycleGrid) -> sc.ApplyResult:
    return {m: signals[m] + op.offset for m in op.muscles}, {}


@pytest.fixture
def offset_operator() -> Iterator[None]:
    sc.register_operator(_Offset, _apply_offset)
    try:
        yield
    finally:
        del sc.OPERATORS["offset"]


def test_a_new_operator_is_one_function_and_one_schema_entry(offset_operator: None, tmp_path: Path) -> None:
    schema = yaml.safe_load(SCHEMA.read_text())
    schema["$defs"]["operator"]["properties"]["op"]["enum"].append("offset")
    schema["$defs"]["operator"]["allOf"].append(
        {
            "if": {"properties": {"op": {"const": "offset"}}, "required": ["op"]},
            "then": {"$ref": "#/$defs/offset"},
        }
    )
    schema["$defs"]["offset"] = {
        "type": "object",
        "additionalProperties": False,
        "required": ["op", "muscles", "offset"],
        "properties": {
            "op": {"const": "offset"},
            "muscles": {"$ref": "#/$defs/muscle_list"},
            "offset": {"type": "number", "minimum": -1, "maximum": 1},
        },
    }
    schema_path = tmp_path / "scenarios.schema.yaml"
    schema_path.write_text(yaml.safe_dump(schema, sort_keys=False))
    config = tmp_path / "scenarios.yaml"
    config.write_text(
        "baseline: {name: healthy, level_label: healthy}\n"
        "families:\n  shift:\n    levels:\n"
        "      - name: down\n        level_label: down\n"
        "        operators: [{op: offset, muscles: [BIClong], offset: -0.3}]\n"
    )
    loaded = sc.load_scenarios(config, schema_path=schema_path)
    excitations, meta = sc.apply_scenario(_ramp_cycle(), loaded["down"])
    # a - 0.3 < 0  <=>  a < 0.3: samples 0.00 ... 0.29, i.e. 30 of 101
    assert meta["clipped_fraction"]["BIClong"] == {"below_0": 30 / 101, "above_1": 0.0}
    assert np.all(excitations["BIClong"].to_numpy()[:30] == 0.0)
    with pytest.raises(sc.ScenarioError, match=r"field 'operators\[0\]\.op': 'offset' is not one of"):
        sc.load_scenarios(config)  # the default schema does not know the operator


# ---------------------------------------------------------------------------------------------------------
# loader errors name the file, the scenario and the field
# ---------------------------------------------------------------------------------------------------------


INVALID_EDITS = [  # (text in the paper config, replacement, scenario named, field named, message part)
    ("[BIClong, BRA, BRD], factor: 0.6", "[BIClong, BRX, BRD], factor: 0.6",
     "weakness_40", "operators[0].muscles[1]", "'BRX' is not one of"),
    ("{op: scale, muscles: [TRIlong], factor: 1.4}", "{op: stretch, muscles: [TRIlong], factor: 1.4}",
     "coactivation_40", "operators[0].op", "'stretch' is not one of"),
    ("factor: 0.4}", "factor: 40}",
     "weakness_60", "operators[0].factor", "40 is greater than the maximum of 5"),
    ("factor: 0.8}", "factor: -0.8}",
     "weakness_20", "operators[0].factor", "less than the minimum of 0"),
    ("amplitude: 0.6}", "amplitude: 1.6}",
     "tremor_60", "operators[0].amplitude", "greater than the maximum"),
    ("frequency_hz: 6.0", "frequency_hz: 25.0",
     "tremor_20", "operators[0].frequency_hz", "maximum of 12"),
    ("tonic_level: 0.15", "tonic_level: 15",
     "spasticity_severe", "operators[0].tonic_level", "15"),
    ("BRD: 0.0, TRIlong", "BRX: 0.0, TRIlong",
     "tremor_20", "operators[0].phase_deg", "'BRX' is not one of"),
    (", factor: 1.2}", "}",
     "coactivation_20", "operators[0].factor", "'factor' is a required property"),
    ("tonic_level: 0.10", "tonic_levl: 0.10",
     "spasticity_moderate", "operators[0]", "'tonic_levl' was unexpected"),
    ("name: tremor_60", "name: tremor_40",
     "tremor_40", "name", "duplicate name"),
    ("name: weakness_20", "name: weakness 20",
     "weakness 20", "name", "does not match"),
    ("edge_width_pct: 5.0", "edge_width_pct: 40.0",
     "tremor_20", "operators[0].edge_width_pct", "at most half"),
    ("windows_pct: [[20.0, 60.0], [60.0, 85.0]]", "windows_pct: [[60.0, 20.0]]",
     "tremor_20", "operators[0].windows_pct", "start < end"),
]  # fmt: skip


@pytest.mark.parametrize(("old", "new", "scenario", "field", "message"), INVALID_EDITS)
def test_invalid_scenarios_name_the_file_scenario_and_field(
    tmp_path: Path, old: str, new: str, scenario: str, field: str, message: str
) -> None:
    text = CONFIG.read_text()
    assert old in text
    bad = tmp_path / "scenarios.yaml"
    bad.write_text(text.replace(old, new, 1))
    with pytest.raises(sc.ScenarioError) as caught:
        sc.load_scenarios(bad)
    lines = str(caught.value).splitlines()
    assert any(
        line.startswith(f"{bad}: scenario '{scenario}', field '{field}': ") and message in line
        for line in lines
    ), str(caught.value)


def test_repeated_yaml_keys_are_an_error_not_silently_dropped(tmp_path: Path) -> None:
    text = CONFIG.read_text()
    bad = tmp_path / "scenarios.yaml"
    bad.write_text(text.replace("  tremor:\n    description", "  weakness:\n    description"))
    with pytest.raises(
        sc.ScenarioError, match=r"scenarios\.yaml: line [0-9]+: duplicate key 'weakness' \(first at line"
    ):
        sc.load_scenarios(bad)


def test_missing_or_empty_file_is_a_scenario_error(tmp_path: Path) -> None:
    with pytest.raises(sc.ScenarioError, match="nope.yaml: cannot read"):
        sc.load_scenarios(tmp_path / "nope.yaml")
    (tmp_path / "empty.yaml").write_text("# nothing\n")
    with pytest.raises(sc.ScenarioError, match="empty.yaml: the scenario file is empty"):
        sc.load_scenarios(tmp_path / "empty.yaml")


def test_muscles_argument_sets_the_allowed_muscles(tmp_path: Path) -> None:
    config = tmp_path / "scenarios.yaml"
    config.write_text(
        "baseline: {name: healthy, level_label: healthy}\n"
        "families:\n  weak:\n    levels:\n"
        "      - name: anc_50\n        level_label: '-50 %'\n"
        "        operators: [{op: scale, muscles: [ANC], factor: 0.5}]\n"
    )
    with pytest.raises(sc.ScenarioError, match=r"scenario 'anc_50', field 'operators\[0\]\.muscles\[0\]'"):
        sc.load_scenarios(config)
    loaded = sc.load_scenarios(config, muscles=(*emgsim.MUSCLES, "ANC"))
    assert loaded.muscles == (*emgsim.MUSCLES, "ANC") and loaded["anc_50"].operators[0].muscles == ("ANC",)


# ---------------------------------------------------------------------------------------------------------
# extensibility by editing the config alone
# ---------------------------------------------------------------------------------------------------------


NEW_LEVEL = """      - name: weakness_80
        level_label: "-80 %"
        operators:
          - {op: scale, muscles: [BIClong, BRA, BRD], factor: 0.2}
"""

NEW_FAMILY = """
  spastic_tremor:
    description: Spastic flexors with a superimposed 5 Hz tremor (not in the paper).
    levels:
      - name: spastic_tremor_mild
        level_label: mild
        operators:
          - {op: spasticity, muscles: [BIClong, BRA, BRD], tonic_level: 0.05, phasic_gain: 1.1,
             modulation_depth: 0.8}
          - {<<: *tremor_common, frequency_hz: 5.0, amplitude: 0.3}
"""


def test_new_level_and_new_family_load_and_apply_without_code_change(
    tmp_path: Path, cycle: pd.DataFrame
) -> None:
    config = tmp_path / "config" / "scenarios.yaml"
    config.parent.mkdir()
    shutil.copy(CONFIG, config)
    text = config.read_text()
    anchor = "          - {op: scale, muscles: [BIClong, BRA, BRD], factor: 0.4}\n"
    assert text.count(anchor) == 1
    config.write_text(text.replace(anchor, anchor + NEW_LEVEL) + NEW_FAMILY)

    loaded = sc.load_scenarios(config)
    assert len(loaded) == 15
    assert loaded.families["weakness"] == (
        "healthy",
        "weakness_20",
        "weakness_40",
        "weakness_60",
        "weakness_80",
    )
    assert loaded.families["spastic_tremor"] == ("healthy", "spastic_tremor_mild")
    assert list(loaded.families)[-1] == "spastic_tremor"

    weak, _ = sc.apply_scenario(cycle, loaded["weakness_80"])
    np.testing.assert_allclose(weak["BRA"], 0.2 * cycle["BRA"], rtol=1e-15)
    combined, meta = sc.apply_scenario(cycle, loaded["spastic_tremor_mild"])
    assert [o["op"] for o in meta["operators"]] == ["spasticity", "tremor"]
    assert meta["operators"][1]["frequency_hz"] == 5.0
    spastic_only = sc.apply_scenario(cycle, loaded["spasticity_mild"])[0]
    added = combined["BIClong"].to_numpy() - spastic_only["BIClong"].to_numpy()
    assert _peak_frequency_hz(added, dt_s=DT_S) == pytest.approx(5.0, abs=0.05)


# ---------------------------------------------------------------------------------------------------------
# input validation, metadata, determinism
# ---------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (lambda c: c.drop(columns="BRD"), r"muscle columns \['BRD'\] are missing"),
        (lambda c: c.drop(columns="phase_pct"), "column 'phase_pct' is missing"),
        (lambda c: c.assign(BIClong=c["BIClong"] * 2.0), r"column 'BIClong' must be normalised to \[0, 1\]"),
        (
            lambda c: c.assign(TRIlong=np.where(c.index == 5, np.nan, c["TRIlong"])),
            "'TRIlong' has non-finite",
        ),
        (lambda c: c.assign(time_s=c["time_s"] ** 1.1), "uniform grid"),
        (lambda c: c.assign(time_s=c["time_s"][::-1].to_numpy()), "increase strictly"),
        (
            lambda c: c.assign(phase_pct=c["phase_pct"] * 1.5),
            r"'phase_pct' must be finite and within \[0, 100\]",
        ),
    ],
)
def test_bad_activations_raise_a_clear_error(
    paper: sc.ScenarioSet, cycle: pd.DataFrame, mutate, message
) -> None:
    with pytest.raises(ValueError, match=message):
        sc.apply_scenario(mutate(cycle), paper["weakness_20"])


def test_metadata_is_json_and_outputs_are_deterministic(paper: sc.ScenarioSet, cycle: pd.DataFrame) -> None:
    for scenario in paper:
        first, meta_first = sc.apply_scenario(cycle, scenario)
        second, meta_second = sc.apply_scenario(cycle.copy(), scenario)
        for column in emgsim.MUSCLES:
            assert first[column].to_numpy().tobytes() == second[column].to_numpy().tobytes()
        pd.testing.assert_frame_equal(first, second, check_exact=True)
        assert json.dumps(meta_first, sort_keys=True) == json.dumps(meta_second, sort_keys=True)
        assert meta_first["scenario"] == scenario.name and meta_first["n_samples"] == len(cycle)
        assert first.index.equals(cycle.index) and list(first.columns) == list(cycle.columns)
        muscles = first[list(emgsim.MUSCLES)].to_numpy()
        assert muscles.min() >= 0.0 and muscles.max() <= 1.0
    _, tremor_meta = sc.apply_scenario(cycle, paper["tremor_20"])
    assert tremor_meta["parameters"][0]["merged_windows_pct"] == [[20.0, 85.0]]


def test_every_missing_field_is_named(tmp_path: Path) -> None:
    config = tmp_path / "scenarios.yaml"
    config.write_text(
        "baseline: {name: healthy, level_label: healthy}\n"
        "families:\n  f:\n    levels:\n"
        "      - {name: a, level_label: a, operators: [{op: spasticity, muscles: [BRA]}]}\n"
    )
    with pytest.raises(sc.ScenarioError) as caught:
        sc.load_scenarios(config)
    fields = [line.split("field '")[1].split("'")[0] for line in str(caught.value).splitlines()]
    assert fields == [f"operators[0].{k}" for k in ("modulation_depth", "phasic_gain", "tonic_level")]


def test_module_docstring_example_runs() -> None:
    import doctest

    result = doctest.testmod(sc, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted >= 5 and result.failed == 0


def test_scenario_on_unrecorded_muscles_only_is_marked_not_applicable(paper: sc.ScenarioSet) -> None:
    """Biceps only recorded: co-activation (triceps) cannot act, so it equals healthy and is marked; weakness
    (on the flexors, one of them recorded) applies."""
    biceps_only = make_cycle()
    absent = ["TRIlong", "BRA", "BRD"]
    for m in absent:
        biceps_only[m] = 0.0
    healthy, _ = sc.apply_scenario(biceps_only, paper.baseline, absent_muscles=absent)
    for name in paper.family("coactivation"):
        if name.is_baseline:
            continue
        excitations, meta = sc.apply_scenario(biceps_only, name, absent_muscles=absent)
        pd.testing.assert_frame_equal(excitations, healthy)  # the non-finding the mark is for
        assert meta["applicable"] is False
        assert "TRIlong" in meta["not_applicable_reason"] and "no EMG" in meta["not_applicable_reason"]
    _, weak = sc.apply_scenario(biceps_only, paper["weakness_40"], absent_muscles=absent)
    assert weak["applicable"] is True and weak["not_applicable_reason"] is None
    _, full = sc.apply_scenario(make_cycle(), paper["coactivation_60"], absent_muscles=[])
    assert full["applicable"] is True
