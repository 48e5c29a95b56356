"""Snakemake adapter: the paper's claims beside our results (emgsim.pipeline.steps.paper_comparison_step)."""

from pathlib import Path

from emgsim.pipeline.runner import run_step
from emgsim.pipeline.steps import paper_comparison_step


def main(smk) -> None:
    paper_comparison_step(
        config=smk.config,
        outcomes_parquet=Path(smk.input.outcomes),
        scores_tsv=Path(smk.input.scores),
        representative=Path(smk.input.representative),
        scenarios_file=Path(smk.input.scenarios),
        out_md=Path(smk.output.md),
        out_tsv=Path(smk.output.tsv),
        claims_file=Path(smk.input.claims),
    )


if __name__ == "__main__" or "snakemake" in globals():
    run_step(main, globals().get("snakemake"))
