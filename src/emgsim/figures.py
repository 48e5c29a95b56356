"""Figures of the pipeline: preprocessing QC here; the paper's figures are added beside it.

All figures use the non-interactive Agg backend and are saved with fixed metadata, so the same data give
byte-identical PNG and PDF files.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from emgsim.preprocess import FilterSpec, TrialEnvelopes, band_pass, remove_offset  # noqa: E402

matplotlib.rcParams.update(
    {
        "svg.hashsalt": "emgsim",
        "pdf.fonttype": 42,
        "figure.dpi": 100,
        "font.size": 9,
        "axes.spines.top": False,
        "axes.spines.right": False,
    }
)

#: Colours of the four model muscles, used in every figure.
MUSCLE_COLOURS = {"BIClong": "#1f77b4", "TRIlong": "#d62728", "BRA": "#2ca02c", "BRD": "#9467bd"}


def save_figure(fig: plt.Figure, path: Path | str) -> None:
    """Save ``fig`` with metadata stripped of dates and versions (deterministic files), then close it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    suffix = path.suffix.lower()
    metadata = {
        "png": {"Software": None},
        "pdf": {"Creator": None, "Producer": None, "CreationDate": None},
        "svg": {"Date": None, "Creator": None},
    }.get(suffix.lstrip("."), {})
    fig.savefig(path, metadata=metadata, dpi=150 if suffix == ".png" else None)
    plt.close(fig)


def qc_preprocessing(
    *,
    raw_emg_mv: dict[str, np.ndarray],
    trial: TrialEnvelopes,
    spec: FilterSpec,
    muscles: Sequence[str],
    title: str,
) -> plt.Figure:
    """QC figure of one trial: raw, band-passed, envelope and normalised EMG per muscle, with cycle bounds.

    One column per recorded muscle; rows: raw EMG (mV), band-passed EMG (mV), linear envelope (mV), normalised
    activation with the detected cycle boundaries and (if recorded) the elbow angle on a twin axis.
    """
    recorded = [m for m in muscles if m in raw_emg_mv]
    fs = trial.sampling_rate_hz
    fig, axes = plt.subplots(4, len(recorded), figsize=(3.2 * len(recorded), 8), sharex=True, squeeze=False)
    for j, m in enumerate(recorded):
        raw = raw_emg_mv[m]
        t = np.arange(len(raw)) / fs
        colour = MUSCLE_COLOURS.get(m, "k")
        axes[0, j].plot(t, raw, lw=0.3, color=colour)
        axes[0, j].set_title(m)
        axes[1, j].plot(
            t, band_pass(remove_offset(raw), sampling_rate_hz=fs, spec=spec), lw=0.3, color=colour
        )
        axes[2, j].plot(t, trial.envelopes_mv[m], lw=0.8, color=colour)
        axes[3, j].plot(t, trial.normalised[m], lw=0.8, color=colour)
        for c in trial.cycles.itertuples(index=False):
            axes[3, j].axvspan(c.start_s, c.end_s, color="0.9", zorder=0)
        if trial.angle_deg is not None:
            twin = axes[3, j].twinx()
            twin.plot(t, trial.angle_deg, lw=0.6, color="0.4")
            twin.set_ylabel("elbow angle (deg)" if j == len(recorded) - 1 else "")
        axes[3, j].set_xlabel("time (s)")
    axes[0, 0].set_ylabel("raw EMG (mV)")
    axes[1, 0].set_ylabel(f"band-pass {spec.bandpass_low_hz:g}-{spec.bandpass_high_hz:g} Hz (mV)")
    axes[2, 0].set_ylabel(f"envelope {spec.envelope_cutoff_hz:g} Hz (mV)")
    axes[3, 0].set_ylabel("normalised (-), cycles shaded")
    fig.suptitle(title)
    fig.tight_layout()
    return fig
