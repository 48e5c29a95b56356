"""Audit of the paper's Table 4 (``results/paper/audit.md``).

:func:`audit_table4` recomputes the moment and stability scores and the MQI of Table 4 from the paper's own
peak moments and oscillation indices, with an interval analysis of the printed rounding;
:func:`audit_markdown` writes the audit text. Reads published values through :mod:`emgsim.reference` and the
MQI formulas from :mod:`emgsim.study.mqi`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np
import pandas as pd

from emgsim.reference import FAMILY_CONDITIONS, TABLE4_COLUMNS, ReferenceDataError
from emgsim.report.render import render_table
from emgsim.study.mqi import (
    COMPONENTS,
    SCORE_COLUMNS,
    fit_table4_weights,
    ranking_stability,
    ratio_score,
    resolve_weights,
    weight_sensitivity,
)

# ----------------------------------------------------------------------------------------------------------
# audit of the paper's Table 4


def _ratio_score_interval(m: float, mh: float, half_step: float) -> tuple[float, float]:
    """Range of ``1 - |M/Mh - 1|`` over the rounding intervals ``M +- h``, ``Mh +- h``."""
    lo_r, hi_r = (m - half_step) / (mh + half_step), (m + half_step) / (mh - half_step)
    ends = [1.0 - abs(lo_r - 1.0), 1.0 - abs(hi_r - 1.0)]
    top = 1.0 if lo_r <= 1.0 <= hi_r else max(ends)
    return min(ends), top


def _stability_interval(oi: np.ndarray, i: int, half_step: float) -> tuple[float, float]:
    """Range of ``1 - x_i / max(x)`` when every printed OI is within ``+- half_step`` of the true one."""
    lo, hi = oi - half_step, oi + half_step
    others_lo = np.delete(lo, i)
    others_hi = np.delete(hi, i)
    smallest = 1.0 - hi[i] / max(hi[i], float(others_lo.max(initial=-np.inf)))
    largest = 1.0 - lo[i] / max(lo[i], float(others_hi.max(initial=-np.inf)))
    return smallest, largest


def audit_table4(table4: pd.DataFrame) -> pd.DataFrame:
    """Recompute Table 4's moment and stability scores and its MQI from the paper's own inputs.

    Moment score ``1 - |M / M_healthy - 1|`` and stability score ``1 - OI / max(OI in family)`` (see
    ``emgsim.study.mqi``), each with the interval the printed rounding allows (peak moments +-0.005 N m, OI
    +-0.0005, scores +-0.005); the MQI with equal weights (the text, §2.7) and with the least-squares
    ``table4`` weights, each from the printed scores (+-0.5 MQI points for the rounding of three scores).

    Args:
        table4: the paper's Table 4 (:func:`load_table4`).

    Returns:
        One row per family x condition x quantity: ``family, condition, quantity, published, recomputed,
        difference, allowed_low, allowed_high, consistent`` (``consistent``: the published value lies within
        rounding of the interval of recomputed values).
    """
    missing = [c for c in TABLE4_COLUMNS if c not in table4.columns]
    if missing:
        raise ReferenceDataError(f"audit_table4: Table 4 lacks column(s) {missing}")
    fit = fit_table4_weights(table4, constrained=True)
    equal = resolve_weights("equal")
    rows = []
    # half a unit of the last printed digit of each published quantity
    published_half = {
        "moment_score": 0.005,
        "stability_score": 0.0005,
        "mqi_equal_weights": 0.005,
        "mqi_table4_weights": 0.005,
    }
    for family, block in table4.groupby("family", sort=False):
        base = block[block["condition"] == "healthy"]
        if len(base) != 1:
            raise ReferenceDataError(f"Table 4: family {family!r} has {len(base)} healthy rows; expected 1")
        mh = float(base["peak_elbow_moment_nm"].iloc[0])
        oi = block["oscillation_index"].to_numpy(dtype=float)
        stab = 1.0 - oi / oi.max()
        for i, (_, r) in enumerate(block.iterrows()):
            m = float(r["peak_elbow_moment_nm"])
            checks = [
                (
                    "moment_score",
                    r["moment_score"],
                    float(ratio_score(m, mh)),
                    _ratio_score_interval(m, mh, 0.005),
                ),
                ("stability_score", r["stability_score"], float(stab[i]), _stability_interval(oi, i, 0.0005)),
            ]
            s = np.array([r[c] for c in SCORE_COLUMNS], dtype=float)
            for label, w in (("mqi_equal_weights", equal), ("mqi_table4_weights", fit.weights)):
                value = 100.0 * float(s @ np.array([w[c] for c in COMPONENTS]))
                checks.append((label, r["mqi"], value, (value - 0.5, value + 0.5)))
            for quantity, published, value, (lo, hi) in checks:
                tol = published_half[quantity]
                rows.append(
                    {
                        "family": family,
                        "condition": r["condition"],
                        "quantity": quantity,
                        "published": float(published),
                        "recomputed": value,
                        "difference": float(published) - value,
                        "allowed_low": lo,
                        "allowed_high": hi,
                        "consistent": bool(lo - tol <= float(published) <= hi + tol),
                    }
                )
    return pd.DataFrame(rows)


#: Candidate kinematic-score formulas that can be evaluated from Table 3 (weakness rows only).
_KINEMATIC_CANDIDATES: dict[str, Callable[[np.ndarray, np.ndarray], np.ndarray]] = {
    "peak_flexion_ratio": lambda p, t: 1.0 - np.abs(p - 1.0),
    "time_to_peak_ratio": lambda p, t: 1.0 - np.abs(t - 1.0),
    "mean_of_peak_and_time": lambda p, t: 0.5 * ((1.0 - np.abs(p - 1.0)) + (1.0 - np.abs(t - 1.0))),
    "geometric_mean_of_peak_and_time": lambda p, t: np.sqrt(
        (1.0 - np.abs(p - 1.0)) * (1.0 - np.abs(t - 1.0))
    ),
    "product_of_peak_and_time": lambda p, t: (1.0 - np.abs(p - 1.0)) * (1.0 - np.abs(t - 1.0)),
}


def kinematic_candidates(table3: pd.DataFrame, table4: pd.DataFrame) -> pd.DataFrame:
    """Which kinematic-score formula reproduces Table 4's kinematic column from Table 3's numbers?

    Only the weakness family has Table 3 values (peak flexion, time to peak); ROM and waveforms are not
    published, so ROM-based and waveform-based scores cannot be tested on the paper's data.

    Returns:
        One row per candidate x weakness condition: ``candidate, condition, published, recomputed,
        difference``, plus one ``condition == "rmse"`` row per candidate (RMS difference over the three
        impaired conditions).
    """
    weak = table4[table4["family"] == "weakness"].set_index("condition")
    t3 = table3.set_index("condition")
    if "healthy" not in t3.index:
        raise ReferenceDataError("Table 3 lacks its healthy row")
    conditions = [c for c in FAMILY_CONDITIONS["weakness"] if c in t3.index and c in weak.index]
    p = t3.loc[conditions, "peak_flexion_deg"].to_numpy() / t3.loc["healthy", "peak_flexion_deg"]
    t = t3.loc[conditions, "time_to_peak_s"].to_numpy() / t3.loc["healthy", "time_to_peak_s"]
    published = weak.loc[conditions, "kinematic_score"].to_numpy(dtype=float)
    rows = []
    for name, formula in _KINEMATIC_CANDIDATES.items():
        values = formula(p, t)
        for c, pub, val in zip(conditions, published, values, strict=True):
            rows.append(
                {
                    "candidate": name,
                    "condition": c,
                    "published": pub,
                    "recomputed": float(val),
                    "difference": float(pub - val),
                }
            )
        rmse = float(np.sqrt(np.mean((published - values) ** 2)))
        rows.append(
            {
                "candidate": name,
                "condition": "rmse",
                "published": np.nan,
                "recomputed": np.nan,
                "difference": rmse,
            }
        )
    return pd.DataFrame(rows)


def _text_vs_table(table3: pd.DataFrame, table4: pd.DataFrame) -> pd.DataFrame:
    """Numbers quoted in the paper's text next to the table values they should equal."""
    t3 = table3.set_index("condition")
    t4 = table4.set_index(["family", "condition"])
    quoted = [
        ("§3.1.1", "peak flexion, healthy (deg)", 85.2, t3.loc["healthy", "peak_flexion_deg"], 1),
        ("§3.1.1", "peak flexion, -20 % (deg)", 64.8, t3.loc["weakness_20", "peak_flexion_deg"], 1),
        ("§3.1.1", "peak flexion, -40 % (deg)", 53.7, t3.loc["weakness_40", "peak_flexion_deg"], 1),
        ("§3.1.1", "peak flexion, -60 % (deg)", 43.7, t3.loc["weakness_60", "peak_flexion_deg"], 1),
        (
            "§3.1.2",
            "peak moment, healthy (N m)",
            74.4,
            t4.loc[("weakness", "healthy"), "peak_elbow_moment_nm"],
            1,
        ),
        (
            "§3.1.2",
            "peak moment, -20 % (N m)",
            44.4,
            t4.loc[("weakness", "weakness_20"), "peak_elbow_moment_nm"],
            1,
        ),
        (
            "§3.1.2",
            "peak moment, -40 % (N m)",
            30.1,
            t4.loc[("weakness", "weakness_40"), "peak_elbow_moment_nm"],
            1,
        ),
        (
            "§3.1.2",
            "peak moment, -60 % (N m)",
            17.4,
            t4.loc[("weakness", "weakness_60"), "peak_elbow_moment_nm"],
            1,
        ),
        (
            "§3.2",
            "peak moment, +40 % (N m)",
            104.9,
            t4.loc[("coactivation", "coactivation_2"), "peak_elbow_moment_nm"],
            1,
        ),
        (
            "§3.2",
            "peak moment, +60 % (N m)",
            117.6,
            t4.loc[("coactivation", "coactivation_3"), "peak_elbow_moment_nm"],
            1,
        ),
    ]
    mqi_text = {
        "weakness": (79, 55, 44, 34),
        "coactivation": (76, 69, 58, 52),
        "spasticity": (76, 69, 55, 33),
        "tremor": (75, 74, 71, 66),
    }
    for family, values in mqi_text.items():
        for cond, v in zip(("healthy", *FAMILY_CONDITIONS[family]), values, strict=True):
            quoted.append(("§3.5", f"MQI, {family} {cond}", float(v), t4.loc[(family, cond), "mqi"], 0))
    rows = []
    for section, what, text_value, table_value, digits in quoted:
        half = 0.5 * 10.0**-digits
        rows.append(
            {
                "section": section,
                "quantity": what,
                "text": text_value,
                "table": float(table_value),
                "difference": float(table_value) - text_value,
                "agrees_to_printed_digits": bool(abs(float(table_value) - text_value) <= half + 1e-9),
            }
        )
    return pd.DataFrame(rows)


def audit_markdown(
    table4: pd.DataFrame,
    table3: pd.DataFrame,
    *,
    sensitivity_samples: int = 2000,
    sensitivity_seed: int = 0,
) -> str:
    """The audit text body (Markdown) of the paper's Tables 3-4 against its formulas and text.

    Args:
        table4: the paper's Table 4.
        table3: the paper's Table 3.
        sensitivity_samples: Dirichlet weight samples for the ranking stability of the published scores.
        sensitivity_seed: seed of those samples.

    Returns:
        Markdown text; every number in it is computed here from the two tables.
    """
    audit = audit_table4(table4)
    fit = fit_table4_weights(table4, constrained=True)
    free = fit_table4_weights(table4, constrained=False)
    kin = kinematic_candidates(table3, table4)
    text = _text_vs_table(table3, table4)
    lines = ["# Audit of the paper's Tables 3-4", ""]
    lines.append(
        "Source: Cicėnas & Daunoravičienė, Medicina 2026, 62(3):530, doi:10.3390/medicina62030530 "
        "(CC BY 4.0). All numbers below are recomputed from `emgsim/data/reference/table3.csv` and "
        "`table4.csv` by `emgsim.report.audit`."
    )
    lines.append("")
    for quantity, title, formula in (
        ("moment_score", "Moment score", "1 − |M_peak / M_peak,healthy − 1|"),
        ("stability_score", "Stability score", "1 − OI / max(OI within the family)"),
    ):
        sub = audit[audit["quantity"] == quantity]
        n_ok = int(sub["consistent"].sum())
        lines.append(f"## {title} = {formula}")
        lines.append("")
        lines.append(
            f"Largest |published − recomputed| = {sub['difference'].abs().max():.4f}; "
            f"{n_ok} of {len(sub)} rows are consistent with the formula within the printed rounding."
        )
        lines.append("")
        lines.append(render_table(sub.drop(columns="quantity"), "md", decimals=4))
    lines.append("## MQI weights")
    lines.append("")
    eq = audit[audit["quantity"] == "mqi_equal_weights"]
    w = fit.weights
    lines.append(
        "The text (§2.7, §4) states equal weighting of the three components. The published MQI does not "
        f"follow it: published minus equal-weight MQI ranges from {eq['difference'].min():.2f} to "
        f"{eq['difference'].max():.2f} points ({int(eq['consistent'].sum())} of {len(eq)} rows consistent)."
    )
    lines.append("")
    lines.append(
        f"Least squares over the 16 rows, weights constrained to sum to 1: kinematic {w['kinematic']:.4f}, "
        f"moment {w['moment']:.4f}, stability {w['stability']:.4f}; RMS residual {fit.rmse_mqi:.3f}, "
        f"max |residual| {fit.max_abs_residual_mqi:.3f} MQI points. Unconstrained: "
        + ", ".join(f"{c} {v:.4f}" for c, v in free.weights.items())
        + f" (sum {sum(free.weights.values()):.4f}), RMS residual {free.rmse_mqi:.3f}."
    )
    lines.append("")
    lines.append(
        render_table(
            audit[audit["quantity"] == "mqi_table4_weights"].drop(columns="quantity"), "md", decimals=3
        )
    )
    lines.append("## Kinematic score")
    lines.append("")
    rmse = kin[kin["condition"] == "rmse"].sort_values("difference")
    best = rmse.iloc[0]
    lines.append(
        "The paper does not define the kinematic score. Of the formulas computable from Table 3 (weakness "
        f"only), the best is `{best['candidate']}` with RMS difference {best['difference']:.3f}; none is "
        "within the printed rounding, so the paper's kinematic column cannot be reproduced from its "
        "published numbers (ROM and waveforms are not published)."
    )
    lines.append("")
    lines.append(render_table(kin, "md", decimals=3))
    lines.append("## Weight sensitivity of the published scores")
    lines.append("")
    published_scores = table4.rename(columns={"condition": "scenario"}).assign(participant_id="paper")
    sens = weight_sensitivity(
        published_scores, n_samples=sensitivity_samples, seed=sensitivity_seed, reference_weights=fit.weights
    )
    stability = ranking_stability(sens).drop(columns="participant_id")
    published_rank = published_scores.groupby("family", sort=False)["mqi"].rank(
        ascending=False, method="first"
    )
    same_order = bool((published_rank.to_numpy() == sens["rank_reference"].to_numpy()).all())
    lines.append(
        f"Table 4's component scores under {sensitivity_samples} weightings drawn uniformly from the simplex "
        f"(Dirichlet(1, 1, 1), seed {sensitivity_seed}); reference: the least-squares table4 weights, whose "
        + (
            "ordering equals the published MQI ordering in every family"
            if same_order
            else "ordering differs from the published MQI ordering in at least one family"
        )
        + ". `p_family_order_reference` is the share of "
        "weightings that keep the whole within-family ordering."
    )
    lines.append("")
    lines.append(render_table(stability, "md", decimals=3))
    lines.append("## Numbers in the text against the tables")
    lines.append("")
    bad = text[~text["agrees_to_printed_digits"]]
    lines.append(f"{len(text) - len(bad)} of {len(text)} quoted numbers agree to their printed digits.")
    lines.append("")
    lines.append(render_table(text, "md", decimals=2))
    lines.append("## Further observations")
    lines.append("")
    lines += ["- " + note for note in _observations(table3, table4, fit.weights)]
    lines.append("")
    return "\n".join(lines)


def _observations(table3: pd.DataFrame, table4: pd.DataFrame, weights: Mapping[str, float]) -> list[str]:
    """Internal contradictions of the paper found from its tables (each sentence computed)."""
    t3 = table3.set_index("condition")
    t4 = table4.set_index(["family", "condition"])
    notes = []
    healthy = table4[table4["condition"] == "healthy"]
    notes.append(
        "The healthy row differs between families although it is one simulation: peak moment "
        + ", ".join(f"{r.family} {r.peak_elbow_moment_nm:.2f}" for r in healthy.itertuples())
        + " N m; OI "
        + ", ".join(f"{r.oscillation_index:.3f}" for r in healthy.itertuples())
        + "; its stability score "
        + ", ".join(f"{r.stability_score:.3f}" for r in healthy.itertuples())
        + " and MQI "
        + ", ".join(f"{r.mqi:.2f}" for r in healthy.itertuples())
        + " (the within-family max normalisation makes the healthy stability depend on the other scenarios)."
    )
    th = t3.loc["healthy", "time_to_peak_s"]
    d40 = th - t3.loc["weakness_40", "time_to_peak_s"]
    d60 = th - t3.loc["weakness_60", "time_to_peak_s"]
    lo40, hi40 = d40 / 0.08, d40 / 0.05
    lo60, hi60 = d60 / 0.08, d60 / 0.05
    notes.append(
        f"§3.1.1 says the peak is '5–8% earlier' at −40 % and −60 %; Table 3 gives {d40:.3f} s and "
        f"{d60:.3f} s earlier ({100 * d40 / th:.1f} % and {100 * d60 / th:.1f} % of the healthy time to "
        "peak). As a share "
        f"of the cycle this needs a cycle of {lo40:.2f}–{hi40:.2f} s and {lo60:.2f}–{hi60:.2f} s: "
        + ("no single cycle duration satisfies both." if hi40 < lo60 or hi60 < lo40 else "both are possible.")
    )
    drop = {
        c: (t4.loc[("tremor", "healthy"), f"{c}_score"] - t4.loc[("tremor", "tremor_60"), f"{c}_score"])
        * weights[c]
        * 100
        for c in COMPONENTS
    }
    biggest = max(drop, key=drop.get)
    notes.append(
        "§3.5.4 says the tremor MQI decrease is 'primarily driven by changes in the stability component'. "
        "Weighted contributions to the drop at tremor 60 % (table4 weights): "
        + ", ".join(f"{c} {v:.2f}" for c, v in drop.items())
        + f" points; the largest is the {biggest} component."
    )
    tr = table4[table4["family"] == "tremor"]["oscillation_index"]
    wk = table4[table4["family"] == "weakness"]["oscillation_index"]
    notes.append(
        "§4 says tremor makes joint moments 'significantly more oscillatory', yet the tremor OI rises only "
        f"from {tr.iloc[0]:.3f} to {tr.iloc[-1]:.3f} ({100 * (tr.iloc[-1] / tr.iloc[0] - 1):.1f} %), less "
        f"than under weakness ({wk.iloc[0]:.3f} to {wk.iloc[-1]:.3f}, "
        f"{100 * (wk.iloc[-1] / wk.iloc[0] - 1):.1f} %)."
    )
    co = table4[table4["family"] == "coactivation"].set_index("condition")["oscillation_index"]
    notes.append(
        "§4 says co-activation stabilisation comes 'at the cost of increased ... moment variability', but "
        f"the co-activation OI falls below healthy ({co['healthy']:.3f}) at levels 2-3 "
        f"({co['coactivation_2']:.3f}, {co['coactivation_3']:.3f}), so their stability scores rise."
    )
    notes.append(
        "§3.4 says tremor oscillatory activity 'was present throughout the movement cycle', while §2.4.4 "
        "applies tremor only in 20–60 % and 60–85 % of the cycle (not computed; a contradiction in the text)."
    )
    notes.append(
        "The paper's oscillation index is not defined, so its OI values cannot be recomputed; our OI "
        "(`emgsim.study.outcomes.oscillation_index`) is a documented, different quantity."
    )
    return notes
