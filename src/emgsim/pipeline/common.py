"""Helpers shared by the steps of several stages: provenance metadata, config sections, scenario lookups."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from emgsim.datafiles import config_hash
from emgsim.errors import ConfigError
from emgsim.report.provenance import code_version_string


def provenance_metadata(config: Mapping[str, Any], **fields: Any) -> dict[str, Any]:
    """Metadata every data file carries: what it is about, the config hash and the code version.

    ``emgsim_version`` is the package version with the git commit (and ``.dirty`` for an uncommitted tree) as
    PEP 440 local part, e.g. ``0.1.0+g1a2b3c4d5e6f``; without git, a hash of the package source
    (:func:`emgsim.report.provenance.code_version_string`). Two clean runs of the same commit give the same
    value.
    """
    return {**fields, "config_sha256": config_hash(config), "emgsim_version": code_version_string()}


def config_value(build: Callable[..., Any], section: Mapping[str, Any], *, where: str) -> Any:
    """Build a parameter object from a config section; its ValueError becomes a ConfigError naming it."""
    try:
        return build(section, where=where)
    except ValueError as err:
        raise ConfigError(str(err)) from None


def tremor_of(scenario: Any) -> tuple[list[tuple[float, float]] | None, float | None]:
    """Tremor windows (% cycle) and frequency (Hz) of a scenario's first tremor operator, if any."""
    from emgsim.study.scenarios import Tremor, merge_windows

    for op in scenario.operators:
        if isinstance(op, Tremor):
            windows = [(float(lo), float(hi)) for lo, hi in merge_windows(op.windows_pct)]
            return windows, float(op.frequency_hz)
    return None, None


def scenario_map(scenarios: Any) -> dict[str, str]:
    """Paper condition (Table 3/4 name) -> our scenario name, from ``paper_condition`` in scenarios.yaml."""
    return {s.paper_condition: s.name for s in scenarios.scenarios if s.paper_condition}
