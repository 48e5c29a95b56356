"""Stage 5, rule ``outcomes``: outcome measures, MQI and weight sensitivity (paper §2.5-2.8)."""

from __future__ import annotations

import logging
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from emgsim import MUSCLES
from emgsim.datafiles import write_parquet, write_tsv
from emgsim.pipeline.common import config_value, provenance_metadata, tremor_of
from emgsim.pipeline.runner import Named

log = logging.getLogger("emgsim")


def simulation_paths(keys: list[str], paths: list[str]) -> dict[tuple[str, str], Path]:
    """(participant, scenario) -> path, from the rule's ``participant/scenario`` keys and its input list."""
    out: dict[tuple[str, str], Path] = {}
    for key, path in zip(keys, paths, strict=True):
        participant, _, scenario = key.partition("/")
        out[(participant, scenario)] = Path(path)
    return out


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
    mode: str = "paper",
    table4_csv: Path | None = None,
) -> None:
    """Outcome measures of every participant x scenario, MQI components and MQI, weight sensitivity.

    ``simulations`` maps (participant, scenario) to its simulation parquet. Writes the tidy outcomes table
    (parquet + TSV), the MQI scores per participant x family x scenario (with the configured weights as
    ``mqi`` and the Table 4-implied weights as ``mqi_table4``), and the Dirichlet weight-sensitivity summary.
    ``mode``: the excitation mode of the simulations (recorded in the metadata). ``table4_csv``: the paper's
    Table 4 (the ``mqi_table4`` weights; default the bundled copy).
    """
    from emgsim import reference
    from emgsim.datafiles import read_parquet
    from emgsim.study import mqi as mq
    from emgsim.study import outcomes as oc
    from emgsim.study.scenarios import load_scenarios

    scenarios = load_scenarios(scenarios_file, muscles=MUSCLES)
    params = config_value(oc.OutcomeParams.from_mapping, config["outcomes"], where="config.yaml outcomes")
    runs = []
    not_applicable: dict[tuple[str, str], str] = {}
    for (participant, name), path in simulations.items():
        sim, sim_meta = read_parquet(path)
        reason = (sim_meta.get("scenario_metadata") or {}).get("not_applicable_reason")
        if reason:
            not_applicable[(participant, name)] = str(reason)
        scenario = scenarios[name]
        windows, frequency = tremor_of(scenario)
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
    # a scenario that does not apply to a participant (its operator acts on unrecorded muscles only) is left
    # out of the MQI (its family's stability score, the rankings): its row stays, scored NaN, with the reason
    applicable = mq.drop_scenarios(outcomes, not_applicable)
    scores = mq.component_scores(
        applicable,
        baseline_scenario=scenarios.baseline.name,
        kinematic_method=c["kinematic_method"],
        stability_method=c["stability_method"],
    )
    table4 = reference.load_table4(table4_csv)
    scores["mqi"] = mq.mqi(scores, weights=mq.resolve_weights(c["weights"], table4=table4))
    scores["mqi_table4"] = mq.mqi(scores, weights=mq.resolve_weights("table4", table4=table4))
    s = c["sensitivity"]
    sensitivity = mq.weight_sensitivity(
        scores, n_samples=int(s["n_samples"]), seed=int(s["seed"]), concentration=float(s["concentration"])
    )
    scores = mq.with_not_applicable(
        scores, not_applicable, families={n: scenarios[n].family for _, n in not_applicable}
    )
    for (participant, name), reason in sorted(not_applicable.items()):
        log.warning(
            "%s mode: %s %s is not applicable (%s); left out of the MQI", mode, participant, name, reason
        )
    meta = provenance_metadata(
        config,
        excitation_mode=mode,
        participants=sorted({p for p, _ in simulations}),
        scenarios=list(scenarios.names),
        not_applicable={f"{p}/{n}": r for (p, n), r in sorted(not_applicable.items())},
    )
    write_parquet(outcomes, outcomes_parquet, metadata=meta)
    write_tsv(outcomes, outcomes_tsv)
    write_tsv(scores, scores_tsv)
    write_tsv(sensitivity, sensitivity_tsv)
    write_tsv(mq.ranking_stability(sensitivity), ranking_tsv)
    log.info(
        "%s mode: outcomes of %d simulations, %d participants",
        mode,
        len(runs),
        len({p for p, _ in simulations}),
    )


def outcomes(
    *, inputs: Named, outputs: Named, params: Named, wildcards: Named, config: Mapping[str, Any]
) -> None:
    """Rule ``outcomes``: :func:`outcomes_step` over every participant x scenario."""
    outcomes_step(
        config=config,
        simulations=simulation_paths(params.simulation_keys, inputs.simulations),
        scenarios_file=Path(inputs.scenarios),
        outcomes_parquet=Path(outputs.outcomes),
        outcomes_tsv=Path(outputs.outcomes_tsv),
        scores_tsv=Path(outputs.scores),
        sensitivity_tsv=Path(outputs.sensitivity),
        ranking_tsv=Path(outputs.ranking),
        mode=wildcards.mode,
        table4_csv=Path(inputs.table4),
    )
