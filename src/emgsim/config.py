"""The study configuration: one schema holds every parameter's type, bounds, default and description.

``emgsim/schemas/config.schema.yaml`` (package data) is the single home of each parameter's definition;
``config/config.yaml`` states the study's values with their sources. :func:`validate_config` checks a config
mapping against the schema and fills every default the config leaves out; :func:`config_block` returns one
block of it, complete. Each stage's typed settings are built from its block by that stage's own
``from_config`` loader (e.g. :meth:`emgsim.emg.preprocess.FilterSpec.from_config`), so no default is written
twice.

Imports only :mod:`emgsim.errors`, :mod:`emgsim.resources` and :mod:`emgsim.yamlio`: every stage may read its
settings through here.

Example:
    >>> config_block({}, "preprocess")["bandpass_low_hz"]
    20.0
    >>> config_block({"preprocess": {"bandpass_low_hz": 10.0}}, "preprocess")["bandpass_low_hz"]
    10.0
"""

from __future__ import annotations

import copy
import os
from collections.abc import Mapping, Sequence
from functools import lru_cache
from pathlib import Path
from typing import Any

import jsonschema

from emgsim.errors import ConfigError
from emgsim.resources import reference_path, schema_path
from emgsim.yamlio import load_bundled, read_yaml


@lru_cache(maxsize=8)
def _schema(name: str) -> dict[str, Any]:
    return load_bundled(schema_path(name).read_text(encoding="utf-8"))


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


def _message(error: jsonschema.ValidationError) -> str:
    """jsonschema's message, said plainly where it does not name what was expected (a list that must hold a
    value: ``contains`` a ``const``)."""
    wanted = error.validator_value
    if error.validator == "contains" and isinstance(wanted, dict) and "const" in wanted:
        return f"{error.instance!r} must include {wanted['const']!r}"
    return error.message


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
        raise ConfigError(f"{source}: {_where(first)}: {_message(first)}")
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
        raise ConfigError(f"{source}: {path}: {_message(first)}")
    return value


def check_config_files(
    paths: Sequence[str | Path], config: Mapping[str, Any] | None = None
) -> dict[str, Any] | None:
    """Re-read the config files Snakemake loaded with emgsim's strict YAML reader, then validate ``config``.

    Snakemake reads ``config/config.yaml`` (and every ``--configfile``) with its own YAML loader, which keeps
    the last of two equal keys, expands aliases and evaluates YTE templates; this re-read refuses all of
    those (:func:`emgsim.yamlio.read_yaml`), naming the file and the line. Then the merged ``config``
    (files plus ``--config`` overrides, as Snakemake built it) is validated against the schema, naming the
    files, the key and the value: unknown keys at any level and out-of-range numbers are refused here.

    Args:
        paths: the config files (``workflow.configfiles`` in the Snakefile).
        config: the merged config; ``None`` checks the files' syntax only.

    Returns:
        ``config`` with every default of the schema filled in (:func:`validate_config`: the same as
        ``snakemake.utils.validate`` fills, tested), or ``None`` when no ``config`` was given.

    Raises:
        ConfigError: one line naming the file.
    """
    for path in paths:
        data = read_yaml(path, what="config file")
        if not isinstance(data, dict):
            raise ConfigError(
                f"{path}: expected a mapping of keys at the top level, got {type(data).__name__}"
            )
    if config is None:
        return None
    source = ", ".join(str(p) for p in paths) or "config"
    filled = validate_config(config, source=source)
    check_config_consistency(filled, source=source)
    return filled


#: ``[low, high]`` pairs of the config that must be increasing (key paths).
ORDERED_PAIRS: tuple[tuple[str, ...], ...] = (
    ("io", "angle_plausible_deg"),
    ("segmentation", "cycle_duration_s"),
    ("outcomes", "tremor_band_hz"),
    ("screening", "motion", "motion_band_hz"),
    ("screening", "mains", "mains_floor_hz"),
)


def check_config_consistency(config: Mapping[str, Any], *, source: str = "config") -> None:
    """The checks between values that the schema cannot express, on a validated config (defaults filled).

    ``[low, high]`` pairs must increase (:data:`ORDERED_PAIRS`, and the excitation-mapping bounds must not
    decrease); the band-pass edges must increase; the envelope cut-off must lie below the Nyquist frequency of
    the simulation grid, ``0.5 / preprocess.resample_dt_s`` (above it, the resampled envelope cannot carry
    what the filter let through).

    Raises:
        ConfigError: naming ``source``, the key and the values.
    """

    def value(path: Sequence[str]) -> Any:
        node: Any = config
        for key in path:
            node = node[key]
        return node

    for path in ORDERED_PAIRS:
        lo, hi = value(path)
        if not lo < hi:
            raise ConfigError(f"{source}: {'.'.join(path)}: [{lo}, {hi}] must be increasing (low < high)")
    for name, (lo, hi) in value(("excitation_mapping", "bounds")).items():
        if lo > hi:
            where = f"excitation_mapping.bounds.{name}"
            raise ConfigError(f"{source}: {where}: [{lo}, {hi}] must have low <= high")
    pre = value(("preprocess",))
    if not pre["bandpass_low_hz"] < pre["bandpass_high_hz"]:
        raise ConfigError(
            f"{source}: preprocess.bandpass_low_hz: {pre['bandpass_low_hz']} must be below "
            f"preprocess.bandpass_high_hz ({pre['bandpass_high_hz']})"
        )
    nyquist = 0.5 / float(pre["resample_dt_s"])
    if not pre["envelope_cutoff_hz"] < nyquist:
        raise ConfigError(
            f"{source}: preprocess.envelope_cutoff_hz: {pre['envelope_cutoff_hz']} Hz must be below the "
            f"Nyquist frequency of the simulation grid, 0.5 / preprocess.resample_dt_s = {nyquist:g} Hz"
        )


#: The config key that allows a ``raw_root`` outside the working directory (documented in config/README.md).
EXTERNAL_ROOT_KEY = "allow_external_data_root"


def study_relative(path: str | os.PathLike[str], *, workdir: str | os.PathLike[str] | None = None) -> str:
    """``path`` as a rule names it: relative to ``workdir`` (the study folder) when it lies inside it.

    Snakemake compares a job's input files and parameters as text to decide re-runs, so an absolute path
    (the bundled reference data, the notebooks, the interpreter) would re-run jobs in a moved or re-cloned
    checkout whose results were copied (issue 17). Symbolic links are not followed (``.venv/bin/python`` must
    stay the venv's interpreter); a path outside ``workdir`` stays absolute.

    Args:
        path: a file or folder, absolute or relative to the current working directory.
        workdir: the study folder; default the current working directory (Snakemake's ``--directory``).

    >>> study_relative("/study/src/emgsim/data/reference/table4.csv", workdir="/study")
    'src/emgsim/data/reference/table4.csv'
    >>> study_relative("/elsewhere/table4.csv", workdir="/study")
    '/elsewhere/table4.csv'
    """
    base = os.path.abspath(os.getcwd() if workdir is None else os.fspath(workdir))
    full = os.path.abspath(os.fspath(path))
    if os.path.commonpath([base, full]) != base:
        return full
    return Path(os.path.relpath(full, base)).as_posix()


def data_root(config: Mapping[str, Any], *, workdir: Path | None = None, source: str = "config") -> Path:
    """The study's data root: ``raw_root`` resolved (``realpath``: ``..`` and symlinks followed).

    The trial paths of the participants sheet must lie inside it (checked by
    :func:`emgsim.emg.sheet.load_participants`). It must itself lie inside ``workdir`` (the project: the
    working directory Snakemake runs in) unless ``allow_external_data_root: true`` declares a data root
    elsewhere (e.g. a shared ``/data/emg`` mount); the filesystem root is never a data root.

    Args:
        config: the study config (``raw_root``, optional ``allow_external_data_root``).
        workdir: the project folder; default the current working directory.
        source: names the config in errors.

    Raises:
        ConfigError: naming ``raw_root``, its value and what it resolves to.
    """
    raw = config.get("raw_root")
    if not isinstance(raw, str) or not raw.strip():
        raise ConfigError(f"{source}: raw_root: expected a folder, got {raw!r}")
    project = (Path.cwd() if workdir is None else Path(workdir)).resolve()
    root = (project / raw).resolve()
    external = config.get(EXTERNAL_ROOT_KEY, False) is True
    if root == Path(root.anchor):
        raise ConfigError(
            f"{source}: raw_root: {raw!r} is the filesystem root; give the folder of the raw data"
        )
    if not external and not root.is_relative_to(project):
        raise ConfigError(
            f"{source}: raw_root: {raw!r} resolves to {root}, outside the project {project}; keep the raw "
            f"data inside the project, or set {EXTERNAL_ROOT_KEY}: true for an external data root "
            "(config/README.md)"
        )
    if not root.is_dir():
        raise ConfigError(f"{source}: raw_root: {raw!r} ({root}) is not a folder")
    return root
