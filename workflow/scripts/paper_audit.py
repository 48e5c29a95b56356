"""Snakemake adapter: the audit of the paper's Table 4 (emgsim.pipeline.steps.paper_audit_step)."""

from pathlib import Path

from emgsim.pipeline.runner import run_step
from emgsim.pipeline.steps import paper_audit_step


def main(smk) -> None:
    paper_audit_step(config=smk.config, out=Path(smk.output[0]))


if __name__ == "__main__" or "snakemake" in globals():
    run_step(main, globals().get("snakemake"))
