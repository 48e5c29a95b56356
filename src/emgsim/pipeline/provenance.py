"""Last stage, rule ``provenance``: the manifest of the whole run and its HTML summary."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from emgsim.pipeline.runner import Named


def provenance(
    *, inputs: Named, outputs: Named, params: Named, wildcards: Named, config: Mapping[str, Any]
) -> None:
    """Rule ``provenance``: :func:`emgsim.report.provenance.provenance_step`, paths relative to the working
    directory (the study folder)."""
    from emgsim.report.provenance import provenance_step

    provenance_step(
        config=config,
        outputs=params.producers,
        inputs=params.kinds,
        manifest=Path(outputs.manifest),
        summary=Path(outputs.summary),
        root=Path.cwd(),
    )
