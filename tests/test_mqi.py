"""MQI: the component formulas reproduce the paper's own Table 4; weights, sensitivity on known cases."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from emgsim.resources import reference_path
from emgsim.study.mqi import (
    COMPONENTS,
    component_scores,
    fit_table4_weights,
    mqi,
    ratio_score,
    resolve_weights,
    stability_scores,
    weight_sensitivity,
)


@pytest.fixture(scope="module")
def table4() -> pd.DataFrame:
    return pd.read_csv(reference_path("table4.csv"), comment="#")


def _table4_as_outcomes(table4: pd.DataFrame) -> pd.DataFrame:
    """Table 4 rows as wide outcomes; each family is its own 'participant' (its healthy row differs)."""
    rows = []
    for family, block in table4.groupby("family", sort=False):
        for _, r in block.iterrows():
            rows.append(
                {
                    "participant_id": family,
                    "family": "baseline" if r["condition"] == "healthy" else family,
                    "scenario": r["condition"],
                    "peak_moment_nm": r["peak_elbow_moment_nm"],
                    "oscillation_index": r["oscillation_index"],
                    "rom_deg": 1.0,  # not published; the kinematic column is not checked here
                }
            )
    return pd.DataFrame(rows)


def test_moment_and_stability_scores_reproduce_table4(table4: pd.DataFrame) -> None:
    scores = component_scores(_table4_as_outcomes(table4))
    merged = scores.merge(
        table4, left_on=["family", "scenario"], right_on=["family", "condition"], suffixes=("", "_paper")
    )
    assert len(merged) == len(table4) == 16
    moment_err = (merged["moment_score"] - merged["moment_score_paper"]).abs()
    stability_err = (merged["stability_score"] - merged["stability_score_paper"]).abs()
    assert moment_err.max() <= 0.01, merged.loc[moment_err.idxmax(), ["family", "scenario"]].tolist()
    assert stability_err.max() <= 0.01, merged.loc[stability_err.idxmax(), ["family", "scenario"]].tolist()
    # the moment score is even reproduced to the table's rounding (2 decimals) in every row
    assert (moment_err <= 0.005 + 1e-9).all()


def test_ratio_score_is_symmetric_and_unclipped() -> None:
    assert ratio_score(60.0, 100.0) == pytest.approx(0.6)
    assert ratio_score(140.0, 100.0) == pytest.approx(0.6)
    assert ratio_score(250.0, 100.0) == pytest.approx(-0.5)  # not clipped to 0
    with pytest.raises(ValueError, match="non-zero"):
        ratio_score(1.0, 0.0)


def test_stability_methods() -> None:
    oi = np.array([0.05, 0.10, 0.08])
    assert stability_scores(oi, baseline_oi=0.05) == pytest.approx([0.5, 0.0, 0.2])
    assert stability_scores(oi, baseline_oi=0.05, method="baseline_ratio") == pytest.approx([1.0, 0.5, 0.625])
    with pytest.raises(ValueError, match="unknown"):
        stability_scores(oi, baseline_oi=0.05, method="nope")


def test_fit_recovers_known_weights_exactly() -> None:
    rng = np.random.default_rng(3)
    s = pd.DataFrame(rng.uniform(0, 1, size=(12, 3)), columns=[f"{c}_score" for c in COMPONENTS])
    w = {"kinematic": 0.5, "moment": 0.3, "stability": 0.2}
    s["mqi"] = mqi(s, weights=w)
    for constrained in (True, False):
        fit = fit_table4_weights(s, constrained=constrained)
        assert fit.weights == pytest.approx(w, abs=1e-12)
        assert fit.max_abs_residual_mqi < 1e-9


def test_table4_weights_and_equal_weighting_contradiction(table4: pd.DataFrame) -> None:
    fit = fit_table4_weights(table4, constrained=True)
    assert sum(fit.weights.values()) == pytest.approx(1.0)
    # the published MQIs are explained by one weight vector to within ~1 MQI point (rounded inputs) ...
    assert fit.max_abs_residual_mqi < 1.0
    assert fit.weights["kinematic"] > fit.weights["moment"] > fit.weights["stability"]
    free = fit_table4_weights(table4, constrained=False)
    assert sum(free.weights.values()) == pytest.approx(1.0, abs=0.01)  # the free fit lands on sum ~1 too
    # ... but not by the equal weights the text states: every published MQI is 4-9 points above them
    equal = mqi(table4, weights=resolve_weights("equal"))
    gap = table4["mqi"] - equal
    assert (gap > 4.0).all() and (gap < 9.0).all()


def test_mqi_validation_and_range() -> None:
    s = pd.DataFrame(
        {"kinematic_score": [1.0, 0.0], "moment_score": [1.0, 0.0], "stability_score": [1.0, 0.0]}
    )
    assert mqi(s, weights=resolve_weights("equal")).tolist() == pytest.approx([100.0, 0.0])
    with pytest.raises(ValueError, match="sum to 1"):
        mqi(s, weights={"kinematic": 0.5, "moment": 0.5, "stability": 0.5})
    with pytest.raises(ValueError, match="exactly"):
        mqi(s, weights={"kinematic": 1.0})
    with pytest.raises(ValueError, match="table4"):
        resolve_weights("table4")


def test_kinematic_score_rom_ratio_and_baseline_repeated_per_family() -> None:
    wide = pd.DataFrame(
        {
            "participant_id": ["P01"] * 4,
            "family": ["baseline", "weakness", "weakness", "tremor"],
            "scenario": ["healthy", "weakness_20", "weakness_40", "tremor_20"],
            "rom_deg": [80.0, 60.0, 40.0, 88.0],
            "peak_moment_nm": [70.0, 42.0, 28.0, 77.0],
            "oscillation_index": [0.01, 0.012, 0.015, 0.04],
        }
    )
    scores = component_scores(wide)
    assert scores[["family", "scenario"]].values.tolist() == [
        ["weakness", "healthy"],
        ["weakness", "weakness_20"],
        ["weakness", "weakness_40"],
        ["tremor", "healthy"],
        ["tremor", "tremor_20"],
    ]
    assert scores["kinematic_score"].tolist() == pytest.approx([1.0, 0.75, 0.5, 1.0, 0.9])
    assert scores["moment_score"].tolist() == pytest.approx([1.0, 0.6, 0.4, 1.0, 0.9])
    assert scores["stability_score"].tolist() == pytest.approx(
        [1 - 0.01 / 0.015, 1 - 0.012 / 0.015, 0, 0.75, 0]
    )


def test_weight_sensitivity_known_cases() -> None:
    scores = pd.DataFrame(
        {
            "participant_id": ["P01"] * 6,
            "family": ["a"] * 3 + ["b"] * 3,
            "scenario": ["h", "x", "y", "h", "u", "v"],
            # family a: strictly dominated ordering h > x > y in every component -> order never changes
            # family b: u best in kinematics, v best in stability -> the order depends on the weights
            "kinematic_score": [1.0, 0.8, 0.5, 1.0, 0.9, 0.2],
            "moment_score": [1.0, 0.7, 0.4, 1.0, 0.5, 0.5],
            "stability_score": [0.9, 0.5, 0.1, 0.3, 0.0, 1.0],
        }
    )
    out = weight_sensitivity(scores, n_samples=4000, seed=11)
    a, b = out[out["family"] == "a"], out[out["family"] == "b"]
    assert (a["p_family_order_reference"] == 1.0).all() and (a["kendall_tau_mean"] == 1.0).all()
    assert a["rank_reference"].tolist() == [1, 2, 3]
    assert 0.0 < b["p_family_order_reference"].iloc[0] < 1.0
    # the MQI is linear in the weights and E[w] = 1/3 each: the mean MQI equals the equal-weight MQI
    assert out["mqi_mean"].to_numpy() == pytest.approx(out["mqi_reference"].to_numpy(), abs=1.0)
    again = weight_sensitivity(scores, n_samples=4000, seed=11)
    pd.testing.assert_frame_equal(out, again)
    # a very concentrated Dirichlet keeps the weights near equal -> the reference order is kept
    tight = weight_sensitivity(scores, n_samples=500, seed=1, concentration=1e5)
    assert (tight["p_family_order_reference"] == 1.0).all()


def test_ranking_stability_summary(table4: pd.DataFrame) -> None:
    from emgsim.study.mqi import ranking_stability

    scores = table4.rename(columns={"condition": "scenario"}).assign(participant_id="paper")
    summary = ranking_stability(weight_sensitivity(scores, n_samples=1000, seed=5)).set_index("family")
    # weakness: every component decreases with severity, so no weighting can reorder the family
    assert summary.loc["weakness", "p_family_order_reference"] == 1.0
    assert summary.loc["weakness", "reference_order"] == "healthy > weakness_20 > weakness_40 > weakness_60"
    # co-activation: stability rises with level while kinematic/moment fall, so some weightings reorder it
    assert summary.loc["coactivation", "p_family_order_reference"] < 1.0


def test_not_applicable_scenario_is_left_out_and_marked() -> None:
    """A scenario that does not apply (operator on unrecorded muscles) is scored NaN with its reason and does
    not enter its family's stability normalisation: the other rows equal a table that never had it."""
    from emgsim.study.mqi import drop_scenarios, with_not_applicable

    def row(participant, family, scenario, oi):
        return {
            "participant_id": participant,
            "family": family,
            "scenario": scenario,
            "peak_moment_nm": 10.0,
            "oscillation_index": oi,
            "rom_deg": 80.0,
        }

    full = pd.DataFrame(
        [row(p, "baseline", "healthy", 0.1) for p in ("A", "B")]
        + [row("A", "coact", "c1", 0.2), row("A", "coact", "c2", 0.9)]
        + [row("B", "coact", "c1", 0.3), row("B", "coact", "c2", 0.5)]
    )
    reason = "operator 1 (scale) acts only on TRIlong, which has no EMG (not recorded)"
    excluded = {("A", "c2"): reason}
    scores = component_scores(drop_scenarios(full, excluded))
    expected = component_scores(full[~((full["participant_id"] == "A") & (full["scenario"] == "c2"))])
    pd.testing.assert_frame_equal(scores, expected)
    # A's c1 is normalised by its own family maximum without c2 (0.2), not 0.9
    a_c1 = scores[(scores["participant_id"] == "A") & (scores["scenario"] == "c1")]
    assert float(a_c1["stability_score"].iloc[0]) == pytest.approx(0.0)
    marked = with_not_applicable(scores, excluded, families={"c2": "coact"})
    assert len(marked) == len(scores) + 1
    na = marked[~marked["applicable"]]
    assert na[["participant_id", "scenario"]].values.tolist() == [["A", "c2"]]
    assert na["not_applicable_reason"].iloc[0] == reason
    assert na[["kinematic_score", "moment_score", "stability_score"]].isna().all(axis=None)
    # it sits with its participant and family, after the applicable rows
    a_rows = marked[marked["participant_id"] == "A"]["scenario"].tolist()
    assert a_rows == ["healthy", "c1", "c2"]
    assert (marked.loc[marked["applicable"], "not_applicable_reason"] == "").all()
