"""Checks of the pipeline against the synthetic cohort's hidden ground truth (tests and `make validate` only).

The study workflow never imports this module: the truth files stand in for what a real study cannot know.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from emgsim import MUSCLES
from emgsim.emg import preprocess as pp
from emgsim.emg import readers
from emgsim.pipeline.preprocess import filter_spec, participants_table, segmentation_spec
from emgsim.synth.cohort import TRUTH_DECIMATION


def preprocess_cohort(config: Mapping, *, root: Path) -> dict[str, tuple]:
    """Read and preprocess every participant of ``config``'s sheet, in memory (no files written).

    Returns:
        participant id -> (recordings, :class:`~emgsim.emg.preprocess.ParticipantPreprocessing`).
    """
    sheet = participants_table(root / config["participants"], root=root / config["raw_root"])
    results = {}
    for row in sheet.to_dict("records"):
        recs = readers.read_participant(
            row,
            root=root / config["raw_root"],
            max_gap_samples=int(config["io"]["max_gap_samples"]),
            muscles=MUSCLES,
        )
        results[row["participant_id"]] = (
            recs,
            pp.preprocess_participant(
                recs,
                filters=filter_spec(config),
                segmentation=segmentation_spec(config),
                segmentation_source=row["segmentation"],
                dt_s=float(config["preprocess"]["resample_dt_s"]),
                muscles=MUSCLES,
            ),
        )
    return results


def envelope_recovery(results: Mapping[str, tuple], *, truth_root: Path) -> pd.DataFrame:
    """Pearson r between each recorded muscle's normalised envelope and its hidden drive.

    Args:
        results: participant id -> (recordings, :class:`~emgsim.emg.preprocess.ParticipantPreprocessing`).
        truth_root: folder holding ``<participant>/truth/<trial>.csv``.

    Returns:
        One row per participant and recorded muscle: ``participant_id, muscle, n_samples, pearson_r``,
        with the envelope taken at the truth file's samples (every
        :data:`~emgsim.synth.cohort.TRUTH_DECIMATION`-th raw sample) over all trials, rest segments included.
        Both signals are divided by their maximum across trials (the same normalisation); Pearson's r
        does not depend on it.
    """
    rows = []
    for pid, (_, result) in results.items():
        env: dict[str, list[np.ndarray]] = {}
        drive: dict[str, list[np.ndarray]] = {}
        for trial in result.trials:
            truth = pd.read_csv(Path(truth_root) / pid / "truth" / f"{trial.trial}.csv")
            for m, x in trial.normalised.items():
                sampled = x[::TRUTH_DECIMATION]
                n = min(len(sampled), len(truth))
                env.setdefault(m, []).append(sampled[:n])
                drive.setdefault(m, []).append(truth[f"drive_{m}"].to_numpy()[:n])
        for m in env:
            e, d = np.concatenate(env[m]), np.concatenate(drive[m])
            r = float(np.corrcoef(e / e.max(), d / d.max())[0, 1])
            rows.append({"participant_id": pid, "muscle": m, "n_samples": len(e), "pearson_r": round(r, 4)})
    return pd.DataFrame(rows)
