"""Screening outputs for readers: ``selection.md`` (why the representative was chosen) and the heat map of
every criterion's margin (``heatmap.png``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pandas as pd

from emgsim.study.screening import (
    ALL_TRIALS,
    CRITERIA,
    TIE_RULE,
    ScreeningSpec,
    Selection,
    _threshold,
    distances_to_median,
)


def _fmt(x: float) -> str:
    return "n/a" if not math.isfinite(x) else f"{x:.4g}"


def _no_motion(angle_range_deg: float) -> str:
    if not math.isfinite(angle_range_deg):
        return "no elbow angle recorded"
    return f"angle range {_fmt(angle_range_deg)} deg: the angle does not move"


def selection_markdown(
    *,
    selection: Selection,
    summary: pd.DataFrame,
    metrics: pd.DataFrame,
    used: Sequence[str],
    dropped: Sequence[str],
    selected_cycles: pd.DataFrame,
    spec: ScreeningSpec,
    table: pd.DataFrame | None = None,
) -> str:
    """``selection.md``: which dataset was chosen and why, with the numbers.

    ``table`` (``screening.tsv``) adds the cycle-plausibility rows, the per-trial criteria that could not be
    evaluated on the data, and the dynamic-consistency rows, each with its note.
    """
    pid = selection.participant_id
    cyc = selected_cycles.set_index("participant_id").loc[pid]
    how = {
        "median_closest": "it passes every evaluated criterion and is, among the passing datasets, the "
        "closest "
        "to the cohort median of the screening metrics (typical, not best; paper §3.1)",
        "override": "it was set explicitly by `screening.representative` in config/config.yaml (override)",
        "flagged_median_closest": "NO dataset passes every criterion; `screening.allow_flagged: true` let "
        "the "
        "workflow continue with the dataset closest to the cohort median. Its outputs are FLAGGED",
    }[selection.reason]
    lines = [
        "# Representative dataset (paper §3.1)",
        "",
        f"**{pid}** was chosen: {how}.",
        "",
        f"- typical cycle: trial `{cyc['trial']}`, cycle {int(cyc['cycle'])} (distance to the participant's "
        f"median cycle {_fmt(float(cyc['distance_to_median']))}), initial angle "
        f"{_fmt(float(cyc['initial_angle_deg']))} deg",
        f"- distance to the cohort median: {_fmt(selection.distance_to_cohort_median)} (RMS robust z-score "
        f"over {len(used)} metrics: {', '.join(used) or 'none'})",
        f"- flagged: {'yes (' + selection.failing_criteria + ')' if selection.flagged else 'no'}",
    ]
    if selection.tied_with:
        lines.append(
            f"- tie: {', '.join(selection.tied_with)} {'is' if len(selection.tied_with) == 1 else 'are'} "
            f"as close to the cohort median as {pid}; broken by the tie rule: {TIE_RULE}"
        )
    if selection.excluded_no_motion:
        ranges = summary.set_index("participant_id")["angle_range_deg"].astype(float)
        why = [f"{p} ({_no_motion(float(ranges[p]))})" for p in selection.excluded_no_motion]
        lines.append(
            f"- left out of the automatic choice: {', '.join(why)}; without a moving elbow angle a "
            "dataset cannot represent the paper's kinematic claims, and another candidate has one (an angle "
            "moves when its range over the cycles reaches segmentation.min_excursion_deg)"
        )
    if dropped:
        lines.append(
            f"- metrics without spread across the cohort (not used for ranking): {', '.join(dropped)}"
        )
    not_eval = sorted({c for s in summary["not_evaluated"] for c in s.split(";") if c})
    if not_eval:
        lines.append(
            f"- not evaluated (never counted as passed): {', '.join(not_eval)}; the forward-dynamics check "
            "runs once the baseline simulation exists, the dynamic-consistency check in rule `screening`; "
            "per-trial criteria the data do not allow are listed with their reason below"
        )
    kinematics = all(c in summary.columns for c in ("angle_range_deg", "n_passing_cycles"))
    extra_head, extra_rule = (" angle range (deg) | passing cycles |", "---|---|") if kinematics else ("", "")
    lines += [
        "",
        "## Participants",
        "",
        "| participant | trials | evaluated | failed | failing criteria (rows) |"
        + extra_head
        + " distance to "
        "median | chosen |",
        "|---|---|---|---|---|" + extra_rule + "---|---|",
    ]
    dist, _, _ = distances_to_median(metrics)
    for r in summary.to_dict("records"):
        extra = f" {_fmt(float(r['angle_range_deg']))} | {int(r['n_passing_cycles'])} |" if kinematics else ""
        distance = _fmt(float(dist.get(r["participant_id"], math.nan)))
        lines.append(
            f"| {r['participant_id']} | {r['n_trials']} | {r['n_evaluated']} | {r['n_failed']} "
            f"| {r['failed_criteria'] or '-'} |{extra} {distance} "
            f"| {'**yes**' if r['participant_id'] == pid else ''} |"
        )
    lines += [
        "",
        "## Screening metrics (median over trials and muscles; they rank typicality)",
        "",
        "| criterion | threshold | " + " | ".join(metrics.index) + " | cohort median |",
        "|---|---|" + "---|" * (len(metrics.index) + 1),
    ]
    for c in metrics.columns:
        _, unit, direction, _, _ = CRITERIA[c]
        unit_text = "" if unit == "-" else f" {unit}"
        thr = f"{'<=' if direction == 'max' else '>='} {_fmt(_threshold(spec, c))}{unit_text}"
        vals = " | ".join(_fmt(float(v)) for v in metrics[c])
        lines.append(f"| {c} | {thr} | {vals} | {_fmt(float(metrics[c].median()))} |")
    if table is not None:
        lines += _plausibility_section(table) + _not_evaluable_section(table)
        rows = table[table["criterion"] == "moment_corr"].sort_values("participant_id")
        if not rows.empty:
            lines += [
                "",
                "## Dynamic consistency (`moment_corr`, median over cycles)",
                "",
                "Per cycle, the Pearson r of the moment inverse dynamics requires along the recorded angle "
                "and the moment the normalised EMG would produce along it; passes if the median is >= "
                f"{_fmt(spec.min_moment_correlation)}.",
                "",
                "| participant | median r | status | note |",
                "|---|---|---|---|",
            ]
            lines += [
                f"| {r.participant_id} | {_fmt(float(r.value))} | {r.status} | {r.note or '-'} |"
                for r in rows.itertuples(index=False)
            ]
    return "\n".join(lines) + "\n"


def _plausibility_section(table: pd.DataFrame) -> list[str]:
    """The cycle-plausibility rows of ``screening.tsv``: the trials with an implausible cycle (or that none
    has)."""
    rows = table[table["criterion"] == "implausible_cycle_frac"]
    if rows.empty:
        return []
    lines = [
        "",
        "## Cycle plausibility (`implausible_cycle_frac`)",
        "",
        "A cycle is implausible when its duration lies outside `segmentation.cycle_duration_s` or deviates "
        "from its trial's median by more than `segmentation.max_cycle_deviation` (flagged in `cycles.tsv`); "
        "it is never the typical cycle, and a trial fails when the share of its cycles that are implausible "
        f"exceeds {_fmt(float(rows['threshold'].iloc[0]))} "
        "(`screening.movement.max_implausible_cycle_frac`).",
        "",
    ]
    flagged = rows[(rows["value"] > 0) | (rows["status"] != "pass")].sort_values(["participant_id", "trial"])
    if flagged.empty:
        return lines + [f"Every cycle of all {len(rows)} trials is plausible."]
    lines += ["| participant | trial | share implausible | status | note |", "|---|---|---|---|---|"]
    lines += [
        f"| {r.participant_id} | {r.trial} | {_fmt(float(r.value))} | {r.status} | {r.note or '-'} |"
        for r in flagged.itertuples(index=False)
    ]
    return lines


def _not_evaluable_section(table: pd.DataFrame) -> list[str]:
    """Per-trial rows the data do not allow (``not_evaluated`` with a reason, e.g. no quiet rest for the
    SNR)."""
    rows = table[(table["status"] == "not_evaluated") & (table["trial"] != ALL_TRIALS)]
    if rows.empty:
        return []
    rows = rows.sort_values(["participant_id", "trial", "criterion", "muscle"])
    return [
        "",
        "## Per-trial criteria not evaluable on the data (never counted as passed)",
        "",
        "| participant | trial | muscle | criterion | reason |",
        "|---|---|---|---|---|",
    ] + [
        f"| {r.participant_id} | {r.trial} | {r.muscle or '-'} | {r.criterion} | {r.note or '-'} |"
        for r in rows.itertuples(index=False)
    ]


# ---------------------------------------------------------------------------------------------------------
# Figure: participants x criteria heat map of margins
# ---------------------------------------------------------------------------------------------------------
def heatmap_figure(table: pd.DataFrame, *, margin_limit: float = 2.0):
    """Participants x criteria heat map of the worst margin to threshold (over trials and muscles).

    The margin is signed (> 0 passes) in units of the threshold (see :func:`margin`). Colours saturate at
    ``+-margin_limit`` (the colour bar's arrows say so); every cell is annotated with its actual worst margin,
    and criteria not evaluated are grey with ``n/e``.
    """
    from matplotlib.colors import Normalize

    from emgsim.report.figures import plt

    participants = sorted(table["participant_id"].unique())
    criteria = [c for c in CRITERIA if c in set(table["criterion"])]
    values = np.full((len(participants), len(criteria)), np.nan)
    text = [["" for _ in criteria] for _ in participants]
    for i, p in enumerate(participants):
        for j, c in enumerate(criteria):
            cell = table[(table["participant_id"] == p) & (table["criterion"] == c)]
            evaluated = cell[cell["status"].isin(["pass", "fail"])]
            if evaluated.empty:
                text[i][j] = "n/e" if (cell["status"] == "not_evaluated").any() else "n/a"
                continue
            worst = float(evaluated["margin"].min()) if evaluated["margin"].notna().all() else math.nan
            failed = bool((evaluated["status"] == "fail").any())
            values[i, j] = worst if math.isfinite(worst) else -margin_limit
            text[i][j] = ("FAIL\n" if failed else "") + (_fmt(worst) if math.isfinite(worst) else "n/a")
    fig, ax = plt.subplots(figsize=(1.0 + 0.85 * len(criteria), 1.2 + 0.55 * len(participants)))
    cmap = plt.get_cmap("RdBu").with_extremes(bad="0.85")
    image = ax.imshow(
        np.ma.masked_invalid(values),
        cmap=cmap,
        aspect="auto",
        norm=Normalize(vmin=-margin_limit, vmax=margin_limit),
    )
    for i in range(len(participants)):
        for j in range(len(criteria)):
            ax.text(j, i, text[i][j], ha="center", va="center", fontsize=6)
    ax.set_xticks(range(len(criteria)), criteria, rotation=45, ha="right")
    ax.set_yticks(range(len(participants)), participants)
    bar = fig.colorbar(image, ax=ax, extend="both")
    bar.set_label("worst margin to threshold\n(units of threshold; > 0 passes)")
    ax.set_title("Dataset screening (paper §3.1): margin to threshold")
    fig.tight_layout()
    return fig
