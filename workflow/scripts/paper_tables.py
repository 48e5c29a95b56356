"""Snakemake adapter: the paper's Tables 1-4 (emgsim.pipeline.steps.paper_tables_step)."""

from pathlib import Path

from emgsim.pipeline.runner import run_step
from emgsim.pipeline.steps import paper_tables_step


def main(smk) -> None:
    paper_tables_step(
        config=smk.config,
        outcomes_parquet=Path(smk.input.outcomes),
        scores_tsv=Path(smk.input.scores),
        representative=Path(smk.input.representative),
        scenarios_file=Path(smk.input.scenarios),
        out_dir=Path(smk.output[0]).parent,
    )


if __name__ == "__main__" or "snakemake" in globals():
    run_step(main, globals().get("snakemake"))
