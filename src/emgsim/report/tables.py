"""The paper's Tables 1-4 regenerated beside its published values, and cohort summaries.

:func:`build_tables` assembles every table; :func:`write_table_files` writes csv, Markdown and LaTeX through
:mod:`emgsim.report.render`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from emgsim.datafiles import atomic_path
from emgsim.reference import literature_table_frames
from emgsim.report.claims import _one_row_per_scenario
from emgsim.report.render import render_table
from emgsim.study.mqi import (
    SCORE_COLUMNS,
)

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
        from emgsim.study.outcomes import outcomes_wide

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
        scores: component scores with ``mqi`` (``emgsim.study.mqi``).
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
        outcomes: tidy or wide outcomes of all participants (``emgsim.study.outcomes``).
        scores: component scores with ``mqi`` of all participants (``emgsim.study.mqi``).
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
        from emgsim.study.outcomes import outcomes_wide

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


def write_table_files(
    frames: Mapping[str, pd.DataFrame], out_dir: Path, *, decimals: int = 3, note: str | None = None
) -> list[Path]:
    """Write each table as ``<name>.csv``, ``<name>.md`` and ``<name>.tex`` (UTF-8, ``\\n`` line ends).

    Args:
        frames: name -> table (e.g. from :func:`build_tables`).
        out_dir: output folder (created if missing).
        decimals: decimals of float cells.
        note: a line written above the table in the ``.md`` (as a paragraph) and ``.tex`` (as a comment)
            files, e.g. the excitation mode that made it; the ``.csv`` stays the bare table.

    Returns:
        The written paths, in order.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for name, frame in frames.items():
        for fmt in ("csv", "md", "tex"):
            path = out_dir / f"{name}.{fmt}"
            text = render_table(frame, fmt, decimals=decimals)
            if note and fmt == "md":
                text = f"{note}\n\n{text}"
            elif note and fmt == "tex":
                text = f"% {note}\n{text}"
            with atomic_path(path) as tmp:
                tmp.write_text(text, encoding="utf-8", newline="\n")
            written.append(path)
    return written
