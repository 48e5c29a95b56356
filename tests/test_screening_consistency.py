"""The dynamic-consistency screening criterion ``moment_corr`` (emgsim.study.screening, rule ``screening``).

(a) Negative control: a participant of the project's synthetic generator (emgsim.synth.cohort, which made the
    committed data/raw/ and draws the EMG drive and the angle independently), preprocessed and screened as the
    workflow does, fails the criterion. (b) Dynamically consistent data pass: the study's engine
    (emgsim.biomech.simulate) driven by known excitations, its angle taken as the recorded one and the
    excitations, max-normalised per muscle as preprocessing does, as the envelopes. (c) A participant without
    an angle gets ``not_applicable`` with a note, neither a pass nor a failure.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from emgsim.biomech.model import load_model
from emgsim.biomech.simulate import SimulationOptions, simulate
from emgsim.config import config_block
from emgsim.errors import ConfigError
from emgsim.study import screening as sc
from emgsim.study.consistency import NO_ANGLE_NOTE, cycle_correlations
from emgsim.synth.cohort import write_cohort

OUTPUTS = {
    "table": "screening.tsv",
    "summary": "summary.tsv",
    "representative": "representative.txt",
    "selection": "selection.md",
    "heatmap": "heatmap.png",
    "selected_cycles": "selected_cycles.tsv",
}


@pytest.fixture(scope="module")
def model(repo):
    return load_model(repo / "config" / "model.yaml")


@pytest.fixture(scope="module")
def config(repo, study_config) -> dict:
    """The study config with an absolute model path; flagged data allowed, since the generated participant
    fails this criterion and the tests are about the criterion, not about the choice of representative."""
    screening = {**study_config["screening"], "allow_flagged": True}
    return {**study_config, "model": str(repo / study_config["model"]), "screening": screening}


@pytest.fixture(scope="module")
def threshold(study_config) -> float:
    return float(config_block(study_config, "screening")["consistency"]["min_moment_correlation"])


@pytest.fixture(scope="module")
def preprocessed(repo, synth_config, study_config, tmp_path_factory) -> dict[str, dict[str, Path]]:
    """One generated participant (one trial, 3 cycles) preprocessed twice: ``S01`` with its goniometer,
    ``S02`` from the same files without it (segmented from the EMG, as a participant without an angle)."""
    from emgsim.pipeline.preprocess import participants_table, preprocess_step

    where = tmp_path_factory.mktemp("consistency")
    tiny = dict(synth_config)
    tiny["participants"] = [{"id": "S01", "sex": "F", "age_years": 22, "n_trials": 1, "format": "csv"}]
    tiny["cycles_per_trial"] = [3, 3]
    raw = where / "data" / "raw"
    raw.mkdir(parents=True)
    write_cohort(tiny, raw, repo_root=where)
    row = participants_table(raw / "participants.tsv", root=where).loc["S01"].to_dict()
    rows = {
        "S01": {**row, "participant_id": "S01"},
        "S02": {**row, "participant_id": "S02", "angle_channel": "", "segmentation": "emg"},
    }
    out = {}
    for pid, r in rows.items():
        paths = {
            k: where / pid / name
            for k, name in [
                ("activations", "activations.parquet"),
                ("cycles", "cycles.tsv"),
                ("report", "report.json"),
                ("metrics", "screening_metrics.tsv"),
            ]
        }
        preprocess_step(row=r, config=study_config, root=where, qc=where / pid / "qc.png", **paths)
        out[pid] = paths
    return out


@pytest.fixture(scope="module")
def screened(config, preprocessed, tmp_path_factory) -> dict[str, Path]:
    """The ``screening`` rule's step on both participants (no baseline simulations: fd not evaluated)."""
    from emgsim.pipeline.screening import screening_step

    where = tmp_path_factory.mktemp("screened")
    paths = {k: where / v for k, v in OUTPUTS.items()}
    screening_step(config=config, preprocessed=preprocessed, dynamic_consistency=True, **paths)
    return paths


def _table(path: Path) -> pd.DataFrame:
    return pd.read_csv(path, sep="\t", keep_default_na=False, na_values={"value": [""], "margin": [""]})


def _row(table: pd.DataFrame, pid: str) -> pd.Series:
    rows = table[(table["participant_id"] == pid) & (table["criterion"] == "moment_corr")]
    assert len(rows) == 1, rows
    return rows.iloc[0]


# ----------------------------------------------------------------------------------------------------------
# (a) negative control: the independent-draw generator's data fail
# ----------------------------------------------------------------------------------------------------------
def test_independent_draw_participant_fails(screened, threshold) -> None:
    table = _table(screened["table"])
    row = _row(table, "S01")
    assert row["family"] == "dynamic_consistency" and row["trial"] == sc.ALL_TRIALS
    assert row["status"] == "fail" and row["direction"] == "min" and row["threshold"] == threshold
    assert row["value"] < threshold - 0.3  # not a knife edge: measured 0.006 here, -0.21..-0.05 on data/raw
    assert row["margin"] < 0 and "of 3 cycles" in row["note"]
    summary = pd.read_csv(screened["summary"], sep="\t", keep_default_na=False).set_index("participant_id")
    assert "moment_corr (1)" in summary.loc["S01", "failed_criteria"]
    assert summary.loc["S01", "passed"] in (False, "False")
    text = screened["selection"].read_text()
    assert "## Dynamic consistency" in text and "| S01 |" in text.split("## Dynamic consistency")[1]


def test_the_criterion_does_not_move_the_cycle_selection(config, preprocessed, screened) -> None:
    """Rule select_cycle runs without it (not evaluated there) and picks the same cycles."""
    from emgsim.pipeline.screening import screening_step

    cycles = screened["selected_cycles"].with_name("select_cycles.tsv")
    screening_step(config=config, preprocessed=preprocessed, selected_cycles=cycles)
    assert cycles.read_bytes() == screened["selected_cycles"].read_bytes()


# ----------------------------------------------------------------------------------------------------------
# (b) dynamically consistent data pass
# ----------------------------------------------------------------------------------------------------------
def _bump(t: np.ndarray, centre: float, width: float) -> np.ndarray:
    return np.exp(-0.5 * ((t - centre) / width) ** 2)


@pytest.fixture(scope="module")
def consistent_activations(model) -> pd.DataFrame:
    """Three cycles simulated from known excitations (a flexor burst, then a triceps braking burst, small
    enough for the paper mapping's strong muscles); the simulated angle is the recorded one and the
    excitations, max-normalised per muscle over the data set, are the envelopes."""
    dt = 0.005
    options = SimulationOptions.from_model(model, rtol=1e-6, atol=1e-6, label="consistent data")
    parts = []
    for cycle, (duration_s, flexor_peak, triceps_peak) in enumerate(
        [(2.4, 0.045, 0.02), (2.6, 0.05, 0.015), (2.8, 0.04, 0.015)], start=1
    ):
        t = np.arange(int(round(duration_s / dt)) + 1) * dt
        flexor = 0.005 + flexor_peak * _bump(t, 0.3 * duration_s, 0.12 * duration_s)
        excitation = {
            "BIClong": flexor,
            "BRA": 0.9 * flexor,
            "BRD": 0.8 * np.interp(t - 0.01, t, flexor),
            "TRIlong": 0.01 + triceps_peak * _bump(t, 0.55 * duration_s, 0.1 * duration_s),
        }
        sim = simulate(model, time_s=t, excitation=excitation, initial_angle_deg=12.0, options=options)
        angle = sim["angle_deg"].to_numpy()
        assert angle.min() >= model.range_deg[0] and np.ptp(angle) > 40.0  # a real flexion-extension
        parts.append(
            pd.DataFrame(
                {"trial": "trial01", "cycle": cycle, "time_s": t, "phase_pct": 100.0 * t / t[-1]}
                | excitation
                | {"angle_deg": angle}
            )
        )
    activations = pd.concat(parts, ignore_index=True)
    for m in model.muscles:
        activations[m] = activations[m] / activations[m].max()
    return activations


def test_consistent_data_pass(model, study_config, consistent_activations, threshold) -> None:
    correlations = cycle_correlations(model, consistent_activations, label="consistent")
    assert list(correlations.columns) == list(sc.MOMENT_CORRELATION_COLUMNS) and len(correlations) == 3
    assert (correlations["moment_corr"] > 0.9).all()  # measured 0.92-0.96
    spec = sc.spec_from_config(config_block(study_config, "screening"), joint_range_deg=model.range_deg)
    empty = pd.DataFrame(columns=list(sc.METRIC_COLUMNS))
    table = sc.screen_metrics(empty, participant_id="C01", spec=spec, moment_correlations=correlations)
    row = _row(table, "C01")
    assert row["status"] == "pass" and row["value"] == pytest.approx(correlations["moment_corr"].median())
    assert row["margin"] == pytest.approx((row["value"] - threshold) / (1.0 - threshold))
    assert "0 below" in row["note"]


# ----------------------------------------------------------------------------------------------------------
# (c) no angle: not applicable, with its note
# ----------------------------------------------------------------------------------------------------------
def test_participant_without_angle_is_not_applicable(screened) -> None:
    table = _table(screened["table"])
    row = _row(table, "S02")
    assert row["status"] == "not_applicable" and math.isnan(row["value"]) and row["note"] == NO_ANGLE_NOTE
    angle = table[(table["participant_id"] == "S02") & (table["criterion"] == "angle_corr_min")]
    assert set(angle["status"]) == {"not_applicable"}  # as the other angle criterion
    summary = pd.read_csv(screened["summary"], sep="\t", keep_default_na=False).set_index("participant_id")
    assert "moment_corr" not in summary.loc["S02", "failed_criteria"]  # not a failure ...
    assert "moment_corr" not in summary.loc["S02", "not_evaluated"]  # ... and not "not yet evaluated"
    section = screened["selection"].read_text().split("## Dynamic consistency")[1]
    assert f"| S02 | n/a | not_applicable | {NO_ANGLE_NOTE} |" in section


def test_heatmap_cells(screened) -> None:
    from emgsim.report.figures import plt
    from emgsim.report.screening import heatmap_figure

    fig = heatmap_figure(_table(screened["table"]))
    ax = fig.axes[0]
    column = [t.get_text() for t in ax.get_xticklabels()].index("moment_corr")
    cells = {(round(t.get_position()[1]), round(t.get_position()[0])): t.get_text() for t in ax.texts}
    assert cells[(0, column)].startswith("FAIL") and cells[(1, column)] == "n/a"  # rows S01, S02
    plt.close(fig)


def test_not_evaluated_without_correlations_and_threshold_bounds(study_config) -> None:
    cv = sc.check_dynamic_consistency(None, min_moment_correlation=0.5)
    assert cv.status == "not_evaluated" and math.isnan(cv.value)
    constant = pd.DataFrame({"trial": "t", "cycle": [1], "moment_corr": [math.nan]})
    assert sc.check_dynamic_consistency(constant, min_moment_correlation=0.5).status == "fail"
    block = config_block({"screening": {"consistency": {"min_moment_correlation": 0.7}}}, "screening")
    assert sc.spec_from_config(block, joint_range_deg=(0.0, 130.0)).min_moment_correlation == 0.7
    with pytest.raises(ConfigError, match="min_moment_correlation"):
        config_block({"screening": {"consistency": {"min_moment_correlation": 1.5}}}, "screening")
    bad = {**block, "consistency": {"min_moment_correlation": -1.5}}
    with pytest.raises(ConfigError, match="min_moment_correlation"):
        sc.spec_from_config(bad, joint_range_deg=(0.0, 130.0))
