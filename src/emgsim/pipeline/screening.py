"""Stage 2, rules ``select_cycle`` (per participant) and ``screening``: dataset screening and the
representative (paper §3.1).

Both rules work from the participants' ``screening_metrics.tsv`` (measured by their preprocessing jobs) and
``activations.parquet``; ``screening`` adds the forward-dynamics criterion on the healthy simulations and the
dynamic-consistency criterion on the activations and the model. No raw recording is read here.
"""

from __future__ import annotations

import logging
import math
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
    from emgsim.biomech.model import with_overrides
    from emgsim.study.calibration import NoAngleError
    from emgsim.study.consistency import cycle_correlations

    try:
        correlations = cycle_correlations(
            with_overrides(model, meta.get("model_overrides")),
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
        cycle_rows.append(
            participant_cycle(
                activations, meta, spec=spec, participant=pid, passing=passing, implausible=implausible
            )
        )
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


def participant_cycle(
    activations: pd.DataFrame,
    meta: Mapping[str, Any],
    *,
    spec: sc.ScreeningSpec,
    participant: str,
    passing: Sequence[str],
    implausible: Sequence[tuple[str, int]],
) -> dict[str, Any]:
    """The cycle a participant's scenarios are simulated on: its typical cycle among its passing trials
    (``passing``; all trials when none passes), never one of the ``implausible`` cycles.

    The simulation starts from the recorded angle at the cycle's onset; a participant without a goniometer
    starts from its ``start_angle_deg`` (recorded by rule preprocess in the activations' metadata: the sheet's
    value or the study default, config ``simulation.start_angle_deg``). ``initial_angle_source`` says which.

    Raises:
        EmgsimError: no eligible plausible cycle, or no angle was recorded and the activations carry no
            start angle.
    """
    try:
        row = sc.typical_cycle(
            activations,
            muscles=MUSCLES,
            n_points=spec.n_phase_points,
            eligible_trials=list(passing) or None,
            excluded_cycles=list(implausible),
        )
    except EmgsimError as err:
        raise EmgsimError(f"participant {participant!r}: {err}") from None
    source = "recorded"
    if not math.isfinite(float(row["initial_angle_deg"])):
        start = meta.get("start_angle_deg")
        if start is None:
            raise EmgsimError(
                f"participant {participant}: no elbow angle was recorded and its activations carry no "
                "start_angle_deg (re-run rule preprocess)"
            )
        row["initial_angle_deg"], source = (
            float(start),
            str(meta.get("start_angle_source", "start_angle_deg")),
        )
    return {"participant_id": participant, **row, "initial_angle_source": source}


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
            (rule ``screening``); ``False``: reported ``not_evaluated`` (rule ``select_cycle``, whose cycle
            choice uses the per-trial criteria only).

    Returns:
        The :class:`emgsim.study.screening.Selection`, or ``None`` without ``representative``.

    Raises:
        ScreeningError: no participant passes and ``screening.allow_flagged`` is false.
        EmgsimError: a bad metrics table or config.
    """
    from emgsim.biomech.model import load_model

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
    if selected_cycles is not None:
        write_tsv(cyc_table, selected_cycles)
    if representative is None:
        # rule select_cycle: one participant's cycle; the representative is chosen over the whole cohort
        return None
    # imported here: rule select_cycle draws nothing (matplotlib is 0.3-0.4 CPU-s of its start-up; issue 17)
    from emgsim.report import screening as screening_report
    from emgsim.report.figures import save_figure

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


def select_cycle(
    *, inputs: Named, outputs: Named, params: Named, wildcards: Named, config: Mapping[str, Any]
) -> None:
    """Rule ``select_cycle`` (one participant): its typical cycle among its passing trials (one-row
    ``selected_cycles.tsv`` table), so that a participant's simulations depend on its own data only."""
    participant = wildcards.participant
    screening_step(
        config=config,
        preprocessed={
            participant: {"metrics": Path(inputs.metrics), "activations": Path(inputs.activations)}
        },
        selected_cycles=Path(outputs.selected_cycle),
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
        selected_cycles=Path(outputs.selected_cycles),
        **{name: Path(getattr(outputs, name)) for name in SCREENING_OUTPUTS},
    )
