"""Snakemake adapter: write the provenance manifest and its summary (emgsim.report.provenance.provenance_step)."""

from pathlib import Path

from emgsim.pipeline.runner import run_step
from emgsim.report.provenance import provenance_step


def main(smk) -> None:
    provenance_step(
        config=smk.config,
        outputs=smk.params.producers,
        inputs=smk.params.kinds,
        manifest=Path(smk.output.manifest),
        summary=Path(smk.output.summary),
        root=Path.cwd(),
        rule=smk.rule,
    )


if __name__ == "__main__" or "snakemake" in globals():
    run_step(main, globals().get("snakemake"))
