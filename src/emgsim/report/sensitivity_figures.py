"""Figure of the MQI weight sensitivity (paper §2.7 and §4 name alternative weightings as future work).

:func:`mqi_range_figure` draws, for every family x scenario of one participant, the range of the MQI over the
Dirichlet-sampled weights of ``results/outcomes/mqi_weight_sensitivity.tsv``
(``emgsim.study.mqi.weight_sensitivity``) beside the MQI under the reference (equal) weights and,
optionally, the paper's published value. It uses the style of :mod:`emgsim.report.figures` (family colours
of the paper's Fig. 13, the same MQI axis label) and, like the figures there, builds a
:class:`matplotlib.figure.Figure` without pyplot (nothing global, no file I/O).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from emgsim.report.figures import MQI_LABEL, FigureInputError, family_colour, label_family_groups

__all__ = ["SENSITIVITY_COLUMNS", "mqi_range_figure"]

#: Columns of the weight-sensitivity table the figure reads.
SENSITIVITY_COLUMNS: tuple[str, ...] = (
    "family",
    "scenario",
    "mqi_reference",
    "mqi_mean",
    "mqi_p05",
    "mqi_p95",
)


def _numeric(table: pd.DataFrame, column: str) -> np.ndarray:
    values = pd.to_numeric(table[column], errors="coerce").to_numpy(dtype=float)
    bad = np.flatnonzero(~np.isfinite(values))
    if bad.size:
        row = table.iloc[int(bad[0])]
        raise FigureInputError(
            f"sensitivity: column {column!r} has a non-finite or non-numeric value at family "
            f"{row['family']!r}, scenario {row['scenario']!r}"
        )
    return values


def _one_participant(sensitivity: object, participant_id: str | None) -> pd.DataFrame:
    """The rows of one participant, checked for the columns and for one row per family x scenario."""
    if not isinstance(sensitivity, pd.DataFrame):
        raise FigureInputError(f"sensitivity: expected a pandas DataFrame, got {type(sensitivity).__name__}")
    missing = [c for c in SENSITIVITY_COLUMNS if c not in sensitivity.columns]
    if missing:
        raise FigureInputError(
            f"sensitivity: missing column(s) {missing}; expected the table of "
            "emgsim.study.mqi.weight_sensitivity "
            "(results/outcomes/mqi_weight_sensitivity.tsv)"
        )
    table = sensitivity
    if "participant_id" in table.columns:
        ids = list(dict.fromkeys(table["participant_id"].astype(str)))
        if participant_id is None:
            if len(ids) > 1:
                raise FigureInputError(f"sensitivity: holds participants {ids}; pass participant_id")
        elif participant_id not in ids:
            raise FigureInputError(f"sensitivity: no rows of participant {participant_id!r} (has {ids})")
        else:
            table = table[table["participant_id"].astype(str) == participant_id]
    elif participant_id is not None:
        raise FigureInputError("sensitivity: no participant_id column, so participant_id cannot be selected")
    if table.empty:
        raise FigureInputError("sensitivity: the table has no rows")
    dup = table.duplicated(["family", "scenario"])
    if dup.any():
        row = table[dup].iloc[0]
        raise FigureInputError(
            f"sensitivity: family {row['family']!r}, scenario {row['scenario']!r} occurs more than once"
        )
    return table.reset_index(drop=True)


def mqi_range_figure(
    sensitivity: pd.DataFrame,
    *,
    participant_id: str | None = None,
    paper_mqi: Mapping[tuple[str, str], float] | None = None,
    labels: Mapping[str, str] | None = None,
    baseline: str = "healthy",
    title: str | None = None,
) -> Figure:
    """MQI range under sampled weights per scenario, grouped by family (weight sensitivity of Fig. 13).

    Args:
        sensitivity: the weight-sensitivity table (``family, scenario, mqi_reference, mqi_mean, mqi_p05,
            mqi_p95``, optionally ``participant_id``; ``emgsim.study.mqi.weight_sensitivity``). MQI in points
            (0-100). Families and scenarios are drawn in the table's row order.
        participant_id: the participant to draw (required when the table holds several).
        paper_mqi: optional (family, scenario) -> the paper's published MQI (Table 4), drawn as a black
            diamond; pairs not in the mapping get none.
        labels: scenario name -> tick label (e.g. the level label); default the scenario names.
        baseline: name of the healthy baseline (its marker is hollow).
        title: figure title (default names the participant when given).

    Returns:
        One axes. Per row of the table, at x = 0, 1, ... (families separated by a gap): a vertical line from
        ``mqi_p05`` to ``mqi_p95`` in the family colour (gid ``range:<family>:<scenario>``), a marker at
        ``mqi_reference`` (gid ``reference:...``) and a small tick at ``mqi_mean`` (gid ``mean:...``).

    Raises:
        FigureInputError: not a DataFrame, missing columns, several participants without ``participant_id``,
            a duplicate family x scenario, a non-finite value, or ``mqi_p05 > mqi_p95``.
    """
    table = _one_participant(sensitivity, participant_id)
    values = {c: _numeric(table, c) for c in SENSITIVITY_COLUMNS[2:]}
    inverted = np.flatnonzero(values["mqi_p05"] > values["mqi_p95"])
    if inverted.size:
        row = table.iloc[int(inverted[0])]
        raise FigureInputError(
            f"sensitivity: mqi_p05 > mqi_p95 at family {row['family']!r}, scenario {row['scenario']!r}"
        )
    families = list(dict.fromkeys(table["family"].astype(str)))
    fig = Figure(figsize=(max(6.0, 0.42 * len(table) + 1.5), 3.8), layout="constrained")
    ax = fig.add_subplot(1, 1, 1)
    positions, ticks, centres = [], [], []
    x = 0.0
    for family in families:
        colour = family_colour(family)
        start = x
        for i in np.flatnonzero(table["family"].astype(str).to_numpy() == family):
            scenario = str(table["scenario"].iloc[i])
            key = f"{family}:{scenario}"
            ax.plot(
                [x, x],
                [values["mqi_p05"][i], values["mqi_p95"][i]],
                color=colour,
                linewidth=5.0,
                solid_capstyle="butt",
                alpha=0.6,
                gid=f"range:{key}",
            )
            ax.plot(
                [x],
                [values["mqi_reference"][i]],
                marker="o",
                markersize=5,
                linestyle="none",
                markerfacecolor="white" if scenario == baseline else colour,
                markeredgecolor="black",
                markeredgewidth=0.7,
                gid=f"reference:{key}",
            )
            ax.plot(
                [x - 0.25, x + 0.25],
                [values["mqi_mean"][i]] * 2,
                color="black",
                linewidth=0.8,
                gid=f"mean:{key}",
            )
            if paper_mqi is not None and (family, scenario) in paper_mqi:
                ax.plot(
                    [x + 0.3],
                    [float(paper_mqi[(family, scenario)])],
                    marker="D",
                    markersize=3.5,
                    linestyle="none",
                    color="black",
                    gid=f"paper:{key}",
                )
            positions.append(x)
            ticks.append(scenario if labels is None else labels.get(scenario, scenario))
            x += 1.0
        centres.append((start + x - 1.0) / 2.0)
        x += 0.8
    label_family_groups(ax, positions=positions, ticks=ticks, centres=centres, families=families)
    ax.set_xlabel("scenario")
    ax.set_ylabel(MQI_LABEL)
    top = max(100.0, float(np.max(values["mqi_p95"])))
    ax.set_ylim(min(0.0, float(np.min(values["mqi_p05"]))), top * 1.08)
    ax.grid(True, axis="y", color="0.9", linewidth=0.6)
    handles = [
        Line2D([], [], color="0.5", linewidth=5.0, alpha=0.6, label="5-95 % over sampled weights"),
        Line2D([], [], color="black", linewidth=0.8, label="mean over sampled weights"),
        Line2D(
            [],
            [],
            marker="o",
            linestyle="none",
            markerfacecolor="0.5",
            markeredgecolor="black",
            label="equal weights (reference)",
        ),
    ]
    if paper_mqi is not None:
        handles.append(
            Line2D(
                [], [], marker="D", linestyle="none", color="black", markersize=3.5, label="paper (Table 4)"
            )
        )
    ax.legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    if title is None:
        who = f" (participant {participant_id})" if participant_id is not None else ""
        title = f"MQI under sampled component weights{who}"
    fig.suptitle(title, fontsize=9)
    return fig
