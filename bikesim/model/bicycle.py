"""Build the MuJoCo bicycle from a parameter set with :class:`mujoco.MjSpec`.

Every number in the model comes from a
:class:`~bikesim.parameters.WhippleParameters` object (bodies, inertials, joint
axes, tyre radii) or from :class:`ModelOptions` (contact and solver settings,
documented with the measurements that chose them in ``docs/rolling_contact.md``).
Frame conversions are delegated to :mod:`bikesim.conventions`.

Model tree (MuJoCo frame, z up; see ``assets/README.md``)::

    world
    └── rear_frame   free joint; origin at the rear wheel centre; inertial = B
        ├── rear_wheel    hinge about +y (rolls forward); inertial = R
        └── front_frame   origin at the front wheel centre; hinge "steer" down the
            │             steer axis; inertial = H
            └── front_wheel   hinge about +y; inertial = F
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from bikesim.conventions import (
    WHEEL_AXIS_MUJOCO,
    inertia_to_mujoco,
    point_to_mujoco,
    steer_axis_mujoco,
)
from bikesim.model import names
from bikesim.model.common import (
    ModelOptions,
    add_builtin_texture,
    add_floor,
    add_joint_motor,
    full_precision_xml,
    new_rolling_spec,
    scene_xml_of,
)
from bikesim.parameters import ParameterError, WhippleParameters, fork_offset, require_triangle_inequality

#: Collision bit of the frame geoms (frame, fork, handlebar, rider, mechanism), matched by the
#: floor's affinity: they meet the floor in both contact modes, and nothing else.  The tyres
#: touch the floor through their explicit pairs (fast mode) or the rolling constraints (exact).
FRAME_CONTYPE = 2
#: Semi-axes of the rider's ellipsoid around B's centre of mass (x, y, z in MuJoCo's axes) [m].
RIDER_SIZE = (0.18, 0.2, 0.4)
#: The least clearance [m] at rest for which the rider's ellipsoid collides with the floor.
RIDER_MIN_CLEARANCE = 1e-3

__all__ = [
    "add_scene",
    "bicycle_xml",
    "build_bicycle_spec",
    "build_scene_spec",
    "scene_xml",
    "write_assets",
]


def build_bicycle_spec(p: WhippleParameters, options: ModelOptions | None = None) -> mujoco.MjSpec:
    """The bicycle alone (no floor): bodies, joints, inertials, tyres, motors.  A set whose
    principal moments break the triangle inequality is refused (:mod:`bikesim.parameters.inertia`)."""
    o = options or ModelOptions()
    require_triangle_inequality(p, option="--balance-inertia")
    if o.tyre_half_width >= 0.5 * min(p.rR, p.rF):
        raise ParameterError("tyre_half_width: must be < half the smaller wheel radius")
    spec = new_rolling_spec(
        "bicycle",
        timestep=o.timestep,
        integrator=o.integrator,
        impratio=o.impratio,
        tolerance=o.solver_tolerance,
        iterations=o.solver_iterations,
        gravity=point_to_mujoco(0.0, 0.0, p.g),
    )
    frame = spec.add_default(names.FRAME_CLASS, spec.default)
    frame.geom.group = 2
    frame.geom.rgba = [0.25, 0.3, 0.35, 1.0]
    frame.geom.contype = FRAME_CONTYPE  # the frame, fork, rider (and mechanism) meet the floor
    frame.geom.conaffinity = 0  # and nothing else
    _add_bodies(spec, p, o)
    add_joint_motor(spec, names.PEDAL, names.REAR_WHEEL_JOINT, o.pedal_torque_limit)
    add_joint_motor(spec, names.STEER_MOTOR, names.STEER, o.steer_torque_limit)
    return spec


def build_scene_spec(p: WhippleParameters, options: ModelOptions | None = None) -> mujoco.MjSpec:
    """The bicycle plus floor, light, cameras and the tyre–floor contact pairs."""
    o = options or ModelOptions()
    spec = build_bicycle_spec(p, o)
    add_scene(spec, p, o)
    return spec


def _add_bodies(spec: mujoco.MjSpec, p: WhippleParameters, o: ModelOptions) -> None:
    tyre_class, visual_class = spec.find_default("tyre"), spec.find_default(names.FRAME_CLASS)
    rear_centre = point_to_mujoco(0.0, 0.0, -p.rR)
    front_centre = point_to_mujoco(p.w, 0.0, -p.rF)
    steer_axis = steer_axis_mujoco(p.lam)
    # Point of the steer axis nearest to the front wheel centre.  The fork offset is
    # the distance from the axis to the centre along the unit normal to the axis in
    # the x–z plane that points forward-up, (cos λ, 0, sin λ) in MuJoCo axes.
    to_centre = np.cross(steer_axis, [0.0, 1.0, 0.0])
    steer_point = front_centre - fork_offset(p) * to_centre

    rear = spec.worldbody.add_body(name=names.REAR_FRAME, pos=rear_centre)
    rear.add_freejoint(name=names.FREE_JOINT)
    rear.explicitinertial = True
    rear.mass = p.mB
    rear.ipos = point_to_mujoco(p.xB, 0.0, p.zB) - rear_centre
    rear.fullinertia = inertia_to_mujoco(p.IBxx, p.IByy, p.IBzz, p.IBxz)
    # Frame geoms (no mass; they meet the floor, nothing else): a diamond frame, the rider as a
    # translucent ellipsoid around B's centre of mass, the fork and handlebar.
    head_top = steer_point - 0.25 * steer_axis
    head_bottom = steer_point + 0.05 * steer_axis
    crank = np.array([0.35 * p.w, 0.0, p.rR]) - rear_centre
    rider = point_to_mujoco(p.xB, 0.0, p.zB) - rear_centre
    seat = crank + 0.8 * (rider - crank)
    for name, a, b in (
        ("chain_stay", [0.0, 0.0, 0.0], crank),
        ("seat_stay", [0.0, 0.0, 0.0], seat),
        ("seat_tube", crank, seat),
        ("down_tube", crank, head_bottom - rear_centre),
        ("top_tube", seat, head_top - rear_centre),
    ):
        _capsule(rear, visual_class, a, b, 0.015, name)
    # Shrunk where B's centre of mass is low, so that at rest it stays a tenth of that height
    # clear of the floor (reaching into it, it would push the bicycle up: energy from nowhere),
    # and colliding with nothing when that is under 1 mm (MuJoCo's collision would touch anyway).
    height = -p.zB
    rider_geom = rear.add_geom(
        default=visual_class,
        name="rider",
        type=mujoco.mjtGeom.mjGEOM_ELLIPSOID,
        size=[min(1.0, 0.9 * height / RIDER_SIZE[2]) * x for x in RIDER_SIZE],
        pos=rider,
        rgba=[0.8, 0.5, 0.3, 0.35],
    )
    if 0.1 * height < RIDER_MIN_CLEARANCE:
        rider_geom.contype = 0

    rear.add_camera(
        name=names.TRACKING_CAMERA,
        mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM,
        pos=[-2.5, -3.5, 1.2],
        xyaxes=[0.814, -0.581, 0.0, 0.15, 0.21, 0.966],
    )

    _add_wheel(
        rear,
        tyre_class,
        names.REAR_WHEEL,
        names.REAR_WHEEL_JOINT,
        names.REAR_TYRE,
        p.mR,
        p.IRxx,
        p.IRyy,
        p.rR,
        o.tyre_half_width,
    )

    front = rear.add_body(name=names.FRONT_FRAME, pos=front_centre - rear_centre)
    front.add_joint(
        name=names.STEER, type=mujoco.mjtJoint.mjJNT_HINGE, pos=steer_point - front_centre, axis=steer_axis
    )
    front.explicitinertial = True
    front.mass = p.mH
    front.ipos = point_to_mujoco(p.xH, 0.0, p.zH) - front_centre
    front.fullinertia = inertia_to_mujoco(p.IHxx, p.IHyy, p.IHzz, p.IHxz)
    _capsule(front, visual_class, [0.0, 0.0, 0.0], head_top - front_centre, 0.015, "fork")
    bar, half_bar = head_top - front_centre, np.array([0.0, 0.25, 0.0])
    _capsule(front, visual_class, bar + half_bar, bar - half_bar, 0.012, "handlebar")

    _add_wheel(
        front,
        tyre_class,
        names.FRONT_WHEEL,
        names.FRONT_WHEEL_JOINT,
        names.FRONT_TYRE,
        p.mF,
        p.IFxx,
        p.IFyy,
        p.rF,
        o.tyre_half_width,
    )


def _add_wheel(
    parent: mujoco.MjsBody,
    tyre_class: mujoco.MjsDefault,
    body: str,
    joint: str,
    tyre: str,
    mass: float,
    i_diameter: float,
    i_axle: float,
    radius: float,
    half_width: float,
) -> None:
    """An axisymmetric wheel centred on its parent's origin, spinning about +y."""
    wheel = parent.add_body(name=body, pos=[0.0, 0.0, 0.0])
    wheel.add_joint(name=joint, type=mujoco.mjtJoint.mjJNT_HINGE, axis=WHEEL_AXIS_MUJOCO)
    wheel.explicitinertial = True
    wheel.mass = mass
    wheel.ipos = [0.0, 0.0, 0.0]
    wheel.inertia = [i_diameter, i_axle, i_diameter]
    # A thin ellipsoid with its short semi-axis along the axle: one smooth contact
    # at the analytic support point, O(half_width²/radius) from the knife edge.
    wheel.add_geom(default=tyre_class, name=tyre, size=[radius, half_width, radius])


def _capsule(
    body: mujoco.MjsBody, cls: mujoco.MjsDefault, a: object, b: object, radius: float, name: str
) -> None:
    body.add_geom(
        default=cls,
        name=name,
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        size=[radius, 0.0, 0.0],
        fromto=np.concatenate([np.asarray(a, float), np.asarray(b, float)]),
    )


def add_scene(spec: mujoco.MjSpec, p: WhippleParameters, o: ModelOptions) -> None:
    """Add the floor, light, side camera and tyre–floor contact pairs to a bicycle spec."""
    spec.modelname = "bicycle scene"
    if o.textures:
        sky, gradient = mujoco.mjtTexture.mjTEXTURE_SKYBOX, mujoco.mjtBuiltin.mjBUILTIN_GRADIENT
        add_builtin_texture(spec, "sky", sky, gradient, [0.6, 0.75, 0.9], [0.1, 0.15, 0.25])
    world = add_floor(spec, names.FLOOR, light_height=6.0, textures=o.textures)
    spec.geom(names.FLOOR).conaffinity = FRAME_CONTYPE
    world.add_camera(
        name=names.SIDE_CAMERA, pos=[0.5 * p.w, -4.0, 1.0], xyaxes=[1.0, 0.0, 0.0, 0.0, 0.2, 1.0]
    )
    for tyre in (names.REAR_TYRE, names.FRONT_TYRE):
        spec.add_pair(
            name=f"{tyre}_floor",
            geomname1=tyre,
            geomname2=names.FLOOR,
            condim=3,
            friction=[o.friction, o.friction, 0.0, 0.0, 0.0],
            solref=[o.solref_normal, 1.0],
            solreffriction=[o.friction_timeconst, 1.0],
        )


def bicycle_xml(p: WhippleParameters, options: ModelOptions | None = None) -> str:
    """``bicycle.xml`` with every parameter-derived number at full double precision."""
    return full_precision_xml(build_bicycle_spec(p, options))


def scene_xml(p: WhippleParameters, options: ModelOptions | None = None) -> str:
    """``scene.xml``: includes ``bicycle.xml`` and adds only what :func:`build_scene_spec` adds."""
    return scene_xml_of(
        build_scene_spec(p, options or ModelOptions()), names.BICYCLE_XML.name, "bicycle scene"
    )


def write_assets(p: WhippleParameters, folder: str | Path, options: ModelOptions | None = None) -> list[Path]:
    """Write ``bicycle.xml`` and ``scene.xml`` for the parameter set; return the paths."""
    o = options or ModelOptions()
    folder = Path(folder)
    bicycle = folder / names.BICYCLE_XML.name
    scene = folder / names.SCENE_XML.name
    bicycle.write_text(bicycle_xml(p, o), encoding="utf-8")
    scene.write_text(scene_xml(p, o), encoding="utf-8")
    return [bicycle, scene]
