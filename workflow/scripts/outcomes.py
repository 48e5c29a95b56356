"""Snakemake adapter: outcomes and MQI of every participant x scenario (emgsim.pipeline.steps.outcomes_step)."""

from pathlib import Path

from emgsim.pipeline.runner import run_step
from emgsim.pipeline.steps import outcomes_step


def main(smk) -> None:
    simulations = {
        tuple(key.split("/")): Path(path)
        for key, path in zip(smk.params.simulation_keys, smk.input.simulations, strict=True)
    }
    outcomes_step(
        config=smk.config,
        simulations=simulations,
        scenarios_file=Path(smk.input.scenarios),
        outcomes_parquet=Path(smk.output.outcomes),
        outcomes_tsv=Path(smk.output.outcomes_tsv),
        scores_tsv=Path(smk.output.scores),
        sensitivity_tsv=Path(smk.output.sensitivity),
        ranking_tsv=Path(smk.output.ranking),
    )


if __name__ == "__main__" or "snakemake" in globals():
    run_step(main, globals().get("snakemake"))
