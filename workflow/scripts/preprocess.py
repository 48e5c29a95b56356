"""Snakemake adapter: preprocess one participant (emgsim.pipeline.steps.preprocess_step)."""

from pathlib import Path

from emgsim.pipeline.runner import run_step
from emgsim.pipeline.steps import preprocess_step


def main(smk) -> None:
    preprocess_step(
        row=smk.params.row,
        config=smk.config,
        root=Path(smk.params.root),
        activations=Path(smk.output.activations),
        cycles=Path(smk.output.cycles),
        qc=Path(smk.output.qc),
        report=Path(smk.output.report),
    )


if __name__ == "__main__" or "snakemake" in globals():
    run_step(main, globals().get("snakemake"))
