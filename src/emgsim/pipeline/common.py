"""Helpers shared by the steps of several stages: provenance metadata, config sections, scenario lookups, the
participant's model."""

from __future__ import annotations

import hashlib
from collections.abc import Callable, Mapping
from pathlib import Path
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


#: Participant models built in this process: (model file, its SHA-256, the overrides) -> model (at most 8).
_PARTICIPANT_MODELS: dict[tuple[str, str, str], Any] = {}
_MAX_PARTICIPANT_MODELS = 8


def participant_model(model_file: Path, overrides: Mapping[str, Any] | None) -> Any:
    """The study model (``model_file``) with a participant's overrides, as rule preprocess recorded them
    (:func:`emgsim.biomech.model.with_overrides`).

    Built once per process for the same file contents and overrides (the model is immutable): rule simulate
    needs it for its runs and again for their OpenSim export, and a model load costs about 0.2 CPU-s (the
    length surrogates' fits).

    Raises:
        ConfigError: an override the model cannot take, naming the model file.
        ModelConfigError: the model file is missing or invalid (:func:`emgsim.biomech.model.load_model`).
    """
    from emgsim.biomech.model import load_model, with_overrides

    overrides = dict(overrides or {})

    def build() -> Any:
        try:
            return with_overrides(load_model(model_file), overrides)
        except ValueError as err:
            raise ConfigError(f"{model_file}: {err}") from None

    try:
        digest = hashlib.sha256(Path(model_file).read_bytes()).hexdigest()
    except OSError:
        return build()  # load_model names the problem
    key = (str(Path(model_file).resolve()), digest, repr(sorted(overrides.items())))
    if key not in _PARTICIPANT_MODELS:
        if len(_PARTICIPANT_MODELS) >= _MAX_PARTICIPANT_MODELS:
            _PARTICIPANT_MODELS.pop(next(iter(_PARTICIPANT_MODELS)))
        _PARTICIPANT_MODELS[key] = build()
    return _PARTICIPANT_MODELS[key]
