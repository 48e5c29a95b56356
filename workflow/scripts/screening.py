"""Snakemake adapter: screen every participant and choose the representative (emgsim.pipeline.steps.screening_step)."""

from pathlib import Path

from emgsim.pipeline.runner import run_step
from emgsim.pipeline.steps import participants_table, screening_step

OUTPUTS = ("table", "summary", "representative", "selection", "heatmap", "selected_cycles")


def main(smk) -> None:
    pids = list(smk.params.participants)
    preprocessed = {
        pid: {
            "activations": Path(smk.input.activations[i]),
            "cycles": Path(smk.input.cycles[i]),
            "report": Path(smk.input.reports[i]),
        }
        for i, pid in enumerate(pids)
    }
    simulations = None
    if hasattr(smk.input, "simulations"):  # the forward-dynamics criterion (rule screening)
        simulations = {pid: Path(smk.input.simulations[i]) for i, pid in enumerate(pids)}
    root = Path(smk.params.root)
    # rule select_cycles writes only selected_cycles; rule screening (with the simulations) the others
    outputs = {k: Path(smk.output[k]) for k in OUTPUTS if hasattr(smk.output, k)}
    screening_step(
        sheet=participants_table(Path(smk.input.sheet), root=root),
        config=smk.config,
        root=root,
        preprocessed=preprocessed,
        simulations=simulations,
        **outputs,
    )


if __name__ == "__main__" or "snakemake" in globals():
    run_step(main, globals().get("snakemake"))
