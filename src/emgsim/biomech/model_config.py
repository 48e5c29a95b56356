"""``model.yaml`` read and validated without building the model: the checks the workflow runs at parse time.

Kept free of CasADi and Pinocchio (imports only numpy, yaml and jsonschema), so that Snakemake can validate
the model file when it starts, with a one-line error naming the file and the key, instead of every
simulation job failing with the same error later. :func:`emgsim.biomech.model.load_model` runs the same
checks.
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import lru_cache
from pathlib import Path
from typing import Any

import jsonschema
import numpy as np
import yaml

from emgsim.errors import ConfigError, ModelError
from emgsim.resources import schema_path

#: JSON Schema of the model file (package data ``emgsim/schemas/model.schema.yaml``).
SCHEMA_PATH = schema_path("model")


class ModelConfigError(ModelError, ConfigError):
    """Invalid ``model.yaml``: the message names the file and the offending key."""


@lru_cache(maxsize=2)
def _validator(path: Path) -> jsonschema.Draft202012Validator:
    return jsonschema.Draft202012Validator(yaml.safe_load(path.read_text(encoding="utf-8")))


def read_model_config(path: Path | str) -> dict[str, Any]:
    """Read ``model.yaml`` and check it against the schema and :func:`check_model_config`.

    Args:
        path: the model YAML file (a relative path is resolved against the working directory).

    Returns:
        The parsed, valid configuration mapping.

    Raises:
        ModelConfigError: the file is missing, is not YAML, violates the schema (the message names the file
            and the key path), or is inconsistent (ranges, axis, path frames).
    """
    path = Path(path)
    if not path.is_file():
        raise ModelConfigError(f"{path}: model file not found")
    try:
        config = yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        raise ModelConfigError(f"{path}: not valid YAML ({exc})") from None
    errors = sorted(_validator(SCHEMA_PATH).iter_errors(config), key=lambda e: list(e.absolute_path))
    if errors:
        err = errors[0]
        key = ".".join(str(p) for p in err.absolute_path) or "<top level>"
        raise ModelConfigError(f"{path}: key '{key}': {err.message}")
    check_model_config(config, source=str(path))
    return config


def check_model_config(config: Mapping[str, Any], *, source: str = "<dict>") -> None:
    """The consistency checks the schema cannot express, on an already schema-valid mapping.

    Raises:
        ModelConfigError: the joint range is not increasing, the axis is zero, a path point uses the
            ``base``/``radius`` frame without its offset, a path does not cross the elbow, or the surrogate
            fit range does not contain the joint range.
    """
    elbow = config["elbow"]
    lo_deg, hi_deg = (float(v) for v in elbow["range_deg"])
    if not lo_deg < hi_deg:
        raise ModelConfigError(f"{source}: key 'elbow.range_deg': lower {lo_deg} must be < upper {hi_deg}")
    if float(np.linalg.norm(np.asarray(elbow["axis"], dtype=float))) < 1e-12:
        raise ModelConfigError(f"{source}: key 'elbow.axis': must be a non-zero vector")
    offsets = {"base": ("humerus", "shoulder_in_base_m"), "radius": ("forearm", "radius_in_ulna_m")}
    for name, m in config["muscles"].items():
        frames = set()
        for i, point in enumerate(m["path"]):
            frame = point["frame"]
            if frame in offsets:
                body, key = offsets[frame]
                if key not in config[body]:
                    raise ModelConfigError(
                        f"{source}: key 'muscles.{name}.path.{i}.frame': '{frame}' needs {body}.{key}"
                    )
                frame = body
            frames.add(frame)
        if frames != {"humerus", "forearm"}:
            raise ModelConfigError(
                f"{source}: key 'muscles.{name}.path': the path must have points on both the humerus and the "
                f"forearm to cross the elbow (got frames {sorted(frames)})"
            )
    fit_lo, fit_hi = (float(v) for v in config["surrogate"]["fit_range_deg"])
    if not (fit_lo <= lo_deg and fit_hi >= hi_deg):
        raise ModelConfigError(
            f"{source}: key 'surrogate.fit_range_deg': [{fit_lo}, {fit_hi}] must contain the joint range "
            f"[{lo_deg}, {hi_deg}]"
        )
