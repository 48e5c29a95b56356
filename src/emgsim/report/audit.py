"""Audit of the paper's Table 4 (``results/paper/audit.md``).

:func:`audit_table4` recomputes the moment and stability scores and the MQI of Table 4 from the paper's own
peak moments and oscillation indices, with an interval analysis of the printed rounding;
:func:`peak_flexion_moment_check` confronts the paper's healthy peak net moment with the rigid-body bound at
its peak flexion, using our elbow model (:mod:`emgsim.biomech.model`); :func:`audit_markdown` writes the
audit text. Reads published values through :mod:`emgsim.reference` and the MQI formulas from
:mod:`emgsim.study.mqi`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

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

if TYPE_CHECKING:  # the model module pulls in Pinocchio and CasADi: imported where it is used
    from emgsim.biomech.model import ElbowModel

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


# ----------------------------------------------------------------------------------------------------------
# rigid-body check of the healthy peak moment against the healthy peak flexion

#: Time to the healthy peak net elbow flexion moment (s). Printed only in the text, so typed here with its
#: quote (Tables 3-4 do not give it): §3.1.2, "the time to peak net elbow flexion moment progressively shifted
#: earlier in the movement cycle, from 1.34 s in the healthy condition to 0.85 s at −60% weakness".
PAPER_TIME_TO_PEAK_MOMENT_S = 1.34
#: Half a unit of the last printed digit: Table 3's times (3 decimals) and the text's 1.34 s (2 decimals).
_TABLE3_TIME_HALF_STEP_S = 0.0005
_TEXT_TIME_HALF_STEP_S = 0.005


@dataclass(frozen=True)
class PeakFlexionMomentCheck:
    """The paper's healthy peak net moment against the rigid-body bound at its healthy peak flexion.

    At a peak of flexion the angular velocity is zero and the angular acceleration is <= 0, so the elbow's
    equation of motion ``I qdd = M_net - M_g(q)`` (``M_net``: muscles + passive joint) gives
    ``M_net <= M_g(q_peak)``.

    Attributes:
        peak_flexion_deg: the paper's healthy peak flexion (Table 3, row healthy, ``peak_flexion_deg``).
        time_to_peak_flexion_s: its time (Table 3, row healthy, ``time_to_peak_s``).
        peak_moment_nm: the paper's healthy peak net moment (Table 4, weakness family, row healthy,
            ``peak_elbow_moment_nm``).
        time_to_peak_moment_s: its time (the text, §3.1.2; :data:`PAPER_TIME_TO_PEAK_MOMENT_S`).
        gravity_moment_nm: our model's gravity moment at ``peak_flexion_deg`` (the net moment that holds the
            forearm still there), i.e. the upper bound of the net moment at a peak of flexion.
        max_gravity_moment_nm: the largest gravity moment of our model at any elbow angle.
        inertia_kgm2: our model's forearm + hand moment of inertia about the elbow axis.
        gravity_bound_factor: the tolerance: the paper's moment is inconsistent above this factor times
            ``gravity_moment_nm`` (config ``audit.gravity_bound_factor``).
        implied_acceleration_rad_s2: ``(peak_moment_nm - gravity_moment_nm) / inertia_kgm2``, the angular
            acceleration the paper's moment would give at the peak angle.
        dt_s: ``time_to_peak_moment_s - time_to_peak_flexion_s``.
        dt_range_s: the range of that difference the printed rounding of both times allows.
        angle_change_deg: ``0.5 * implied_acceleration * dt_s**2`` (from zero velocity at the peak), the
            flexion gained ``dt_s`` before and after the peak if that acceleration acted there.
        angle_change_range_deg: the same over ``dt_range_s``.
    """

    peak_flexion_deg: float
    time_to_peak_flexion_s: float
    peak_moment_nm: float
    time_to_peak_moment_s: float
    gravity_moment_nm: float
    max_gravity_moment_nm: float
    inertia_kgm2: float
    gravity_bound_factor: float
    implied_acceleration_rad_s2: float
    dt_s: float
    dt_range_s: tuple[float, float]
    angle_change_deg: float
    angle_change_range_deg: tuple[float, float]

    @property
    def bound_nm(self) -> float:
        """The largest net moment counted as consistent: ``gravity_bound_factor * gravity_moment_nm``."""
        return self.gravity_bound_factor * self.gravity_moment_nm

    @property
    def ratio_to_gravity(self) -> float:
        """``peak_moment_nm / gravity_moment_nm``."""
        return self.peak_moment_nm / self.gravity_moment_nm

    @property
    def consistent(self) -> bool:
        """The paper's peak moment is within the tolerated gravity bound (``<= bound_nm``)."""
        return self.peak_moment_nm <= self.bound_nm


def peak_flexion_moment_check(
    table3: pd.DataFrame,
    table4: pd.DataFrame,
    model: ElbowModel,
    *,
    gravity_bound_factor: float,
    time_to_peak_moment_s: float = PAPER_TIME_TO_PEAK_MOMENT_S,
) -> PeakFlexionMomentCheck:
    """Is the paper's healthy peak net moment possible at (or 0.02 s from) its healthy peak flexion?

    The gravity moment and the inertia come from the model's own equation-of-motion terms
    (:func:`emgsim.biomech.model.dynamics_terms`: Pinocchio CRBA and RNEA), the ones the simulations use.

    Args:
        table3: the paper's Table 3 (:func:`emgsim.reference.load_table3`); its ``healthy`` row is read.
        table4: the paper's Table 4 (:func:`emgsim.reference.load_table4`); the weakness family's
            ``healthy`` row is read (Table 3 is the weakness table; every family prints the same 74.41).
        model: our elbow model (:func:`emgsim.biomech.model.load_model`).
        gravity_bound_factor: tolerance, >= 1: the paper's moment is consistent up to this factor times the
            gravity moment (config ``audit.gravity_bound_factor``).
        time_to_peak_moment_s: the time of the healthy peak moment (default: the paper's text, §3.1.2).

    Returns:
        The :class:`PeakFlexionMomentCheck`.

    Raises:
        ReferenceDataError: a table lacks its healthy row.
        ValueError: ``gravity_bound_factor`` is not a finite number >= 1.
    """
    from emgsim.biomech.model import dynamics_terms

    if not (np.isfinite(gravity_bound_factor) and gravity_bound_factor >= 1.0):
        raise ValueError(f"gravity_bound_factor must be a finite number >= 1, got {gravity_bound_factor!r}")
    t3 = table3[table3["condition"] == "healthy"]
    t4 = table4[(table4["family"] == "weakness") & (table4["condition"] == "healthy")]
    if len(t3) != 1 or len(t4) != 1:
        raise ReferenceDataError(
            f"peak_flexion_moment_check: expected one healthy row in Table 3 and one weakness/healthy row "
            f"in Table 4, found {len(t3)} and {len(t4)}"
        )
    peak_deg = float(t3["peak_flexion_deg"].iloc[0])
    t_flex = float(t3["time_to_peak_s"].iloc[0])
    moment = float(t4["peak_elbow_moment_nm"].iloc[0])
    terms = dynamics_terms(model)
    q = np.deg2rad(peak_deg)
    gravity = terms.gravity_const_nm + terms.gravity_cos_nm * np.cos(q) + terms.gravity_sin_nm * np.sin(q)
    max_gravity = abs(terms.gravity_const_nm) + float(np.hypot(terms.gravity_cos_nm, terms.gravity_sin_nm))
    qdd = (moment - float(gravity)) / terms.inertia_kgm2
    dt = time_to_peak_moment_s - t_flex
    half = _TABLE3_TIME_HALF_STEP_S + _TEXT_TIME_HALF_STEP_S
    dt_range = (max(abs(dt) - half, 0.0), abs(dt) + half)

    def gained_deg(step_s: float) -> float:
        return float(np.rad2deg(0.5 * qdd * step_s**2))

    return PeakFlexionMomentCheck(
        peak_flexion_deg=peak_deg,
        time_to_peak_flexion_s=t_flex,
        peak_moment_nm=moment,
        time_to_peak_moment_s=float(time_to_peak_moment_s),
        gravity_moment_nm=float(gravity),
        max_gravity_moment_nm=max_gravity,
        inertia_kgm2=float(terms.inertia_kgm2),
        gravity_bound_factor=float(gravity_bound_factor),
        implied_acceleration_rad_s2=float(qdd),
        dt_s=float(dt),
        dt_range_s=dt_range,
        angle_change_deg=gained_deg(dt),
        angle_change_range_deg=(gained_deg(dt_range[0]), gained_deg(dt_range[1])),
    )


def _peak_flexion_moment_lines(check: PeakFlexionMomentCheck) -> list[str]:
    """The audit section of :func:`peak_flexion_moment_check` (every number from ``check``)."""
    c = check
    lines = ["## Peak net moment at peak flexion (rigid-body bound)", ""]
    lines.append(
        "The paper's net elbow moment is that of all muscles plus the passive joint (§2.6), and the task "
        "is unloaded (§2.2: 'without external loading'). At a peak of flexion the angular velocity is zero "
        "and the angular acceleration is ≤ 0, so the equation of motion I·q̈ = M_net − M_g(q) bounds the "
        "net moment there by the gravity moment: M_net ≤ M_g(q_peak). M_g and I are our model's "
        "(`config/model.yaml`, `emgsim.biomech.model.dynamics_terms`: Pinocchio RNEA and CRBA, the terms "
        "the simulations integrate)."
    )
    lines.append("")
    rows = pd.DataFrame(
        [
            ("peak flexion, healthy (deg)", c.peak_flexion_deg, "Table 3, Healthy, 'Peak Flexion, °'"),
            ("time to peak flexion (s)", c.time_to_peak_flexion_s, "Table 3, Healthy, 'Time to Peak, s'"),
            (
                "peak net moment, healthy (N m)",
                c.peak_moment_nm,
                "Table 4, Weakness/Healthy, 'Peak Elbow Moment, Nm' (§3.1.2: 74.4 Nm)",
            ),
            ("time to peak net moment (s)", c.time_to_peak_moment_s, "§3.1.2 text only ('1.34 s')"),
            ("gravity moment at the peak flexion (N m)", c.gravity_moment_nm, "our model"),
            ("largest gravity moment at any angle (N m)", c.max_gravity_moment_nm, "our model"),
            ("inertia about the elbow axis (kg m²)", c.inertia_kgm2, "our model"),
            (
                "tolerated bound: factor × gravity moment (N m)",
                c.bound_nm,
                "config audit.gravity_bound_factor",
            ),
            ("paper's moment / gravity moment (-)", c.ratio_to_gravity, "computed"),
            ("implied acceleration (M − M_g)/I (rad/s²)", c.implied_acceleration_rad_s2, "computed"),
            ("time between the two peaks (s)", c.dt_s, "computed"),
            ("½·q̈·Δt² over that time (deg)", c.angle_change_deg, "computed"),
        ],
        columns=["quantity", "value", "source"],
    )
    lines.append(render_table(rows, "md", decimals=4))
    verdict = "inconsistent" if not c.consistent else "consistent"
    tolerated = f"the tolerated {c.gravity_bound_factor:g} × ({c.bound_nm:.2f} N m)"
    lines.append(
        f"**Verdict: {verdict}.** The paper's healthy peak net moment, {c.peak_moment_nm:.2f} N m, is "
        f"{c.ratio_to_gravity:.1f} times the gravity moment of the unloaded forearm + hand at the paper's "
        f"peak flexion of {c.peak_flexion_deg:.2f}° ({c.gravity_moment_nm:.3f} N m in our model, the most "
        "the net moment can be at a peak of flexion), "
        + (
            f"beyond {tolerated}: a moment that large cannot act at a peak of flexion."
            if not c.consistent
            else f"within {tolerated}."
        )
    )
    lines.append("")
    lo_dt, hi_dt = c.dt_range_s
    lo_deg, hi_deg = c.angle_change_range_deg
    rising = c.implied_acceleration_rad_s2 > 0
    lines.append(
        f"The paper puts its peak moment {c.dt_s:.3f} s after its peak flexion ({lo_dt:.4f}–{hi_dt:.4f} s "
        "within the printed rounding of both times). Acting at the peak angle, that moment would "
        f"accelerate the forearm at q̈ = ({c.peak_moment_nm:.2f} − {c.gravity_moment_nm:.3f}) / "
        f"{c.inertia_kgm2:.4f} = {c.implied_acceleration_rad_s2:.0f} rad/s² (I: our forearm + hand about "
        f"the elbow axis); from zero velocity the angle would be ½·q̈·Δt² = {abs(c.angle_change_deg):.1f}° "
        f"({abs(lo_deg):.1f}–{abs(hi_deg):.1f}°) "
        + ("larger" if rising else "smaller")
        + f" {c.dt_s:.3f} s before and after it, "
        + ("so that instant would be a minimum of flexion, not its peak." if rising else "as at a peak.")
        + (
            f" The two published peaks are therefore {c.dt_s:.3f} s apart only if the net moment climbs "
            f"from at most {c.gravity_moment_nm:.2f} N m to {c.peak_moment_nm:.2f} N m within that time "
            "(an illustration of scale; the bound itself holds at the peak-flexion instant)."
            if not c.consistent
            else ""
        )
    )
    lines.append("")
    return lines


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
    peak_flexion: PeakFlexionMomentCheck | None = None,
) -> str:
    """The audit text body (Markdown) of the paper's Tables 3-4 against its formulas and text.

    Args:
        table4: the paper's Table 4.
        table3: the paper's Table 3.
        sensitivity_samples: Dirichlet weight samples for the ranking stability of the published scores.
        sensitivity_seed: seed of those samples.
        peak_flexion: the rigid-body check of :func:`peak_flexion_moment_check` (it needs our model); its
            section is written before the further observations when given.

    Returns:
        Markdown text; every number in it is computed here from the two tables (and, for the rigid-body
        check, our elbow model).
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
    if peak_flexion is not None:
        lines += _peak_flexion_moment_lines(peak_flexion)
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
