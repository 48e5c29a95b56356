"""Snakemake adapter: screen every participant and choose the representative (emgsim.steps.screening_step)."""

from pathlib import Path

from emgsim.steps import participants_table, screening_step
from emgsim.workflow import run_step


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
    if hasattr(smk.input, "simulations"):  # hook for the forward-dynamics criterion (see screening.smk)
        simulations = {pid: Path(smk.input.simulations[i]) for i, pid in enumerate(pids)}
    root = Path(smk.params.root)
    screening_step(
        sheet=participants_table(Path(smk.input.sheet), root=root),
        config=smk.config,
        root=root,
        preprocessed=preprocessed,
        table=Path(smk.output.table),
        summary=Path(smk.output.summary),
        representative=Path(smk.output.representative),
        selection=Path(smk.output.selection),
        heatmap=Path(smk.output.heatmap),
        selected_cycles=Path(smk.output.selected_cycles),
        simulations=simulations,
    )


if __name__ == "__main__" or "snakemake" in globals():
    run_step(main, globals().get("snakemake"))
