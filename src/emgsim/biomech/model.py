"""Elbow musculoskeletal model: configuration, Pinocchio skeleton and muscle-path geometry (paper §2.3).

The model is defined by a model file, the study's ``config/model.yaml`` (schema: the bundled ``model`` schema,
``src/emgsim/schemas/model.schema.yaml``); callers pass its path, there is no default. Pinocchio is
the source of truth for the skeleton: path-point positions come from its forward kinematics, moment arms
from its frame Jacobians, and the elbow equation-of-motion terms (inertia about the axis, gravity torque)
from its CRBA/RNEA. For use inside CasADi, musculotendon lengths are fitted by Chebyshev polynomials in the
elbow angle (:func:`surrogate_errors` reports their accuracy).

Conventions: elbow angle ``q`` in radians internally, flexion positive, 0 = full extension (OpenSim Arm26
``r_elbow_flex``). The humerus frame is the ground frame (humerus fixed, hanging along -y).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

import casadi as ca
import numpy as np
import pinocchio as pin
from numpy.polynomial import chebyshev as cheb

# ModelConfigError and SCHEMA_PATH are re-exported: they were defined here before the parse-time checks moved
from emgsim.biomech.model_config import SCHEMA_PATH as SCHEMA_PATH
from emgsim.biomech.model_config import ModelConfigError as ModelConfigError
from emgsim.biomech.model_config import check_model_config, read_model_config


@dataclass(frozen=True)
class PathPoint:
    """A muscle path point fixed in a segment frame.

    Attributes:
        frame: ``"humerus"`` (fixed to ground) or ``"forearm"`` (moves with the elbow).
        location_m: position in that frame (m).
    """

    frame: str
    location_m: tuple[float, float, float]
    #: The frame the model file gives the point in (``base``, ``humerus``, ``forearm`` or ``radius``), before
    #: it is carried into ``frame``; segment scaling (:func:`with_segment_scaling`) scales by that body.
    body: str = ""


@dataclass(frozen=True)
class MuscleParameters:
    """Hill-type (DeGrooteFregly2016Muscle) parameters of one muscle; lengths in m, forces in N."""

    name: str
    max_isometric_force_n: float
    optimal_fiber_length_m: float
    tendon_slack_length_m: float
    pennation_at_optimal_rad: float
    max_contraction_velocity_lopt_per_s: float
    tendon_strain_at_one_norm_force: float
    passive_fiber_strain_at_one_norm_force: float
    active_force_width_scale: float
    fiber_damping: float
    activation_time_constant_s: float
    deactivation_time_constant_s: float
    activation_smoothing: float
    path: tuple[PathPoint, ...]
    #: Lower bound of the excitation that drives the muscle (``muscle_defaults.min_excitation``): the engine
    #: drives it with ``max(excitation, min_excitation)``, absent muscles included (OpenSim ``min_control``).
    min_excitation: float = 0.0


@dataclass(frozen=True)
class Body:
    """Rigid body: mass (kg), centre of mass (m, body frame), principal inertia about the COM (kg m^2)."""

    mass_kg: float
    com_m: tuple[float, float, float]
    inertia_kgm2: tuple[float, float, float]


@dataclass(frozen=True)
class HandLoad:
    """A load held in the hand: a point mass on the forearm's long axis (the forearm frame's -y axis).

    Attributes:
        mass_kg: mass of the load (kg).
        distance_m: distance of the load from the elbow joint centre along the forearm (m).
    """

    mass_kg: float
    distance_m: float


@dataclass(frozen=True)
class SegmentScaling:
    """A participant's segment scaling (:func:`with_segment_scaling`), as OpenSim's ScaleTool applies it.

    Attributes:
        humerus_scale: uniform geometric scale factor of the humerus (its path points, centre of mass and
            the elbow joint centre in the humerus frame).
        forearm_scale: uniform geometric scale factor of the forearm + hand body.
        forearm_mass_kg: the forearm + hand mass given for the participant (kg); ``None``: the model's mass
            scaled with the forearm's volume.
        reference_angle_deg: elbow angle at which optimal fibre and tendon slack lengths keep their share of
            the musculotendon length (the model's ``scaling.reference_angle_deg``).
    """

    humerus_scale: float
    forearm_scale: float
    forearm_mass_kg: float | None
    reference_angle_deg: float


@dataclass(frozen=True)
class PassiveJoint:
    """Passive elbow moment: exponential range-limit torques plus viscous damping (see model.yaml)."""

    limit_stiffness_nm: float
    limit_width_deg: float
    damping_nm_s_per_rad: float


@dataclass(frozen=True)
class Surrogate:
    """Chebyshev fit of a musculotendon length on ``[lo_rad, hi_rad]`` (``x = (2q - lo - hi)/(hi - lo)``)."""

    lo_rad: float
    hi_rad: float
    coefficients: tuple[float, ...]


@dataclass(frozen=True)
class ElbowModel:
    """The elbow model as loaded from ``model.yaml`` (immutable).

    Attributes:
        muscles: ordered muscle names (the order of ``model.yaml``; ``emgsim.MUSCLES`` for the default file).
        parameters: per-muscle parameters.
        humerus, forearm: inertial parameters.
        elbow_name: OpenSim coordinate name.
        elbow_location_m: elbow joint centre in the humerus frame.
        elbow_axis: unit rotation axis in the humerus frame.
        range_deg: joint range (lower, upper) in degrees.
        passive: passive joint parameters.
        gravity_m_s2: gravity in ground.
        surrogates: per-muscle Chebyshev fits of the musculotendon length.
        simulation: the ``simulation`` block of ``model.yaml`` (options; see ``emgsim.biomech.simulate``).
        source: the file the model was loaded from.
        hand_load: the participant's hand-held load already merged into ``forearm``
            (:func:`with_hand_load`), or ``None``.
        scaling: the participant's segment scaling already applied (:func:`with_segment_scaling`), or
            ``None``.
        surrogate_fit: (fit range low deg, high deg, degree, number of fit angles) of ``surrogates``, so
            that a changed path geometry can be refitted the same way.
        scaling_reference_angle_deg: ``scaling.reference_angle_deg`` of the model file (default 0, the
            default pose of OpenSim Arm26).
    """

    muscles: tuple[str, ...]
    parameters: Mapping[str, MuscleParameters]
    humerus: Body
    forearm: Body
    elbow_name: str
    elbow_location_m: tuple[float, float, float]
    elbow_axis: tuple[float, float, float]
    range_deg: tuple[float, float]
    passive: PassiveJoint
    gravity_m_s2: tuple[float, float, float]
    surrogates: Mapping[str, Surrogate] = field(repr=False)
    simulation: Mapping[str, Any] = field(repr=False)
    source: str = ""
    hand_load: HandLoad | None = None
    scaling: SegmentScaling | None = None
    surrogate_fit: tuple[float, float, int, int] = (-30.0, 155.0, 24, 381)
    scaling_reference_angle_deg: float = 0.0

    def pinocchio_model(self) -> pin.Model:
        """Build the Pinocchio model (see :func:`build_pinocchio_model`)."""
        return build_pinocchio_model(self)


def _vec3(values: Any) -> tuple[float, float, float]:
    return (float(values[0]), float(values[1]), float(values[2]))


def load_model(path: Path | str) -> ElbowModel:
    """Load and validate ``model.yaml``.

    Args:
        path: the model YAML file (the study's is ``config/model.yaml``; a relative path is resolved against
            the working directory).

    Returns:
        The :class:`ElbowModel`, with musculotendon-length surrogates fitted.

    Raises:
        ModelConfigError: the file is missing, is not YAML, or violates the schema (the message names the
            file and the key path), or the joint range / surrogate range is inconsistent.
    """
    config = read_model_config(path)
    return model_from_config(config, source=str(path))


def model_from_config(config: Mapping[str, Any], *, source: str = "<dict>") -> ElbowModel:
    """Build an :class:`ElbowModel` from an already schema-valid configuration mapping.

    Args:
        config: the parsed ``model.yaml`` content.
        source: description of where it came from (for error messages).

    Returns:
        The model.

    Raises:
        ModelConfigError: inconsistent ranges or a zero axis.
    """
    check_model_config(config, source=source)
    elbow = config["elbow"]
    lo_deg, hi_deg = (float(v) for v in elbow["range_deg"])
    axis = np.asarray(elbow["axis"], dtype=float)
    axis = axis / float(np.linalg.norm(axis))
    shoulder = np.asarray(config["humerus"].get("shoulder_in_base_m", [0.0, 0.0, 0.0]), dtype=float)
    radius = np.asarray(config["forearm"].get("radius_in_ulna_m", [0.0, 0.0, 0.0]), dtype=float)
    defaults = config["muscle_defaults"]
    parameters: dict[str, MuscleParameters] = {}
    for name, m in config["muscles"].items():
        points = []
        for point in m["path"]:
            loc = np.asarray(point["location_m"], dtype=float)
            frame = body = point["frame"]
            if frame == "base":
                loc, frame = loc - shoulder, "humerus"
            elif frame == "radius":
                loc, frame = loc + radius, "forearm"
            points.append(PathPoint(frame=frame, location_m=_vec3(loc), body=body))
        parameters[name] = MuscleParameters(
            name=name,
            max_isometric_force_n=float(m["max_isometric_force_n"]),
            optimal_fiber_length_m=float(m["optimal_fiber_length_m"]),
            tendon_slack_length_m=float(m["tendon_slack_length_m"]),
            pennation_at_optimal_rad=float(m["pennation_at_optimal_rad"]),
            max_contraction_velocity_lopt_per_s=float(defaults["max_contraction_velocity_lopt_per_s"]),
            tendon_strain_at_one_norm_force=float(defaults["tendon_strain_at_one_norm_force"]),
            passive_fiber_strain_at_one_norm_force=float(defaults["passive_fiber_strain_at_one_norm_force"]),
            active_force_width_scale=float(defaults["active_force_width_scale"]),
            fiber_damping=float(defaults["fiber_damping"]),
            activation_time_constant_s=float(defaults["activation_time_constant_s"]),
            deactivation_time_constant_s=float(defaults["deactivation_time_constant_s"]),
            activation_smoothing=float(defaults["activation_smoothing"]),
            path=tuple(points),
            min_excitation=float(defaults["min_excitation"]),
        )
    sur = config["surrogate"]
    fit_lo, fit_hi = (float(v) for v in sur["fit_range_deg"])
    passive = elbow["passive"]
    model = ElbowModel(
        muscles=tuple(config["muscles"].keys()),
        parameters=MappingProxyType(parameters),
        humerus=Body(
            float(config["humerus"]["mass_kg"]),
            _vec3(config["humerus"]["com_m"]),
            _vec3(config["humerus"]["inertia_kgm2"]),
        ),
        forearm=Body(
            float(config["forearm"]["mass_kg"]),
            _vec3(config["forearm"]["com_m"]),
            _vec3(config["forearm"]["inertia_kgm2"]),
        ),
        elbow_name=str(elbow["name"]),
        elbow_location_m=_vec3(elbow["location_in_humerus_m"]),
        elbow_axis=_vec3(axis),
        range_deg=(lo_deg, hi_deg),
        passive=PassiveJoint(
            limit_stiffness_nm=float(passive["limit_stiffness_nm"]),
            limit_width_deg=float(passive["limit_width_deg"]),
            damping_nm_s_per_rad=float(passive["damping_nm_s_per_rad"]),
        ),
        gravity_m_s2=_vec3(config["gravity_m_s2"]),
        surrogates={},
        simulation=MappingProxyType(dict(config["simulation"])),
        source=source,
        surrogate_fit=(fit_lo, fit_hi, int(sur["degree"]), int(sur["n_fit_points"])),
        scaling_reference_angle_deg=float(config.get("scaling", {}).get("reference_angle_deg", 0.0)),
    )
    return _with_fitted_surrogates(model)


def _with_fitted_surrogates(model: ElbowModel) -> ElbowModel:
    """``model`` with its length surrogates fitted on its own geometry, as ``model.surrogate_fit`` says."""
    lo, hi, degree, n_points = model.surrogate_fit
    surrogates = fit_length_surrogates(model, fit_range_deg=(lo, hi), degree=degree, n_points=n_points)
    object.__setattr__(model, "surrogates", MappingProxyType(surrogates))
    return model


# --------------------------------------------------------------------------------------------------------
# Pinocchio skeleton
# --------------------------------------------------------------------------------------------------------
def build_pinocchio_model(model: ElbowModel) -> pin.Model:
    """Pinocchio model: the humerus is the universe (fixed), the forearm hangs on one revolute elbow joint.

    The joint is ``JointModelRevoluteUnaligned`` about ``model.elbow_axis`` placed at
    ``model.elbow_location_m`` with identity orientation, so at q = 0 the forearm frame is the humerus frame
    translated to the elbow (as in OpenSim Arm26). Every forearm path point is added as an operational frame
    named ``"{muscle}_{index}"``.

    Args:
        model: the elbow model.

    Returns:
        A ``pinocchio.Model`` with ``nq = nv = 1`` and gravity ``model.gravity_m_s2``.
    """
    pm = pin.Model()
    pm.name = "emgsim_elbow"
    placement = pin.SE3(np.eye(3), np.asarray(model.elbow_location_m))
    joint = pin.JointModelRevoluteUnaligned(np.asarray(model.elbow_axis))
    jid = pm.addJoint(0, joint, placement, model.elbow_name)
    fa = model.forearm
    inertia = pin.Inertia(fa.mass_kg, np.asarray(fa.com_m), np.diag(fa.inertia_kgm2))
    pm.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
    pm.addBodyFrame("forearm", jid, pin.SE3.Identity(), 0)
    pm.lowerPositionLimit[:] = np.deg2rad(model.range_deg[0])
    pm.upperPositionLimit[:] = np.deg2rad(model.range_deg[1])
    for name in model.muscles:
        for i, p in enumerate(model.parameters[name].path):
            if p.frame == "forearm":
                frame = pin.Frame(
                    f"{name}_{i}",
                    jid,
                    0,
                    pin.SE3(np.eye(3), np.asarray(p.location_m)),
                    pin.FrameType.OP_FRAME,
                )
                pm.addFrame(frame)
    pm.gravity = pin.Motion(np.asarray(model.gravity_m_s2), np.zeros(3))
    return pm


def _as_angles_rad(angle_deg: np.ndarray | float) -> np.ndarray:
    q = np.atleast_1d(np.asarray(angle_deg, dtype=float))
    if q.ndim != 1:
        raise ValueError(f"angle_deg must be a scalar or 1-D array, got shape {q.shape}")
    if not np.all(np.isfinite(q)):
        raise ValueError("angle_deg contains non-finite values")
    return np.deg2rad(q)


def _path_points(model: ElbowModel, pm: pin.Model) -> dict[str, list[np.ndarray | int]]:
    """Per muscle, its path points in order: the location (humerus frame = world) of a point on the
    humerus, else the id of the point's Pinocchio frame (:func:`build_pinocchio_model` names it)."""
    return {
        name: [
            np.asarray(p.location_m) if p.frame == "humerus" else pm.getFrameId(f"{name}_{i}")
            for i, p in enumerate(model.parameters[name].path)
        ]
        for name in model.muscles
    }


def _path_geometry(
    model: ElbowModel, pm: pin.Model, q_rad: float
) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """World positions and d(position)/dq of every path point at one angle (Pinocchio FK + Jacobians)."""
    data = pm.createData()
    q = np.array([q_rad])
    pin.forwardKinematics(pm, data, q)
    pin.computeJointJacobians(pm, data, q)
    pin.updateFramePlacements(pm, data)
    positions: dict[str, np.ndarray] = {}
    derivatives: dict[str, np.ndarray] = {}
    for name, points in _path_points(model, pm).items():
        pos, der = [], []
        for point in points:
            if isinstance(point, np.ndarray):  # on the humerus: fixed
                pos.append(point)
                der.append(np.zeros(3))
            else:
                pos.append(data.oMf[point].translation.copy())
                jac = pin.getFrameJacobian(pm, data, point, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
                der.append(np.asarray(jac).reshape(6, -1)[:3, 0].copy())
        positions[name] = np.array(pos)
        derivatives[name] = np.array(der)
    return positions, derivatives


def path_points_m(model: ElbowModel, angle_deg: float) -> dict[str, np.ndarray]:
    """Path-point positions in the humerus (= ground) frame at one elbow angle.

    Args:
        model: the elbow model.
        angle_deg: elbow flexion angle (deg).

    Returns:
        Per muscle an ``(n_points, 3)`` array (m).
    """
    pm = build_pinocchio_model(model)
    return _path_geometry(model, pm, float(_as_angles_rad(angle_deg)[0]))[0]


def _path_lengths(model: ElbowModel, q_rad: np.ndarray) -> dict[str, np.ndarray]:
    """Per muscle, the path length at each angle: the lengths of :func:`_length_and_derivative`, bit for bit
    (the same positions, differences and sums), without the Jacobians, with one Pinocchio data object and
    the frame ids looked up once (0.16 -> 0.06 CPU-s for the 381 fit angles of a model load)."""
    pm = build_pinocchio_model(model)
    data = pm.createData()
    points = _path_points(model, pm)
    lengths = {m: np.empty(q_rad.size) for m in model.muscles}
    for k, q in enumerate(q_rad):
        pin.forwardKinematics(pm, data, np.array([float(q)]))
        pin.updateFramePlacements(pm, data)
        for m in model.muscles:
            positions = np.array(
                [p if isinstance(p, np.ndarray) else data.oMf[p].translation.copy() for p in points[m]]
            )
            lengths[m][k] = np.linalg.norm(np.diff(positions, axis=0), axis=1).sum()
    return lengths


def _length_and_derivative(model: ElbowModel, q_rad: np.ndarray) -> tuple[dict, dict]:
    pm = build_pinocchio_model(model)
    lengths = {m: np.empty(q_rad.size) for m in model.muscles}
    dl_dq = {m: np.empty(q_rad.size) for m in model.muscles}
    for k, q in enumerate(q_rad):
        positions, derivatives = _path_geometry(model, pm, float(q))
        for m in model.muscles:
            seg = np.diff(positions[m], axis=0)
            seg_len = np.linalg.norm(seg, axis=1)
            unit = seg / seg_len[:, None]
            dseg = np.diff(derivatives[m], axis=0)
            lengths[m][k] = seg_len.sum()
            dl_dq[m][k] = float(np.sum(unit * dseg))
    return lengths, dl_dq


def musculotendon_length_m(model: ElbowModel, angle_deg: np.ndarray) -> dict[str, np.ndarray]:
    """Musculotendon (path) length of every muscle, exact from Pinocchio forward kinematics.

    Args:
        model: the elbow model.
        angle_deg: elbow flexion angles (deg), scalar or 1-D.

    Returns:
        Per muscle, path length (m) at each angle.
    """
    return _path_lengths(model, _as_angles_rad(angle_deg))


def moment_arm_m(model: ElbowModel, angle_deg: np.ndarray) -> dict[str, np.ndarray]:
    """Elbow-flexion moment arm ``r = -dL/dq`` of every muscle (positive = flexor), from Pinocchio Jacobians.

    Args:
        model: the elbow model.
        angle_deg: elbow flexion angles (deg), scalar or 1-D.

    Returns:
        Per muscle, moment arm (m) at each angle.
    """
    dl = _length_and_derivative(model, _as_angles_rad(angle_deg))[1]
    return {m: -v for m, v in dl.items()}


# --------------------------------------------------------------------------------------------------------
# Surrogates
# --------------------------------------------------------------------------------------------------------
def fit_length_surrogates(
    model: ElbowModel, *, fit_range_deg: tuple[float, float], degree: int, n_points: int
) -> dict[str, Surrogate]:
    """Least-squares Chebyshev fits of every musculotendon length on a uniform angle grid (deterministic).

    Args:
        model: the elbow model (its surrogates are not used).
        fit_range_deg: fit interval (deg).
        degree: polynomial degree.
        n_points: number of uniformly spaced fit angles.

    Returns:
        Per muscle the fitted :class:`Surrogate`.
    """
    lo, hi = np.deg2rad(fit_range_deg[0]), np.deg2rad(fit_range_deg[1])
    q = np.linspace(lo, hi, n_points)
    lengths = _path_lengths(model, q)
    x = (2.0 * q - lo - hi) / (hi - lo)
    out = {}
    for muscle in model.muscles:
        coef = cheb.chebfit(x, lengths[muscle], degree)
        out[muscle] = Surrogate(
            lo_rad=float(lo), hi_rad=float(hi), coefficients=tuple(float(c) for c in coef)
        )
    return out


def surrogate_length_m(model: ElbowModel, muscle: str, angle_rad: np.ndarray) -> np.ndarray:
    """Musculotendon length from the Chebyshev surrogate (numpy).

    Args:
        model: the elbow model.
        muscle: muscle name.
        angle_rad: elbow angles (rad).

    Returns:
        Length (m).
    """
    s = model.surrogates[muscle]
    x = (2.0 * np.asarray(angle_rad, dtype=float) - s.lo_rad - s.hi_rad) / (s.hi_rad - s.lo_rad)
    return cheb.chebval(x, np.asarray(s.coefficients))


def surrogate_moment_arm_m(model: ElbowModel, muscle: str, angle_rad: np.ndarray) -> np.ndarray:
    """Moment arm ``-dL/dq`` of the Chebyshev surrogate (numpy).

    Args:
        model: the elbow model.
        muscle: muscle name.
        angle_rad: elbow angles (rad).

    Returns:
        Moment arm (m).
    """
    s = model.surrogates[muscle]
    x = (2.0 * np.asarray(angle_rad, dtype=float) - s.lo_rad - s.hi_rad) / (s.hi_rad - s.lo_rad)
    d = cheb.chebder(np.asarray(s.coefficients))
    return -cheb.chebval(x, d) * 2.0 / (s.hi_rad - s.lo_rad)


def surrogate_errors(model: ElbowModel, *, n_points: int = 261) -> dict[str, dict[str, float]]:
    """Maximum surrogate error over the joint range, against exact Pinocchio geometry.

    Args:
        model: the elbow model.
        n_points: number of check angles over ``model.range_deg`` (not the fit grid).

    Returns:
        Per muscle: ``length_mm`` (max |error|, mm), ``moment_arm_mm`` (max |error|, mm) and
        ``moment_arm_pct`` (max |error| as % of the muscle's peak |moment arm|).
    """
    angle_deg = np.linspace(model.range_deg[0], model.range_deg[1], n_points)
    q = np.deg2rad(angle_deg)
    lengths, dl = _length_and_derivative(model, q)
    out = {}
    for m in model.muscles:
        el = np.abs(surrogate_length_m(model, m, q) - lengths[m]).max()
        er = np.abs(surrogate_moment_arm_m(model, m, q) + dl[m]).max()
        out[m] = {
            "length_mm": float(el * 1e3),
            "moment_arm_mm": float(er * 1e3),
            "moment_arm_pct": float(100.0 * er / np.abs(dl[m]).max()),
        }
    return out


# --------------------------------------------------------------------------------------------------------
# Equation-of-motion terms from Pinocchio
# --------------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ElbowDynamicsTerms:
    """Single-revolute-joint equation of motion ``I qdd = tau - (g0 + gc cos q + gs sin q)``.

    For one revolute joint about an axis fixed in ground the joint-space inertia is constant and there are
    no velocity-product terms; the generalised gravity is exactly ``g0 + gc cos q + gs sin q``.
    """

    inertia_kgm2: float
    gravity_const_nm: float
    gravity_cos_nm: float
    gravity_sin_nm: float


def dynamics_terms(model: ElbowModel) -> ElbowDynamicsTerms:
    """Equation-of-motion terms taken from Pinocchio (CRBA for inertia, RNEA at rest for gravity).

    Args:
        model: the elbow model.

    Returns:
        The :class:`ElbowDynamicsTerms`; tests check them against ``pin.aba`` at random states.
    """
    pm = build_pinocchio_model(model)
    data = pm.createData()
    inertia = float(pin.crba(pm, data, np.zeros(1))[0, 0])
    zero = np.zeros(1)
    g = [float(pin.rnea(pm, data, np.array([q]), zero, zero)[0]) for q in (0.0, np.pi / 2, np.pi)]
    g0 = 0.5 * (g[0] + g[2])
    gc = 0.5 * (g[0] - g[2])
    gs = g[1] - g0
    return ElbowDynamicsTerms(inertia, g0, gc, gs)


def passive_moment_nm(model: ElbowModel, *, angle_rad: Any, velocity_rad_s: Any) -> Any:
    """Passive elbow moment (N m): ``k exp((lo - q)/w) - k exp((q - hi)/w) - c qdot``.

    Works on numpy arrays and CasADi expressions.

    Args:
        model: the elbow model.
        angle_rad: elbow angle (rad).
        velocity_rad_s: elbow angular velocity (rad/s).

    Returns:
        Passive moment (N m, flexion positive).
    """
    p = model.passive
    lo, hi = np.deg2rad(model.range_deg[0]), np.deg2rad(model.range_deg[1])
    w = np.deg2rad(p.limit_width_deg)
    k = p.limit_stiffness_nm
    if isinstance(angle_rad, ca.SX | ca.MX | ca.DM):
        return (
            k * ca.exp((lo - angle_rad) / w)
            - k * ca.exp((angle_rad - hi) / w)
            - p.damping_nm_s_per_rad * velocity_rad_s
        )
    q = np.asarray(angle_rad, dtype=float)
    return (
        k * np.exp((lo - q) / w)
        - k * np.exp((q - hi) / w)
        - p.damping_nm_s_per_rad * np.asarray(velocity_rad_s, dtype=float)
    )


def combined_body(body: Body, *, mass_kg: float, location_m: tuple[float, float, float]) -> Body:
    """``body`` with a point mass added at ``location_m`` (body frame): the composite rigid body.

    Mass adds; the centre of mass is the mass-weighted mean; the inertia about the new centre of mass is each
    part's inertia carried there by the parallel-axis theorem (a point mass has none of its own). The body's
    inertia must be principal in the body frame and the offset between the two centres must lie along a body
    axis (true for a load on the forearm's long axis, which passes through the forearm's COM in Arm26), so the
    result stays diagonal; otherwise a ``ValueError``.

    Args:
        body: the rigid body.
        mass_kg: the point mass (kg, >= 0).
        location_m: where it sits, in the body frame (m).

    Returns:
        The composite body.
    """
    if not (np.isfinite(mass_kg) and mass_kg >= 0.0):
        raise ValueError(f"combined_body: mass_kg must be finite and >= 0, got {mass_kg}")
    if mass_kg == 0.0:
        return body
    m1, c1 = body.mass_kg, np.asarray(body.com_m, dtype=float)
    m2, c2 = float(mass_kg), np.asarray(location_m, dtype=float)
    total = m1 + m2
    com = (m1 * c1 + m2 * c2) / total
    inertia = np.diag(body.inertia_kgm2).astype(float)
    for mass, point in ((m1, c1), (m2, c2)):
        r = point - com
        inertia += mass * (float(r @ r) * np.eye(3) - np.outer(r, r))
    off_diagonal = inertia - np.diag(np.diag(inertia))
    if np.max(np.abs(off_diagonal)) > 1e-12 * max(1.0, float(np.max(np.abs(inertia)))):
        raise ValueError(
            "combined_body: the load is not on a principal axis through the body's centre of mass, so the "
            "composite inertia is not diagonal in the body frame"
        )
    diag = np.diag(inertia)
    return Body(
        total, (float(com[0]), float(com[1]), float(com[2])), (float(diag[0]), float(diag[1]), float(diag[2]))
    )


def with_hand_load(model: ElbowModel, *, mass_kg: float, distance_m: float) -> ElbowModel:
    """A copy of the model whose forearm holds a load (e.g. a dumbbell) ``distance_m`` from the elbow.

    The load is a point mass on the forearm's long axis (Arm26 forearm frame, -y from the elbow joint
    centre, which is the forearm frame's origin), merged into the forearm body (:func:`combined_body`), so
    every consumer of the model (Pinocchio dynamics, inverse dynamics, the OpenSim export) sees it. The load
    is recorded in ``model.hand_load``. A second load on a loaded model is refused (apply one combined load).

    Args:
        model: the elbow model (without a hand load).
        mass_kg: load mass (kg, >= 0); 0 returns ``model`` unchanged.
        distance_m: distance from the elbow along the forearm (m, > 0).

    Returns:
        The loaded model.

    Raises:
        ValueError: a negative or non-finite mass, a non-positive distance, or a model already loaded.
    """
    import dataclasses

    if not (np.isfinite(distance_m) and distance_m > 0.0):
        raise ValueError(f"with_hand_load: distance_m must be finite and > 0, got {distance_m}")
    if model.hand_load is not None:
        raise ValueError(f"with_hand_load: the model already holds a hand load ({model.hand_load})")
    if mass_kg == 0.0:
        return model
    forearm = combined_body(model.forearm, mass_kg=mass_kg, location_m=(0.0, -float(distance_m), 0.0))
    return dataclasses.replace(model, forearm=forearm, hand_load=HandLoad(float(mass_kg), float(distance_m)))


def with_segment_scaling(
    model: ElbowModel,
    *,
    humerus_scale: float = 1.0,
    forearm_scale: float = 1.0,
    forearm_mass_kg: float | None = None,
) -> ElbowModel:
    """A copy of the model scaled to a participant's segments, as OpenSim's ScaleTool scales a model.

    Uniform geometric factors per body (OpenSim ``Scale`` with equal x, y, z factors and no mass
    preservation): every path point given on the humerus (or the forearm / radius) is multiplied by that
    body's factor, as are the elbow joint centre in the humerus frame and each body's centre of mass;
    points on the scapula (``base``) keep their place. A body's mass scales with its volume (factor cubed)
    and its inertia with mass times factor squared (OpenSim ``Model::scale`` without mass-distribution
    preservation); a given ``forearm_mass_kg`` then sets the forearm's mass, its inertia scaled by the same
    ratio (OpenSim ``Body::scaleMass``). Optimal fibre and tendon slack lengths are multiplied by the ratio
    of the new to the old musculotendon length at ``model.scaling_reference_angle_deg`` (OpenSim
    ``Muscle::postScale`` at the model's default pose), so that their share of it is kept; maximal isometric
    forces are not scaled (as ScaleTool). The length surrogates are refitted on the new geometry. The
    scaling is recorded in ``model.scaling`` (and named in the exported ``.osim``).

    Apply it before a hand load (:func:`with_overrides` does): the load's distance is measured on the
    participant, so it is not scaled.

    Args:
        model: the study model (not yet scaled, without a hand load).
        humerus_scale: humerus factor (> 0).
        forearm_scale: forearm + hand factor (> 0).
        forearm_mass_kg: the participant's forearm + hand mass (kg, > 0), or ``None``: the model's mass
            times ``forearm_scale`` cubed.

    Returns:
        The scaled model (``model`` itself when every factor is 1 and no mass is given).

    Raises:
        ValueError: a non-positive or non-finite factor or mass, or a model already scaled or loaded.
    """
    import dataclasses

    for name, value in (("humerus_scale", humerus_scale), ("forearm_scale", forearm_scale)):
        if not (np.isfinite(value) and value > 0.0):
            raise ValueError(f"with_segment_scaling: {name} must be finite and > 0, got {value}")
    if forearm_mass_kg is not None and not (np.isfinite(forearm_mass_kg) and forearm_mass_kg > 0.0):
        raise ValueError(
            f"with_segment_scaling: forearm_mass_kg must be finite and > 0, got {forearm_mass_kg}"
        )
    if model.scaling is not None or model.hand_load is not None:
        raise ValueError("with_segment_scaling: scale the study model, before any scaling or hand load")
    if humerus_scale == 1.0 and forearm_scale == 1.0 and forearm_mass_kg is None:
        return model
    # by the frame the model file gives a point in; the scapula (base) is not part of the elbow model
    factor = {"base": 1.0, "humerus": float(humerus_scale), "forearm": float(forearm_scale)}
    factor["radius"] = factor["forearm"]

    def scaled(v: tuple[float, float, float], f: float) -> tuple[float, float, float]:
        return _vec3(np.asarray(v) * f)

    def scaled_body(body: Body, f: float, mass_kg: float | None) -> Body:
        mass = body.mass_kg * f**3 if mass_kg is None else float(mass_kg)
        inertia = np.asarray(body.inertia_kgm2) * f**2 * (mass / body.mass_kg)
        return Body(float(mass), scaled(body.com_m, f), _vec3(inertia))

    parameters = {}
    for name, p in model.parameters.items():
        path = tuple(
            dataclasses.replace(pt, location_m=scaled(pt.location_m, factor[pt.body or pt.frame]))
            for pt in p.path
        )
        parameters[name] = dataclasses.replace(p, path=path)
    record = SegmentScaling(
        float(humerus_scale), float(forearm_scale), forearm_mass_kg, model.scaling_reference_angle_deg
    )
    out = dataclasses.replace(
        model,
        parameters=MappingProxyType(parameters),
        humerus=scaled_body(model.humerus, factor["humerus"], None),
        forearm=scaled_body(model.forearm, factor["forearm"], forearm_mass_kg),
        elbow_location_m=scaled(model.elbow_location_m, factor["humerus"]),
        surrogates={},
        scaling=record,
    )
    q_ref = np.deg2rad(np.array([model.scaling_reference_angle_deg]))
    before, after = _path_lengths(model, q_ref), _path_lengths(out, q_ref)
    lengths = {}
    for name, p in out.parameters.items():
        ratio = float(after[name][0] / before[name][0])
        lengths[name] = dataclasses.replace(
            p,
            optimal_fiber_length_m=p.optimal_fiber_length_m * ratio,
            tendon_slack_length_m=p.tendon_slack_length_m * ratio,
        )
    return _with_fitted_surrogates(dataclasses.replace(out, parameters=MappingProxyType(lengths)))


#: Keys of a participant's model overrides (participants sheet columns of the same names) -> meaning.
OVERRIDE_KEYS: Mapping[str, str] = MappingProxyType(
    {
        "hand_load_kg": "mass of a load held in the hand (kg)",
        "hand_load_distance_m": "distance of that load from the elbow along the forearm (m)",
        "humerus_scale": "uniform scale factor of the humerus (OpenSim ScaleTool)",
        "forearm_scale": "uniform scale factor of the forearm + hand (OpenSim ScaleTool)",
        "forearm_mass_kg": "the participant's forearm + hand mass (kg; default: scaled with the volume)",
    }
)


def with_overrides(model: ElbowModel, overrides: Mapping[str, Any] | None) -> ElbowModel:
    """The study model adapted to one participant: ``overrides`` as recorded by rule preprocess.

    Args:
        model: the study's elbow model (``model.yaml``).
        overrides: :data:`OVERRIDE_KEYS` -> value; ``None`` or empty = the study model. A load of 0 kg (or
            no ``hand_load_kg``) is no load.

    Returns:
        The participant's model: segment scaling first (:func:`with_segment_scaling`; absent factors 1),
        then the hand load (:func:`with_hand_load`).

    Raises:
        ValueError: an unknown key, a load without its distance, or a bad value.
    """
    overrides = dict(overrides or {})
    unknown = sorted(set(overrides) - set(OVERRIDE_KEYS))
    if unknown:
        raise ValueError(f"unknown model override(s) {unknown}; expected {sorted(OVERRIDE_KEYS)}")
    forearm_mass = overrides.get("forearm_mass_kg")
    model = with_segment_scaling(
        model,
        humerus_scale=float(overrides.get("humerus_scale", 1.0)),
        forearm_scale=float(overrides.get("forearm_scale", 1.0)),
        forearm_mass_kg=None if forearm_mass is None else float(forearm_mass),
    )
    mass = float(overrides.get("hand_load_kg") or 0.0)
    if mass == 0.0:
        return model
    distance = overrides.get("hand_load_distance_m")
    if distance is None:
        raise ValueError("a hand load needs hand_load_distance_m (distance from the elbow along the forearm)")
    return with_hand_load(model, mass_kg=mass, distance_m=float(distance))


def with_muscle_parameters(model: ElbowModel, **changes: float) -> ElbowModel:
    """A copy of the model with the same change applied to every muscle (e.g. ``fiber_damping=0.0``).

    Surrogates are kept (the path geometry does not change).

    Args:
        model: the elbow model.
        **changes: :class:`MuscleParameters` field values (not ``name`` or ``path``).

    Returns:
        The modified model.

    Raises:
        ValueError: an unknown or geometric field is named.
    """
    import dataclasses

    allowed = {f.name for f in dataclasses.fields(MuscleParameters)} - {"name", "path"}
    bad = sorted(set(changes) - allowed)
    if bad:
        raise ValueError(
            f"with_muscle_parameters: unknown or non-scalar field(s) {bad}; allowed {sorted(allowed)}"
        )
    params = {m: dataclasses.replace(p, **changes) for m, p in model.parameters.items()}
    return dataclasses.replace(model, parameters=MappingProxyType(params))


def moment_arm_comparison(model: ElbowModel, reference_csv: Path | str) -> Any:
    """Our moment arms versus a published reference table (``elbow_moment_arms_cm.csv`` format).

    Args:
        model: the elbow model.
        reference_csv: CSV with ``angle_deg`` and ``{muscle}_cm`` columns (``#`` comment lines allowed).

    Returns:
        ``pandas.DataFrame`` with ``angle_deg`` and per muscle ``{m}_model_cm``, ``{m}_reference_cm``.

    Raises:
        ValueError: the reference lacks ``angle_deg`` or a model muscle's column (names the file).
    """
    import pandas as pd

    ref = pd.read_csv(reference_csv, comment="#")
    missing = [c for c in ["angle_deg", *[f"{m}_cm" for m in model.muscles]] if c not in ref.columns]
    if missing:
        raise ValueError(f"{reference_csv}: missing column(s) {missing}")
    angle = ref["angle_deg"].to_numpy(dtype=float)
    ours = moment_arm_m(model, angle)
    out = {"angle_deg": angle}
    for m in model.muscles:
        out[f"{m}_model_cm"] = ours[m] * 100.0
        out[f"{m}_reference_cm"] = ref[f"{m}_cm"].to_numpy(dtype=float)
    return pd.DataFrame(out)


def moment_arm_plausibility(
    table: Any, *, peak_tolerance: float = 0.25
) -> dict[str, dict[str, float | bool]]:
    """Plausibility of moment arms against the reference (issue 4 §3): peak within ±25 %, sign everywhere.

    Args:
        table: output of :func:`moment_arm_comparison`.
        peak_tolerance: allowed relative deviation of the peak |moment arm|.

    Returns:
        Per muscle ``peak_model_cm``, ``peak_reference_cm``, ``peak_error_pct``, ``sign_ok``, ``passes``.
    """
    muscles = [c[: -len("_model_cm")] for c in table.columns if c.endswith("_model_cm")]
    out: dict[str, dict[str, float | bool]] = {}
    for m in muscles:
        ours = table[f"{m}_model_cm"].to_numpy()
        ref = table[f"{m}_reference_cm"].to_numpy()
        peak_ours, peak_ref = float(np.abs(ours).max()), float(np.abs(ref).max())
        err = 100.0 * (peak_ours - peak_ref) / peak_ref
        sign_ok = bool(np.all(np.sign(ours) == np.sign(ref)))
        out[m] = {
            "peak_model_cm": peak_ours,
            "peak_reference_cm": peak_ref,
            "peak_error_pct": err,
            "sign_ok": sign_ok,
            "passes": bool(sign_ok and abs(err) <= 100.0 * peak_tolerance),
        }
    return out


def plot_moment_arm_comparison(table: Any, path: Path | str) -> Path:
    """Figure of our moment arms (solid) versus the reference (dashed), one line pair per muscle.

    Args:
        table: output of :func:`moment_arm_comparison`.
        path: image file to write (format from the suffix).

    Returns:
        The path written.
    """
    import matplotlib

    matplotlib.use("agg")
    import matplotlib.pyplot as plt

    muscles = [c[: -len("_model_cm")] for c in table.columns if c.endswith("_model_cm")]
    fig, ax = plt.subplots(figsize=(6, 4))
    for i, m in enumerate(muscles):
        color = f"C{i}"
        ax.plot(table["angle_deg"], table[f"{m}_model_cm"], color=color, label=f"{m} model")
        ax.plot(table["angle_deg"], table[f"{m}_reference_cm"], color=color, ls="--", label=f"{m} reference")
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel("elbow flexion angle (deg)")
    ax.set_ylabel("moment arm (cm, + = flexion)")
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120, metadata={"Software": None} if path.suffix == ".png" else None)
    plt.close(fig)
    return path
