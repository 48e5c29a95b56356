"""Stage 1, rule ``preprocess``: one participant's raw trials to activations, cycles, QC, screening metrics.

This is the only step that reads the raw recordings: besides the preprocessing (paper §2.2) it measures the
per-trial screening criteria (``screening_metrics.tsv``), so the cohort-wide screening never re-reads them.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pandas as pd

from emgsim import MUSCLES
from emgsim.config import config_block
from emgsim.datafiles import read_parquet, write_json, write_parquet, write_tsv
from emgsim.emg import preprocess as pp
from emgsim.emg import readers, sheet
from emgsim.pipeline.common import provenance_metadata
from emgsim.pipeline.runner import Named
from emgsim.study import screening as sc

log = logging.getLogger("emgsim")


def filter_spec(config: Mapping[str, Any]) -> pp.FilterSpec:
    """The :class:`~emgsim.emg.preprocess.FilterSpec` of ``config['preprocess']``, schema defaults filled."""
    return pp.FilterSpec.from_config(config_block(config, "preprocess"))


def segmentation_spec(config: Mapping[str, Any]) -> pp.SegmentationSpec:
    """The :class:`~emgsim.emg.preprocess.SegmentationSpec` of ``config['segmentation']``, defaults filled."""
    return pp.SegmentationSpec.from_config(config_block(config, "segmentation"))


def participants_table(path: Path, *, root: Path) -> pd.DataFrame:
    """The validated participants sheet (see :func:`emgsim.emg.sheet.load_participants`)."""
    return sheet.load_participants(path, muscles=MUSCLES, root=root)


def model_overrides(participant: sheet.ParticipantSpec) -> dict[str, float]:
    """The participant's changes to the study model (sheet columns of
    :data:`emgsim.biomech.model.OVERRIDE_KEYS`): recorded in the activations' metadata, from which every
    model-using step of this participant applies them (:func:`emgsim.biomech.model.with_overrides`). Only
    what differs from the study model: empty without segment scaling and a hand load."""
    out: dict[str, float] = {}
    for key in ("humerus_scale", "forearm_scale"):
        if getattr(participant, key) != 1.0:
            out[key] = getattr(participant, key)
    if participant.forearm_mass_kg is not None:
        out["forearm_mass_kg"] = participant.forearm_mass_kg
    if participant.hand_load_kg:
        assert participant.hand_load_distance_m is not None  # required with a load by participant_spec
        out["hand_load_kg"] = participant.hand_load_kg
        out["hand_load_distance_m"] = participant.hand_load_distance_m
    return out


def start_angle(participant: sheet.ParticipantSpec, config: Mapping[str, Any]) -> dict[str, Any]:
    """The start angle of a participant without a goniometer: the sheet's ``start_angle_deg``, else the
    study default ``simulation.start_angle_deg``; nothing for a participant whose angle was recorded (its
    simulations start from the recorded angle at the cycle's onset)."""
    if participant.angle_channel is not None:
        return {}
    if participant.start_angle_deg is not None:
        return {"start_angle_deg": participant.start_angle_deg, "start_angle_source": "participants sheet"}
    default = float(config_block(config, "simulation")["start_angle_deg"])
    return {"start_angle_deg": default, "start_angle_source": "config simulation.start_angle_deg"}


def read_cycles(path: Path) -> pd.DataFrame:
    """A ``cycles.tsv`` table (participant and trial ids as text, ``plausible`` bool, an empty
    ``implausible_reason`` as the empty string)."""
    return pd.read_csv(
        path,
        sep="\t",
        dtype={"participant_id": str, "trial": str, "plausible": bool, "implausible_reason": str},
        keep_default_na=False,
    )


def implausible_cycles(cycles: pd.DataFrame) -> list[dict[str, Any]]:
    """The cycles flagged implausible (``trial``, ``cycle``, ``reason``), in table order."""
    bad = cycles[~cycles["plausible"].astype(bool)]
    return [
        {"trial": str(c.trial), "cycle": int(c.cycle), "reason": str(c.implausible_reason)}
        for c in bad.itertuples(index=False)
    ]


def _report_info(result: pp.ParticipantPreprocessing, recordings: list[Any]) -> dict[str, Any]:
    """The body of ``report.json``: normalisers, absent muscles, the negative envelope samples clipped to 0,
    the implausible cycles (count and list), per trial its time column (checked against the rate), samples,
    the trailing empty rows and end samples trimmed, its slower channels (``channel_rates``), gaps, cycles and
    implausible cycles."""
    bad = implausible_cycles(result.cycles)
    return {
        "participant_id": result.participant_id,
        "absent_muscles": list(result.absent_muscles),
        "normalisers_mv": result.normalisers_mv,
        # envelope samples below 0 (zero-lag filter undershoot) before they were clipped to 0, and the lowest
        # normalised value among them: the activations are in [0, 1]
        "negative_envelope_samples": result.negative_envelope_samples,
        "negative_envelope_min": result.negative_envelope_min,
        "n_cycles": len(result.cycles),
        "n_implausible_cycles": len(bad),
        "implausible_cycles": bad,
        "trials": [
            {
                "trial": r.trial,
                "file": str(Path(r.path).as_posix()),
                "sampling_rate_hz": r.sampling_rate_hz,
                "time_column": r.time_column,
                "time_column_rate_hz": r.time_column_rate_hz,
                "n_samples": len(next(iter(r.emg_mv.values()))),
                "trailing_empty_rows": r.trailing_empty_rows,
                "trimmed_end_samples": r.trimmed_end_samples,
                "slow_channels": [c.to_record() for c in r.slow_channels.values()],
                "gaps": r.gaps.to_records(),
                "n_cycles": int((result.cycles["trial"] == r.trial).sum()),
                "n_implausible_cycles": sum(b["trial"] == r.trial for b in bad),
            }
            for r in recordings
        ],
    }


def _log_summary(result: pp.ParticipantPreprocessing, recordings: list[Any]) -> None:
    for r in recordings:
        log.info(
            "%s: %d samples at %g Hz, %d missing samples interpolated, %d cycles",
            r.path,
            r.n_samples,
            r.sampling_rate_hz,
            r.gaps.interpolated_samples,
            int((result.cycles["trial"] == r.trial).sum()),
        )
        if r.trailing_empty_rows or r.trimmed_end_samples:
            log.info(
                "%s: %d trailing empty row(s) trimmed, %d EMG sample(s) after the last slow-channel sample "
                "trimmed",
                r.path,
                r.trailing_empty_rows,
                r.trimmed_end_samples,
            )
        for c in r.slow_channels.values():
            log.info(
                "%s: channel %s at %g Hz (%s), %d samples, resampling: %s",
                r.path,
                c.channel,
                c.rate_hz,
                "inferred" if c.rate_inferred else "sheet",
                c.n_samples,
                c.resampling,
            )
    log.info(
        "normalisers (mV): %s; absent muscles: %s; negative envelope samples (clipped to 0): %s, lowest "
        "normalised value: %s",
        result.normalisers_mv,
        list(result.absent_muscles) or "none",
        result.negative_envelope_samples,
        result.negative_envelope_min,
    )
    for r in recordings:
        trial = result.cycles[result.cycles["trial"] == r.trial]
        bad = implausible_cycles(trial)
        if bad:
            log.warning(
                "%s: %d of %d cycles implausible (flagged in cycles.tsv; they fail the screening criterion "
                "implausible_cycle_frac and are never the typical cycle): %s",
                r.path,
                len(bad),
                len(trial),
                "; ".join(f"cycle {b['cycle']}: {b['reason']}" for b in bad),
            )


def preprocess_step(
    *,
    row: Mapping[str, str],
    config: Mapping[str, Any],
    root: Path,
    activations: Path,
    cycles: Path,
    qc: Path,
    report: Path,
    metrics: Path,
) -> pp.ParticipantPreprocessing:
    """Preprocess one participant (paper §2.2) and measure its screening criteria (§3.1).

    Writes the activations (parquet; its metadata list the implausible cycles), cycles (TSV, with each cycle's
    plausibility flag and reason), QC figure, report (JSON, with the implausible cycles) and ``metrics``
    (``screening_metrics.tsv``: :func:`emgsim.study.screening.measure_participant` on the raw recordings and
    on the activations and cycles as written, i.e. exactly as a later rule reads them back).
    """
    from emgsim.report.figures import qc_preprocessing, save_figure

    recordings = readers.read_participant(
        row, root=root, muscles=MUSCLES, **readers.reader_options(config_block(config, "io"))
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
    _log_summary(result, recordings)
    participant = sheet.participant_spec(row, muscles=MUSCLES)
    meta = provenance_metadata(
        config,
        participant_id=result.participant_id,
        absent_muscles=list(result.absent_muscles),
        normalisers_mv=result.normalisers_mv,
        model_overrides=model_overrides(participant),
        **start_angle(participant, config),
        # the screening rules read no cycles.tsv: they take the flags from here (never the typical cycle)
        implausible_cycles=[[b["trial"], b["cycle"]] for b in implausible_cycles(result.cycles)],
    )
    write_parquet(result.activations, activations, metadata=meta)
    write_tsv(result.cycles, cycles)
    write_json({**_report_info(result, recordings), **provenance_metadata(config)}, report)
    first = recordings[0]
    save_figure(
        qc_preprocessing(
            raw_emg_mv=first.emg_mv,
            trial=result.trials[0],
            spec=spec,
            muscles=MUSCLES,
            title=f"{result.participant_id} {first.trial}: preprocessing QC",
        ),
        qc,
    )
    # cycles.tsv rounds its times (10 significant digits): measure on the tables as written
    measured = sc.measure_participant(
        recordings,
        read_parquet(activations)[0],
        read_cycles(cycles),
        # the per-trial signal criteria only: the joint range is a forward-dynamics matter
        spec=sc.spec_from_config(config_block(config, "screening"), joint_range_deg=None),
        filters=spec,
        muscles=MUSCLES,
    )
    sc.write_metrics(measured, metrics)
    return result


def preprocess(
    *, inputs: Named, outputs: Named, params: Named, wildcards: Named, config: Mapping[str, Any]
) -> None:
    """Rule ``preprocess`` (one participant): :func:`preprocess_step` on the participant's sheet row."""
    preprocess_step(
        row=params.row,
        config=config,
        root=Path(params.root),
        activations=Path(outputs.activations),
        cycles=Path(outputs.cycles),
        qc=Path(outputs.qc),
        report=Path(outputs.report),
        metrics=Path(outputs.metrics),
    )
