"""Build the MuJoCo bicycle from a parameter set with :class:`mujoco.MjSpec`.

This is the only module that knows MJCF.  Every number in the model comes from a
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

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from bikesim import names
from bikesim.conventions import (
    WHEEL_AXIS_MUJOCO,
    inertia_to_mujoco,
    point_to_mujoco,
    steer_axis_mujoco,
)
from bikesim.parameters import ParameterError, WhippleParameters, fork_offset

__all__ = [
    "INTEGRATORS",
    "ModelOptions",
    "add_floor",
    "add_joint_motor",
    "add_rolling_defaults",
    "bicycle_xml",
    "build_bicycle_spec",
    "build_scene_spec",
    "format_vector",
    "new_rolling_spec",
    "scene_xml",
    "write_assets",
]

INTEGRATORS = {
    "euler": mujoco.mjtIntegrator.mjINT_EULER,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
    "rk4": mujoco.mjtIntegrator.mjINT_RK4,
}


@dataclass(frozen=True, kw_only=True)
class ModelOptions:
    """Settings of the MJCF model that are not bicycle parameters.

    The defaults are the fast mode's tuned values; ``docs/rolling_contact.md``
    gives the measurements behind each one.
    """

    timestep: float = 0.00025
    """Physics timestep [s].  The fast mode's error against the knife edge is
    proportional to it (the friction rows lag by 2 × timestep / 2)."""
    integrator: str = "implicitfast"
    """MuJoCo integrator: euler, implicitfast, implicit or rk4."""
    tyre_half_width: float = 0.001
    """Thin semi-axis of the ellipsoid tyres [m]; the knife edge is the limit 0."""
    friction: float = 1.5
    """Tyre–ground Coulomb friction coefficient (sliding, both tangent directions)."""
    solref_normal: float = 0.002
    """Time constant of the normal contact row [s] (critically damped)."""
    solref_friction: float | None = None
    """Time constant of the friction rows [s]; ``None`` = 2 × timestep (the smallest
    that MuJoCo's refsafe allows)."""
    impratio: float = 100.0
    """Ratio of friction-to-normal constraint impedance (elliptic cones)."""
    solver_tolerance: float = 1e-10
    """Newton solver tolerance."""
    solver_iterations: int = 50
    """Newton solver iteration limit."""
    pedal_torque_limit: float = 50.0
    """Control range of the pedal (rear wheel) motor, ± [N m]."""
    steer_torque_limit: float = 20.0
    """Control range of the steer motor, ± [N m]."""

    def __post_init__(self) -> None:
        positive = (
            "timestep",
            "tyre_half_width",
            "friction",
            "solref_normal",
            "impratio",
            "solver_tolerance",
            "pedal_torque_limit",
            "steer_torque_limit",
        )
        for name in positive:
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ParameterError(f"{name}: must be a finite number > 0, got {value!r}")
        if self.integrator not in INTEGRATORS:
            raise ParameterError(
                f"integrator: must be one of {', '.join(INTEGRATORS)}, got {self.integrator!r}"
            )
        if self.solref_friction is not None and not (
            math.isfinite(self.solref_friction) and self.solref_friction >= 2 * self.timestep
        ):
            raise ParameterError(
                "solref_friction: must be >= 2 * timestep (MuJoCo's refsafe limit), "
                f"got {self.solref_friction!r} with timestep {self.timestep!r}"
            )
        if self.solref_normal < 2 * self.timestep:
            raise ParameterError(
                "solref_normal: must be >= 2 * timestep (MuJoCo's refsafe limit), "
                f"got {self.solref_normal!r} with timestep {self.timestep!r}"
            )
        if not (isinstance(self.solver_iterations, int) and self.solver_iterations > 0):
            raise ParameterError(f"solver_iterations: must be an integer > 0, got {self.solver_iterations!r}")

    @property
    def friction_timeconst(self) -> float:
        return self.solref_friction if self.solref_friction is not None else 2.0 * self.timestep


def build_bicycle_spec(p: WhippleParameters, options: ModelOptions | None = None) -> mujoco.MjSpec:
    """The bicycle alone (no floor): bodies, joints, inertials, tyres, motors."""
    o = options or ModelOptions()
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
    _add_bodies(spec, p, o)
    add_joint_motor(spec, names.PEDAL, names.REAR_WHEEL_JOINT, o.pedal_torque_limit)
    add_joint_motor(spec, names.STEER_MOTOR, names.STEER, o.steer_torque_limit)
    return spec


def add_joint_motor(spec: mujoco.MjSpec, name: str, joint: str, limit: float) -> None:
    """A direct-drive actuator on ``joint`` (force or torque = control) limited to ± ``limit``."""
    spec.add_actuator(
        name=name,
        target=joint,
        trntype=mujoco.mjtTrn.mjTRN_JOINT,
        ctrlrange=[-limit, limit],
        ctrllimited=mujoco.mjtLimited.mjLIMITED_TRUE,
    )


def build_scene_spec(p: WhippleParameters, options: ModelOptions | None = None) -> mujoco.MjSpec:
    """The bicycle plus floor, light, cameras and the tyre–floor contact pairs."""
    o = options or ModelOptions()
    spec = build_bicycle_spec(p, o)
    add_scene(spec, p, o)
    return spec


def new_rolling_spec(
    name: str,
    *,
    timestep: float,
    integrator: str,
    impratio: float,
    tolerance: float,
    iterations: int,
    gravity: np.ndarray,
) -> mujoco.MjSpec:
    """An empty spec with bikesim's compiler and solver settings for rolling contact (radians,
    explicit inertials, elliptic cones, Newton) and :func:`add_rolling_defaults`; ``gravity``
    in MuJoCo axes [m/s²]."""
    spec = mujoco.MjSpec()
    spec.modelname = name
    spec.compiler.degree = False
    spec.compiler.autolimits = True
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    opt = spec.option
    opt.timestep = timestep
    opt.integrator = INTEGRATORS[integrator]
    opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    opt.impratio = impratio
    opt.solver = mujoco.mjtSolver.mjSOL_NEWTON
    opt.tolerance = tolerance
    opt.iterations = iterations
    opt.gravity = gravity
    add_rolling_defaults(spec)
    return spec


def add_rolling_defaults(spec: mujoco.MjSpec) -> None:
    """The defaults every bikesim vehicle shares: no collisions but the explicit tyre–floor
    pairs, a ``visual`` class and a ``tyre`` class (ellipsoid, condim 3)."""
    main = spec.default
    main.geom.contype = 0  # no collisions except the explicit tyre–floor pairs
    main.geom.conaffinity = 0
    visual = spec.add_default("visual", main)
    visual.geom.group = 2
    visual.geom.rgba = [0.25, 0.3, 0.35, 1.0]
    tyre = spec.add_default("tyre", main)
    tyre.geom.type = mujoco.mjtGeom.mjGEOM_ELLIPSOID
    tyre.geom.group = 1
    tyre.geom.rgba = [0.1, 0.1, 0.1, 1.0]
    tyre.geom.condim = 3


def _add_bodies(spec: mujoco.MjSpec, p: WhippleParameters, o: ModelOptions) -> None:
    tyre_class, visual_class = spec.find_default("tyre"), spec.find_default("visual")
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
    # Visual geoms only (no mass, no contacts): a diamond frame, the rider as a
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
    rear.add_geom(
        default=visual_class,
        name="rider",
        type=mujoco.mjtGeom.mjGEOM_ELLIPSOID,
        size=[0.18, 0.2, 0.4],
        pos=rider,
        rgba=[0.8, 0.5, 0.3, 0.35],
    )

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


def add_floor(spec: mujoco.MjSpec, name: str, light_height: float) -> mujoco.MjsBody:
    """A checkered ground plane ``name`` (z = 0), head light and an overhead sun at
    ``light_height`` [m]; returns the world body."""
    spec.visual.headlight.diffuse = [0.6, 0.6, 0.6]
    spec.visual.headlight.ambient = [0.3, 0.3, 0.3]
    spec.add_texture(
        name="grid",
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        width=512,
        height=512,
        rgb1=[0.2, 0.3, 0.4],
        rgb2=[0.1, 0.2, 0.3],
    )
    spec.add_material(name="grid", textures=["", "grid"], texrepeat=[1.0, 1.0], reflectance=0.1)
    world = spec.worldbody
    world.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0.0, 0.0, 0.05], material="grid")
    world.add_light(
        name="sun",
        pos=[0.0, 0.0, light_height],
        dir=[0.0, 0.0, -1.0],
        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
    )
    return world


def add_scene(spec: mujoco.MjSpec, p: WhippleParameters, o: ModelOptions) -> None:
    """Add the floor, light, side camera and tyre–floor contact pairs to a bicycle spec."""
    spec.modelname = "bicycle scene"
    spec.add_texture(
        name="sky",
        type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
        width=512,
        height=512,
        rgb1=[0.6, 0.75, 0.9],
        rgb2=[0.1, 0.15, 0.25],
    )
    world = add_floor(spec, names.FLOOR, light_height=6.0)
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


def format_vector(values: object) -> str:
    """Shortest round-tripping text of a float vector ("0" for zeros)."""
    out = []
    for v in np.atleast_1d(np.asarray(values, dtype=float)):
        text = repr(float(v))
        out.append(text[:-2] if text.endswith(".0") else text)
    return " ".join(out)


def bicycle_xml(p: WhippleParameters, options: ModelOptions | None = None) -> str:
    """``bicycle.xml`` with every parameter-derived number at full double precision."""
    return full_precision_xml(build_bicycle_spec(p, options))


def full_precision_xml(spec: mujoco.MjSpec) -> str:
    """The spec's MJCF with every parameter-derived number at full double precision.

    ``MjSpec.to_xml`` prints 6 significant digits and turns ``fullinertia`` into a
    rounded principal frame; the bodies' positions, inertials, joint axes and
    tyre sizes are therefore rewritten from the spec with round-tripping digits.
    """
    root = ET.fromstring(spec.to_xml())
    for body_el in root.iter("body"):
        body = spec.body(body_el.get("name"))
        body_el.set("pos", format_vector(body.pos))
        inertial = body_el.find("inertial")
        if inertial is None and body.explicitinertial:
            inertial = ET.Element("inertial")
            body_el.insert(0, inertial)  # MJCF wants <inertial> before joints and geoms
        if inertial is not None:
            inertial.attrib.clear()
            inertial.set("pos", format_vector(body.ipos))
            inertial.set("mass", format_vector(body.mass))
            if np.any(np.isnan(body.fullinertia)):
                inertial.set("diaginertia", format_vector(body.inertia))
            else:
                inertial.set("fullinertia", format_vector(body.fullinertia))
        for joint_el in body_el.findall("joint"):
            joint = spec.joint(joint_el.get("name"))
            if joint.type in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE):
                joint_el.set("pos", format_vector(joint.pos))
                joint_el.set("axis", format_vector(joint.axis))
                if "range" in joint_el.attrib:
                    joint_el.set("range", format_vector(joint.range))
        for geom_el in body_el.findall("geom"):
            geom = spec.geom(geom_el.get("name"))
            if geom.type == mujoco.mjtGeom.mjGEOM_ELLIPSOID:
                geom_el.set("size", format_vector(geom.size))
    option = root.find("option")
    if option is not None:
        option.set("gravity", format_vector(spec.option.gravity))
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="unicode") + "\n"


def scene_xml(p: WhippleParameters, options: ModelOptions | None = None) -> str:
    """``scene.xml``: includes ``bicycle.xml`` and adds only what :func:`build_scene_spec` adds."""
    return scene_xml_of(
        build_scene_spec(p, options or ModelOptions()), names.BICYCLE_XML.name, "bicycle scene"
    )


def scene_xml_of(scene_spec: mujoco.MjSpec, include: str, model_name: str) -> str:
    """A scene file that includes ``include`` and holds the scene parts of ``scene_spec``
    (visual, assets, contact pairs, and the world's non-body children)."""
    full = ET.fromstring(scene_spec.to_xml())
    scene = ET.Element("mujoco", model=model_name)
    ET.SubElement(scene, "include", file=include)
    for child in full:
        if child.tag == "worldbody":
            world = ET.SubElement(scene, "worldbody")
            world.extend(c for c in child if c.tag != "body")
        elif child.tag in ("visual", "asset", "contact"):
            scene.append(child)
    ET.indent(scene, space="  ")
    return ET.tostring(scene, encoding="unicode") + "\n"


def write_assets(p: WhippleParameters, folder: str | Path, options: ModelOptions | None = None) -> list[Path]:
    """Write ``bicycle.xml`` and ``scene.xml`` for the parameter set; return the paths."""
    o = options or ModelOptions()
    folder = Path(folder)
    bicycle = folder / names.BICYCLE_XML.name
    scene = folder / names.SCENE_XML.name
    bicycle.write_text(bicycle_xml(p, o), encoding="utf-8")
    scene.write_text(scene_xml(p, o), encoding="utf-8")
    return [bicycle, scene]
