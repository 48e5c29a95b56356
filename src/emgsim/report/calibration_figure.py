"""Figure of a calibrated excitation mapping: measured vs simulated elbow angle per cycle.

One panel per cycle (time from movement onset), recorded goniometer angle in black, simulated angle in colour
(the fitted mapping; optionally a reference mapping, e.g. the known truth of constructed data, dashed).
Calibration cycles are marked (grey background, "calibration" in the title); held-out cycles carry their
RMS and r. Pure: data in, :class:`matplotlib.figure.Figure` out (Agg backend, no dates or versions in the
figure; save with :func:`emgsim.report.figures.save_figure` for byte-stable files).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from emgsim.study.calibration import CycleEvaluation  # noqa: E402


def calibration_figure(
    evaluations: Sequence[CycleEvaluation],
    *,
    title: str,
    reference: Sequence[CycleEvaluation] | None = None,
    reference_label: str = "reference mapping",
    max_columns: int = 4,
) -> Figure:
    """Measured vs simulated angle for every evaluated cycle, calibration cycles marked.

    Args:
        evaluations: output of :func:`emgsim.study.calibration.evaluate_cycles` (fitted mapping).
        title: figure title (e.g. participant and fitted parameters).
        reference: the same cycles simulated with another mapping (drawn dashed), or ``None``.
        reference_label: legend label of ``reference``.
        max_columns: panels per row.

    Returns:
        The figure (the caller saves and closes it).

    Raises:
        ValueError: no evaluations, or ``reference`` does not hold the same cycles in the same order.
    """
    if not evaluations:
        raise ValueError("calibration_figure: no evaluated cycles")
    if reference is not None:
        keys = [(e.row["trial"], e.row["cycle"]) for e in evaluations]
        ref_keys = [(e.row["trial"], e.row["cycle"]) for e in reference]
        if keys != ref_keys:
            raise ValueError(f"calibration_figure: reference cycles {ref_keys} differ from {keys}")
    n = len(evaluations)
    cols = min(max_columns, n)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.5 * rows + 0.6), sharey=True, squeeze=False)
    for k, ax in enumerate(axes.flat):
        if k >= n:
            ax.set_visible(False)
            continue
        ev = evaluations[k]
        row = ev.row
        calib = row["role"] == "calibration"
        if calib:
            ax.set_facecolor("0.92")
        ax.plot(ev.time_s, ev.recorded_angle_deg, color="k", lw=1.2, label="recorded")
        if ev.simulated_angle_deg is not None:
            ax.plot(ev.time_s, ev.simulated_angle_deg, color="C0", lw=1.2, label="simulated (fitted)")
        if reference is not None and reference[k].simulated_angle_deg is not None:
            ax.plot(
                ev.time_s,
                reference[k].simulated_angle_deg,
                color="C1",
                lw=1.0,
                ls="--",
                label=f"simulated ({reference_label})",
            )
        role = "calibration" if calib else "held out"
        if ev.simulated_angle_deg is None:
            stats = "simulation failed"
        else:
            stats = f"RMS {row['rms_deg']:.1f} deg, r {row['r']:.3f}"
        ax.set_title(f"{row['trial']} cycle {row['cycle']} ({role})\n{stats}", fontsize=8)
        ax.tick_params(labelsize=7)
        if k % cols == 0:
            ax.set_ylabel("elbow flexion (deg)", fontsize=8)
        if k >= n - cols:
            ax.set_xlabel("time from onset (s)", fontsize=8)
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8, frameon=False)
    fig.suptitle(title, fontsize=9)
    height_in = fig.get_figheight()  # keep ~0.45 in for the title and ~0.35 in for the legend
    fig.tight_layout(rect=(0, 0.35 / height_in, 1, 1 - 0.45 / height_in))
    return fig
