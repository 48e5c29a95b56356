"""Snakemake adapter: execute one notebook headless into results/notebooks (emgsim.report.notebooks)."""

from pathlib import Path

from emgsim.pipeline.runner import run_step
from emgsim.report.notebooks import execute_notebook


def main(smk) -> None:
    execute_notebook(
        Path(smk.input.notebook),
        Path(smk.output[0]),
        results_dir=Path(smk.output[0]).parents[1],  # results/notebooks/<name>.ipynb -> results/
        timeout_s=float(smk.params.timeout_s),
    )


if __name__ == "__main__" or "snakemake" in globals():
    run_step(main, globals().get("snakemake"))
