"""Stage 6, rules ``paper_tables``, ``paper_audit``, ``paper_comparison``, ``paper_figures``: the paper's
tables, figures, audit and claim-by-claim comparison (paper §3), from results only."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pandas as pd

from emgsim import MUSCLES
from emgsim.datafiles import write_json, write_text, write_tsv
from emgsim.errors import ConfigError
from emgsim.pipeline.common import config_value, provenance_metadata, scenario_map, tremor_of
from emgsim.pipeline.outcomes import simulation_paths
from emgsim.pipeline.runner import Named


def require_representative(outcomes: pd.DataFrame, representative: str, *, mode: str, source: Path) -> None:
    """Raise :class:`ConfigError` when the representative has no results in ``mode`` (a participant without a
    recorded angle has no calibrated-mode results)."""
    if representative not in set(outcomes["participant_id"]):
        raise ConfigError(
            f"{source}: the representative participant {representative} has no {mode}-mode results (no "
            "recorded angle, so it cannot be calibrated); choose another with screening.representative"
        )


def dataset_metadata(
    config: Mapping[str, Any], representative: Mapping[str, Any], *, mode: str
) -> dict[str, Any]:
    """Sidecar metadata of the paper outputs: the excitation mode, the representative dataset and its
    screening flag (§3.1)."""
    return provenance_metadata(
        config,
        excitation_mode=mode,
        participant_id=representative["participant_id"],
        trial=representative["trial"],
        cycle=int(representative["cycle"]),
        screening_flagged=bool(representative["flagged"]),
        screening_failing_criteria=representative["failing_criteria"],
    )


def reference_files(config: Mapping[str, Any], given: Mapping[str, Path] | None) -> dict[str, Path]:
    """Published reference file -> path: the rule's declared inputs (``given``), else config
    ``reference_data`` (:func:`emgsim.config.reference_file`)."""
    from emgsim.config import STUDY_REFERENCE_FILES, reference_file

    given = dict(given or {})
    return {
        name: Path(given[name]) if name in given else reference_file(config, name)
        for name in STUDY_REFERENCE_FILES
    }


def applicable_results(
    outcomes: pd.DataFrame, scores_tsv: Path
) -> tuple[pd.DataFrame, pd.DataFrame, dict[tuple[str, str], str]]:
    """Outcomes and MQI scores without the scenarios that do not apply to a participant (rule outcomes marks
    them in ``mqi.tsv``: an operator on unrecorded muscles only), and those (participant, scenario) -> reason.

    The paper's tables, figures and claims are built from what this returns, so a non-finding is never
    scored; the tables' notes and the comparison list what was left out.
    """
    from emgsim.study.mqi import drop_scenarios

    scores = pd.read_csv(scores_tsv, sep="\t", dtype={"participant_id": str}, keep_default_na=True)
    if "applicable" not in scores.columns:
        return outcomes, scores, {}
    flags = scores["applicable"].astype(str).str.lower() == "true"
    excluded = {
        (str(p), str(n)): str(r)
        for p, n, r in scores.loc[~flags, ["participant_id", "scenario", "not_applicable_reason"]].itertuples(
            index=False
        )
    }
    return drop_scenarios(outcomes, excluded), scores[flags].reset_index(drop=True), excluded


def excluded_note(excluded: Mapping[tuple[str, str], str]) -> str:
    """One sentence naming the scenarios left out as not applicable (empty when none)."""
    if not excluded:
        return ""
    items = "; ".join(f"{p} {n}: {r}" for (p, n), r in sorted(excluded.items()))
    return f" Not applicable, left out: {items}."


def paper_tables_step(
    *,
    config: Mapping[str, Any],
    outcomes_parquet: Path,
    scores_tsv: Path,
    representative: Path,
    scenarios_file: Path,
    out_dir: Path,
    mode: str,
    reference_inputs: Mapping[str, Path] | None = None,
) -> list[Path]:
    """The paper's Tables 1–4 (and cohort mean ± SD versions) of one excitation mode beside the published
    values (§3).

    Also writes ``metadata.json`` beside them: the excitation mode, the representative dataset, its
    screening flag (when no dataset passed every criterion), the config hash and the code version.
    """
    from emgsim import reference
    from emgsim.datafiles import read_parquet
    from emgsim.report import tables as table_report
    from emgsim.study.scenarios import load_scenarios
    from emgsim.study.screening import read_representative

    ref = reference_files(config, reference_inputs)
    outcomes, scores, excluded = applicable_results(read_parquet(outcomes_parquet)[0], scores_tsv)
    rep_info = read_representative(representative)
    rep = rep_info["participant_id"]
    require_representative(outcomes, rep, mode=mode, source=outcomes_parquet)
    write_json(dataset_metadata(config, rep_info, mode=mode), out_dir / "metadata.json")
    frames = table_report.build_tables(
        outcomes,
        scores,
        participant_id=rep,
        table3=reference.load_table3(ref["table3.csv"]),
        table4=reference.load_table4(ref["table4.csv"]),
        literature=reference.load_literature_tables(ref["literature_tables.yaml"]),
        scenario_map=scenario_map(load_scenarios(scenarios_file, muscles=MUSCLES)),
    )
    return table_report.write_table_files(
        frames,
        out_dir,
        note=f"Excitation mode: {mode} (config excitation_mapping; results/tables/{mode}/)."
        + excluded_note(excluded),
    )


def paper_audit_step(
    *,
    config: Mapping[str, Any],
    model_file: Path,
    out: Path,
    reference_inputs: Mapping[str, Path] | None = None,
) -> None:
    """``results/paper/audit.md``: the paper's Table 4 recomputed from its own numbers (§2.7), and its healthy
    peak moment against the rigid-body bound of our elbow model (``model_file``) at its peak flexion."""
    from emgsim import reference
    from emgsim.biomech.model import load_model
    from emgsim.config import config_block
    from emgsim.report import audit as audit_report

    s = config["mqi"]["sensitivity"]
    ref = reference_files(config, reference_inputs)
    table3, table4 = reference.load_table3(ref["table3.csv"]), reference.load_table4(ref["table4.csv"])
    peak_flexion = audit_report.peak_flexion_moment_check(
        table3,
        table4,
        load_model(model_file),
        gravity_bound_factor=float(config_block(config, "audit")["gravity_bound_factor"]),
    )
    text = audit_report.audit_markdown(
        table4,
        table3,
        sensitivity_samples=int(s["n_samples"]),
        sensitivity_seed=int(s["seed"]),
        peak_flexion=peak_flexion,
    )
    write_text(text, out)


def paper_comparison_step(
    *,
    config: Mapping[str, Any],
    outcomes_parquet: Mapping[str, Path],
    scores_tsv: Mapping[str, Path],
    representative: Path,
    scenarios_file: Path,
    out_md: Path,
    out_tsv: Path,
    claims_file: Path | None = None,
    reference_inputs: Mapping[str, Path] | None = None,
) -> None:
    """``results/paper/comparison.md``: every claim of the paper's Results beside our value in each
    excitation mode (``outcomes_parquet`` and ``scores_tsv`` map mode -> that mode's outcomes and MQI).

    ``claims_file``: the claims (default ``emgsim/data/reference/claims.yaml``; read by
    :func:`emgsim.report.claims.load_claims`).
    """
    from emgsim import reference
    from emgsim.datafiles import read_parquet
    from emgsim.report import claims as paper_claims
    from emgsim.study.scenarios import load_scenarios
    from emgsim.study.screening import read_representative

    rep_info = read_representative(representative)
    rep = rep_info["participant_id"]
    tolerances = config_value(
        paper_claims.ClaimTolerances.from_mapping, config["claims"], where="config.yaml claims"
    )
    smap = scenario_map(load_scenarios(scenarios_file, muscles=MUSCLES))
    ref = reference_files(config, reference_inputs)
    claims_list = paper_claims.load_claims(
        claims_file or ref["claims.yaml"],
        table3=reference.load_table3(ref["table3.csv"]),
        table4=reference.load_table4(ref["table4.csv"]),
    )
    by_mode = {}
    left_out: dict[str, dict[tuple[str, str], str]] = {}
    for mode, path in outcomes_parquet.items():
        outcomes, scores, left_out[mode] = applicable_results(read_parquet(path)[0], scores_tsv[mode])
        require_representative(outcomes, rep, mode=mode, source=path)
        by_mode[mode] = paper_claims.compare_claims(
            outcomes,
            scores,
            participant_id=rep,
            tolerances=tolerances,
            scenario_map=smap,
            claims=claims_list,
        )
    table = paper_claims.claims_side_by_side(by_mode)
    write_tsv(table, out_tsv)
    text = paper_claims.comparison_markdown_modes(table, modes=list(by_mode), participant_id=rep)
    if rep_info["flagged"]:
        text += (
            f"\n**Flagged dataset.** No participant passed every screening criterion; {rep} was used with "
            f"the flag `screening.allow_flagged: true`. Failing criteria: {rep_info['failing_criteria']} "
            "(see results/screening/selection.md).\n"
        )
    for mode, excluded in left_out.items():
        mine = {key: reason for key, reason in excluded.items() if key[0] == rep}
        if mine:
            text += (
                f"\n**Not applicable ({mode} mode).** Scenarios that cannot act on {rep}'s recorded muscles "
                "are not scored; claims about them are reported as missing data:"
                + excluded_note(mine).removeprefix(" Not applicable, left out:")
                + "\n"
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
    mode: str,
    config: Mapping[str, Any] | None = None,
    reference_inputs: Mapping[str, Path] | None = None,
) -> None:
    """The paper's Figures 1–13 of one excitation mode for the representative participant, plus cohort
    mean ± SD variants; every figure is labelled with the mode in its lower right corner.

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
    outcomes, scores, _ = applicable_results(read_parquet(outcomes_parquet)[0], scores_tsv)
    require_representative(outcomes, rep, mode=mode, source=outcomes_parquet)
    wide = outcomes_wide(outcomes)
    wide = wide[wide["participant_id"] == rep]
    table4 = reference.load_table4(reference_files(config or {}, reference_inputs)["table4.csv"])
    paper_mqi = {
        (f, scenario_map(scenarios).get(c, c)): v
        for f, c, v in table4[["family", "condition", "mqi"]].itertuples(index=False)
    }

    def family_data(family: str) -> dict[str, Any]:
        members = [s.name for s in scenarios.family(family)]
        labels = {s.name: s.level_label for s in scenarios.family(family)}
        windows = next((w for s in scenarios.family(family) if (w := tremor_of(s)[0])), None)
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
        fig.text(0.995, 0.005, f"excitation mode: {mode}", ha="right", va="bottom", fontsize=7, color="0.35")
        for fmt in formats:
            fg.save_figure(fig, out_dir / f"{name}.{fmt}", close=fmt == formats[-1])


#: Rule input name -> published reference file (the paper rules declare the ones they read).
REFERENCE_INPUTS: dict[str, str] = {
    "table3": "table3.csv",
    "table4": "table4.csv",
    "literature": "literature_tables.yaml",
    "claims": "claims.yaml",
}


def _reference_inputs(inputs: Named) -> dict[str, Path]:
    """The reference files among a rule's declared inputs (:data:`REFERENCE_INPUTS`)."""
    return {f: Path(getattr(inputs, k)) for k, f in REFERENCE_INPUTS.items() if getattr(inputs, k, None)}


def paper_tables(
    *, inputs: Named, outputs: Named, params: Named, wildcards: Named, config: Mapping[str, Any]
) -> None:
    """Rule ``paper_tables``: :func:`paper_tables_step` into the folder of the rule's outputs."""
    paper_tables_step(
        config=config,
        outcomes_parquet=Path(inputs.outcomes),
        scores_tsv=Path(inputs.scores),
        representative=Path(inputs.representative),
        scenarios_file=Path(inputs.scenarios),
        out_dir=Path(outputs[0]).parent,
        mode=wildcards.mode,
        reference_inputs=_reference_inputs(inputs),
    )


def paper_audit(
    *, inputs: Named, outputs: Named, params: Named, wildcards: Named, config: Mapping[str, Any]
) -> None:
    """Rule ``paper_audit``: :func:`paper_audit_step`."""
    paper_audit_step(
        config=config,
        model_file=Path(inputs.model),
        out=Path(outputs[0]),
        reference_inputs=_reference_inputs(inputs),
    )


def paper_comparison(
    *, inputs: Named, outputs: Named, params: Named, wildcards: Named, config: Mapping[str, Any]
) -> None:
    """Rule ``paper_comparison``: :func:`paper_comparison_step`."""
    paper_comparison_step(
        config=config,
        outcomes_parquet=dict(zip(params.modes, map(Path, inputs.outcomes), strict=True)),
        scores_tsv=dict(zip(params.modes, map(Path, inputs.scores), strict=True)),
        representative=Path(inputs.representative),
        scenarios_file=Path(inputs.scenarios),
        out_md=Path(outputs.md),
        out_tsv=Path(outputs.tsv),
        claims_file=Path(inputs.claims),
        reference_inputs=_reference_inputs(inputs),
    )


def paper_figures(
    *, inputs: Named, outputs: Named, params: Named, wildcards: Named, config: Mapping[str, Any]
) -> None:
    """Rule ``paper_figures``: :func:`paper_figures_step` into the folder of the rule's outputs."""
    keys = list(params.simulation_keys)
    paper_figures_step(
        rulegraph=Path(inputs.rulegraph),
        representative=Path(inputs.representative),
        scenarios_file=Path(inputs.scenarios),
        simulations=simulation_paths(keys, inputs.simulations),
        excitations=simulation_paths(keys, inputs.excitations),
        outcomes_parquet=Path(inputs.outcomes),
        scores_tsv=Path(inputs.scores),
        sensitivity_tsv=Path(inputs.sensitivity),
        out_dir=Path(outputs[0]).parent,
        formats=tuple(params.formats),
        mode=wildcards.mode,
        config=config,
        reference_inputs=_reference_inputs(inputs),
    )
