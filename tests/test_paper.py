"""Paper tables, audit of Table 4 and the claims engine, against the paper's own numbers and known cases."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from emgsim import reference
from emgsim.biomech.model import ElbowModel, load_model
from emgsim.report import audit as paper_audit
from emgsim.report import claims as paper_claims
from emgsim.report import render
from emgsim.report import tables as paper_tables
from emgsim.resources import reference_path
from emgsim.study.mqi import fit_table4_weights

ROOT = Path(__file__).resolve().parents[1]
SHARED_PAPER = ROOT.parent / "shared" / "paper"
needs_shared = pytest.mark.skipif(
    not SHARED_PAPER.is_dir(), reason="shared/paper (the paper capture) not present"
)


@pytest.fixture(scope="module")
def t3() -> pd.DataFrame:
    return reference.load_table3()


@pytest.fixture(scope="module")
def t4() -> pd.DataFrame:
    return reference.load_table4()


# ---- reference data ---------------------------------------------------------------------------------------


@needs_shared
def test_reference_tables_equal_the_shared_copies(t3: pd.DataFrame, t4: pd.DataFrame) -> None:
    for ours, name in ((t3, "table3.csv"), (t4, "table4.csv")):
        original = pd.read_csv(SHARED_PAPER / name)
        pd.testing.assert_frame_equal(ours, original, check_dtype=False)
    assert reference_path("table4.csv").read_text(encoding="utf-8").startswith("# Table 4")


@needs_shared
def test_table4_matches_the_paper_text_capture(t4: pd.DataFrame) -> None:
    # each printed row of Table 4 in the capture ends with "<mqi><kin><mom><stab><peak><oi>" run together
    text = (SHARED_PAPER / "cicenas2026_medicina.txt").read_text(encoding="utf-8")
    for r in t4.itertuples():
        cells = (
            f"{r.mqi:.2f}{r.kinematic_score:.2f}{r.moment_score:.2f}{r.stability_score:.3f}"
            f"{r.peak_elbow_moment_nm:.2f}{r.oscillation_index:.3f}"
        )
        assert cells in text, (r.family, r.condition)


@needs_shared
def test_literature_tables_are_verbatim_from_the_capture() -> None:
    data = reference.load_literature_tables()
    lines = (SHARED_PAPER / "cicenas2026_medicina.txt").read_text(encoding="utf-8").splitlines()
    for key, table in data["tables"].items():
        assert "".join(table["columns"]) in lines, key
        for row in table["rows"]:
            assert "".join(row) in lines, row[0]  # the capture runs the cells together
    frames = reference.literature_table_frames(data)
    assert frames["table1"].shape == (4, 5) and frames["table2"].shape == (4, 2)


def test_literature_citations_resolve() -> None:
    import re

    data = reference.load_literature_tables()
    cited = set()
    for table in data["tables"].values():
        for row in table["rows"]:
            for group in re.findall(r"\[([\d,]+)\]", " ".join(row)):
                cited |= {int(x) for x in group.split(",")}
    assert cited and cited <= set(data["references"])


def test_reference_reader_rejects_bad_files(tmp_path: Path) -> None:
    bad = tmp_path / "t3.csv"
    bad.write_text("# c\ncondition,peak_flexion_deg\nhealthy,1\n", encoding="utf-8")
    with pytest.raises(reference.ReferenceDataError, match="t3.csv.*columns"):
        reference.load_table3(bad)
    bad.write_text("condition,peak_flexion_deg,time_to_peak_s\nhealthy,abc,1\n", encoding="utf-8")
    with pytest.raises(reference.ReferenceDataError, match="peak_flexion_deg.*numeric"):
        reference.load_table3(bad)
    with pytest.raises(reference.ReferenceDataError, match="not found"):
        reference.load_table4(tmp_path / "missing.csv")


# ---- rendering --------------------------------------------------------------------------------------------


def test_render_table_formats() -> None:
    df = pd.DataFrame({"name": ["a_b", "c&d"], "x": [1.23456, np.nan], "n": [3, 4], "ok": [True, False]})
    csv_text = render.render_table(df, "csv", decimals={"x": 2})
    assert csv_text == "name,x,n,ok\na_b,1.23,3,yes\nc&d,,4,no\n"
    back = pd.read_csv(io.StringIO(csv_text))
    assert back["x"].iloc[0] == pytest.approx(1.23)
    md = render.render_table(df, "md", decimals=1, na_rep="NA", caption="T")
    assert md.splitlines()[2:4] == ["| name | x | n | ok |", "|---|---:|---:|---|"]
    assert "| c&d | NA | 4 | no |" in md
    tex = render.render_table(df, "tex", decimals=3)
    assert r"\begin{tabular}{lrrl}" in tex and r"a\_b & 1.235 & 3 & yes \\" in tex and r"c\&d" in tex
    assert render.render_table(df, "tex") == render.render_table(df.copy(), "tex")  # deterministic
    assert render.render_table(pd.DataFrame({"v": [-0.0001]}), "csv", decimals=2) == "v\n0.00\n"
    with pytest.raises(ValueError, match="fmt"):
        render.render_table(df, "html")


# ---- audit ------------------------------------------------------------------------------------------------


def test_audit_agrees_with_rounding_where_expected(t4: pd.DataFrame) -> None:
    audit = paper_audit.audit_table4(t4)
    by = {q: g for q, g in audit.groupby("quantity")}
    assert by["moment_score"]["consistent"].all()
    assert by["moment_score"]["difference"].abs().max() <= 0.005
    assert by["stability_score"]["consistent"].all()
    assert by["stability_score"]["difference"].abs().max() <= 0.01
    # equal weighting (the text) is contradicted by every published MQI
    assert not by["mqi_equal_weights"]["consistent"].any()
    assert (by["mqi_equal_weights"]["difference"] > 4.0).all()
    fit = fit_table4_weights(t4)
    assert by["mqi_table4_weights"]["difference"].abs().max() == pytest.approx(fit.max_abs_residual_mqi)


def test_stability_interval_detects_an_inconsistent_value(t4: pd.DataFrame) -> None:
    broken = t4.copy()
    broken.loc[(broken["family"] == "tremor") & (broken["condition"] == "healthy"), "stability_score"] = 0.30
    audit = paper_audit.audit_table4(broken)
    row = audit[(audit["family"] == "tremor") & (audit["condition"] == "healthy")]
    assert not row[row["quantity"] == "stability_score"]["consistent"].item()


def test_kinematic_column_not_reproducible_from_table3(t3: pd.DataFrame, t4: pd.DataFrame) -> None:
    cand = paper_audit.kinematic_candidates(t3, t4)
    per_row = cand[cand["condition"] != "rmse"]
    # no candidate reproduces all three published weakness scores within rounding (+-0.005)
    worst = per_row.groupby("candidate")["difference"].apply(lambda d: d.abs().max())
    assert (worst > 0.005).all()
    # the simple peak-flexion ratio is 64.83 / 85.18 at -20 %
    pf = per_row[(per_row["candidate"] == "peak_flexion_ratio") & (per_row["condition"] == "weakness_20")]
    assert pf["recomputed"].item() == pytest.approx(64.83 / 85.18)


def test_audit_markdown_reports_the_findings(t3: pd.DataFrame, t4: pd.DataFrame) -> None:
    text = paper_audit.audit_markdown(t4, t3)
    assert "16 of 16 rows are consistent" in text
    assert "(0 of 16 rows consistent)" in text
    assert "| §3.2 | peak moment, +40 % (N m) | 104.90 | 105.02 | 0.12 | no |" in text
    assert "no single cycle duration satisfies both" in text
    assert "the largest is the kinematic component" in text  # contradicts §3.5.4
    assert text == paper_audit.audit_markdown(t4, t3)


@pytest.fixture(scope="module")
def elbow() -> ElbowModel:
    return load_model(ROOT / "config" / "model.yaml")


def test_peak_flexion_gravity_moment_is_m_g_l_sin_q(
    t3: pd.DataFrame, t4: pd.DataFrame, elbow: ElbowModel
) -> None:
    """Independent expectation from the model's parameters: the forearm + hand (mass m, COM at distance l
    from the elbow along the forearm, hanging along gravity at 0 deg) held at angle q needs m g l sin q. The
    elbow axis is tilted 3.5 deg from the horizontal ground z axis, so the exact value is ~0.2 % smaller."""
    check = paper_audit.peak_flexion_moment_check(t3, t4, elbow, gravity_bound_factor=2.0)
    m = elbow.forearm.mass_kg
    l_com = float(np.linalg.norm(elbow.forearm.com_m))
    g = float(np.linalg.norm(elbow.gravity_m_s2))
    q = np.deg2rad(t3.set_index("condition").loc["healthy", "peak_flexion_deg"])
    assert check.gravity_moment_nm == pytest.approx(m * g * l_com * np.sin(q), rel=2e-3)
    assert check.max_gravity_moment_nm == pytest.approx(m * g * l_com, rel=2e-3)
    # unloaded forearm + hand of the Arm26 model near 85 deg: ~2.7 N m
    assert 2.6 < check.gravity_moment_nm < 2.8
    # the implied acceleration and angle change follow from the model's inertia and the published times
    moment = t4.set_index(["family", "condition"]).loc[("weakness", "healthy"), "peak_elbow_moment_nm"]
    qdd = (moment - check.gravity_moment_nm) / check.inertia_kgm2
    assert check.implied_acceleration_rad_s2 == pytest.approx(qdd, rel=1e-12)
    dt = paper_audit.PAPER_TIME_TO_PEAK_MOMENT_S - t3.set_index("condition").loc["healthy", "time_to_peak_s"]
    assert check.dt_s == pytest.approx(dt, abs=1e-12)
    assert check.angle_change_deg == pytest.approx(np.rad2deg(0.5 * qdd * dt**2), rel=1e-12)


def test_peak_flexion_check_flags_the_papers_numbers(
    t3: pd.DataFrame, t4: pd.DataFrame, elbow: ElbowModel
) -> None:
    check = paper_audit.peak_flexion_moment_check(t3, t4, elbow, gravity_bound_factor=2.0)
    assert check.peak_moment_nm == 74.41 and check.peak_flexion_deg == 85.18  # Tables 4 and 3, as printed
    assert not check.consistent
    assert check.ratio_to_gravity > 20
    assert check.implied_acceleration_rad_s2 > 900  # rad/s^2
    assert 10 < check.angle_change_deg < 15  # deg over the 0.021 s between the two peaks
    text = paper_audit.audit_markdown(t4, t3, sensitivity_samples=50, peak_flexion=check)
    assert "## Peak net moment at peak flexion (rigid-body bound)" in text
    assert "**Verdict: inconsistent.**" in text
    assert "| peak flexion, healthy (deg) | 85.1800 | Table 3, Healthy, 'Peak Flexion, °' |" in text
    # a tolerance ten times looser still flags it
    assert not paper_audit.peak_flexion_moment_check(t3, t4, elbow, gravity_bound_factor=20.0).consistent
    with pytest.raises(ValueError, match="gravity_bound_factor"):
        paper_audit.peak_flexion_moment_check(t3, t4, elbow, gravity_bound_factor=0.5)


def test_peak_flexion_check_passes_a_moment_below_the_gravity_bound(
    t4: pd.DataFrame, elbow: ElbowModel
) -> None:
    """A made-up Table 3 (peak 60 deg at 1.0 s) and a healthy moment of 2.0 N m, below m g l sin 60 deg."""
    made_up3 = pd.DataFrame({"condition": ["healthy"], "peak_flexion_deg": [60.0], "time_to_peak_s": [1.0]})
    made_up4 = t4.copy()
    made_up4.loc[made_up4["condition"] == "healthy", "peak_elbow_moment_nm"] = 2.0
    check = paper_audit.peak_flexion_moment_check(made_up3, made_up4, elbow, gravity_bound_factor=2.0)
    assert check.gravity_moment_nm > 2.0 and check.consistent
    assert check.implied_acceleration_rad_s2 < 0  # the forearm would be turning back: a peak
    text = "\n".join(paper_audit._peak_flexion_moment_lines(check))
    assert "**Verdict: consistent.**" in text and "minimum of flexion" not in text
    # between the gravity moment and the tolerated bound: consistent only within the tolerance
    made_up4.loc[made_up4["condition"] == "healthy", "peak_elbow_moment_nm"] = 1.5 * check.gravity_moment_nm
    assert paper_audit.peak_flexion_moment_check(
        made_up3, made_up4, elbow, gravity_bound_factor=2.0
    ).consistent
    assert not paper_audit.peak_flexion_moment_check(
        made_up3, made_up4, elbow, gravity_bound_factor=1.0
    ).consistent


def test_paper_audit_step_uses_the_model_and_the_audit_config(tmp_path: Path, study_config: dict) -> None:
    from emgsim.config import config_block, validate_config
    from emgsim.pipeline.paper import paper_audit_step

    assert config_block({}, "audit")["gravity_bound_factor"] == 2.0  # schema default
    config = validate_config(study_config, source="config/config.yaml")
    config["mqi"]["sensitivity"]["n_samples"] = 50
    out = tmp_path / "audit.md"
    paper_audit_step(config=config, model_file=ROOT / "config" / "model.yaml", out=out)
    text = out.read_text(encoding="utf-8")
    factor = config["audit"]["gravity_bound_factor"]
    assert f"beyond the tolerated {factor:g} ×" in text and "**Verdict: inconsistent.**" in text


# ---- claims -----------------------------------------------------------------------------------------------


def _paper_like_results(t3: pd.DataFrame, t4: pd.DataFrame) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Outcomes and scores of a fictitious participant built from the paper's own published numbers."""
    t3i = t3.set_index("condition")
    scores = t4.rename(columns={"condition": "scenario", "peak_elbow_moment_nm": "peak_moment_nm"})
    scores = scores.assign(participant_id="X")
    rows = []
    for _, r in t4.drop_duplicates("condition").iterrows():
        c = r["condition"]
        rows.append(
            {
                "participant_id": "X",
                "scenario": c,
                "peak_moment_nm": r["peak_elbow_moment_nm"],
                "oscillation_index": r["oscillation_index"],
                "peak_flexion_deg": t3i.loc[c, "peak_flexion_deg"] if c in t3i.index else np.nan,
                "time_to_peak_flexion_s": t3i.loc[c, "time_to_peak_s"] if c in t3i.index else np.nan,
            }
        )
    return pd.DataFrame(rows), scores


def test_claims_on_the_papers_own_numbers(t3: pd.DataFrame, t4: pd.DataFrame) -> None:
    outcomes, scores = _paper_like_results(t3, t4)
    claims = paper_claims.compare_claims(outcomes, scores, participant_id="X").set_index("claim_id")
    assert list(claims.index) == [c.claim_id for c in paper_claims.load_claims()]
    assert len(claims) == 44 and claims.index.is_unique
    for cid in (
        "W1",
        "W2",
        "W3",
        "W7",
        "C2",
        "C3",
        "S5",
        "S6",
        "T3",
        "M1",
        "M2",
        "M3",
        "M4",
        "M5",
        "M6",
        "M7",
        "M8",
        "M10",
    ):
        assert claims.loc[cid, "reproduced"] == "yes", (cid, claims.loc[cid, "our_value"])
    # W6: 44.43 / 74.41 is a 40.3 % reduction
    assert claims.loc["W6", "reproduced"] == "yes" and "40.3 %" in claims.loc["W6", "our_value"]
    # the paper's own Table 4 contradicts its claim that the tremor MQI drop is driven by stability
    assert claims.loc["M9", "reproduced"] == "no"
    # measures the paper does not publish cannot be evaluated
    assert claims.loc["C1", "reproduced"] == "not evaluated" and "rom_deg" in claims.loc["C1", "our_value"]
    # spasticity peak flexion is not published (NaN): not evaluated, never "no"
    assert claims.loc["S1", "reproduced"] == "not evaluated" and "not finite" in claims.loc["S1", "our_value"]
    assert set(claims["reproduced"]) == {"yes", "no", "not evaluated"}


def test_claims_detect_a_reversed_trend_and_use_scenario_map(t3: pd.DataFrame, t4: pd.DataFrame) -> None:
    outcomes, scores = _paper_like_results(t3, t4)
    flipped = outcomes.copy()
    weak = flipped["scenario"].str.startswith("weakness")
    flipped.loc[weak, "peak_flexion_deg"] = [90.0, 95.0, 99.0]  # increasing with weakness
    renamed = flipped.assign(scenario=flipped["scenario"].replace({"weakness_60": "W60"}))
    claims = paper_claims.compare_claims(
        renamed, scores, participant_id="X", scenario_map={"weakness_60": "W60"}
    ).set_index("claim_id")
    assert claims.loc["W1", "reproduced"] == "no"
    assert claims.loc["W2", "reproduced"] == "no"
    md = paper_claims.comparison_markdown(claims.reset_index(), participant_id="X")
    assert md.startswith("# The paper's claims") and "| W1 |" in md


def test_table_comparisons_and_cohort_summary(t3: pd.DataFrame, t4: pd.DataFrame) -> None:
    outcomes, scores = _paper_like_results(t3, t4)
    c3 = paper_tables.table3_comparison(outcomes, t3, participant_id="X")
    assert np.allclose(c3["peak_flexion_deg"], c3["peak_flexion_deg_paper"])
    c4 = paper_tables.table4_comparison(scores, t4, participant_id="X")
    assert np.allclose(c4["mqi"], c4["mqi_paper"]) and len(c4) == 16
    df = pd.DataFrame({"scenario": ["a", "a", "b"], "v": [1.0, 3.0, 5.0]})
    s = paper_tables.cohort_summary(df, group_columns=["scenario"], value_columns=["v"])
    assert s["n"].tolist() == [2, 1]
    assert s["v"].tolist() == ["2.00 ± 1.41", "5.00"]


def _analytic_sim(
    rom_deg: float,
    moment_nm: float,
    tremor_nm: float = 0.0,
    tremor_hz: float = 6.0,
    flexor_scale: float = 1.0,
    extensor_scale: float = 1.0,
) -> pd.DataFrame:
    """One analytic cycle: angle = ROM sin^2(pi t/T), moment = M sin(2 pi t/T) + tremor in 20-85 %.

    Excitations: flexors ``0.5 * flexor_scale * sin^2``, the extensor ``0.2 * extensor_scale``; BRD absent.
    """
    t = np.arange(0.0, 2.5 + 1e-9, 0.004)
    phase = 100.0 * t / t[-1]
    on = (phase >= 20.0) & (phase < 85.0)
    shape = np.sin(np.pi * t / t[-1]) ** 2
    moment = moment_nm * np.sin(2.0 * np.pi * t / t[-1]) + np.where(
        on, tremor_nm * np.sin(2 * np.pi * tremor_hz * t), 0
    )
    return pd.DataFrame(
        {
            "time_s": t,
            "angle_deg": rom_deg * shape,
            "net_moment_nm": moment,
            "BIClong_excitation": 0.5 * flexor_scale * shape,
            "BRA_excitation": 0.4 * flexor_scale * shape,
            "BRD_excitation": 0.0,
            "TRIlong_excitation": 0.2 * extensor_scale + 0.0 * t,
        }
    )


def test_pipeline_glue_from_simulation_tables_to_claims() -> None:
    from emgsim.study.mqi import component_scores, mqi, resolve_weights
    from emgsim.study.outcomes import OutcomeParams, ScenarioRun, outcomes_table

    windows = ((20.0, 60.0), (60.0, 85.0))
    # scenario: (family, ROM deg, peak moment N m, tremor amplitude N m, flexor scale, extensor scale)
    spec = {
        "healthy": ("baseline", 80.0, 70.0, 0.0, 1.0, 1.0),
        "weakness_20": ("weakness", 62.0, 42.0, 0.0, 0.8, 1.0),
        "weakness_40": ("weakness", 50.0, 28.0, 0.0, 0.6, 1.0),
        "weakness_60": ("weakness", 40.0, 16.0, 0.0, 0.4, 1.0),
        "coactivation_1": ("coactivation", 82.0, 66.0, 0.0, 1.0, 1.2),
        "coactivation_2": ("coactivation", 84.0, 100.0, 0.0, 1.0, 1.4),
        "coactivation_3": ("coactivation", 86.0, 115.0, 0.0, 1.0, 1.5),  # +50 %, not the +60 % claimed
        "tremor_20": ("tremor", 80.5, 70.5, 2.0, 1.0, 1.0),
        "tremor_40": ("tremor", 81.0, 72.0, 4.0, 1.0, 1.0),
        "tremor_60": ("tremor", 82.0, 75.0, 6.0, 1.0, 1.0),
    }
    runs = [
        ScenarioRun(
            "P01",
            s,
            fam,
            _analytic_sim(rom, mom, trem, flexor_scale=fs, extensor_scale=es),
            tremor_windows_pct=windows if trem else None,
            tremor_frequency_hz=6.0 if trem else None,
        )
        for s, (fam, rom, mom, trem, fs, es) in spec.items()
    ]
    tidy = outcomes_table(runs, params=OutcomeParams.from_mapping({}))
    scores = component_scores(tidy)
    scores["mqi"] = mqi(scores, weights=resolve_weights("equal"))
    weak = scores[scores["family"] == "weakness"].set_index("scenario")
    assert weak.loc["weakness_40", "kinematic_score"] == pytest.approx(50.0 / 80.0)
    assert weak.loc["weakness_40", "moment_score"] == pytest.approx(28.0 / 70.0, abs=1e-3)
    claims = paper_claims.compare_claims(tidy, scores, participant_id="P01").set_index("claim_id")
    verdict = claims["reproduced"].to_dict()
    assert verdict["A1"] == "yes"  # flexors scaled 0.8/0.6/0.4, same timing (BRD absent, skipped)
    assert verdict["A2"] == "yes"  # extensor unchanged under weakness
    assert verdict["A3"] == "partial"  # flexors unchanged, but the extensor is +50 % at level 3
    assert verdict["W1"] == "yes"  # 80 > 62 > 50 > 40
    assert verdict["C1"] == "yes"  # ROM 80 < 82 < 84 < 86
    assert verdict["C2"] == "yes"  # 66 < 70 < 100 < 115 N m
    assert verdict["A4"] == "yes"  # tremor leaves the mean excitation unchanged here
    assert verdict["T4"] == "yes"  # tremor amplitude 2 < 4 < 6 N m, OI rising
    assert verdict["T6"] == "yes"  # angle preserved (r ~ 1), OI above healthy
    assert verdict["S1"] == "not evaluated"  # no spasticity scenario simulated
    assert "mild" in claims.loc["S1", "our_value"]
    table3 = paper_tables.table3_comparison(tidy, reference.load_table3(), participant_id="P01")
    md = render.render_table(table3, "md")
    assert "| weakness_60 | 40.000 | 43.690 |" in md


def test_claim_tolerances_from_config() -> None:
    tol = paper_claims.ClaimTolerances.from_mapping({"ratio_abs": 0.05})
    defaults = paper_claims.ClaimTolerances.from_mapping({})
    assert tol.ratio_abs == 0.05 and tol.mqi_points == defaults.mqi_points
    with pytest.raises(ValueError, match="unknown key"):
        paper_claims.ClaimTolerances.from_mapping({"ratio": 0.05})
    with pytest.raises(ValueError, match=">= 0"):
        paper_claims.ClaimTolerances.from_mapping({"ratio_abs": -1})


# ---- claims as data: data/reference/claims.yaml and its loader -------------------------------------------


def _claims_file(tmp_path: Path, *entries: dict) -> Path:
    path = tmp_path / "claims.yaml"
    path.write_text(yaml.safe_dump({"claims": list(entries)}, allow_unicode=True, sort_keys=False))
    return path


def _entry(cid: str = "X1", rule: str = "trend", **args) -> dict:
    return {
        "id": cid,
        "section": "§0",
        "kind": "qualitative",
        "text": "a claim",
        "paper_value": "a value",
        "decision": "a rule",
        "rule": rule,
        "args": args or {"measure": "m", "conditions": ["weakness_20"], "direction": "decreasing"},
    }


def test_shipped_claims_file_follows_its_schema_and_the_registry() -> None:
    import inspect

    import jsonschema

    schema = yaml.safe_load(paper_claims.SCHEMA_PATH.read_text(encoding="utf-8"))
    jsonschema.Draft202012Validator.check_schema(schema)
    data = yaml.safe_load(reference_path("claims.yaml").read_text(encoding="utf-8"))
    jsonschema.Draft202012Validator(schema).validate(data)
    claims = paper_claims.load_claims()
    assert {c.kind for c in claims} == {"quantitative", "qualitative"}
    assert {c.rule for c in claims} == set(paper_claims.RULES)  # every rule is used
    for name, rule in paper_claims.RULES.items():
        keyword_only = [
            p.name for p in inspect.signature(rule.function).parameters.values() if p.kind is p.KEYWORD_ONLY
        ]
        assert keyword_only == list(rule.params), name
        assert all(p.kind in paper_claims.PARAM_KINDS for p in rule.params.values()), name


def test_claims_read_published_numbers_from_the_tables(t3: pd.DataFrame, t4: pd.DataFrame) -> None:
    claims = {c.claim_id: c for c in paper_claims.load_claims()}
    assert claims["W2"].args["paper"] == dict(zip(t3["condition"], t3["peak_flexion_deg"], strict=True))
    tremor = t4[t4["family"] == "tremor"]
    assert claims["M7"].args["paper"] == dict(zip(tremor["condition"], tremor["mqi"], strict=True))
    # C3's numbers are printed only in the text (Table 4 has 105.02 and 117.27 N m): typed, with a source
    assert claims["C3"].args["paper"]["coactivation_3"] == 117.6 and "117.6 Nm" in claims["C3"].source
    # the displayed ratios of ratio claims agree with the numbers the rule compares against
    for c in claims.values():
        if c.rule == "ratio_to_healthy":
            paper = c.args["paper"]
            shown = ", ".join(f"{paper[k] / paper['healthy']:.2f}" for k in c.args["conditions"])
            assert c.paper_value == f"ratios {shown}", c.claim_id
    # a different published table changes the verdict: the rule reads the table, not a copy of it
    outcomes, scores = _paper_like_results(t3, t4)
    assert (
        paper_claims.compare_claims(outcomes, scores, participant_id="X")
        .set_index("claim_id")
        .loc["M7", "reproduced"]
        == "yes"
    )
    shifted = t4.copy()
    shifted.loc[(shifted["family"] == "tremor") & (shifted["condition"] == "tremor_60"), "mqi"] = 60.0
    other = paper_claims.load_claims(table4=shifted)
    verdicts = paper_claims.compare_claims(outcomes, scores, participant_id="X", claims=other)
    assert verdicts.set_index("claim_id").loc["M7", "reproduced"] == "partial"  # 66.3 is not within 5 of 60


def _constructed(values: dict[str, dict[str, float]]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Outcomes of participant X: scenario -> {measure: value}; MQI scores are not needed by these rules."""
    outcomes = pd.DataFrame([{"participant_id": "X", "scenario": s, **m} for s, m in values.items()])
    scores = pd.DataFrame(columns=["participant_id", "family", "scenario", "mqi"])
    return outcomes, scores


_W6 = {
    "condition": "weakness_20",
    "paper_reduction": 0.4,
    "proportional_reduction": 0.2,
    "tolerance": "ratio_abs",
}
_W4 = {"conditions": ["weakness_40", "weakness_60"], "paper_range_pct": [5.0, 8.0], "slack_pct": 0.5}
_C2 = {"lowered": ["coactivation_1"], "raised": ["coactivation_2", "coactivation_3"]}
_S = {"conditions": ["mild", "moderate", "severe"]}


@pytest.mark.parametrize(
    ("rule", "args", "values", "expected"),
    [
        # against the paper's 40 % (ratio_abs 0.10): 40.3 % reduction yes; 25 % more than proportional
        # (> 20 %), partial; 10 % no
        ("reduction_vs_healthy", _W6, {"healthy": 100.0, "weakness_20": 59.7}, "yes"),
        ("reduction_vs_healthy", _W6, {"healthy": 100.0, "weakness_20": 75.0}, "partial"),
        ("reduction_vs_healthy", _W6, {"healthy": 100.0, "weakness_20": 90.0}, "no"),
        # peak 4.6 and 8.4 % earlier: inside 5-8 % widened by 0.5; 5 and 9 % earlier: outside, still earlier
        ("phase_shift_earlier", _W4, {"healthy": 40.0, "weakness_40": 35.4, "weakness_60": 31.6}, "yes"),
        ("phase_shift_earlier", _W4, {"healthy": 40.0, "weakness_40": 35.0, "weakness_60": 31.0}, "partial"),
        # +20 % below healthy, +40/+60 % above and rising: yes; +20 % above healthy: partial
        (
            "lowered_then_raised",
            _C2,
            {"healthy": 74, "coactivation_1": 69, "coactivation_2": 105, "coactivation_3": 118},
            "yes",
        ),
        (
            "lowered_then_raised",
            _C2,
            {"healthy": 74, "coactivation_1": 80, "coactivation_2": 105, "coactivation_3": 118},
            "partial",
        ),
        (
            "trend",
            _S | {"direction": "decreasing"},
            {"healthy": 4.0, "mild": 3.0, "moderate": 3.5, "severe": 1.0},
            "partial",
        ),
        (
            "trend",
            _S | {"direction": "increasing"},
            {"healthy": 4.0, "mild": 3.0, "moderate": 3.5, "severe": 1.0},
            "no",
        ),
    ],
)
def test_claim_rules_on_constructed_outcomes(
    tmp_path: Path, rule: str, args: dict, values: dict[str, float], expected: str
) -> None:
    path = _claims_file(tmp_path, _entry(rule=rule, measure="m", **args) | {"source": "§0: a quote"})
    outcomes, scores = _constructed({s: {"m": v} for s, v in values.items()})
    claims = paper_claims.compare_claims(
        outcomes, scores, participant_id="X", claims=paper_claims.load_claims(path)
    )
    assert claims.loc[0, "reproduced"] == expected, claims.loc[0, "our_value"]
    assert claims.loc[0, "rule"] == "a rule"  # the decision text of the claims file


_TREND = {"measure": "m", "conditions": ["mild"], "direction": "decreasing"}
_MQI = {
    "family": "tremor",
    "paper": {"table": "table4", "family": "tremor", "column": "mqi"},
    "tolerance": "mqi_points",
}
_RATIO = {"measure": "m", "conditions": ["mild"], "tolerance": "ratio_abs"}


@pytest.mark.parametrize(
    ("change", "field", "message"),
    [
        ({"rule": "no_such_rule"}, "rule", "unknown rule 'no_such_rule'"),
        ({"args": {"measure": "m", "conditions": ["weakness_20"]}}, "args.direction", "missing"),
        (
            {"args": _TREND | {"conditions": ["weakness_80"]}},
            "args.conditions[0]",
            "'weakness_80' is not in table4.csv",
        ),
        ({"args": _TREND | {"direction": "down"}}, "args.direction", "unknown direction 'down'"),
        ({"args": _TREND | {"tol": 1}}, "args.tol", "not an argument of rule 'trend'"),
        (
            {"rule": "mqi_values", "args": _MQI | {"tolerance": "mqi_pts"}},
            "args.tolerance",
            "unknown tolerance key",
        ),
        (
            {
                "rule": "mqi_values",
                "args": _MQI | {"paper": {"table": "table4", "family": "tremor", "column": "MQI"}},
            },
            "args.paper.column",
            "unknown table4 column 'MQI'",
        ),
        (
            {
                "rule": "ratio_to_healthy",
                "args": _RATIO | {"paper": {"table": "table3", "column": "peak_flexion_deg"}},
            },
            "args.paper",
            "no published value for condition(s) ['mild']",
        ),
        (
            {
                "rule": "ratio_to_healthy",
                "args": _RATIO | {"paper": {"values": {"healthy": 1.0, "mild": 0.9}}},
            },
            "source",
            "numbers typed from the paper",
        ),
        (
            {
                "rule": "phase_shift_earlier",
                "source": "§0",
                "args": _W4 | {"measure": "m", "paper_range_pct": [5.0]},
            },
            "args.paper_range_pct",
            "expected 2 values, got 1",
        ),
        ({"kind": "anecdotal"}, "kind", "is not one of"),
        ({"decision": None}, "decision", "None is not of type 'string'"),
        ({"note": "x"}, "note", "Additional properties are not allowed"),
    ],
)
def test_claims_loader_names_file_claim_and_field(
    tmp_path: Path, change: dict, field: str, message: str
) -> None:
    entry = _entry("Q7") | change
    path = _claims_file(tmp_path, _entry("Q1"), entry)
    with pytest.raises(paper_claims.ClaimsFileError) as err:
        paper_claims.load_claims(path)
    text = str(err.value)
    assert text.startswith(f"{path}: claim 'Q7', field '{field}': "), text
    assert message in text, text


def test_claims_loader_rejects_duplicates_and_missing_fields(tmp_path: Path) -> None:
    with pytest.raises(paper_claims.ClaimsFileError, match=r"claim 'Q1', field 'id': duplicate claim id"):
        paper_claims.load_claims(_claims_file(tmp_path, _entry("Q1"), _entry("Q1")))
    entry = _entry("Q2")
    del entry["text"]
    with pytest.raises(paper_claims.ClaimsFileError, match=r"claim 'Q2', field 'text': 'text' is a required"):
        paper_claims.load_claims(_claims_file(tmp_path, entry))
    with pytest.raises(paper_claims.ClaimsFileError, match="claims file not found"):
        paper_claims.load_claims(tmp_path / "absent.yaml")


def test_audit_reports_weight_sensitivity(t3: pd.DataFrame, t4: pd.DataFrame) -> None:
    text = paper_audit.audit_markdown(t4, t3, sensitivity_samples=500, sensitivity_seed=2)
    assert "ordering equals the published MQI ordering in every family" in text
    assert "| weakness | 4 | healthy > weakness_20 > weakness_40 > weakness_60 | 1.000 | 1.000 |" in text


@pytest.mark.parametrize("module", ["emgsim.study.outcomes", "emgsim.study.mqi", "emgsim.report.render"])
def test_docstring_examples_run(module: str) -> None:
    import doctest
    import importlib

    result = doctest.testmod(importlib.import_module(module), optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0 and result.attempted > 0


def test_build_and_write_tables(tmp_path: Path, t3: pd.DataFrame, t4: pd.DataFrame) -> None:
    outcomes, scores = _paper_like_results(t3, t4)
    # a second participant identical to the first: cohort SD 0, mean = the value
    outcomes2 = pd.concat([outcomes, outcomes.assign(participant_id="Y")], ignore_index=True)
    scores2 = pd.concat([scores, scores.assign(participant_id="Y")], ignore_index=True)
    frames = paper_tables.build_tables(
        outcomes2,
        scores2,
        participant_id="X",
        table3=t3,
        table4=t4,
        literature=reference.load_literature_tables(),
    )
    assert set(frames) == {"table1", "table2", "table3", "table4", "table3_cohort", "table4_cohort"}
    cohort = frames["table3_cohort"].set_index("scenario")
    assert cohort.loc["weakness_20", "peak_flexion_deg"] == "64.83 ± 0.00"
    assert cohort.loc["weakness_20", "n"] == 2
    paths = paper_tables.write_table_files(frames, tmp_path / "tables")
    assert len(paths) == 18 and all(p.stat().st_size > 0 for p in paths)
    first = {p.name: p.read_bytes() for p in paths}
    paper_tables.write_table_files(frames, tmp_path / "tables")
    assert first == {p.name: p.read_bytes() for p in paths}  # byte-identical on rewrite


def test_duplicate_scenario_rows_are_rejected(t3: pd.DataFrame, t4: pd.DataFrame) -> None:
    outcomes, scores = _paper_like_results(t3, t4)
    doubled = pd.concat([outcomes, outcomes.iloc[[1]]], ignore_index=True)
    with pytest.raises(ValueError, match="more than one row"):
        paper_claims.compare_claims(doubled, scores, participant_id="X")
    with pytest.raises(ValueError, match="more than one row"):
        paper_tables.table3_comparison(doubled, t3, participant_id="X")
