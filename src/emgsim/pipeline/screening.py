"""Stage 2, rules ``select_cycles`` and ``screening``: dataset screening and the representative (paper §3.1).

Both rules work from the participants' ``screening_metrics.tsv`` (measured by their preprocessing jobs) and
``activations.parquet``; ``screening`` adds the forward-dynamics criterion on the healthy simulations and the
dynamic-consistency criterion on the activations and the model. No raw recording is read here.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pandas as pd

from emgsim import MUSCLES
from emgsim.config import config_block
from emgsim.datafiles import read_parquet, write_text, write_tsv
from emgsim.errors import EmgsimError
from emgsim.pipeline.common import provenance_metadata
from emgsim.pipeline.runner import Named
from emgsim.study import screening as sc

if TYPE_CHECKING:
    from emgsim.biomech.model import ElbowModel

log = logging.getLogger("emgsim")

#: Output names of rule ``screening`` (its ``output:`` keys) -> :func:`screening_step` arguments.
SCREENING_OUTPUTS: tuple[str, ...] = ("table", "summary", "representative", "selection", "heatmap")


def _baseline_simulation(path: Path | None, participant: str) -> tuple[pd.DataFrame | None, str | None]:
    """The healthy simulation table of a participant, or the error that stands for a failed integration."""
    try:
        if path is None:
            raise FileNotFoundError(f"no baseline simulation given for {participant}")
        return read_parquet(path)[0], None
    except (OSError, ValueError) as err:
        return None, f"{path}: {err}"


def _consistency(
    model: ElbowModel | None, activations: pd.DataFrame, meta: Mapping[str, Any], participant: str
) -> dict[str, Any]:
    """The dynamic-consistency arguments of :func:`emgsim.study.screening.screen_metrics`: the per-cycle
    correlations, or why they do not apply (no angle); none without a model (``not_evaluated``)."""
    if model is None:
        return {}
    from emgsim.study.calibration import NoAngleError
    from emgsim.study.consistency import cycle_correlations

    try:
        correlations = cycle_correlations(
            model,
            activations,
            absent_muscles=tuple(meta.get("absent_muscles", ())),
            label=f"{participant} activations",
        )
    except NoAngleError as err:
        return {"consistency_not_applicable": str(err)}
    return {"moment_correlations": correlations}


def implausible_cycle_keys(meta: Mapping[str, Any], *, source: Path | str) -> list[tuple[str, int]]:
    """The ``(trial, cycle)`` keys flagged implausible, from the metadata of ``activations.parquet``
    (written by :func:`emgsim.pipeline.preprocess.preprocess_step`).

    Raises:
        EmgsimError: the metadata lack the list (preprocessed by an older version: rerun preprocessing).
    """
    if "implausible_cycles" not in meta:
        raise EmgsimError(
            f"{source}: the metadata lack 'implausible_cycles' (stale preprocessing: rerun rule preprocess)"
        )
    return [(str(t), int(c)) for t, c in meta["implausible_cycles"]]


def _screen_cohort(
    preprocessed: Mapping[str, Mapping[str, Path]],
    *,
    spec: sc.ScreeningSpec,
    simulations: Mapping[str, Path] | None,
    baseline_modes: Mapping[str, str] | None = None,
    model: ElbowModel | None = None,
) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    """``screening.tsv`` of every participant (sorted), each one's typical cycle (selected_cycles.tsv), and
    the :data:`emgsim.study.screening.SELECTION_COLUMNS` per participant (indexed by participant).

    ``baseline_modes``: participant -> excitation mode of its baseline simulation, named in the notes of the
    forward-dynamics criteria. With ``model``, the dynamic-consistency criterion too. The typical cycle is
    never one of the cycles flagged implausible.
    """
    parts, cycle_rows, selection_rows = [], [], []
    for pid in sorted(preprocessed):
        paths = preprocessed[pid]
        simulation, error = None, None
        if simulations is not None:
            simulation, error = _baseline_simulation(simulations.get(pid), pid)
        activations, meta = read_parquet(paths["activations"])
        implausible = implausible_cycle_keys(meta, source=paths["activations"])
        screened = sc.screen_metrics(
            sc.read_metrics(paths["metrics"]),
            participant_id=pid,
            spec=spec,
            simulation=simulation,
            simulation_error=error,
            **_consistency(model, activations, meta, pid),
        )
        if baseline_modes and pid in baseline_modes:
            fd = screened["family"] == "forward_dynamics"
            screened.loc[fd, "note"] = [
                f"{baseline_modes[pid]}-mode baseline" + (f"; {n}" if n else "")
                for n in screened.loc[fd, "note"].fillna("").astype(str)
            ]
        parts.append(screened)
        passing = sc.passing_trials(screened, pid)
        try:
            row = sc.typical_cycle(
                activations,
                muscles=MUSCLES,
                n_points=spec.n_phase_points,
                eligible_trials=passing or None,
                excluded_cycles=implausible,
            )
        except EmgsimError as err:
            raise EmgsimError(f"participant {pid!r}: {err}") from None
        cycle_rows.append({"participant_id": pid, **row})
        selection_rows.append(
            {
                "participant_id": pid,
                "angle_range_deg": sc.angle_range_deg(activations),
                "n_passing_cycles": sc.passing_cycle_count(
                    activations, trials=passing, excluded_cycles=implausible
                ),
            }
        )
    cycles = pd.DataFrame(cycle_rows, columns=list(sc.SELECTED_CYCLE_COLUMNS))
    selection = pd.DataFrame(selection_rows, columns=["participant_id", *sc.SELECTION_COLUMNS])
    return pd.concat(parts, ignore_index=True), cycles, selection.set_index("participant_id")


def screening_step(
    *,
    config: Mapping[str, Any],
    preprocessed: Mapping[str, Mapping[str, Path]],
    table: Path | None = None,
    summary: Path | None = None,
    representative: Path | None = None,
    selection: Path | None = None,
    heatmap: Path | None = None,
    selected_cycles: Path | None = None,
    simulations: Mapping[str, Path] | None = None,
    baseline_modes: Mapping[str, str] | None = None,
    dynamic_consistency: bool = False,
) -> sc.Selection | None:
    """Screen every participant (paper §3.1) and choose the representative dataset; write the outputs.

    Args:
        config: the validated study config (uses ``screening``).
        preprocessed: per participant the paths ``metrics`` (``screening_metrics.tsv``) and ``activations``
            (``activations.parquet``) of its preprocessing.
        table, summary, representative, selection, heatmap, selected_cycles: output paths
            (``screening.tsv``, ``summary.tsv``, ``representative.txt``, ``selection.md``, ``heatmap.png``,
            ``selected_cycles.tsv``). The workflow runs the step twice: first for ``selected_cycles`` alone
            (the cycle every participant's scenarios are simulated on, chosen among trials that pass the
            signal criteria), then, with the healthy simulations of those cycles, for the other outputs
            (the forward-dynamics criterion enters the choice of the representative). ``None``: not written;
            without ``representative`` no representative is chosen and the step returns ``None``.
        simulations: per participant the healthy baseline simulation table (parquet), for the
            forward-dynamics criterion; ``None``: the criterion is reported ``not_evaluated``. A participant
            missing from the mapping, or whose file is missing or unreadable, fails the integrator check.
        baseline_modes: participant -> the excitation mode of its baseline simulation (the active mode;
            paper mode for a participant without a recorded angle), named in the criterion's notes.
        dynamic_consistency: evaluate the dynamic-consistency criterion on the activations and the model
            (rule ``screening``); ``False``: reported ``not_evaluated`` (rule ``select_cycles``, whose cycle
            choice uses the per-trial criteria only).

    Returns:
        The :class:`emgsim.study.screening.Selection`, or ``None`` without ``representative``.

    Raises:
        ScreeningError: no participant passes and ``screening.allow_flagged`` is false.
        EmgsimError: a bad metrics table or config.
    """
    from emgsim.biomech.model import load_model
    from emgsim.report import screening as screening_report
    from emgsim.report.figures import save_figure

    scfg = config_block(config, "screening")
    model = load_model(Path(config["model"]))
    spec = sc.spec_from_config(scfg, joint_range_deg=model.range_deg)
    long, cyc_table, selection_info = _screen_cohort(
        preprocessed,
        spec=spec,
        simulations=simulations,
        baseline_modes=baseline_modes,
        model=model if dynamic_consistency else None,
    )
    metrics = sc.participant_metrics(long)
    distances, used, dropped = sc.distances_to_median(metrics)
    summ = sc.participant_summary(long)
    for column in sc.SELECTION_COLUMNS:
        summ[column] = summ["participant_id"].map(selection_info[column])
    summ["distance_to_cohort_median"] = summ["participant_id"].map(distances)
    chosen = sc.select_representative(
        summ,
        distances,
        override=scfg["representative"],
        allow_flagged=bool(scfg["allow_flagged"]),
        # the smallest flexion that counts as a cycle: a range below it is an angle that does not move
        min_angle_range_deg=float(config_block(config, "segmentation")["min_excursion_deg"]),
    )
    summ["selected"] = summ["participant_id"] == chosen.participant_id
    summ["flagged"] = summ["selected"] & chosen.flagged
    if selected_cycles is not None:
        write_tsv(cyc_table, selected_cycles)
    if representative is None:
        return None
    write_tsv(long, table)
    write_tsv(summ, summary)
    chosen_row = cyc_table.set_index("participant_id").loc[chosen.participant_id]
    not_eval = str(summ.set_index("participant_id").loc[chosen.participant_id, "not_evaluated"])
    text = sc.representative_text(
        chosen, chosen_row.to_dict(), not_evaluated=not_eval, provenance=provenance_metadata(config)
    )
    write_text(text, representative)
    write_text(
        screening_report.selection_markdown(
            selection=chosen,
            summary=summ,
            metrics=metrics,
            used=used,
            dropped=dropped,
            selected_cycles=cyc_table,
            spec=spec,
            table=long,
        ),
        selection,
    )
    save_figure(screening_report.heatmap_figure(long), heatmap)
    return chosen


def _preprocessed(participants: Sequence[str], inputs: Named) -> dict[str, dict[str, Path]]:
    """Participant -> its ``metrics`` and ``activations`` paths (the rule's inputs, in participant order)."""
    return {
        pid: {"metrics": Path(inputs.metrics[i]), "activations": Path(inputs.activations[i])}
        for i, pid in enumerate(participants)
    }


def select_cycles(
    *, inputs: Named, outputs: Named, params: Named, wildcards: Named, config: Mapping[str, Any]
) -> None:
    """Rule ``select_cycles``: every participant's typical cycle among its passing trials."""
    screening_step(
        config=config,
        preprocessed=_preprocessed(params.participants, inputs),
        selected_cycles=Path(outputs.selected_cycles),
    )


def screening(
    *, inputs: Named, outputs: Named, params: Named, wildcards: Named, config: Mapping[str, Any]
) -> None:
    """Rule ``screening``: the screening table and summary, the representative, selection.md, heat map."""
    pids = list(params.participants)
    screening_step(
        config=config,
        preprocessed=_preprocessed(pids, inputs),
        simulations={pid: Path(p) for pid, p in zip(pids, inputs.simulations, strict=True)},
        baseline_modes=dict(zip(pids, params.baseline_modes, strict=True)),
        dynamic_consistency=True,
        **{name: Path(getattr(outputs, name)) for name in SCREENING_OUTPUTS},
    )
