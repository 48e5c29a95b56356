"""Snakemake adapter: scenarios and forward simulations of one participant and family."""

from pathlib import Path

from emgsim.pipeline.runner import run_step
from emgsim.pipeline.steps import simulate_family_step


def main(smk) -> None:
    names = list(smk.params.scenarios)
    outputs = {
        name: {
            "excitations": Path(smk.output.excitations[i]),
            "controls": Path(smk.output.controls[i]),
            "simulation": Path(smk.output.simulations[i]),
            "states": Path(smk.output.states[i]),
        }
        for i, name in enumerate(names)
    }
    simulate_family_step(
        participant=smk.wildcards.participant,
        family=smk.params.family,
        config=smk.config,
        activations=Path(smk.input.activations),
        selected_cycles=Path(smk.input.selected),
        scenarios_file=Path(smk.params.scenarios_file),
        model_file=Path(smk.input.model),
        outputs=outputs,
    )


if __name__ == "__main__" or "snakemake" in globals():
    run_step(main, globals().get("snakemake"))
