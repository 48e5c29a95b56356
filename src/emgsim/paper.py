"""The paper's tables, the audit of its Table 4, and the comparison of its claims with our results.

Reference data (``data/reference/``, copied from the paper with attribution, CC BY 4.0): ``table3.csv``,
``table4.csv`` (``#`` lines are comments) and ``literature_tables.yaml`` (Tables 1-2, literature summaries).

* :func:`render_table` renders any table to csv, Markdown or LaTeX, deterministically.
* :func:`audit_table4` recomputes the moment and stability scores and the MQI of Table 4 from the paper's own
  peak moments and oscillation indices, with an interval analysis of the printed rounding;
  :func:`audit_markdown` writes the audit text (the workflow saves it as ``results/paper/audit.md``).
* :func:`compare_claims` evaluates every quantitative and qualitative claim of the paper's §3 Results, §4 and
  §5 against our outcomes and MQI; :func:`comparison_markdown` renders ``results/paper/comparison.md``.

Paper condition ids (the ``condition`` column of ``table4.csv``) are the canonical keys: ``healthy``,
``weakness_20/40/60``, ``coactivation_1/2/3``, ``mild/moderate/severe`` (spasticity), ``tremor_20/40/60``;
pass ``scenario_map`` when the pipeline names its scenarios differently.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from emgsim import EXTENSORS, FLEXORS
from emgsim.errors import EmgsimError
from emgsim.mqi import (
    COMPONENTS,
    SCORE_COLUMNS,
    fit_table4_weights,
    ranking_stability,
    ratio_score,
    resolve_weights,
    weight_sensitivity,
)

__all__ = [
    "CLAIMS",
    "Claim",
    "ClaimTolerances",
    "ReferenceDataError",
    "audit_markdown",
    "audit_table4",
    "build_tables",
    "cohort_summary",
    "compare_claims",
    "comparison_markdown",
    "kinematic_candidates",
    "literature_table_frames",
    "load_literature_tables",
    "load_table3",
    "load_table4",
    "read_reference_csv",
    "reference_dir",
    "render_table",
    "table3_comparison",
    "table4_comparison",
    "write_table_files",
]

#: Families of the paper, in its order, and the conditions of each (Table 4).
FAMILY_CONDITIONS: dict[str, tuple[str, ...]] = {
    "weakness": ("weakness_20", "weakness_40", "weakness_60"),
    "coactivation": ("coactivation_1", "coactivation_2", "coactivation_3"),
    "spasticity": ("mild", "moderate", "severe"),
    "tremor": ("tremor_20", "tremor_40", "tremor_60"),
}
TABLE3_COLUMNS: tuple[str, ...] = ("condition", "peak_flexion_deg", "time_to_peak_s")
TABLE4_COLUMNS: tuple[str, ...] = (
    "family",
    "condition",
    "mqi",
    "kinematic_score",
    "moment_score",
    "stability_score",
    "peak_elbow_moment_nm",
    "oscillation_index",
)


class ReferenceDataError(EmgsimError):
    """A reference data file is missing a column or holds an invalid value (message names file and field)."""


# ----------------------------------------------------------------------------------------------------------
# reference data


def reference_dir() -> Path:
    """The repository's ``data/reference`` folder, found from this file's location (src layout)."""
    return Path(__file__).resolve().parents[2] / "data" / "reference"


def read_reference_csv(path: Path, *, columns: Sequence[str]) -> pd.DataFrame:
    """Read a reference csv, skipping ``#`` comment lines, and check its columns.

    Args:
        path: the csv file.
        columns: required columns (in this order; extra columns are an error).

    Returns:
        The table; every column except ``family``/``condition`` as float64.
    """
    path = Path(path)
    if not path.is_file():
        raise ReferenceDataError(f"{path}: reference table not found")
    table = pd.read_csv(path, comment="#", dtype=str, keep_default_na=False)
    if tuple(table.columns) != tuple(columns):
        raise ReferenceDataError(f"{path}: columns {list(table.columns)}; expected {list(columns)}")
    for c in columns:
        if c in ("family", "condition"):
            continue
        try:
            table[c] = table[c].astype("float64")
        except ValueError as exc:
            raise ReferenceDataError(f"{path}: column {c!r} must be numeric ({exc})") from exc
        if not np.isfinite(table[c]).all():
            raise ReferenceDataError(f"{path}: column {c!r} has a non-finite value")
    return table


def load_table3(path: Path | None = None) -> pd.DataFrame:
    """The paper's Table 3 (peak elbow flexion and time to peak under weakness)."""
    return read_reference_csv(path or reference_dir() / "table3.csv", columns=TABLE3_COLUMNS)


def load_table4(path: Path | None = None) -> pd.DataFrame:
    """The paper's Table 4 (MQI components per family and condition)."""
    return read_reference_csv(path or reference_dir() / "table4.csv", columns=TABLE4_COLUMNS)


def load_literature_tables(path: Path | None = None) -> dict:
    """The paper's Tables 1-2 (literature summaries) with their references, from the YAML file."""
    path = Path(path or reference_dir() / "literature_tables.yaml")
    if not path.is_file():
        raise ReferenceDataError(f"{path}: literature tables not found")
    data = yaml.safe_load(path.read_text(encoding="utf-8"))
    if not isinstance(data, dict) or "tables" not in data or "references" not in data:
        raise ReferenceDataError(f"{path}: expected top-level keys 'tables' and 'references'")
    for key, table in data["tables"].items():
        for field in ("number", "caption", "columns", "rows"):
            if field not in table:
                raise ReferenceDataError(f"{path}: tables.{key} lacks {field!r}")
        for i, row in enumerate(table["rows"]):
            if len(row) != len(table["columns"]):
                raise ReferenceDataError(
                    f"{path}: tables.{key}.rows[{i}] has {len(row)} cells; expected {len(table['columns'])}"
                )
    return data


def literature_table_frames(data: Mapping) -> dict[str, pd.DataFrame]:
    """Tables 1-2 as DataFrames (key ``table1``, ``table2``), from :func:`load_literature_tables`."""
    return {
        key: pd.DataFrame(table["rows"], columns=table["columns"]) for key, table in data["tables"].items()
    }


# ----------------------------------------------------------------------------------------------------------
# rendering


_TEX_ESCAPES = {
    "\\": r"\textbackslash{}",
    "&": r"\&",
    "%": r"\%",
    "$": r"\$",
    "#": r"\#",
    "_": r"\_",
    "{": r"\{",
    "}": r"\}",
    "~": r"\textasciitilde{}",
    "^": r"\textasciicircum{}",
}


def _format_cell(value: object, decimals: int, na_rep: str) -> str:
    """One cell as text: floats with fixed decimals, NaN as ``na_rep``, booleans as yes/no."""
    if value is None:
        return na_rep
    if isinstance(value, bool | np.bool_):
        return "yes" if value else "no"
    if isinstance(value, int | np.integer):
        return str(int(value))
    if isinstance(value, float | np.floating):
        if math.isnan(value):
            return na_rep
        text = f"{float(value):.{decimals}f}"
        return "0" + text[2:] if text.startswith("-0") and float(text) == 0 else text
    return str(value)


def render_table(
    df: pd.DataFrame,
    fmt: str,
    *,
    decimals: int | Mapping[str, int] = 3,
    na_rep: str = "",
    caption: str | None = None,
) -> str:
    """Render a table as csv, Markdown or LaTeX (booktabs) text; same input -> identical text.

    Args:
        df: the table (the index is not rendered).
        fmt: ``"csv"``, ``"md"`` or ``"tex"``.
        decimals: decimals of float cells, one number or per column (default 3 for unlisted columns).
        na_rep: text of missing values.
        caption: optional caption (Markdown: a bold line above; LaTeX: a comment line; csv: ignored).

    Returns:
        The rendered table, ending with a newline.

    Example:
        >>> df = pd.DataFrame({"condition": ["healthy"], "peak_flexion_deg": [85.18]})
        >>> print(render_table(df, "md", decimals=1), end="")
        | condition | peak_flexion_deg |
        |---|---:|
        | healthy | 85.2 |
    """
    if fmt not in ("csv", "md", "tex"):
        raise ValueError(f"render_table: fmt must be 'csv', 'md' or 'tex', got {fmt!r}")
    columns = [str(c) for c in df.columns]

    def dec(c: str) -> int:
        return decimals if isinstance(decimals, int) else int(decimals.get(c, 3))

    cells = [
        [_format_cell(v, dec(c), na_rep) for c, v in zip(columns, row, strict=True)]
        for row in df.itertuples(index=False, name=None)
    ]
    if fmt == "csv":
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(columns)
        writer.writerows(cells)
        return buf.getvalue()
    numeric = [
        pd.api.types.is_numeric_dtype(df[c]) and not pd.api.types.is_bool_dtype(df[c]) for c in df.columns
    ]
    if fmt == "md":

        def md(text: str) -> str:
            return text.replace("|", r"\|").replace("\n", " ")

        lines = [f"**{caption}**", ""] if caption else []
        lines.append("| " + " | ".join(md(c) for c in columns) + " |")
        lines.append("|" + "|".join("---:" if n else "---" for n in numeric) + "|")
        lines += ["| " + " | ".join(md(x) for x in row) + " |" for row in cells]
        return "\n".join(lines) + "\n"

    def tex(text: str) -> str:
        return "".join(_TEX_ESCAPES.get(ch, ch) for ch in text)

    spec = "".join("r" if n else "l" for n in numeric)
    lines = [f"% {caption}"] if caption else []
    lines += [f"\\begin{{tabular}}{{{spec}}}", "\\toprule", " & ".join(tex(c) for c in columns) + r" \\"]
    lines.append("\\midrule")
    lines += [" & ".join(tex(x) for x in row) + r" \\" for row in cells]
    lines += ["\\bottomrule", "\\end{tabular}"]
    return "\n".join(lines) + "\n"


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
    ``emgsim.mqi``), each with the interval the printed rounding allows (peak moments +-0.005 N m, OI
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
        "(CC BY 4.0). All numbers below are recomputed from `data/reference/table3.csv` and `table4.csv` "
        "by `emgsim.paper`."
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
        "(`emgsim.outcomes.oscillation_index`) is a documented, different quantity."
    )
    return notes


# ----------------------------------------------------------------------------------------------------------
# claims of the paper against our results


@dataclass(frozen=True)
class ClaimTolerances:
    """Decision rules of :func:`compare_claims` (config section ``claims``).

    Attributes:
        ratio_abs: a quantitative claim about values relative to healthy is "yes" when each of our ratios is
            within this absolute distance of the paper's ratio (dimensionless).
        mqi_points: a quantitative MQI claim is "yes" when each of our MQIs is within this many points.
        phase_pct: phases within this many percent of the cycle count as "similar".
        preserved_correlation: an angle waveform with correlation to healthy at least this is "preserved".
        return_fraction_of_rom: a return error larger than this fraction of the healthy ROM means the
            starting position is "not reached".
        similar_mqi_points: two MQIs within this many points are "similar".
        input_ratio_abs: tolerance on ratios of the prescribed excitations (scenario inputs), which should
            follow the scenario definition exactly.
        end_deviation_fraction: the angle deviation at movement initiation/termination counts as "minimal"
            when below this fraction of the largest deviation.
    """

    ratio_abs: float = 0.10
    mqi_points: float = 5.0
    phase_pct: float = 5.0
    preserved_correlation: float = 0.99
    return_fraction_of_rom: float = 0.05
    similar_mqi_points: float = 5.0
    input_ratio_abs: float = 0.02
    end_deviation_fraction: float = 0.25

    @classmethod
    def from_mapping(cls, config: Mapping[str, float], *, where: str = "config claims") -> ClaimTolerances:
        """Build from a config mapping (the ``claims`` section); unknown keys raise ``ValueError``."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(config) - known)
        if unknown:
            raise ValueError(f"{where}: unknown key(s) {unknown}; expected some of {sorted(known)}")
        values = {k: float(v) for k, v in config.items()}
        bad = [k for k, v in values.items() if not (v >= 0 and math.isfinite(v))]
        if bad:
            raise ValueError(f"{where}: {bad} must be finite and >= 0")
        return cls(**values)


class _MissingData(LookupError):
    """A value a claim needs is not in our results."""


@dataclass
class _Results:
    """Our results of one participant, addressed by the paper's condition ids."""

    outcomes: pd.DataFrame  # wide, index scenario
    scores: pd.DataFrame  # index (family, scenario), columns scores + mqi
    scenario_map: Mapping[str, str]
    family_map: Mapping[str, str]
    tol: ClaimTolerances

    def value(self, condition: str, measure: str) -> float:
        scenario = self.scenario_map.get(condition, condition)
        if scenario not in self.outcomes.index or measure not in self.outcomes.columns:
            raise _MissingData(f"{measure} of {scenario}")
        value = float(self.outcomes.loc[scenario, measure])
        if not np.isfinite(value):
            raise _MissingData(f"{measure} of {scenario} is not finite")
        return value

    def values(self, conditions: Sequence[str], measure: str) -> np.ndarray:
        return np.array([self.value(c, measure) for c in conditions])

    def score(self, family: str, condition: str, column: str) -> float:
        key = (self.family_map.get(family, family), self.scenario_map.get(condition, condition))
        if key not in self.scores.index or column not in self.scores.columns:
            raise _MissingData(f"{column} of {key}")
        value = float(self.scores.loc[key, column])
        if not np.isfinite(value):
            raise _MissingData(f"{column} of {key} is not finite")
        return value

    def scores_of(self, family: str, conditions: Sequence[str], column: str) -> np.ndarray:
        return np.array([self.score(family, c, column) for c in conditions])


Evaluation = tuple[str, str]  # (our value as text, "yes" | "partial" | "no")


@dataclass(frozen=True)
class Claim:
    """One claim of the paper.

    Attributes:
        claim_id: short id, e.g. ``"W1"``.
        section: paper section.
        kind: ``"quantitative"`` or ``"qualitative"``.
        text: the claim, quoted or closely paraphrased.
        paper_value: the paper's value(s) as text.
        rule: how "reproduced" is decided.
        evaluate: function of our results -> (our value, verdict).
    """

    claim_id: str
    section: str
    kind: str
    text: str
    paper_value: str
    rule: str
    evaluate: Callable[[_Results], Evaluation]


def _fmt(values: Sequence[float], digits: int = 2) -> str:
    return ", ".join(f"{v:.{digits}f}" for v in values)


def _monotone(values: np.ndarray, *, decreasing: bool) -> bool:
    d = np.diff(values)
    return bool(np.all(d < 0) if decreasing else np.all(d > 0))


def _ratio_claim(measure: str, conditions: Sequence[str], paper_ratios: Sequence[float], digits: int = 2):
    """Claim evaluator: our values relative to healthy against the paper's ratios."""

    def evaluate(r: _Results) -> Evaluation:
        base = r.value("healthy", measure)
        ours = r.values(conditions, measure) / base
        paper = np.asarray(paper_ratios)
        text = f"ratios to healthy {_fmt(ours)} (healthy {base:.{digits}f})"
        if np.all(np.abs(ours - paper) <= r.tol.ratio_abs):
            return text, "yes"
        same_direction = np.all(np.sign(ours - 1.0) == np.sign(paper - 1.0))
        return text, "partial" if same_direction else "no"

    return evaluate


def _trend_claim(measure: str, conditions: Sequence[str], *, decreasing: bool, include_healthy: bool = True):
    """Claim evaluator: strictly monotone across (healthy +) conditions."""

    def evaluate(r: _Results) -> Evaluation:
        seq = (["healthy"] if include_healthy else []) + list(conditions)
        values = r.values(seq, measure)
        ok = _monotone(values, decreasing=decreasing)
        if ok:
            return _fmt(values), "yes"
        overall = values[-1] < values[0] if decreasing else values[-1] > values[0]
        return _fmt(values), "partial" if overall else "no"

    return evaluate


def _mqi_values_claim(family: str, paper: Sequence[float]):
    def evaluate(r: _Results) -> Evaluation:
        ours = r.scores_of(family, ("healthy", *FAMILY_CONDITIONS[family]), "mqi")
        within = np.all(np.abs(ours - np.asarray(paper)) <= r.tol.mqi_points)
        ordered = _monotone(ours, decreasing=True)
        verdict = "yes" if within and ordered else ("partial" if ordered else "no")
        return _fmt(ours, 1), verdict

    return evaluate


def _family_drop(r: _Results, family: str) -> float:
    conds = ("healthy", *FAMILY_CONDITIONS[family])
    values = r.scores_of(family, conds, "mqi")
    return float(values[0] - values[-1])


def _eval_nonlinear_moment(r: _Results) -> Evaluation:
    ratio = r.value("weakness_20", "peak_moment_nm") / r.value("healthy", "peak_moment_nm")
    reduction = 1.0 - ratio
    verdict = "yes" if abs(reduction - 0.40) <= r.tol.ratio_abs else ("partial" if reduction > 0.20 else "no")
    return f"{100 * reduction:.1f} % reduction", verdict


def _eval_peak_phase_earlier(r: _Results) -> Evaluation:
    h = r.value("healthy", "peak_flexion_phase_pct")
    d = [h - r.value(c, "peak_flexion_phase_pct") for c in ("weakness_40", "weakness_60")]
    ok = all(5.0 - 0.5 <= x <= 8.0 + 0.5 for x in d)
    return f"{_fmt(d, 1)} % of cycle earlier", "yes" if ok else ("partial" if all(x > 0 for x in d) else "no")


def _eval_return(r: _Results) -> Evaluation:
    limit = r.tol.return_fraction_of_rom * r.value("healthy", "rom_deg")
    errs = r.values(("healthy", *FAMILY_CONDITIONS["weakness"]), "return_error_deg")
    not_returned = np.abs(errs) > limit
    text = f"return error {_fmt(errs, 1)} deg (limit {limit:.1f})"
    if not_returned[-1] and not not_returned[:-1].any():
        return text, "yes"
    return text, "partial" if not_returned[-1] else "no"


def _eval_coact_moment(r: _Results) -> Evaluation:
    seq = ("healthy", *FAMILY_CONDITIONS["coactivation"])
    v = r.values(seq, "peak_moment_nm")
    ok = v[1] < v[0] < v[2] < v[3]
    higher = v[2] > v[0] and v[3] > v[0]
    return _fmt(v, 1) + " N m", "yes" if ok else ("partial" if higher else "no")


def _eval_severe_earlier(r: _Results) -> Evaluation:
    h, s = r.value("healthy", "time_to_peak_flexion_s"), r.value("severe", "time_to_peak_flexion_s")
    return f"{h:.3f} -> {s:.3f} s", "yes" if s < h else "no"


def _eval_rom_constrained(r: _Results) -> Evaluation:
    ratios = r.values(FAMILY_CONDITIONS["spasticity"], "rom_deg") / r.value("healthy", "rom_deg")
    mild_ok = abs(ratios[0] - 1.0) <= r.tol.ratio_abs
    constrained = ratios[1] < 1.0 - r.tol.ratio_abs and ratios[2] < 1.0 - r.tol.ratio_abs
    verdict = "yes" if mild_ok and constrained else ("partial" if constrained else "no")
    return f"ROM ratios mild/moderate/severe {_fmt(ratios)}", verdict


def _eval_severe_mid_range(r: _Results) -> Evaluation:
    healthy_peak = r.value("healthy", "peak_flexion_deg")
    severe = r.value("severe", "peak_flexion_deg")
    return (
        f"{severe:.1f} deg vs mid-range {healthy_peak / 2:.1f} deg",
        "yes" if severe < healthy_peak / 2 else "no",
    )


def _eval_tremor_phase(r: _Results) -> Evaluation:
    v = r.values(("healthy", *FAMILY_CONDITIONS["tremor"]), "peak_flexion_phase_pct")
    ok = float(np.max(np.abs(v - v[0]))) <= r.tol.phase_pct
    return _fmt(v, 1) + " % of cycle", "yes" if ok else "no"


def _eval_tremor_peak_flexion(r: _Results) -> Evaluation:
    v = r.values(("healthy", *FAMILY_CONDITIONS["tremor"]), "peak_flexion_deg")
    largest = int(np.argmax(v)) == len(v) - 1
    verdict = "yes" if largest and _monotone(v, decreasing=False) else ("partial" if largest else "no")
    return _fmt(v, 1) + " deg", verdict


def _eval_tremor_oscillation(r: _Results) -> Evaluation:
    v = r.values(FAMILY_CONDITIONS["tremor"], "tremor_moment_amplitude_nm")
    oi = r.values(("healthy", *FAMILY_CONDITIONS["tremor"]), "oscillation_index")
    ok = _monotone(v, decreasing=False) and _monotone(oi, decreasing=False)
    return f"tremor moment amplitude {_fmt(v)} N m; OI {_fmt(oi, 3)}", "yes" if ok else (
        "partial" if v[-1] > v[0] else "no"
    )


def _eval_tremor_moment_timing(r: _Results) -> Evaluation:
    v = r.values(("healthy", *FAMILY_CONDITIONS["tremor"]), "peak_moment_phase_pct")
    shift = abs(v[-1] - v[0])
    return f"{_fmt(v, 1)} % of cycle", "yes" if shift > 1.0 else "no"


def _eval_tremor_dissociation(r: _Results) -> Evaluation:
    corr = r.values(FAMILY_CONDITIONS["tremor"], "angle_correlation")
    oi = r.values(("healthy", *FAMILY_CONDITIONS["tremor"]), "oscillation_index")
    kin_ok = bool(np.all(corr >= r.tol.preserved_correlation))
    osc_ok = bool(oi[-1] > oi[0])
    text = f"angle r {_fmt(corr, 3)}; OI {oi[0]:.3f} -> {oi[-1]:.3f}"
    return text, "yes" if kin_ok and osc_ok else ("partial" if kin_ok or osc_ok else "no")


def _eval_spasticity_moment_vs_rom(r: _Results) -> Evaluation:
    m = r.value("severe", "peak_moment_nm") / r.value("healthy", "peak_moment_nm")
    rom = r.value("severe", "rom_deg") / r.value("healthy", "rom_deg")
    return f"moment ratio {m:.2f}, ROM ratio {rom:.2f}", "yes" if m < rom else "no"


def _eval_coact_preserved_kinematics(r: _Results) -> Evaluation:
    moments = r.values(("healthy", "coactivation_3"), "peak_moment_nm")
    corr = r.values(FAMILY_CONDITIONS["coactivation"], "angle_correlation")
    up = moments[1] > moments[0]
    kin = bool(np.all(corr >= r.tol.preserved_correlation))
    text = f"peak moment {moments[0]:.1f} -> {moments[1]:.1f} N m; angle r {_fmt(corr, 3)}"
    return text, "yes" if up and kin else ("partial" if up or kin else "no")


def _eval_weakness_conclusion(r: _Results) -> Evaluation:
    m = r.values(("healthy", "weakness_60"), "peak_moment_nm")
    rom = r.values(("healthy", "weakness_60"), "rom_deg")
    ok_m, ok_r = m[1] < m[0], rom[1] < rom[0]
    return f"peak moment {_fmt(m, 1)} N m; ROM {_fmt(rom, 1)} deg", "yes" if ok_m and ok_r else (
        "partial" if ok_m or ok_r else "no"
    )


def _eval_coact_less_steep(r: _Results) -> Evaluation:
    c, w = _family_drop(r, "coactivation"), _family_drop(r, "weakness")
    return f"MQI drop co-activation {c:.1f} vs weakness {w:.1f}", "yes" if c < w else "no"


def _eval_spasticity_large_drop(r: _Results) -> Evaluation:
    drops = {f: _family_drop(r, f) for f in FAMILY_CONDITIONS}
    order = sorted(drops, key=drops.get, reverse=True)
    text = "MQI drops " + ", ".join(f"{f} {drops[f]:.1f}" for f in order)
    return text, "yes" if order.index("spasticity") <= 1 else "no"


def _eval_severe_similar(r: _Results) -> Evaluation:
    s, w = r.score("spasticity", "severe", "mqi"), r.score("weakness", "weakness_60", "mqi")
    return f"severe spasticity {s:.1f} vs weakness -60 % {w:.1f}", (
        "yes" if abs(s - w) <= r.tol.similar_mqi_points else "no"
    )


def _eval_tremor_smallest(r: _Results) -> Evaluation:
    drops = {f: _family_drop(r, f) for f in FAMILY_CONDITIONS}
    smallest = min(drops, key=drops.get)
    return "MQI drops " + ", ".join(f"{f} {v:.1f}" for f, v in drops.items()), (
        "yes" if smallest == "tremor" else "no"
    )


def _eval_tremor_stability_driven(r: _Results) -> Evaluation:
    cond = FAMILY_CONDITIONS["tremor"][-1]
    drops = {
        c: r.score("tremor", "healthy", f"{c}_score") - r.score("tremor", cond, f"{c}_score")
        for c in COMPONENTS
    }
    biggest = max(drops, key=drops.get)
    return "score drops " + ", ".join(f"{c} {v:.3f}" for c, v in drops.items()), (
        "yes" if biggest == "stability" else "no"
    )


def _eval_severity_differentiation(r: _Results) -> Evaluation:
    ok = []
    for family, conds in FAMILY_CONDITIONS.items():
        ok.append(_monotone(r.scores_of(family, ("healthy", *conds), "mqi"), decreasing=True))
    n = sum(ok)
    return f"MQI strictly decreasing with severity in {n} of {len(ok)} families", (
        "yes" if n == len(ok) else ("partial" if n else "no")
    )


def _driven(r: _Results, muscles: Sequence[str]) -> list[str]:
    """Muscles with a non-zero healthy excitation (absent muscles are not driven, §2.1)."""
    driven = [m for m in muscles if r.value("healthy", f"{m}_peak_excitation") > 0]
    if not driven:
        raise _MissingData(f"a driven muscle among {list(muscles)}")
    return driven


def _excitation_ratios(
    r: _Results, muscles: Sequence[str], conditions: Sequence[str], kind: str
) -> np.ndarray:
    """(muscle, condition) ratios of peak or mean excitation to healthy."""
    return np.array(
        [
            [
                r.value(c, f"{m}_{kind}_excitation") / r.value("healthy", f"{m}_{kind}_excitation")
                for c in conditions
            ]
            for m in muscles
        ]
    )


def _eval_weakness_inputs(r: _Results) -> Evaluation:
    flexors = _driven(r, FLEXORS)
    ratios = _excitation_ratios(r, flexors, _W, "peak")
    target = np.array([0.8, 0.6, 0.4])
    phase = np.array(
        [[r.value(c, f"{m}_peak_excitation_phase_pct") for c in ("healthy", *_W)] for m in flexors]
    )
    scaled = bool(np.all(np.abs(ratios - target) <= r.tol.input_ratio_abs))
    timed = bool(np.all(np.abs(phase - phase[:, :1]) <= 1.0))
    text = "; ".join(f"{m} peak ratios {_fmt(row)}" for m, row in zip(flexors, ratios, strict=True))
    return text, "yes" if scaled and timed else ("partial" if scaled or timed else "no")


def _eval_weakness_antagonist(r: _Results) -> Evaluation:
    ext = _driven(r, EXTENSORS)
    ratios = np.concatenate([_excitation_ratios(r, ext, _W, k).ravel() for k in ("peak", "mean")])
    ok = bool(np.all(np.abs(ratios - 1.0) <= r.tol.input_ratio_abs))
    return f"{', '.join(ext)} peak/mean ratios {_fmt(ratios)}", "yes" if ok else "no"


def _eval_coact_inputs(r: _Results) -> Evaluation:
    flexors, ext = _driven(r, FLEXORS), _driven(r, EXTENSORS)
    f_ratios = _excitation_ratios(r, flexors, _C, "peak")
    e_ratios = _excitation_ratios(r, ext, _C, "peak")
    f_ok = bool(np.all(np.abs(f_ratios - 1.0) <= r.tol.input_ratio_abs))
    e_ok = bool(np.all(np.abs(e_ratios - np.array([1.2, 1.4, 1.6])) <= r.tol.input_ratio_abs))
    text = f"flexor peak ratios {_fmt(f_ratios.ravel())}; extensor {_fmt(e_ratios.ravel())}"
    return text, "yes" if f_ok and e_ok else ("partial" if f_ok else "no")


def _eval_coact_deviation_location(r: _Results) -> Evaluation:
    peak_phase = r.value("healthy", "peak_flexion_phase_pct")
    where = r.values(_C, "angle_max_deviation_phase_pct")
    size = r.values(_C, "angle_max_deviation_deg")
    ends = r.values(_C, "angle_end_deviation_deg")
    mid = bool(np.all((where >= 10.0) & (where <= peak_phase)))
    small_ends = bool(np.all(ends < r.tol.end_deviation_fraction * size))
    text = (
        f"largest deviation at {_fmt(where, 0)} % (flexion phase ends {peak_phase:.0f} %); "
        f"ends {_fmt(ends, 1)} deg"
    )
    return text, "yes" if mid and small_ends else ("partial" if mid or small_ends else "no")


def _eval_coact_moment_timing(r: _Results) -> Evaluation:
    v = r.values(("healthy", *_C), "peak_moment_phase_pct")
    return f"{_fmt(v, 1)} % of cycle", "yes" if abs(v[-1] - v[0]) > 1.0 else "no"


def _eval_spasticity_duration(r: _Results) -> Evaluation:
    v = r.values(("healthy", *_S), "half_peak_moment_duration_s")
    ok = _monotone(v, decreasing=True)
    return _fmt(v, 3) + " s", "yes" if ok else ("partial" if v[-1] < v[0] else "no")


def _eval_tremor_mean_activation(r: _Results) -> Evaluation:
    muscles = _driven(r, (*FLEXORS, *EXTENSORS))
    ratios = _excitation_ratios(r, muscles, _T, "mean")
    ok = bool(np.all(np.abs(ratios - 1.0) <= r.tol.ratio_abs))
    return f"mean excitation ratios {_fmt(ratios.ravel())}", "yes" if ok else "no"


def _eval_tremor_kinematic_oscillation(r: _Results) -> Evaluation:
    fa = r.values(_T, "tremor_angle_frequency_hz")
    fm = r.values(_T, "tremor_moment_frequency_hz")
    amp = r.values(_T, "tremor_angle_amplitude_deg")
    periodic = bool(np.all(np.abs(fa - fm) <= 0.2))
    growing = _monotone(amp, decreasing=False)
    text = f"angle oscillation {_fmt(amp, 3)} deg at {_fmt(fa)} Hz (moment {_fmt(fm)} Hz)"
    return text, "yes" if periodic and growing else ("partial" if periodic else "no")


_W = FAMILY_CONDITIONS["weakness"]
_C = FAMILY_CONDITIONS["coactivation"]
_S = FAMILY_CONDITIONS["spasticity"]
_T = FAMILY_CONDITIONS["tremor"]

#: Every evaluable claim of the paper's §3 Results, §4 Discussion (result statements) and §5 Conclusions.
CLAIMS: tuple[Claim, ...] = (
    Claim(
        "A1",
        "§3.1",
        "qualitative",
        "Weakness scaled flexor activation by -20/-40/-60 % with unchanged timing",
        "proportional, same timing",
        "flexor peak excitation ratios within input_ratio_abs of 0.8/0.6/0.4, peak phase within 1 %",
        _eval_weakness_inputs,
    ),
    Claim(
        "A2",
        "§3.1",
        "qualitative",
        "Antagonist activation showed no relevant differences between weakness conditions",
        "no difference",
        "extensor peak and mean excitation ratios within input_ratio_abs of 1",
        _eval_weakness_antagonist,
    ),
    Claim(
        "W1",
        "§3.1.1",
        "qualitative",
        "Maximum elbow flexion decreased monotonically with weakness",
        "85.2, 64.8, 53.7, 43.7 deg",
        "strictly decreasing (partial: lower at -60 % only)",
        _trend_claim("peak_flexion_deg", _W, decreasing=True),
    ),
    Claim(
        "W2",
        "§3.1.1",
        "quantitative",
        "Peak flexion 85.2 -> 64.8, 53.7, 43.7 deg (Table 3)",
        "ratios 0.76, 0.63, 0.51",
        "ratios to healthy within ratio_abs",
        _ratio_claim("peak_flexion_deg", _W, (64.83 / 85.18, 53.67 / 85.18, 43.69 / 85.18)),
    ),
    Claim(
        "W3",
        "§3.1.1",
        "qualitative",
        "Time to maximum flexion progressively decreased with weakness",
        "1.319, 1.233, 1.103, 0.793 s",
        "strictly decreasing",
        _trend_claim("time_to_peak_flexion_s", _W, decreasing=True),
    ),
    Claim(
        "W4",
        "§3.1.1",
        "quantitative",
        "Flexion peak 5-8 % (of the cycle) earlier at -40 % and -60 %",
        "5-8 %",
        "both shifts within 4.5-8.5 % of the cycle",
        _eval_peak_phase_earlier,
    ),
    Claim(
        "W5",
        "§3.1.1",
        "qualitative",
        "Full return to the starting position not achieved at -60 % only",
        "not returned at -60 %",
        "|final - initial angle| > return_fraction_of_rom x healthy ROM",
        _eval_return,
    ),
    Claim(
        "W6",
        "§3.1.2",
        "quantitative",
        "A 20 % activation reduction gave ~40 % lower peak moment (nonlinear)",
        "40 %",
        "reduction within ratio_abs of 40 % (partial: more than proportional, > 20 %)",
        _eval_nonlinear_moment,
    ),
    Claim(
        "W7",
        "§3.1.2",
        "quantitative",
        "Peak net moment 74.4 -> 44.4, 30.1, 17.4 N m",
        "ratios 0.60, 0.40, 0.23",
        "ratios to healthy within ratio_abs",
        _ratio_claim("peak_moment_nm", _W, (44.43 / 74.41, 30.07 / 74.41, 17.38 / 74.41)),
    ),
    Claim(
        "W8",
        "§3.1.2",
        "qualitative",
        "Time to peak net moment shifts earlier with weakness (1.34 -> 0.85 s)",
        "1.34 s -> 0.85 s",
        "strictly decreasing",
        _trend_claim("time_to_peak_moment_s", _W, decreasing=True),
    ),
    Claim(
        "A3",
        "§3.2",
        "qualitative",
        "Co-activation: agonist activation identical, triceps +20/+40/+60 %",
        "flexors unchanged; triceps 1.2/1.4/1.6",
        "ratios within input_ratio_abs (partial: flexors unchanged only)",
        _eval_coact_inputs,
    ),
    Claim(
        "C1",
        "§3.2",
        "qualitative",
        "Co-activation progressively enlarged flexion excursion (largest at +60 %)",
        "increasing ROM",
        "ROM strictly increasing",
        _trend_claim("rom_deg", _C, decreasing=False),
    ),
    Claim(
        "C2",
        "§3.2",
        "qualitative",
        "Co-activation raised peak moment at +40/+60 %, lowered it at +20 %",
        "74.4; 68.7, 104.9, 117.6 N m",
        "+20 % < healthy < +40 % < +60 % (partial: +40/+60 % above healthy)",
        _eval_coact_moment,
    ),
    Claim(
        "C3",
        "§3.2",
        "quantitative",
        "Peak moment at +40 % and +60 %: 104.9 and 117.6 N m",
        "ratios 1.41, 1.58",
        "ratios to healthy within ratio_abs",
        _ratio_claim("peak_moment_nm", _C[1:], (104.9 / 74.4, 117.6 / 74.4)),
    ),
    Claim(
        "C4",
        "§3.2",
        "qualitative",
        "Co-activation: minimal differences at initiation/termination, largest in mid-flexion",
        "largest mid-flexion",
        "largest angle deviation between 10 % and the healthy peak-flexion phase; "
        "end deviation < end_deviation_fraction x largest",
        _eval_coact_deviation_location,
    ),
    Claim(
        "C5",
        "abstract",
        "qualitative",
        "Increased co-activation altered joint moment timing",
        "altered timing",
        "|peak-moment phase shift| at +60 % > 1 % of cycle",
        _eval_coact_moment_timing,
    ),
    Claim(
        "S1",
        "§3.3",
        "qualitative",
        "Peak flexion decreased progressively with spasticity severity",
        "decreasing",
        "strictly decreasing",
        _trend_claim("peak_flexion_deg", _S, decreasing=True),
    ),
    Claim(
        "S2",
        "§3.3",
        "qualitative",
        "Earlier peak flexion in severe spasticity",
        "earlier",
        "time to peak flexion severe < healthy",
        _eval_severe_earlier,
    ),
    Claim(
        "S3",
        "§3.3",
        "qualitative",
        "Mild spasticity similar to healthy; moderate/severe constrained ROM",
        "mild ~ healthy",
        "mild ROM ratio within ratio_abs of 1, moderate/severe below 1 - ratio_abs",
        _eval_rom_constrained,
    ),
    Claim(
        "S4",
        "§3.3",
        "qualitative",
        "Severe spasticity: the elbow did not reach mid-range flexion",
        "< mid-range",
        "severe peak flexion < half the healthy peak",
        _eval_severe_mid_range,
    ),
    Claim(
        "S5",
        "§3.3",
        "qualitative",
        "Peak net moment decreased monotonically with spasticity severity",
        "76.5, 67.5, 48.4, 19.4 N m",
        "strictly decreasing",
        _trend_claim("peak_moment_nm", _S, decreasing=True),
    ),
    Claim(
        "S6",
        "§3.3/Table 4",
        "quantitative",
        "Spasticity peak moments 67.5, 48.4, 19.4 N m",
        "ratios 0.88, 0.63, 0.25",
        "ratios to healthy within ratio_abs",
        _ratio_claim("peak_moment_nm", _S, (67.47 / 76.48, 48.40 / 76.48, 19.41 / 76.48)),
    ),
    Claim(
        "S7",
        "§3.3",
        "qualitative",
        "Spasticity: shorter durations of elevated flexion moment",
        "shorter",
        "time at or above half the own peak moment strictly decreasing",
        _eval_spasticity_duration,
    ),
    Claim(
        "A4",
        "§3.4",
        "qualitative",
        "Tremor: mean activation level similar in all conditions",
        "similar",
        "mean excitation ratios to healthy within ratio_abs of 1",
        _eval_tremor_mean_activation,
    ),
    Claim(
        "T1",
        "§3.4.1",
        "qualitative",
        "Tremor: peak flexion at similar phases of the cycle",
        "similar",
        "all within phase_pct of healthy",
        _eval_tremor_phase,
    ),
    Claim(
        "T2",
        "§3.4.1",
        "qualitative",
        "Higher peak flexion at higher tremor, largest at 60 %",
        "increasing",
        "strictly increasing (partial: largest at 60 %)",
        _eval_tremor_peak_flexion,
    ),
    Claim(
        "T3",
        "§3.4.2",
        "qualitative",
        "Peak net moment increased progressively from healthy to tremor 60 %",
        "74.41, 74.44, 77.17, 81.50 N m",
        "strictly increasing",
        _trend_claim("peak_moment_nm", _T, decreasing=False),
    ),
    Claim(
        "T4",
        "§3.4.2",
        "qualitative",
        "Oscillatory moment fluctuations increased with tremor intensity",
        "increasing",
        "tremor amplitude and OI strictly increasing",
        _eval_tremor_oscillation,
    ),
    Claim(
        "T5",
        "§3.4.2",
        "qualitative",
        "Timing of the peak net moment shifted with tremor severity",
        "shift",
        "|peak-moment phase shift| at 60 % > 1 % of cycle",
        _eval_tremor_moment_timing,
    ),
    Claim(
        "T6",
        "§4/§5",
        "qualitative",
        "Tremor keeps angle trajectories near healthy while moments oscillate",
        "kinematics preserved",
        "angle r >= preserved_correlation and OI above healthy",
        _eval_tremor_dissociation,
    ),
    Claim(
        "T7",
        "abstract",
        "qualitative",
        "Tremor generated periodic fluctuations in joint kinematics",
        "periodic",
        "angle oscillates at the moment's tremor frequency (within 0.2 Hz), amplitude increasing",
        _eval_tremor_kinematic_oscillation,
    ),
    Claim(
        "D1",
        "§4",
        "qualitative",
        "Severe spasticity: peak moment decreased proportionally more than ROM",
        "moment 0.25 vs kinematic 0.54 (Table 4)",
        "moment ratio < ROM ratio",
        _eval_spasticity_moment_vs_rom,
    ),
    Claim(
        "D2",
        "§5",
        "qualitative",
        "Weakness reduced joint moment generation and movement amplitude",
        "both reduced",
        "peak moment and ROM lower at -60 %",
        _eval_weakness_conclusion,
    ),
    Claim(
        "D3",
        "§5",
        "qualitative",
        "Co-activation increased net moments with relatively preserved kinematics",
        "moment up, kinematics preserved",
        "peak moment up at +60 %, angle r >= preserved_correlation",
        _eval_coact_preserved_kinematics,
    ),
    Claim(
        "M1",
        "§3.5.1",
        "quantitative",
        "Weakness MQI ~79 -> 55, 44, 34",
        "79, 55, 44, 34",
        "within mqi_points and strictly decreasing (partial: decreasing)",
        _mqi_values_claim("weakness", (79, 55, 44, 34)),
    ),
    Claim(
        "M2",
        "§3.5.2",
        "quantitative",
        "Co-activation MQI ~76 -> 69, 58, 52",
        "76, 69, 58, 52",
        "within mqi_points and strictly decreasing (partial: decreasing)",
        _mqi_values_claim("coactivation", (76, 69, 58, 52)),
    ),
    Claim(
        "M3",
        "§3.5.2",
        "qualitative",
        "Co-activation MQI decline less steep than weakness",
        "24.8 vs 45.5 points (Table 4)",
        "MQI drop (healthy - level 3) smaller than weakness (healthy - 60 %)",
        _eval_coact_less_steep,
    ),
    Claim(
        "M4",
        "§3.5.3",
        "quantitative",
        "Spasticity MQI 76 -> 69, 55, 33",
        "76, 69, 55, 33",
        "within mqi_points and strictly decreasing (partial: decreasing)",
        _mqi_values_claim("spasticity", (76, 69, 55, 33)),
    ),
    Claim(
        "M5",
        "§3.5.3",
        "qualitative",
        "Spasticity showed one of the largest MQI decreases",
        "43.7 points",
        "spasticity drop among the two largest families",
        _eval_spasticity_large_drop,
    ),
    Claim(
        "M6",
        "§3.5.3",
        "qualitative",
        "Severe spasticity MQI similar to severe weakness",
        "32.7 vs 33.6",
        "within similar_mqi_points",
        _eval_severe_similar,
    ),
    Claim(
        "M7",
        "§3.5.4",
        "quantitative",
        "Tremor MQI ~75 -> 74, 71, 66",
        "75, 74, 71, 66",
        "within mqi_points and strictly decreasing (partial: decreasing)",
        _mqi_values_claim("tremor", (75, 74, 71, 66)),
    ),
    Claim(
        "M8",
        "§3.5.4",
        "qualitative",
        "Tremor had the smallest MQI decrease",
        "9.2 points",
        "tremor has the smallest family drop",
        _eval_tremor_smallest,
    ),
    Claim(
        "M9",
        "§3.5.4",
        "qualitative",
        "Tremor MQI decrease primarily driven by the stability component",
        "stability",
        "stability score has the largest drop at tremor 60 %",
        _eval_tremor_stability_driven,
    ),
    Claim(
        "M10",
        "§5/abstract",
        "qualitative",
        "The MQI differentiated severity levels within each mechanism",
        "all families decreasing",
        "MQI strictly decreasing with severity in every family",
        _eval_severity_differentiation,
    ),
)


def _one_row_per_scenario(outcomes: pd.DataFrame, participant_id: str) -> pd.DataFrame:
    """A participant's wide outcomes indexed by scenario; a scenario occurring twice is an error."""
    own = outcomes[outcomes["participant_id"] == participant_id]
    dup = own["scenario"][own["scenario"].duplicated()].unique().tolist()
    if dup:
        raise ValueError(
            f"outcomes: participant {participant_id!r} has more than one row for scenario(s) {dup}"
        )
    return own.set_index("scenario")


def compare_claims(
    outcomes: pd.DataFrame,
    scores: pd.DataFrame,
    *,
    participant_id: str,
    scenario_map: Mapping[str, str] | None = None,
    family_map: Mapping[str, str] | None = None,
    tolerances: ClaimTolerances | None = None,
    claims: Sequence[Claim] | None = None,
) -> pd.DataFrame:
    """Evaluate the paper's claims on one participant's results (the representative one, as in the paper).

    Args:
        outcomes: wide outcomes (``emgsim.outcomes.outcomes_wide``) with ``participant_id, scenario`` and the
            measures; tidy input is pivoted.
        scores: MQI component scores (``emgsim.mqi.component_scores``) with an ``mqi`` column.
        participant_id: whose results to use.
        scenario_map: paper condition id -> our scenario id (default identity).
        family_map: paper family -> our family label (default identity).
        tolerances: decision rules (:class:`ClaimTolerances`).
        claims: the claims (default :data:`CLAIMS`).

    Returns:
        One row per claim: ``claim_id, section, kind, claim, paper_value, our_value, reproduced`` (``yes``,
        ``partial``, ``no`` or ``not evaluated`` when a needed result is missing, named in ``our_value``),
        ``rule``.
    """
    if "measure" in outcomes.columns:
        from emgsim.outcomes import outcomes_wide

        outcomes = outcomes_wide(outcomes)
    for name, table, cols in (
        ("outcomes", outcomes, ("participant_id", "scenario")),
        ("scores", scores, ("participant_id", "family", "scenario", "mqi")),
    ):
        missing = [c for c in cols if c not in table.columns]
        if missing:
            raise ValueError(f"compare_claims: {name} lacks column(s) {missing}")
    own = outcomes[outcomes["participant_id"] == participant_id]
    if own.empty:
        raise ValueError(f"compare_claims: no outcomes for participant {participant_id!r}")
    own_scores = scores[scores["participant_id"] == participant_id]
    results = _Results(
        outcomes=_one_row_per_scenario(own, participant_id),
        scores=own_scores.set_index(["family", "scenario"]),
        scenario_map=dict(scenario_map or {}),
        family_map=dict(family_map or {}),
        tol=tolerances or ClaimTolerances(),
    )
    rows = []
    for claim in CLAIMS if claims is None else claims:
        try:
            our_value, verdict = claim.evaluate(results)
        except _MissingData as exc:
            our_value, verdict = f"missing: {exc}", "not evaluated"
        rows.append(
            {
                "claim_id": claim.claim_id,
                "section": claim.section,
                "kind": claim.kind,
                "claim": claim.text,
                "paper_value": claim.paper_value,
                "our_value": our_value,
                "reproduced": verdict,
                "rule": claim.rule,
            }
        )
    return pd.DataFrame(rows)


def comparison_markdown(claims: pd.DataFrame, *, participant_id: str) -> str:
    """``results/paper/comparison.md``: the claims table with a summary count of verdicts."""
    counts = claims["reproduced"].value_counts()
    order = ("yes", "partial", "no", "not evaluated")
    summary = ", ".join(f"{counts.get(k, 0)} {k}" for k in order)
    lines = [
        "# The paper's claims against our results",
        "",
        f"Participant {participant_id}; {len(claims)} claims: {summary}. Decision rules are in the `rule` "
        "column (thresholds from config `claims`); the model is never tuned per scenario.",
        "",
        render_table(claims, "md"),
    ]
    return "\n".join(lines)


# ----------------------------------------------------------------------------------------------------------
# Tables 3-4 beside the paper's values, and cohort summaries


def table3_comparison(
    outcomes: pd.DataFrame,
    table3: pd.DataFrame,
    *,
    participant_id: str,
    scenario_map: Mapping[str, str] | None = None,
) -> pd.DataFrame:
    """Our Table 3 (peak flexion, time to peak, weakness) beside the paper's, for one participant.

    Returns:
        ``condition, peak_flexion_deg, peak_flexion_deg_paper, time_to_peak_s, time_to_peak_s_paper``; our
        values are NaN for a scenario we did not simulate.
    """
    if "measure" in outcomes.columns:
        from emgsim.outcomes import outcomes_wide

        outcomes = outcomes_wide(outcomes)
    own = _one_row_per_scenario(outcomes, participant_id)
    smap = dict(scenario_map or {})
    rows = []
    for _, r in table3.iterrows():
        s = smap.get(r["condition"], r["condition"])
        have = s in own.index
        rows.append(
            {
                "condition": r["condition"],
                "peak_flexion_deg": float(own.loc[s, "peak_flexion_deg"]) if have else np.nan,
                "peak_flexion_deg_paper": float(r["peak_flexion_deg"]),
                "time_to_peak_s": float(own.loc[s, "time_to_peak_flexion_s"]) if have else np.nan,
                "time_to_peak_s_paper": float(r["time_to_peak_s"]),
            }
        )
    return pd.DataFrame(rows)


def table4_comparison(
    scores: pd.DataFrame,
    table4: pd.DataFrame,
    *,
    participant_id: str,
    scenario_map: Mapping[str, str] | None = None,
    family_map: Mapping[str, str] | None = None,
) -> pd.DataFrame:
    """Our Table 4 (MQI and components) beside the paper's, for one participant.

    Args:
        scores: component scores with ``mqi`` (``emgsim.mqi``).
        table4: the paper's Table 4.
        participant_id: whose scores.
        scenario_map: paper condition -> our scenario id.
        family_map: paper family -> our family label.

    Returns:
        ``family, condition`` then for each of ``mqi``, the three scores, ``peak_elbow_moment_nm`` and
        ``oscillation_index`` our value and ``<name>_paper``.
    """
    own = scores[scores["participant_id"] == participant_id].set_index(["family", "scenario"])
    smap, fmap = dict(scenario_map or {}), dict(family_map or {})
    ours_of = {
        "mqi": "mqi",
        "kinematic_score": "kinematic_score",
        "moment_score": "moment_score",
        "stability_score": "stability_score",
        "peak_elbow_moment_nm": "peak_moment_nm",
        "oscillation_index": "oscillation_index",
    }
    rows = []
    for _, r in table4.iterrows():
        key = (fmap.get(r["family"], r["family"]), smap.get(r["condition"], r["condition"]))
        row: dict[str, object] = {"family": r["family"], "condition": r["condition"]}
        for paper_col, our_col in ours_of.items():
            have = key in own.index and our_col in own.columns
            row[paper_col] = float(own.loc[key, our_col]) if have else np.nan
            row[f"{paper_col}_paper"] = float(r[paper_col])
        rows.append(row)
    return pd.DataFrame(rows)


def cohort_summary(
    df: pd.DataFrame, *, group_columns: Sequence[str], value_columns: Sequence[str], decimals: int = 2
) -> pd.DataFrame:
    """Mean ± SD over participants (cohort versions of the tables).

    Args:
        df: one row per participant x group (e.g. ``scenario``).
        group_columns: columns identifying a row of the summary (e.g. ``["family", "scenario"]``).
        value_columns: numeric columns to summarise.
        decimals: decimals of the ``"mean ± sd"`` text.

    Returns:
        ``group_columns``, ``n`` (participants), then per value column ``<col>_mean``, ``<col>_sd`` (sample
        SD, NaN for n = 1) and ``<col>`` as text ``"mean ± sd"``; groups in order of first appearance.
    """
    missing = [c for c in (*group_columns, *value_columns) if c not in df.columns]
    if missing:
        raise ValueError(f"cohort_summary: missing column(s) {missing}")
    grouped = df.groupby(list(group_columns), sort=False)
    out = grouped.size().rename("n").reset_index()
    for c in value_columns:
        mean = grouped[c].mean().to_numpy()
        sd = grouped[c].std(ddof=1).to_numpy()
        out[f"{c}_mean"] = mean
        out[f"{c}_sd"] = sd
        out[c] = [
            f"{m:.{decimals}f} ± {s:.{decimals}f}" if np.isfinite(s) else f"{m:.{decimals}f}"
            for m, s in zip(mean, sd, strict=True)
        ]
    return out


def build_tables(
    outcomes: pd.DataFrame,
    scores: pd.DataFrame,
    *,
    participant_id: str,
    table3: pd.DataFrame,
    table4: pd.DataFrame,
    literature: Mapping,
    scenario_map: Mapping[str, str] | None = None,
    family_map: Mapping[str, str] | None = None,
) -> dict[str, pd.DataFrame]:
    """Every table of the paper from our results, beside the paper's values where it has them.

    Args:
        outcomes: tidy or wide outcomes of all participants (``emgsim.outcomes``).
        scores: component scores with ``mqi`` of all participants (``emgsim.mqi``).
        participant_id: the representative participant (§3.1) for Tables 3-4.
        table3: the paper's Table 3.
        table4: the paper's Table 4.
        literature: :func:`load_literature_tables` output (Tables 1-2).
        scenario_map: paper condition -> our scenario id.
        family_map: paper family -> our family label.

    Returns:
        ``table1``, ``table2`` (literature), ``table3``, ``table4`` (representative participant beside the
        paper), ``table3_cohort``, ``table4_cohort`` (mean ± SD over participants).
    """
    if "measure" in outcomes.columns:
        from emgsim.outcomes import outcomes_wide

        outcomes = outcomes_wide(outcomes)
    frames = literature_table_frames(literature)
    frames["table3"] = table3_comparison(
        outcomes, table3, participant_id=participant_id, scenario_map=scenario_map
    )
    frames["table4"] = table4_comparison(
        scores, table4, participant_id=participant_id, scenario_map=scenario_map, family_map=family_map
    )
    smap = dict(scenario_map or {})
    weak = [smap.get(c, c) for c in table3["condition"]]
    t3_rows = outcomes[outcomes["scenario"].isin(weak)]
    frames["table3_cohort"] = cohort_summary(
        t3_rows, group_columns=["scenario"], value_columns=["peak_flexion_deg", "time_to_peak_flexion_s"]
    )
    frames["table4_cohort"] = cohort_summary(
        scores,
        group_columns=["family", "scenario"],
        value_columns=["mqi", *SCORE_COLUMNS, "peak_moment_nm", "oscillation_index"],
        decimals=3,
    )
    return frames


def write_table_files(frames: Mapping[str, pd.DataFrame], out_dir: Path, *, decimals: int = 3) -> list[Path]:
    """Write each table as ``<name>.csv``, ``<name>.md`` and ``<name>.tex`` (UTF-8, ``\\n`` line ends).

    Args:
        frames: name -> table (e.g. from :func:`build_tables`).
        out_dir: output folder (created if missing).
        decimals: decimals of float cells.

    Returns:
        The written paths, in order.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for name, frame in frames.items():
        for fmt in ("csv", "md", "tex"):
            path = out_dir / f"{name}.{fmt}"
            path.write_text(render_table(frame, fmt, decimals=decimals), encoding="utf-8", newline="\n")
            written.append(path)
    return written
