"""The study configuration: one schema holds every parameter's type, bounds, default and description.

``emgsim/schemas/config.schema.yaml`` (package data) is the single home of each parameter's definition;
``config/config.yaml`` states the study's values with their sources. :func:`validate_config` checks a config
mapping against the schema and fills every default the config leaves out; :func:`config_block` returns one
block of it, complete. Each stage's typed settings are built from its block by that stage's own
``from_config`` loader (e.g. :meth:`emgsim.emg.preprocess.FilterSpec.from_config`), so no default is written
twice.

Imports only :mod:`emgsim.errors` and :mod:`emgsim.resources`: every stage may read its settings through here.

Example:
    >>> config_block({}, "preprocess")["bandpass_low_hz"]
    20.0
    >>> config_block({"preprocess": {"bandpass_low_hz": 10.0}}, "preprocess")["bandpass_low_hz"]
    10.0
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from functools import lru_cache
from pathlib import Path
from typing import Any

import jsonschema
import yaml

from emgsim.errors import ConfigError
from emgsim.resources import reference_path, schema_path


@lru_cache(maxsize=8)
def _schema(name: str) -> dict[str, Any]:
    return yaml.safe_load(schema_path(name).read_text(encoding="utf-8"))


#: The published reference files a study run reads (config ``reference_data``).
STUDY_REFERENCE_FILES: tuple[str, ...] = ("table3.csv", "table4.csv", "literature_tables.yaml", "claims.yaml")


def reference_file(config: Mapping[str, Any], name: str) -> Path:
    """The study's copy of a published reference file: ``config["reference_data"]/name``, or the bundled one.

    Args:
        config: the study config (``reference_data``: a folder, or ``None`` / absent for the bundled data).
        name: one of :data:`STUDY_REFERENCE_FILES`.

    Raises:
        ConfigError: an unknown name, or the configured folder lacks the file.
    """
    if name not in STUDY_REFERENCE_FILES:
        raise ConfigError(f"reference file {name!r} unknown; expected one of {list(STUDY_REFERENCE_FILES)}")
    folder = config.get("reference_data")
    if folder is None:
        return reference_path(name)
    path = Path(folder) / name
    if not path.is_file():
        raise ConfigError(f"config.yaml reference_data: {path} not found (the folder must hold {name})")
    return path


def schema(name: str) -> dict[str, Any]:
    """A deep copy of the bundled JSON schema ``<name>`` (:func:`emgsim.resources.schema_path`)."""
    return copy.deepcopy(_schema(name))


def _fill_defaults(instance: Any, node: Mapping[str, Any]) -> Any:
    """``instance`` with the schema's ``default`` of every absent property filled in, recursively."""
    if not isinstance(instance, dict) or node.get("type") != "object":
        return instance
    for key, sub in node.get("properties", {}).items():
        if key not in instance and "default" in sub:
            instance[key] = copy.deepcopy(sub["default"])
        if key in instance:
            instance[key] = _fill_defaults(instance[key], sub)
    return instance


def _where(error: jsonschema.ValidationError) -> str:
    return ".".join(str(p) for p in error.absolute_path) or "(top level)"


def validate_config(
    config: Mapping[str, Any], *, source: str = "config", name: str = "config"
) -> dict[str, Any]:
    """Validate ``config`` against the schema ``name`` and return a copy with every default filled in.

    Raises:
        ConfigError: naming ``source``, the key path and what was expected.
    """
    filled = _fill_defaults(copy.deepcopy(dict(config)), _schema(name))
    validator = jsonschema.Draft202012Validator(_schema(name))
    errors = sorted(validator.iter_errors(filled), key=lambda e: list(e.absolute_path))
    if errors:
        first = errors[0]
        raise ConfigError(f"{source}: {_where(first)}: {first.message}")
    return filled


def config_block(config: Mapping[str, Any], block: str, *, source: str = "config") -> dict[str, Any]:
    """The block ``block`` of ``config`` with every default filled in and validated against the schema.

    Works on a partial config (e.g. ``{}`` in tests): only ``block`` is checked.
    """
    node = _schema("config")["properties"][block]
    value = copy.deepcopy(config.get(block, node.get("default")))
    value = _fill_defaults(value, node)
    validator = jsonschema.Draft202012Validator(node)
    errors = sorted(validator.iter_errors(value), key=lambda e: list(e.absolute_path))
    if errors:
        first = errors[0]
        path = ".".join([block, *map(str, first.absolute_path)])
        raise ConfigError(f"{source}: {path}: {first.message}")
    return value
