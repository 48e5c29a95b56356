"""Snakemake adapter: the paper's Figures 1-13 (emgsim.pipeline.steps.paper_figures_step)."""

from pathlib import Path

from emgsim.pipeline.runner import run_step
from emgsim.pipeline.steps import paper_figures_step


def main(smk) -> None:
    keys = [tuple(k.split("/")) for k in smk.params.simulation_keys]
    paper_figures_step(
        rulegraph=Path(smk.input.rulegraph),
        representative=Path(smk.input.representative),
        scenarios_file=Path(smk.input.scenarios),
        simulations={k: Path(p) for k, p in zip(keys, smk.input.simulations, strict=True)},
        excitations={k: Path(p) for k, p in zip(keys, smk.input.excitations, strict=True)},
        outcomes_parquet=Path(smk.input.outcomes),
        scores_tsv=Path(smk.input.scores),
        sensitivity_tsv=Path(smk.input.sensitivity),
        out_dir=Path(smk.output[0]).parent,
        formats=tuple(smk.params.formats),
    )


if __name__ == "__main__" or "snakemake" in globals():
    run_step(main, globals().get("snakemake"))
