"""Reporting, rule ``notebooks``: one notebook of ``notebooks/`` executed headless on the results."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from emgsim.pipeline.runner import Named


def notebooks(
    *, inputs: Named, outputs: Named, params: Named, wildcards: Named, config: Mapping[str, Any]
) -> None:
    """Rule ``notebooks``: :func:`emgsim.report.notebooks.execute_notebook` into ``results/notebooks/``."""
    from emgsim.report.notebooks import execute_notebook

    executed = Path(outputs[0])
    execute_notebook(
        Path(inputs.notebook),
        executed,
        results_dir=executed.parents[1],  # results/notebooks/<name>.ipynb -> results/
        timeout_s=float(params.timeout_s),
        mode=str(params.mode),
        reference_dir=params.reference_dir or None,
    )
