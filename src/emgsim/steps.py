"""One function per workflow rule: read the rule's inputs, call the pure package functions, write the outputs.

The Snakemake scripts in ``workflow/scripts/`` are thin adapters onto these functions, so every step can be
run and tested without Snakemake. Each function takes plain paths and the (validated) config mapping.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pandas as pd

from emgsim import MUSCLES, __version__
from emgsim import io as eio
from emgsim import preprocess as pp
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
    """Metadata every data file carries: what it is about, the config hash and the code version."""
    return {**fields, "config_sha256": config_hash(config), "emgsim_version": __version__}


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


def screening_step(
    *,
    sheet: pd.DataFrame,
    config: Mapping[str, Any],
    root: Path,
    preprocessed: Mapping[str, Mapping[str, Path]],
    table: Path,
    summary: Path,
    representative: Path,
    selection: Path,
    heatmap: Path,
    selected_cycles: Path,
    simulations: Mapping[str, Path] | None = None,
):
    """Screen every participant (paper §3.1) and choose the representative dataset; write the outputs.

    Args:
        sheet: the validated participants sheet (:func:`participants_table`), indexed by participant id.
        config: the validated study config (uses ``io``, ``preprocess`` and ``screening``).
        root: directory the sheet's trial paths are relative to.
        preprocessed: per participant the paths ``activations``, ``cycles`` and ``report`` of preprocessing.
        table, summary, representative, selection, heatmap, selected_cycles: output paths
            (``screening.tsv``, ``summary.tsv``, ``representative.txt``, ``selection.md``, ``heatmap.png``,
            ``selected_cycles.tsv``).
        simulations: hook for the forward-dynamics criterion: per participant the healthy baseline simulation
            table (parquet). ``None`` (the default until ``emgsim.simulate`` lands): the criterion is
            reported ``not_evaluated``.
            A participant missing from the mapping, or whose file is missing or unreadable, fails the
            integrator check.

    Returns:
        The :class:`emgsim.screening.Selection`.

    Raises:
        ScreeningError: no participant passes and ``screening.allow_flagged`` is false.
        EmgsimError: preprocessed outputs do not match the raw recordings (stale), or bad config.
    """
    import json

    from emgsim import screening as sc
    from emgsim.figures import save_figure
    from emgsim.tables import read_parquet

    scfg = config["screening"]
    spec = sc.spec_from_config(scfg)
    filters = filter_spec(config)
    parts, cycle_rows = [], []
    for pid in sorted(preprocessed):
        paths = preprocessed[pid]
        recordings = eio.read_participant(
            sheet.loc[pid].to_dict(),
            root=root,
            max_gap_samples=int(config["io"]["max_gap_samples"]),
            muscles=MUSCLES,
        )
        report = json.loads(Path(paths["report"]).read_text())
        expected = [(t["trial"], int(t["n_samples"])) for t in report["trials"]]
        found = [(r.trial, r.n_samples) for r in recordings]
        if expected != found:
            raise sc.ScreeningError(
                f"{paths['report']}: preprocessed trials {expected} do not match the raw recordings {found} "
                "(stale preprocessing: rerun it)"
            )
        activations, _ = read_parquet(paths["activations"])
        cycles = pd.read_csv(paths["cycles"], sep="\t", dtype={"participant_id": str, "trial": str})
        simulation, error = None, None
        if simulations is not None:
            sim_path = simulations.get(pid)
            try:
                if sim_path is None:
                    raise FileNotFoundError(f"no baseline simulation given for {pid}")
                simulation, _ = read_parquet(sim_path)
            except (OSError, ValueError) as err:
                error = f"{sim_path}: {err}"
        parts.append(
            sc.screen_participant(
                recordings,
                activations,
                cycles,
                spec=spec,
                filters=filters,
                muscles=MUSCLES,
                simulation=simulation,
                simulation_error=error,
            )
        )
        screened = parts[-1]
        eligible = sc.passing_trials(screened, pid) or None
        row = sc.typical_cycle(
            activations, muscles=MUSCLES, n_points=spec.n_phase_points, eligible_trials=eligible
        )
        cycle_rows.append({"participant_id": pid, **row})
    long = pd.concat(parts, ignore_index=True)
    metrics = sc.participant_metrics(long)
    distances, used, dropped = sc.distances_to_median(metrics)
    summ = sc.participant_summary(long)
    summ["distance_to_cohort_median"] = summ["participant_id"].map(distances)
    chosen = sc.select_representative(
        summ, distances, override=scfg["representative"], allow_flagged=bool(scfg["allow_flagged"])
    )
    summ["selected"] = summ["participant_id"] == chosen.participant_id
    summ["flagged"] = summ["selected"] & chosen.flagged
    cyc_table = pd.DataFrame(cycle_rows, columns=list(sc.SELECTED_CYCLE_COLUMNS))
    write_tsv(long, table)
    write_tsv(summ, summary)
    write_tsv(cyc_table, selected_cycles)
    chosen_row = cyc_table.set_index("participant_id").loc[chosen.participant_id]
    not_eval = str(summ.set_index("participant_id").loc[chosen.participant_id, "not_evaluated"])
    text = sc.representative_text(
        chosen, chosen_row.to_dict(), not_evaluated=not_eval, provenance=provenance_metadata(config)
    )
    Path(representative).parent.mkdir(parents=True, exist_ok=True)
    Path(representative).write_text(text)
    Path(selection).write_text(
        sc.selection_markdown(
            selection=chosen,
            summary=summ,
            metrics=metrics,
            used=used,
            dropped=dropped,
            selected_cycles=cyc_table,
            spec=spec,
        )
    )
    save_figure(sc.heatmap_figure(long), heatmap)
    return chosen
