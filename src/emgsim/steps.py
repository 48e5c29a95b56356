"""One function per workflow rule: read the rule's inputs, call the pure package functions, write the outputs.

The Snakemake scripts in ``workflow/scripts/`` are thin adapters onto these functions, so every step can be
run and tested without Snakemake. Each function takes plain paths and the (validated) config mapping.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pandas as pd

from emgsim import MUSCLES
from emgsim import io as eio
from emgsim import preprocess as pp
from emgsim.provenance import code_version_string
from emgsim.tables import config_hash, write_json, write_parquet, write_tsv


def filter_spec(config: Mapping[str, Any]) -> pp.FilterSpec:
    """The :class:`~emgsim.preprocess.FilterSpec` of ``config['preprocess']``."""
    c = config["preprocess"]
    return pp.FilterSpec(
        bandpass_low_hz=float(c["bandpass_low_hz"]),
        bandpass_high_hz=float(c["bandpass_high_hz"]),
        bandpass_order=int(c["bandpass_order"]),
        envelope_cutoff_hz=float(c["envelope_cutoff_hz"]),
        envelope_order=int(c["envelope_order"]),
        cutoff_convention=c["cutoff_convention"],
    )


def segmentation_spec(config: Mapping[str, Any]) -> pp.SegmentationSpec:
    """The :class:`~emgsim.preprocess.SegmentationSpec` of ``config['segmentation']``."""
    c = config["segmentation"]
    return pp.SegmentationSpec(
        angle_lowpass_hz=float(c["angle_lowpass_hz"]),
        min_excursion_deg=float(c["min_excursion_deg"]),
        onset_threshold_deg=float(c["onset_threshold_deg"]),
        min_cycle_s=float(c["min_cycle_s"]),
        emg_threshold=float(c["emg_threshold"]),
    )


def provenance_metadata(config: Mapping[str, Any], **fields: Any) -> dict[str, Any]:
    """Metadata every data file carries: what it is about, the config hash and the code version.

    ``emgsim_version`` is the package version with the git commit (and ``.dirty`` for an uncommitted tree) as
    PEP 440 local part, e.g. ``0.1.0+g1a2b3c4d5e6f``; without git, a hash of the package source
    (:func:`emgsim.provenance.code_version_string`). Two clean runs of the same commit give the same value.
    """
    return {**fields, "config_sha256": config_hash(config), "emgsim_version": code_version_string()}


def preprocess_step(
    *,
    row: Mapping[str, str],
    config: Mapping[str, Any],
    root: Path,
    activations: Path,
    cycles: Path,
    qc: Path,
    report: Path,
) -> pp.ParticipantPreprocessing:
    """Preprocess one participant (paper §2.2) and write its activations, cycles, QC figure and report."""
    from emgsim.figures import qc_preprocessing, save_figure

    recordings = eio.read_participant(
        row, root=root, max_gap_samples=int(config["io"]["max_gap_samples"]), muscles=MUSCLES
    )
    spec = filter_spec(config)
    result = pp.preprocess_participant(
        recordings,
        filters=spec,
        segmentation=segmentation_spec(config),
        segmentation_source=row["segmentation"],
        dt_s=float(config["preprocess"]["resample_dt_s"]),
        muscles=MUSCLES,
    )
    pid = result.participant_id
    info = {
        "participant_id": pid,
        "absent_muscles": list(result.absent_muscles),
        "normalisers_mv": result.normalisers_mv,
        "negative_envelope_samples": result.negative_envelope_samples,
        "trials": [
            {
                "trial": r.trial,
                "file": str(Path(r.path).as_posix()),
                "sampling_rate_hz": r.sampling_rate_hz,
                "n_samples": len(next(iter(r.emg_mv.values()))),
                "gaps": r.gaps.to_records(),
                "n_cycles": int((result.cycles["trial"] == r.trial).sum()),
            }
            for r in recordings
        ],
    }
    meta = provenance_metadata(
        config,
        participant_id=pid,
        absent_muscles=list(result.absent_muscles),
        normalisers_mv=result.normalisers_mv,
    )
    write_parquet(result.activations, activations, metadata=meta)
    write_tsv(result.cycles, cycles)
    write_json({**info, **provenance_metadata(config)}, report)
    first = recordings[0]
    save_figure(
        qc_preprocessing(
            raw_emg_mv=first.emg_mv,
            trial=result.trials[0],
            spec=spec,
            muscles=MUSCLES,
            title=f"{pid} {first.trial}: preprocessing QC",
        ),
        qc,
    )
    return result


def participants_table(path: Path, *, root: Path) -> pd.DataFrame:
    """The validated participants sheet (see :func:`emgsim.io.load_participants`)."""
    return eio.load_participants(path, muscles=MUSCLES, root=root)
