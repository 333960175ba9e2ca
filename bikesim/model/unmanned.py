"""The unmanned bicycle's model: the bicycle of :mod:`bikesim.model.bicycle` plus the 2-RHR tilt mechanism.

Built with :class:`mujoco.MjSpec` from a :class:`~bikesim.parameters.WhippleParameters`
(the riderless bicycle) and a :class:`~bikesim.mechanism.MechanismParameters`.  The
mechanism lives in the rear frame's lateral plane at the mounting point; its planar
coordinates (p right, q up; :mod:`bikesim.mechanism`) map to the rear frame's MuJoCo
axes as p = −y, q = +z.  Tree (children of ``rear_frame``)::

    branch1_lower  hinge psi1 (ψ₁ − ψ₀) at B₁ about −x   └ branch1_upper  slide delta1 along the branch
                                                           └ platform  hinge platform_hinge at P₁
                                                             └ load (welded)
    branch2_lower  hinge psi2 (ψ₂ − ψ₀) at B₂ about +x   └ branch2_upper  slide delta2

and the loop is closed by a ``connect`` equality between branch 2's end and the
platform's right joint P₂ (a revolute in this planar chain).  The seed's H joint is a
slide: exact for a planar mechanism, where the helical joint only sets the branch length.
"""

from __future__ import annotations

import math
from pathlib import Path

import mujoco
import numpy as np

from bikesim.conventions import point_to_mujoco
from bikesim.mechanism import Joints, MechanismParameters
from bikesim.model import names
from bikesim.model.bicycle import add_scene, build_bicycle_spec
from bikesim.model.common import ModelOptions, add_joint_motor, full_precision_xml, scene_xml_of
from bikesim.parameters import WhippleParameters

#: Names of the mechanism's elements.
PSI_JOINTS = ("psi1", "psi2")
DELTA_JOINTS = ("delta1", "delta2")
PLATFORM = "platform"
LOAD = "load"
PLATFORM_HINGE = "platform_hinge"
LOOP_CLOSURE = "loop_closure"
CARGO = "cargo"
MECHANISM_ACTUATORS = ("tau_psi1", "tau_psi2", "force_delta1", "force_delta2")


def joint_positions(m: MechanismParameters, joints: Joints, B: float) -> dict[str, float]:
    """MJCF joint values of a mechanism configuration with platform rotation B [rad]: the
    hinges measure ψᵢ − ψ₀ (zero at the nominal pose); the platform hinge sits on branch 1,
    which turns by −(ψ₁ − ψ₀) in the sense of B, so it reads B + (ψ₁ − ψ₀)."""
    psi0 = m.nominal_angle
    return {
        PSI_JOINTS[0]: joints.psi1 - psi0,
        PSI_JOINTS[1]: joints.psi2 - psi0,
        DELTA_JOINTS[0]: joints.delta1,
        DELTA_JOINTS[1]: joints.delta2,
        PLATFORM_HINGE: B + joints.psi1 - psi0,
    }


def _plane(p: float, q: float) -> np.ndarray:
    """A planar mechanism vector (p right, q up) in MuJoCo axes (x forward, y left, z up)."""
    return np.array([0.0, -p, q])


def add_mechanism(
    spec: mujoco.MjSpec, p: WhippleParameters, m: MechanismParameters, loop_timeconst: float
) -> None:
    """Add the mechanism bodies, joints, loop closure and actuators to a bicycle spec."""
    rear = spec.body(names.REAR_FRAME)
    visual = spec.find_default(names.FRAME_CLASS)
    mount = np.array([m.mount_x, 0.0, m.mount_height - p.rR])  # rear frame origin = rear wheel centre
    psi0 = m.nominal_angle
    half = m.L / 2
    branches = []
    for i, (sign_p, axis) in enumerate(((-1.0, -1.0), (1.0, 1.0))):
        base = mount + _plane(sign_p * m.b / 2, 0.0)
        direction = _plane(-sign_p * math.cos(psi0), math.sin(psi0))  # unit, towards the platform
        lower = rear.add_body(name=f"branch{i + 1}_lower", pos=base)
        lower.add_joint(
            name=PSI_JOINTS[i],
            type=mujoco.mjtJoint.mjJNT_HINGE,
            axis=[axis, 0.0, 0.0],
            range=[-m.psi_range, m.psi_range],
        )
        _bar(lower, m.m_lower, m, half / 2 * direction, direction)
        lower.add_geom(
            default=visual,
            name=f"branch{i + 1}_lower_bar",
            type=mujoco.mjtGeom.mjGEOM_CAPSULE,
            size=[m.r_bar, 0, 0],
            fromto=np.concatenate([np.zeros(3), half * direction]),
        )
        upper = lower.add_body(name=f"branch{i + 1}_upper", pos=[0.0, 0.0, 0.0])
        upper.add_joint(
            name=DELTA_JOINTS[i],
            type=mujoco.mjtJoint.mjJNT_SLIDE,
            axis=direction,
            range=[-m.stroke, m.stroke],
        )
        _bar(upper, m.m_upper, m, 1.5 * half * direction, direction)
        upper.add_geom(
            default=visual,
            name=f"branch{i + 1}_upper_bar",
            type=mujoco.mjtGeom.mjGEOM_CAPSULE,
            size=[0.8 * m.r_bar, 0, 0],
            fromto=np.concatenate([half * direction, m.L * direction]),
        )
        branches.append((upper, m.L * direction))
    upper1, end1 = branches[0]
    platform = upper1.add_body(name=PLATFORM, pos=end1)
    platform.add_joint(name=PLATFORM_HINGE, type=mujoco.mjtJoint.mjJNT_HINGE, axis=[1.0, 0.0, 0.0])
    span = _plane(m.a, 0.0)  # P₁ → P₂ at the nominal pose
    platform.explicitinertial = True
    platform.mass = m.m_platform
    platform.ipos = 0.5 * span
    across, along = m.platform_inertia
    platform.inertia = [across, along, across]
    platform.add_geom(
        default=visual,
        name="platform_plate",
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        size=[m.r_bar, 0, 0],
        fromto=np.concatenate([np.zeros(3), span]),
    )
    load = platform.add_body(name=LOAD, pos=0.5 * span + _plane(0.0, m.load_height))
    load.explicitinertial = True
    load.mass = m.m_load
    load.ipos = [0.0, 0.0, 0.0]
    load.inertia = [m.load_inertia] * 3
    load.add_geom(
        default=visual,
        name="load_box",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[m.load_size] * 3,
        rgba=[0.8, 0.4, 0.1, 1.0],
    )
    upper2, end2 = branches[1]
    # Stiff and nearly hard (solimp 0.99–0.999): a 2-dt time constant, the smallest
    # that MuJoCo's refsafe allows.
    spec.add_equality(
        name=LOOP_CLOSURE,
        type=mujoco.mjtEq.mjEQ_CONNECT,
        objtype=mujoco.mjtObj.mjOBJ_BODY,
        name1=PLATFORM,
        name2=upper2.name,
        data=np.concatenate([span, np.zeros(7), [1.0, 0.0]]),  # [10] torquescale: MJCF's default
        solref=[loop_timeconst, 1.0],
        solimp=[0.99, 0.999, 0.001, 0.5, 2.0],
    )
    for name, joint, limit in zip(
        MECHANISM_ACTUATORS,
        PSI_JOINTS + DELTA_JOINTS,
        (m.torque_limit,) * 2 + (m.force_limit,) * 2,
        strict=True,
    ):
        add_joint_motor(spec, name, joint, limit)
    del end2


def _bar(
    body: mujoco.MjsBody, mass: float, m: MechanismParameters, centre: np.ndarray, direction: np.ndarray
) -> None:
    """Explicit inertial of a slender bar along ``direction`` (body axes are the frame's)."""
    across, _, along = m.bar_inertia(mass)
    tensor = across * np.eye(3) + (along - across) * np.outer(direction, direction)
    body.explicitinertial = True
    body.mass = mass
    body.ipos = centre
    body.fullinertia = [tensor[0, 0], tensor[1, 1], tensor[2, 2], tensor[0, 1], tensor[0, 2], tensor[1, 2]]


def add_cargo(
    spec: mujoco.MjSpec, p: WhippleParameters, mass: float, half_size: float, position: np.ndarray
) -> None:
    """A cargo box of ``mass`` [kg] and half-edge ``half_size`` [m] fixed to the rear frame
    with its centre at ``position`` (x, y, z), Meijaard axes of the upright bicycle (origin at
    the rear contact, y right, z down): a load carried off-centre (a pannier, a side bag).
    Uniform-cube inertia; visual only (no collision).  Its lateral place can be changed
    between episodes through ``model.body_pos``
    (:meth:`bikesim.sim.unmanned.UnmannedSimulation.place_cargo`)."""
    rear = spec.body(names.REAR_FRAME)
    centre = point_to_mujoco(*position) - point_to_mujoco(0.0, 0.0, -p.rR)  # from the rear wheel centre
    body = rear.add_body(name=CARGO, pos=centre)
    body.explicitinertial = True
    body.mass = mass
    body.ipos = [0.0, 0.0, 0.0]
    body.inertia = [mass * (2 * half_size) ** 2 / 6] * 3
    body.add_geom(
        name="cargo_box",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[half_size] * 3,
        rgba=[0.2, 0.5, 0.8, 1.0],
        contype=0,
        conaffinity=0,
        group=2,
        mass=0.0,
    )


def build_unmanned_spec(
    p: WhippleParameters,
    m: MechanismParameters | None = None,
    options: ModelOptions | None = None,
    fixed_frame: bool = False,
) -> mujoco.MjSpec:
    """The unmanned bicycle (without floor); ``fixed_frame`` welds the rear frame to the
    world (for checking the mechanism on a fixed base)."""
    o = options or ModelOptions()
    spec = build_bicycle_spec(p, o)
    spec.modelname = "unmanned bicycle"
    add_mechanism(spec, p, m or MechanismParameters(), loop_timeconst=2.0 * o.timestep)
    if fixed_frame:
        rear = spec.body(names.REAR_FRAME)
        spec.delete(rear.first_joint())
    return spec


def build_unmanned_scene_spec(
    p: WhippleParameters, m: MechanismParameters | None = None, options: ModelOptions | None = None
) -> mujoco.MjSpec:
    """The unmanned bicycle in the bicycle's scene (floor, light, cameras, tyre–floor pairs)."""
    o = options or ModelOptions()
    spec = build_unmanned_spec(p, m, o)
    add_scene(spec, p, o)
    return spec


UNMANNED_XML = "unmanned_bicycle.xml"
UNMANNED_SCENE_XML = "unmanned_scene.xml"


def write_unmanned_assets(
    p: WhippleParameters, m: MechanismParameters, folder: str | Path, options: ModelOptions | None = None
) -> list[Path]:
    """Write ``unmanned_bicycle.xml`` and ``unmanned_scene.xml``; return the paths."""
    o = options or ModelOptions()
    folder = Path(folder)
    model_file, scene_file = folder / UNMANNED_XML, folder / UNMANNED_SCENE_XML
    model_file.write_text(full_precision_xml(build_unmanned_spec(p, m, o)), encoding="utf-8")
    scene = build_unmanned_scene_spec(p, m, o)
    scene_file.write_text(scene_xml_of(scene, UNMANNED_XML, "unmanned bicycle scene"), encoding="utf-8")
    return [model_file, scene_file]
