"""One function per workflow rule: read the rule's inputs, call the pure package functions, write the outputs.

The Snakemake scripts in ``workflow/scripts/`` are thin adapters onto these functions, so every step can be
run and tested without Snakemake. Each function takes plain paths and the (validated) config mapping.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pandas as pd

from emgsim import MUSCLES
from emgsim.config import config_block
from emgsim.datafiles import config_hash, write_json, write_parquet, write_text, write_tsv
from emgsim.emg import preprocess as pp
from emgsim.emg import readers, sheet
from emgsim.errors import ConfigError
from emgsim.report.provenance import code_version_string

log = logging.getLogger("emgsim")


def filter_spec(config: Mapping[str, Any]) -> pp.FilterSpec:
    """The :class:`~emgsim.emg.preprocess.FilterSpec` of ``config['preprocess']`` (schema defaults filled)."""
    return pp.FilterSpec.from_config(config_block(config, "preprocess"))


def segmentation_spec(config: Mapping[str, Any]) -> pp.SegmentationSpec:
    """The :class:`~emgsim.emg.preprocess.SegmentationSpec` of ``config['segmentation']`` (defaults filled)."""
    return pp.SegmentationSpec.from_config(config_block(config, "segmentation"))


def provenance_metadata(config: Mapping[str, Any], **fields: Any) -> dict[str, Any]:
    """Metadata every data file carries: what it is about, the config hash and the code version.

    ``emgsim_version`` is the package version with the git commit (and ``.dirty`` for an uncommitted tree) as
    PEP 440 local part, e.g. ``0.1.0+g1a2b3c4d5e6f``; without git, a hash of the package source
    (:func:`emgsim.report.provenance.code_version_string`). Two clean runs of the same commit give the same value.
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
    from emgsim.report.figures import qc_preprocessing, save_figure

    recordings = readers.read_participant(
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
    for r in recordings:
        log.info(
            "%s: %d samples at %g Hz, %d missing samples interpolated, %d cycles",
            r.path,
            r.n_samples,
            r.sampling_rate_hz,
            r.gaps.interpolated_samples,
            int((result.cycles["trial"] == r.trial).sum()),
        )
    log.info(
        "normalisers (mV): %s; absent muscles: %s; negative envelope samples: %s",
        result.normalisers_mv,
        list(result.absent_muscles) or "none",
        result.negative_envelope_samples,
    )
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
    """The validated participants sheet (see :func:`emgsim.emg.sheet.load_participants`)."""
    return sheet.load_participants(path, muscles=MUSCLES, root=root)


def selected_cycle(
    activations: pd.DataFrame, selected: pd.DataFrame, *, participant: str
) -> tuple[pd.DataFrame, dict]:
    """The participant's selected cycle (from screening) as a table starting at ``time_s = 0``.

    Returns the cycle's rows of ``activations`` and the selection row (``trial, cycle, initial_angle_deg``).
    """
    rows = selected[selected["participant_id"] == participant]
    if len(rows) != 1:
        raise ConfigError(
            f"screening/selected_cycles.tsv: expected one row for participant {participant!r}, "
            f"found {len(rows)}"
        )
    row = rows.iloc[0].to_dict()
    cycle = activations[(activations["trial"] == row["trial"]) & (activations["cycle"] == int(row["cycle"]))]
    if cycle.empty:
        raise ConfigError(
            f"participant {participant!r}: selected trial {row['trial']!r} cycle {row['cycle']} "
            "is not in the preprocessed activations"
        )
    return cycle.reset_index(drop=True), row


def simulate_family_step(
    *,
    participant: str,
    family: str,
    config: Mapping[str, Any],
    activations: Path,
    selected_cycles: Path,
    scenarios_file: Path,
    model_file: Path,
    outputs: Mapping[str, Mapping[str, Path]],
) -> None:
    """Build and simulate every scenario of one family for one participant (paper §2.4, §2.3, §2.6).

    For each scenario: apply its operators to the selected cycle's activations, write the excitations
    (parquet and OpenSim controls ``.sto``), simulate the elbow's forward dynamics from them, and write the
    simulation (parquet and OpenSim states ``.sto``). ``outputs`` maps scenario name to the four paths.
    """
    from emgsim.biomech.model import load_model
    from emgsim.biomech.simulate import SimulationOptions, simulate, states_table
    from emgsim.biomech.sto import write_sto
    from emgsim.datafiles import read_parquet
    from emgsim.study.scenarios import apply_scenario, load_scenarios

    act, act_meta = read_parquet(activations)
    selected = pd.read_csv(selected_cycles, sep="\t", dtype={"participant_id": str, "trial": str})
    cycle, selection = selected_cycle(act, selected, participant=participant)
    scenarios = load_scenarios(scenarios_file, muscles=MUSCLES)
    model = load_model(model_file)
    absent = tuple(act_meta.get("absent_muscles", ()))
    for name, paths in outputs.items():
        scenario = scenarios[name]
        excitations, scen_meta = apply_scenario(
            cycle[["time_s", "phase_pct", *MUSCLES]], scenario, muscles=MUSCLES, absent_muscles=absent
        )
        meta = provenance_metadata(
            config,
            participant_id=participant,
            scenario=name,
            family=family,
            trial=selection["trial"],
            cycle=int(selection["cycle"]),
            scenario_metadata=scen_meta,
        )
        write_parquet(excitations, paths["excitations"], metadata=meta)
        write_sto(
            paths["controls"],
            excitations[["time_s", *MUSCLES]],
            name=f"{participant}_{name}_controls",
            in_degrees=False,
        )
        options = SimulationOptions.from_model(model, label=f"{participant} {name} ({activations})")
        sim = simulate(
            model,
            time_s=excitations["time_s"].to_numpy(),
            excitation={m: excitations[m].to_numpy() for m in MUSCLES if m not in absent},
            initial_angle_deg=float(selection["initial_angle_deg"]),
            options=options,
        )
        write_parquet(sim, paths["simulation"], metadata=meta)
        write_sto(
            paths["states"], states_table(sim, model), name=f"{participant}_{name}_states", in_degrees=True
        )


def _tremor_of(scenario: Any) -> tuple[list[tuple[float, float]] | None, float | None]:
    """Tremor windows (% cycle) and frequency (Hz) of a scenario's first tremor operator, if any."""
    from emgsim.study.scenarios import Tremor, merge_windows

    for op in scenario.operators:
        if isinstance(op, Tremor):
            return [tuple(w) for w in merge_windows(op.windows_pct)], float(op.frequency_hz)
    return None, None


def outcomes_step(
    *,
    config: Mapping[str, Any],
    simulations: Mapping[tuple[str, str], Path],
    scenarios_file: Path,
    outcomes_parquet: Path,
    outcomes_tsv: Path,
    scores_tsv: Path,
    sensitivity_tsv: Path,
    ranking_tsv: Path,
) -> None:
    """Outcome measures of every participant x scenario, MQI components and MQI, weight sensitivity.

    ``simulations`` maps (participant, scenario) to its simulation parquet. Writes the tidy outcomes table
    (parquet + TSV), the MQI scores per participant x family x scenario (with the configured weights as
    ``mqi`` and the Table 4-implied weights as ``mqi_table4``), and the Dirichlet weight-sensitivity summary.
    """
    from emgsim import reference
    from emgsim.datafiles import read_parquet
    from emgsim.study import mqi as mq
    from emgsim.study import outcomes as oc
    from emgsim.study.scenarios import load_scenarios

    scenarios = load_scenarios(scenarios_file, muscles=MUSCLES)
    params = _config_value(oc.OutcomeParams.from_mapping, config["outcomes"], where="config.yaml outcomes")
    runs = []
    for (participant, name), path in simulations.items():
        sim, _ = read_parquet(path)
        scenario = scenarios[name]
        windows, frequency = _tremor_of(scenario)
        runs.append(
            oc.ScenarioRun(
                participant_id=participant,
                scenario=name,
                family=scenario.family or "baseline",
                sim=sim,
                tremor_windows_pct=windows,
                tremor_frequency_hz=frequency,
            )
        )
    outcomes = oc.outcomes_table(
        runs,
        params=params,
        baseline_scenario=scenarios.baseline.name,
        n_points=int(config["similarity_points"]),
    )
    c = config["mqi"]
    scores = mq.component_scores(
        outcomes,
        baseline_scenario=scenarios.baseline.name,
        kinematic_method=c["kinematic_method"],
        stability_method=c["stability_method"],
    )
    table4 = reference.load_table4()
    scores["mqi"] = mq.mqi(scores, weights=mq.resolve_weights(c["weights"], table4=table4))
    scores["mqi_table4"] = mq.mqi(scores, weights=mq.resolve_weights("table4", table4=table4))
    s = c["sensitivity"]
    sensitivity = mq.weight_sensitivity(
        scores, n_samples=int(s["n_samples"]), seed=int(s["seed"]), concentration=float(s["concentration"])
    )
    meta = provenance_metadata(
        config, participants=sorted({p for p, _ in simulations}), scenarios=list(scenarios.names)
    )
    write_parquet(outcomes, outcomes_parquet, metadata=meta)
    write_tsv(outcomes, outcomes_tsv)
    write_tsv(scores, scores_tsv)
    write_tsv(sensitivity, sensitivity_tsv)
    write_tsv(mq.ranking_stability(sensitivity), ranking_tsv)
    log.info("outcomes of %d simulations, %d participants", len(runs), len({p for p, _ in simulations}))


def _config_value(build: Any, section: Mapping[str, Any], *, where: str) -> Any:
    """Build a parameter object from a config section; its ValueError becomes a ConfigError naming it."""
    try:
        return build(section, where=where)
    except ValueError as err:
        raise ConfigError(str(err)) from None


def screening_step(
    *,
    sheet: pd.DataFrame,
    config: Mapping[str, Any],
    root: Path,
    preprocessed: Mapping[str, Mapping[str, Path]],
    table: Path | None = None,
    summary: Path | None = None,
    representative: Path | None = None,
    selection: Path | None = None,
    heatmap: Path | None = None,
    selected_cycles: Path | None = None,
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
            ``selected_cycles.tsv``). The workflow runs the step twice: first for ``selected_cycles`` alone
            (the cycle every participant's scenarios are simulated on, chosen among trials that pass the
            signal criteria), then, with the healthy simulations of those cycles, for the other outputs
            (the forward-dynamics criterion enters the choice of the representative). ``None``: not written;
            without ``representative`` no representative is chosen and the step returns ``None``.
        simulations: hook for the forward-dynamics criterion: per participant the healthy baseline simulation
            table (parquet). ``None`` (the default until ``emgsim.biomech.simulate`` lands): the criterion is
            reported ``not_evaluated``.
            A participant missing from the mapping, or whose file is missing or unreadable, fails the
            integrator check.

    Returns:
        The :class:`emgsim.study.screening.Selection`.

    Raises:
        ScreeningError: no participant passes and ``screening.allow_flagged`` is false.
        EmgsimError: preprocessed outputs do not match the raw recordings (stale), or bad config.
    """
    import json

    from emgsim.biomech.model import load_model
    from emgsim.datafiles import read_parquet
    from emgsim.report import screening as screening_report
    from emgsim.report.figures import save_figure
    from emgsim.study import screening as sc

    scfg = config_block(config, "screening")
    joint_range_deg = tuple(load_model(Path(config["model"])).range_deg)
    spec = sc.spec_from_config(scfg, joint_range_deg=joint_range_deg)
    filters = filter_spec(config)
    parts, cycle_rows = [], []
    for pid in sorted(preprocessed):
        paths = preprocessed[pid]
        recordings = readers.read_participant(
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
        ),
        selection,
    )
    save_figure(screening_report.heatmap_figure(long), heatmap)
    return chosen


def _scenario_maps(scenarios: Any) -> dict[str, str]:
    """Paper condition (Table 3/4 name) -> our scenario name, from ``paper_condition`` in scenarios.yaml."""
    return {s.paper_condition: s.name for s in scenarios.scenarios if s.paper_condition}


def dataset_metadata(config: Mapping[str, Any], representative: Mapping[str, Any]) -> dict[str, Any]:
    """Sidecar metadata of the paper outputs: the representative dataset and its screening flag (§3.1)."""
    return provenance_metadata(
        config,
        participant_id=representative["participant_id"],
        trial=representative["trial"],
        cycle=int(representative["cycle"]),
        screening_flagged=bool(representative["flagged"]),
        screening_failing_criteria=representative["failing_criteria"],
    )


def paper_tables_step(
    *,
    config: Mapping[str, Any],
    outcomes_parquet: Path,
    scores_tsv: Path,
    representative: Path,
    scenarios_file: Path,
    out_dir: Path,
) -> list[Path]:
    """The paper's Tables 1–4 (and cohort mean ± SD versions) beside its published values (§3).

    Also writes ``metadata.json`` beside them: the representative dataset, its screening flag (when no
    dataset passed every criterion), the config hash and the code version.
    """
    from emgsim import reference
    from emgsim.datafiles import read_parquet
    from emgsim.report import tables as paper_tables
    from emgsim.study.scenarios import load_scenarios
    from emgsim.study.screening import read_representative

    outcomes, _ = read_parquet(outcomes_parquet)
    scores = pd.read_csv(scores_tsv, sep="\t", dtype={"participant_id": str})
    rep_info = read_representative(representative)
    rep = rep_info["participant_id"]
    write_json(dataset_metadata(config, rep_info), out_dir / "metadata.json")
    frames = paper_tables.build_tables(
        outcomes,
        scores,
        participant_id=rep,
        table3=reference.load_table3(),
        table4=reference.load_table4(),
        literature=reference.load_literature_tables(),
        scenario_map=_scenario_maps(load_scenarios(scenarios_file, muscles=MUSCLES)),
    )
    return paper_tables.write_table_files(frames, out_dir)


def paper_audit_step(*, config: Mapping[str, Any], out: Path) -> None:
    """``results/paper/audit.md``: the paper's Table 4 recomputed from its own numbers (§2.7)."""
    from emgsim import reference
    from emgsim.report import audit as paper_audit
    s = config["mqi"]["sensitivity"]
    text = paper_audit.audit_markdown(
        reference.load_table4(),
        reference.load_table3(),
        sensitivity_samples=int(s["n_samples"]),
        sensitivity_seed=int(s["seed"]),
    )
    write_text(text, out)


def paper_comparison_step(
    *,
    config: Mapping[str, Any],
    outcomes_parquet: Path,
    scores_tsv: Path,
    representative: Path,
    scenarios_file: Path,
    out_md: Path,
    out_tsv: Path,
    claims_file: Path | None = None,
) -> None:
    """``results/paper/comparison.md``: every claim of the paper's Results beside our value.

    ``claims_file``: the claims (default ``emgsim/data/reference/claims.yaml``; read by
    :func:`emgsim.report.claims.load_claims`).
    """
    from emgsim.datafiles import read_parquet
    from emgsim.report import claims as paper_claims
    from emgsim.study.scenarios import load_scenarios
    from emgsim.study.screening import read_representative

    outcomes, _ = read_parquet(outcomes_parquet)
    scores = pd.read_csv(scores_tsv, sep="\t", dtype={"participant_id": str})
    rep_info = read_representative(representative)
    rep = rep_info["participant_id"]
    tolerances = _config_value(
        paper_claims.ClaimTolerances.from_mapping, config["claims"], where="config.yaml claims"
    )
    claims = paper_claims.compare_claims(
        outcomes,
        scores,
        participant_id=rep,
        tolerances=tolerances,
        scenario_map=_scenario_maps(load_scenarios(scenarios_file, muscles=MUSCLES)),
        claims=paper_claims.load_claims(claims_file),
    )
    write_tsv(claims, out_tsv)
    text = paper_claims.comparison_markdown(claims, participant_id=rep)
    if rep_info["flagged"]:
        text += (
            f"\n**Flagged dataset.** No participant passed every screening criterion; {rep} was used with "
            f"the flag `screening.allow_flagged: true`. Failing criteria: {rep_info['failing_criteria']} "
            "(see results/screening/selection.md).\n"
        )
    write_text(text, out_md)


def paper_figures_step(
    *,
    rulegraph: Path,
    representative: Path,
    scenarios_file: Path,
    simulations: Mapping[tuple[str, str], Path],
    excitations: Mapping[tuple[str, str], Path],
    outcomes_parquet: Path,
    scores_tsv: Path,
    sensitivity_tsv: Path,
    out_dir: Path,
    formats: tuple[str, ...],
) -> None:
    """The paper's Figures 1–13 for the representative participant, plus cohort mean ± SD variants.

    ``simulations`` and ``excitations`` map (participant, scenario) to every simulation and excitation table
    (the representative is only known once screening has run, so the rule takes all of them). Writes
    ``figureNN.<fmt>`` and ``figureNN_cohort.<fmt>`` (the kinematics and moment figures over all
    participants) and ``mqi_weight_sensitivity.<fmt>`` (the MQI range of the representative under Dirichlet-
    sampled weights, the paper's future work) to ``out_dir``.
    """
    from emgsim import reference
    from emgsim.datafiles import read_parquet
    from emgsim.report import figures as fg
    from emgsim.study.outcomes import outcomes_wide
    from emgsim.study.scenarios import load_scenarios
    from emgsim.study.screening import read_representative

    scenarios = load_scenarios(scenarios_file, muscles=MUSCLES)
    rep = read_representative(representative)["participant_id"]
    sims: dict[str, dict[str, pd.DataFrame]] = {}
    for (participant, name), path in simulations.items():
        sims.setdefault(participant, {})[name] = read_parquet(path)[0]
    exc = {
        name: read_parquet(path)[0] for (participant, name), path in excitations.items() if participant == rep
    }
    outcomes, _ = read_parquet(outcomes_parquet)
    wide = outcomes_wide(outcomes)
    wide = wide[wide["participant_id"] == rep]
    scores = pd.read_csv(scores_tsv, sep="\t", dtype={"participant_id": str})
    table4 = reference.load_table4()
    paper_mqi = {
        (f, _scenario_maps(scenarios).get(c, c)): v
        for f, c, v in table4[["family", "condition", "mqi"]].itertuples(index=False)
    }

    def family_data(family: str) -> dict[str, Any]:
        members = [s.name for s in scenarios.family(family)]
        labels = {s.name: s.level_label for s in scenarios.family(family)}
        windows = next((w for s in scenarios.family(family) if (w := _tremor_of(s)[0])), None)
        return {"members": members, "labels": labels, "windows_pct": windows}

    built: dict[str, Any] = {}
    for number, (kind, family) in fg.PAPER_FIGURES.items():
        name = f"figure{number:02d}"
        if kind == "workflow":
            built[name] = fg.paper_figure(number, rulegraph_dot=rulegraph.read_text())
            continue
        if kind == "mqi":
            rows = scores[scores["participant_id"] == rep][["family", "scenario", "mqi"]].copy()
            rows["paper_mqi"] = [
                paper_mqi.get((f, s), float("nan"))
                for f, s in rows[["family", "scenario"]].itertuples(index=False)
            ]
            built[name] = fg.paper_figure(number, mqi=rows.reset_index(drop=True))
            continue
        d = family_data(family)
        if kind == "activation":
            built[name] = fg.paper_figure(
                number,
                excitations={s: exc[s] for s in d["members"]},
                labels=d["labels"],
                windows_pct=d["windows_pct"],
            )
            continue
        rep_sims = {s: sims[rep][s] for s in d["members"]}
        built[name] = fg.paper_figure(
            number, simulations=rep_sims, outcomes=wide, labels=d["labels"], windows_pct=d["windows_pct"]
        )
        cohort = {p: {s: runs[s] for s in d["members"]} for p, runs in sims.items()}
        cohort_fn = fg.cohort_kinematics_figure if kind == "kinematics" else fg.cohort_moment_figure
        built[f"{name}_cohort"] = cohort_fn(
            cohort,
            family=family,
            labels=d["labels"],
            title=f"Figure {number} (cohort mean ± SD, n = {len(cohort)})",
        )
    from emgsim.report.sensitivity_figures import mqi_range_figure

    sensitivity = pd.read_csv(sensitivity_tsv, sep="\t", dtype={"participant_id": str})
    built["mqi_weight_sensitivity"] = mqi_range_figure(
        sensitivity,
        participant_id=rep,
        paper_mqi=paper_mqi,
        title=f"MQI under Dirichlet-sampled weights (5-95 % range), participant {rep}",
    )
    for name, fig in built.items():
        for fmt in formats:
            fg.save_figure(fig, out_dir / f"{name}.{fmt}", close=fmt == formats[-1])
