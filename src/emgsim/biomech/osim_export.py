"""Export the elbow model as an OpenSim 4.6 ``.osim`` file (``DeGrooteFregly2016Muscle``).

The file is written as XML text (this module does not import ``opensim``): humerus welded to ground, the
forearm on a ``PinJoint`` whose offset frames align their z axis with the elbow axis, the same fixed path
points, ``DeGrooteFregly2016Muscle`` with the same parameters (``min_control`` = the model's
``min_excitation``), and the passive joint moment as an ``ExpressionBasedCoordinateForce`` with the same
expression. Output is deterministic (fixed ``repr`` number format).

Only what OpenSim 4.6 integrates the same way is exported (:func:`opensim_differences`): its
``DeGrooteFregly2016Muscle`` drops ``fiber_damping`` with a compliant tendon in explicit mode (the fibre
velocity comes from the force-velocity inverse alone) and its implicit mode cannot be time-stepped by a
``Manager``, so a compliant tendon is exported only with zero damping; with a rigid tendon
(``ignore_tendon_compliance``) the damping enters the fibre force as in
:func:`emgsim.biomech.muscle.rigid_muscle`.
"""

from __future__ import annotations

from pathlib import Path
from xml.sax.saxutils import escape

import numpy as np

from emgsim.biomech.model import ElbowModel


def _num(x: float) -> str:
    return repr(float(x))


def _vec(v) -> str:
    return " ".join(_num(x) for x in v)


def pin_frame_orientation(axis: tuple[float, float, float]) -> tuple[float, float, float]:
    """Body-fixed X-Y-Z Euler angles (rad) of a frame whose z axis is ``axis`` (OpenSim ``orientation``).

    ``Rx(a) Ry(b) e_z = (sin b, -sin a cos b, cos a cos b)``, hence ``b = asin(ax)``, ``a = atan2(-ay, az)``.

    Args:
        axis: unit vector in the parent frame.

    Returns:
        ``(a, b, 0)``.
    """
    ax = np.asarray(axis, dtype=float)
    ax = ax / np.linalg.norm(ax)
    return (float(np.arctan2(-ax[1], ax[2])), float(np.arcsin(ax[0])), 0.0)


def passive_expression(model: ElbowModel) -> str:
    """Lepton expression (variables ``q``, ``qdot``) of the passive moment of :mod:`emgsim.biomech.model`."""
    p = model.passive
    lo, hi = np.deg2rad(model.range_deg[0]), np.deg2rad(model.range_deg[1])
    w = np.deg2rad(p.limit_width_deg)
    k = p.limit_stiffness_nm
    c = p.damping_nm_s_per_rad
    return f"{_num(k)}*exp(({_num(lo)}-q)/{_num(w)})-{_num(k)}*exp((q-{_num(hi)})/{_num(w)})-{_num(c)}*qdot"


def _load_note(model: ElbowModel) -> str:
    """The hand-held load merged into the forearm body, named in the model's credits (or nothing)."""
    load = model.hand_load
    if load is None:
        return ""
    return (
        f"; r_ulna_radius_hand includes a hand-held load of {_num(load.mass_kg)} kg "
        f"{_num(load.distance_m)} m from the elbow along the forearm (emgsim.biomech.model.with_hand_load)"
    )


def _scaling_note(model: ElbowModel) -> str:
    """The participant's segment scaling already applied to the exported geometry (or nothing)."""
    sc = model.scaling
    if sc is None:
        return ""
    mass = "" if sc.forearm_mass_kg is None else f", forearm + hand mass set to {_num(sc.forearm_mass_kg)} kg"
    return (
        f"; scaled to the participant (emgsim.biomech.model.with_segment_scaling, as OpenSim's ScaleTool): "
        f"r_humerus x{_num(sc.humerus_scale)}, r_ulna_radius_hand x{_num(sc.forearm_scale)}{mass}, fibre and "
        f"tendon slack lengths at {_num(sc.reference_angle_deg)} deg"
    )


def opensim_differences(model: ElbowModel, *, tendon: str) -> list[str]:
    """How OpenSim 4.6's forward integration of the exported model would differ from ours (empty: none).

    Args:
        model: the elbow model.
        tendon: ``"compliant"`` or ``"rigid"``.

    Returns:
        One sentence per difference (names the muscle and the property).
    """
    out = []
    if tendon == "compliant":
        for name in model.muscles:
            damping = model.parameters[name].fiber_damping
            if damping != 0.0:
                out.append(
                    f"{name}: fiber_damping = {damping:g} with a compliant tendon: OpenSim 4.6's explicit "
                    "DeGrooteFregly2016Muscle drops it (and its implicit mode cannot be time-stepped)"
                )
    return out


def _body(name: str, body) -> str:
    return (
        f'        <Body name="{name}">\n'
        f"          <mass>{_num(body.mass_kg)}</mass>\n"
        f"          <mass_center>{_vec(body.com_m)}</mass_center>\n"
        f"          <inertia>{_vec(body.inertia_kgm2)} 0 0 0</inertia>\n"
        f"        </Body>\n"
    )


def _properties(p, *, tendon: str, default_activation: float) -> str:
    """DeGrooteFregly2016Muscle property elements of one muscle."""
    values = [
        ("max_isometric_force", _num(p.max_isometric_force_n)),
        ("optimal_fiber_length", _num(p.optimal_fiber_length_m)),
        ("tendon_slack_length", _num(p.tendon_slack_length_m)),
        ("pennation_angle_at_optimal", _num(p.pennation_at_optimal_rad)),
        ("max_contraction_velocity", _num(p.max_contraction_velocity_lopt_per_s)),
        ("ignore_tendon_compliance", "true" if tendon == "rigid" else "false"),
        ("ignore_activation_dynamics", "false"),
        ("activation_time_constant", _num(p.activation_time_constant_s)),
        ("deactivation_time_constant", _num(p.deactivation_time_constant_s)),
        ("default_activation", _num(default_activation)),
        ("default_normalized_tendon_force", "0.5"),
        ("active_force_width_scale", _num(p.active_force_width_scale)),
        ("fiber_damping", _num(p.fiber_damping)),
        ("passive_fiber_strain_at_one_norm_force", _num(p.passive_fiber_strain_at_one_norm_force)),
        ("tendon_strain_at_one_norm_force", _num(p.tendon_strain_at_one_norm_force)),
        ("tendon_compliance_dynamics_mode", "explicit"),
        ("activation_dynamics_smoothing", _num(p.activation_smoothing)),
    ]
    return "".join(f"          <{tag}>{value}</{tag}>\n" for tag, value in values)


def osim_xml(
    model: ElbowModel,
    *,
    tendon: str | None = None,
    initial_angle_deg: float = 0.0,
    default_activation: float = 0.05,
    allow_differences: bool = False,
) -> str:
    """The ``.osim`` XML text of the model.

    Args:
        model: the elbow model.
        tendon: ``"compliant"`` or ``"rigid"`` (``ignore_tendon_compliance``); ``None``: the model's
            ``simulation.tendon``.
        initial_angle_deg: default value of the elbow coordinate (deg).
        default_activation: ``default_activation`` of every muscle (OpenSim requires > 0).
        allow_differences: export even when OpenSim would integrate the model differently
            (:func:`opensim_differences`), e.g. to look at the geometry in the GUI.

    Returns:
        The XML document.

    Raises:
        ValueError: unknown ``tendon``, non-positive ``default_activation``, or a model OpenSim would
            integrate differently (unless ``allow_differences``).
    """
    tendon = str(model.simulation.get("tendon", "compliant")) if tendon is None else tendon
    if tendon not in ("compliant", "rigid"):
        raise ValueError(f"osim_xml: tendon must be 'compliant' or 'rigid', got {tendon!r}")
    if not default_activation > 0:
        raise ValueError(f"osim_xml: default_activation must be > 0, got {default_activation}")
    differences = opensim_differences(model, tendon=tendon)
    if differences and not allow_differences:
        raise ValueError(
            "osim_xml: OpenSim 4.6 would not integrate this model as emgsim does: " + "; ".join(differences)
        )
    orient = pin_frame_orientation(model.elbow_axis)
    coord = escape(model.elbow_name)
    lo, hi = np.deg2rad(model.range_deg[0]), np.deg2rad(model.range_deg[1])
    muscles = []
    for name in model.muscles:
        p = model.parameters[name]
        points = []
        for i, pt in enumerate(p.path):
            frame = "/bodyset/r_humerus" if pt.frame == "humerus" else "/bodyset/r_ulna_radius_hand"
            points.append(
                f'                <PathPoint name="{escape(name)}-P{i + 1}">\n'
                f"                  <socket_parent_frame>{frame}</socket_parent_frame>\n"
                f"                  <location>{_vec(pt.location_m)}</location>\n"
                f"                </PathPoint>\n"
            )
        muscles.append(
            f'        <DeGrooteFregly2016Muscle name="{escape(name)}">\n'
            f"          <min_control>{_num(p.min_excitation)}</min_control>\n"
            f"          <max_control>1</max_control>\n"
            f'          <GeometryPath name="path">\n'
            f"            <PathPointSet>\n"
            f"              <objects>\n" + "".join(points) + "              </objects>\n"
            "            </PathPointSet>\n"
            "          </GeometryPath>\n"
            + _properties(p, tendon=tendon, default_activation=default_activation)
            + "        </DeGrooteFregly2016Muscle>\n"
        )
    return (
        '<?xml version="1.0" encoding="UTF-8" ?>\n'
        '<OpenSimDocument Version="40000">\n'
        '  <Model name="emgsim_elbow">\n'
        "    <credits>emgsim elbow model (exported by emgsim.biomech.osim_export); geometry and inertia from "
        "OpenSim Arm26 (Holzbaur et al. 2005), BRD from MoBL-ARMS (Saul et al. 2014)"
        + _scaling_note(model)
        + _load_note(model)
        + "</credits>\n"
        f"    <gravity>{_vec(model.gravity_m_s2)}</gravity>\n"
        "    <length_units>meters</length_units>\n"
        "    <force_units>N</force_units>\n"
        '    <Ground name="ground" />\n'
        '    <BodySet name="bodyset">\n'
        "      <objects>\n"
        + _body("r_humerus", model.humerus)
        + _body("r_ulna_radius_hand", model.forearm)
        + ""
        "      </objects>\n"
        "    </BodySet>\n"
        '    <JointSet name="jointset">\n'
        "      <objects>\n"
        '        <WeldJoint name="humerus_to_ground">\n'
        "          <socket_parent_frame>/ground</socket_parent_frame>\n"
        "          <socket_child_frame>/bodyset/r_humerus</socket_child_frame>\n"
        "        </WeldJoint>\n"
        '        <PinJoint name="r_elbow">\n'
        "          <socket_parent_frame>r_humerus_offset</socket_parent_frame>\n"
        "          <socket_child_frame>r_ulna_radius_hand_offset</socket_child_frame>\n"
        "          <coordinates>\n"
        f'            <Coordinate name="{coord}">\n'
        f"              <default_value>{_num(np.deg2rad(initial_angle_deg))}</default_value>\n"
        "              <default_speed_value>0</default_speed_value>\n"
        f"              <range>{_num(lo)} {_num(hi)}</range>\n"
        "              <clamped>false</clamped>\n"
        "              <locked>false</locked>\n"
        "            </Coordinate>\n"
        "          </coordinates>\n"
        "          <frames>\n"
        '            <PhysicalOffsetFrame name="r_humerus_offset">\n'
        "              <socket_parent>/bodyset/r_humerus</socket_parent>\n"
        f"              <translation>{_vec(model.elbow_location_m)}</translation>\n"
        f"              <orientation>{_vec(orient)}</orientation>\n"
        "            </PhysicalOffsetFrame>\n"
        '            <PhysicalOffsetFrame name="r_ulna_radius_hand_offset">\n'
        "              <socket_parent>/bodyset/r_ulna_radius_hand</socket_parent>\n"
        "              <translation>0 0 0</translation>\n"
        f"              <orientation>{_vec(orient)}</orientation>\n"
        "            </PhysicalOffsetFrame>\n"
        "          </frames>\n"
        "        </PinJoint>\n"
        "      </objects>\n"
        "    </JointSet>\n"
        '    <ForceSet name="forceset">\n'
        "      <objects>\n" + "".join(muscles) + ""
        '        <ExpressionBasedCoordinateForce name="elbow_passive">\n'
        f"          <coordinate>{coord}</coordinate>\n"
        f"          <expression>{escape(passive_expression(model))}</expression>\n"
        "        </ExpressionBasedCoordinateForce>\n"
        "      </objects>\n"
        "    </ForceSet>\n"
        "  </Model>\n"
        "</OpenSimDocument>\n"
    )


def write_osim(
    model: ElbowModel,
    path: Path | str,
    *,
    tendon: str | None = None,
    initial_angle_deg: float = 0.0,
    default_activation: float = 0.05,
    allow_differences: bool = False,
) -> Path:
    """Write the model as an OpenSim 4.6 ``.osim`` file (see :func:`osim_xml` for the arguments).

    Returns:
        The path written.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    text = osim_xml(
        model,
        tendon=tendon,
        initial_angle_deg=initial_angle_deg,
        default_activation=default_activation,
        allow_differences=allow_differences,
    )
    path.write_text(text, encoding="utf-8", newline="\n")
    return path
