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

from emgsim.errors import ConfigError, ModelError
from emgsim.resources import schema_path
from emgsim.yamlio import load_bundled, read_yaml

#: JSON Schema of the model file (package data ``emgsim/schemas/model.schema.yaml``).
SCHEMA_PATH = schema_path("model")


class ModelConfigError(ModelError, ConfigError):
    """Invalid ``model.yaml``: the message names the file and the offending key."""


@lru_cache(maxsize=2)
def _validator(path: Path) -> jsonschema.Draft202012Validator:
    return jsonschema.Draft202012Validator(load_bundled(path.read_text(encoding="utf-8")))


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
    config = read_yaml(path, what="model file", error=ModelConfigError)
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
            ``base``/``radius`` frame without its offset, a path does not cross the elbow, a tendon slack
            length is longer than the musculotendon path over the whole joint range
            (:func:`check_tendon_slack`), or the surrogate fit range does not contain the joint range.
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
    check_tendon_slack(config, source=source)
    fit_lo, fit_hi = (float(v) for v in config["surrogate"]["fit_range_deg"])
    if not (fit_lo <= lo_deg and fit_hi >= hi_deg):
        raise ModelConfigError(
            f"{source}: key 'surrogate.fit_range_deg': [{fit_lo}, {fit_hi}] must contain the joint range "
            f"[{lo_deg}, {hi_deg}]"
        )


def _rotation(axis: np.ndarray, angle_rad: np.ndarray) -> np.ndarray:
    """Rotation matrices about the unit ``axis`` by each angle (Rodrigues), shape ``(n, 3, 3)``."""
    x, y, z = axis
    k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    s, c = np.sin(angle_rad)[:, None, None], np.cos(angle_rad)[:, None, None]
    return np.eye(3) + s * k + (1.0 - c) * (k @ k)


def path_lengths_m(config: Mapping[str, Any], angle_deg: np.ndarray) -> dict[str, np.ndarray]:
    """Musculotendon path length of every muscle at each elbow angle, with numpy only.

    The same geometry as :func:`emgsim.biomech.model.musculotendon_length_m` (which uses Pinocchio): the
    humerus is fixed; a forearm point ``p`` sits at ``elbow.location_in_humerus_m + R(axis, q) p``, with
    ``base`` points carried into the humerus frame by ``humerus.shoulder_in_base_m`` and ``radius`` points
    into the forearm frame by ``forearm.radius_in_ulna_m``; the length is the sum of the straight segments.

    Args:
        config: a schema-valid ``model.yaml`` mapping whose path frames have their offsets.
        angle_deg: elbow angles (deg), 1-D.
    """
    elbow = config["elbow"]
    axis = np.asarray(elbow["axis"], dtype=float)
    axis = axis / np.linalg.norm(axis)
    rot = _rotation(axis, np.deg2rad(np.asarray(angle_deg, dtype=float)))
    joint = np.asarray(elbow["location_in_humerus_m"], dtype=float)
    shoulder = np.asarray(config["humerus"].get("shoulder_in_base_m", [0.0, 0.0, 0.0]), dtype=float)
    radius = np.asarray(config["forearm"].get("radius_in_ulna_m", [0.0, 0.0, 0.0]), dtype=float)
    lengths: dict[str, np.ndarray] = {}
    for name, m in config["muscles"].items():
        points = []
        for point in m["path"]:
            loc = np.asarray(point["location_m"], dtype=float)
            if point["frame"] == "base":
                points.append(np.broadcast_to(loc - shoulder, (rot.shape[0], 3)))
            elif point["frame"] == "humerus":
                points.append(np.broadcast_to(loc, (rot.shape[0], 3)))
            else:
                local = loc + radius if point["frame"] == "radius" else loc
                points.append(joint + rot @ local)
        xyz = np.stack(points, axis=1)  # (n_angles, n_points, 3)
        lengths[name] = np.linalg.norm(np.diff(xyz, axis=1), axis=2).sum(axis=1)
    return lengths


def check_tendon_slack(config: Mapping[str, Any], *, source: str = "<dict>", n_angles: int = 131) -> None:
    """Refuse a tendon slack length at least as long as the musculotendon path over the whole joint range.

    Such a tendon is slack at every reachable angle, so the muscle can never pull (its fibre length would be
    zero or negative): every simulation would run, silently, without that muscle. A shorter tendon than that
    is a modelling choice and is accepted.

    Raises:
        ModelConfigError: naming the file, ``muscles.<name>.tendon_slack_length_m``, its value and the
            longest path length (with its angle).
    """
    lo_deg, hi_deg = (float(v) for v in config["elbow"]["range_deg"])
    angles = np.linspace(lo_deg, hi_deg, n_angles)
    for name, length in path_lengths_m(config, angles).items():
        slack = float(config["muscles"][name]["tendon_slack_length_m"])
        k = int(np.argmax(length))
        if slack >= length[k]:
            raise ModelConfigError(
                f"{source}: key 'muscles.{name}.tendon_slack_length_m': {slack:g} m is not shorter than the "
                f"musculotendon path at any angle of the joint range [{lo_deg:g}, {hi_deg:g}] deg (longest "
                f"{length[k]:.4f} m at {angles[k]:.0f} deg): the tendon would always be slack and the muscle "
                "could never produce force"
            )
