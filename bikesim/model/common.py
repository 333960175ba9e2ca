"""What every bikesim model shares: model options, the rolling-contact spec, motors, floor, MJCF text.

The bicycle (:mod:`~bikesim.model.bicycle`), the unmanned bicycle
(:mod:`~bikesim.model.unmanned`) and the steering study's vehicles
(:mod:`bikesim.vehicles.model`) are built on :func:`new_rolling_spec`: radians, explicit
inertials, no collisions but the explicit tyre–floor pairs, elliptic cones, Newton.
:class:`ModelOptions` holds the contact and solver settings that are not bicycle parameters,
with the measurements that chose them in ``docs/rolling_contact.md``.  MjSpec prints 6
significant digits, so :func:`full_precision_xml` rewrites every parameter-derived number
at full double precision: a committed file compiles to the built model bit for bit.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from typing import Any

import mujoco
import numpy as np

from bikesim.model.options import ModelOptions

__all__ = [
    "INTEGRATORS",
    "ModelOptions",
    "add_builtin_texture",
    "add_floor",
    "add_joint_motor",
    "add_rolling_defaults",
    "format_vector",
    "full_precision_xml",
    "new_rolling_spec",
    "scene_xml_of",
]

#: MuJoCo's integrator of each name that :class:`ModelOptions` accepts.
INTEGRATORS = {
    "euler": mujoco.mjtIntegrator.mjINT_EULER,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
    "rk4": mujoco.mjtIntegrator.mjINT_RK4,
}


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


def add_joint_motor(spec: mujoco.MjSpec, name: str, joint: str, limit: float) -> None:
    """A direct-drive actuator on ``joint`` (force or torque = control) limited to ± ``limit``."""
    spec.add_actuator(
        name=name,
        target=joint,
        trntype=mujoco.mjtTrn.mjTRN_JOINT,
        ctrlrange=[-limit, limit],
        ctrllimited=mujoco.mjtLimited.mjLIMITED_TRUE,
    )


def add_builtin_texture(
    spec: mujoco.MjSpec, name: str, kind: Any, builtin: Any, rgb1: list[float], rgb2: list[float]
) -> None:
    """A 512 × 512 texture ``name`` of MuJoCo's ``builtin`` pattern in two colours."""
    spec.add_texture(name=name, type=kind, builtin=builtin, width=512, height=512, rgb1=rgb1, rgb2=rgb2)


def add_floor(spec: mujoco.MjSpec, name: str, light_height: float, textures: bool = True) -> mujoco.MjsBody:
    """A checkered ground plane ``name`` (z = 0; plain without ``textures``), head light and
    an overhead sun at ``light_height`` [m]; returns the world body."""
    spec.visual.headlight.diffuse = [0.6, 0.6, 0.6]
    spec.visual.headlight.ambient = [0.3, 0.3, 0.3]
    if textures:
        flat, checker = mujoco.mjtTexture.mjTEXTURE_2D, mujoco.mjtBuiltin.mjBUILTIN_CHECKER
        add_builtin_texture(spec, "grid", flat, checker, [0.2, 0.3, 0.4], [0.1, 0.2, 0.3])
        spec.add_material(name="grid", textures=["", "grid"], texrepeat=[1.0, 1.0], reflectance=0.1)
    else:
        spec.add_material(name="grid", rgba=[0.15, 0.25, 0.35, 1.0], reflectance=0.1)
    world = spec.worldbody
    world.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0.0, 0.0, 0.05], material="grid")
    world.add_light(
        name="sun",
        pos=[0.0, 0.0, light_height],
        dir=[0.0, 0.0, -1.0],
        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
    )
    return world


def format_vector(values: object) -> str:
    """Shortest round-tripping text of a float vector ("0" for zeros)."""
    out = []
    for v in np.atleast_1d(np.asarray(values, dtype=float)):
        text = repr(float(v))
        out.append(text[:-2] if text.endswith(".0") else text)
    return " ".join(out)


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
