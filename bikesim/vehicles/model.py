"""Build the MuJoCo vehicles of the steering study from a parameter set with :class:`mujoco.MjSpec`.

The only module of :mod:`bikesim.vehicles` that knows MJCF.  Every number comes from a
:class:`~bikesim.vehicles.parameters.VehicleParameters` object or from
:class:`VehicleOptions`, whose contact and solver defaults are the bicycle's tuned fast
mode (:class:`bikesim.model.ModelOptions`, measured in ``docs/rolling_contact.md``):
thin ellipsoid tyres, explicit tyre–floor contact pairs with condim 3, elliptic cones,
impratio 100, ``implicitfast`` at 0.25 ms.

Model tree (MuJoCo frame: x forward, y left, z up; ``assets/vehicles/README.md``)::

    world
    └── chassis            free joint; origin at the rear axle centre, wheel-centre height
        ├── <w>_wheel      for each wheel w: [hinge "<w>_steer" about -z if steered],
        │                  hinge "<w>_spin" about +y; inertial = wheel; tyre "<w>_tyre"
        └── front_unit     articulated only: hinge "articulation" about -z at hitch_x;
            └── front_left_wheel, front_right_wheel

A steered wheel carries both hinges in one body: MuJoCo applies them in order, so the
spin axis turns with the steer angle, and the vertical steer axis passes through the
wheel centre and the contact point (no scrub radius).  The steer hinges' axes point
down, so ``qpos[<w>_steer]`` is the paper's steer angle (positive to the right).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from bikesim.conventions import WHEEL_AXIS_MUJOCO, point_to_mujoco
from bikesim.model import (
    ModelOptions,
    add_floor,
    add_joint_motor,
    format_vector,
    full_precision_xml,
    new_rolling_spec,
    scene_xml_of,
)
from bikesim.parameters import ParameterError
from bikesim.vehicles import names
from bikesim.vehicles.parameters import KINDS, VehicleParameters

__all__ = [
    "VehicleOptions",
    "add_vehicle_scene",
    "build_vehicle_scene_spec",
    "build_vehicle_spec",
    "build_wheel_rig_spec",
    "vehicle_scene_xml",
    "vehicle_xml",
    "write_vehicle_assets",
]

_DEFAULTS = ModelOptions()


@dataclass(frozen=True, kw_only=True)
class VehicleOptions:
    """Settings of the vehicle MJCF that are not vehicle parameters.

    The contact and solver defaults are the bicycle's fast-mode values
    (:class:`bikesim.model.ModelOptions`, ``docs/rolling_contact.md``); the tyre–ground
    friction coefficient is the vehicle's own :attr:`VehicleParameters.friction`.
    """

    timestep: float = _DEFAULTS.timestep
    """Physics timestep [s]."""
    integrator: str = _DEFAULTS.integrator
    """MuJoCo integrator: euler, implicitfast, implicit or rk4."""
    tyre_half_width: float = _DEFAULTS.tyre_half_width
    """Thin semi-axis of the ellipsoid tyres [m] (the contact is one smooth point)."""
    solref_normal: float = _DEFAULTS.solref_normal
    """Time constant of the normal contact rows [s] (critically damped)."""
    solref_friction: float | None = _DEFAULTS.solref_friction
    """Time constant of the friction rows [s]; ``None`` = 2 × timestep (refsafe's minimum)."""
    impratio: float = _DEFAULTS.impratio
    """Ratio of friction-to-normal constraint impedance (elliptic cones)."""
    solver_tolerance: float = _DEFAULTS.solver_tolerance
    solver_iterations: int = _DEFAULTS.solver_iterations
    gravity: float = 9.81
    """Gravitational acceleration [m/s²], acting down."""
    drive_torque_limit: float = 200.0
    """Control range of each drive motor, ± [N m]."""
    steer_bandwidth: float = 200.0
    """Natural frequency of the steer position servos [rad/s] (critically damped; the gain
    is ``I ω²`` with I the steered inertia about the steer axis, so any angle is held)."""

    def __post_init__(self) -> None:
        # The bicycle's rules for the shared settings (refsafe, positivity, integrator names).
        self.contact_options()
        for name in ("gravity", "drive_torque_limit", "steer_bandwidth"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ParameterError(f"{name}: must be a finite number > 0, got {value!r}")
        if self.steer_bandwidth * self.timestep >= 0.5:
            raise ParameterError(
                f"steer_bandwidth: the steer servo must be resolved by the timestep, steer_bandwidth × "
                f"timestep < 0.5, got {self.steer_bandwidth!r} × {self.timestep!r}"
            )

    def contact_options(self) -> ModelOptions:
        """These settings as the bicycle's :class:`~bikesim.model.ModelOptions` (validated there)."""
        return ModelOptions(
            timestep=self.timestep,
            integrator=self.integrator,
            tyre_half_width=self.tyre_half_width,
            solref_normal=self.solref_normal,
            solref_friction=self.solref_friction,
            impratio=self.impratio,
            solver_tolerance=self.solver_tolerance,
            solver_iterations=self.solver_iterations,
        )

    @property
    def friction_timeconst(self) -> float:
        return self.solref_friction if self.solref_friction is not None else 2.0 * self.timestep


def build_vehicle_spec(params: VehicleParameters, options: VehicleOptions | None = None) -> mujoco.MjSpec:
    """The vehicle alone (no floor): chassis, wheels, steer servos and drive motors."""
    p, o = params, options or VehicleOptions()
    spec = _new_spec(p, o, p.kind)

    r = p.wheel_radius
    chassis = spec.worldbody.add_body(name=names.CHASSIS, pos=[0.0, 0.0, r])
    chassis.add_freejoint(name=names.CHASSIS)
    _inertial(
        chassis,
        p.chassis_mass,
        [p.com_x, 0.0, p.com_height - r],
        (p.chassis_ixx, p.chassis_iyy, p.chassis_izz),
    )
    visual = spec.find_default("visual")
    front_end = p.hitch_x if p.kind == "articulated" else p.wheelbase
    _box(chassis, visual, "chassis_body", -r, front_end + r, p.track - p.wheel_width - 0.02, p.com_height - r)
    chassis.add_camera(
        name=names.TRACKING_CAMERA,
        mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM,
        pos=[-3.0, -4.0, 2.5],
        xyaxes=[0.8, -0.6, 0.0, 0.3, 0.4, 0.866],
    )

    steered = set(p.steer_names)
    rear_wheels = [w for w in p.wheels() if p.kind != "articulated" or w.name.startswith("rear")]
    for wheel in rear_wheels:
        _add_wheel(
            spec, chassis, p, o, wheel.name, point_to_mujoco(wheel.x, wheel.y, 0.0), wheel.name in steered
        )
    if p.kind == "articulated":
        unit = chassis.add_body(name=names.FRONT_UNIT, pos=[p.hitch_x, 0.0, 0.0])
        unit.add_joint(name=names.ARTICULATION, type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0.0, 0.0, -1.0])
        _inertial(
            unit,
            p.front_mass,
            [p.front_com_x - p.hitch_x, 0.0, p.com_height - r],
            (p.front_ixx, p.front_iyy, p.front_izz),
        )
        width = p.track - p.wheel_width - 0.02
        _box(unit, visual, "front_unit_body", 0.0, p.wheelbase - p.hitch_x + r, width, p.com_height - r)
        for wheel in p.wheels():
            if wheel.name.startswith("front"):
                centre = point_to_mujoco(wheel.x - p.hitch_x, wheel.y, 0.0)
                _add_wheel(spec, unit, p, o, wheel.name, centre, steered=False)

    for steer in p.steer_names:
        gain = steer_inertia(p, steer) * o.steer_bandwidth**2
        damping = 2.0 * steer_inertia(p, steer) * o.steer_bandwidth
        spec.add_actuator(
            name=names.steer_actuator(steer),
            target=names.steer_joint(steer),
            trntype=mujoco.mjtTrn.mjTRN_JOINT,
            gaintype=mujoco.mjtGain.mjGAIN_FIXED,
            gainprm=[gain] + [0.0] * 9,
            biastype=mujoco.mjtBias.mjBIAS_AFFINE,
            biasprm=[0.0, -gain, -damping] + [0.0] * 7,
            ctrlrange=[-0.5 * math.pi, 0.5 * math.pi],
            ctrllimited=mujoco.mjtLimited.mjLIMITED_TRUE,
        )
    for wheel_name in p.driven_wheels:
        add_joint_motor(
            spec, names.drive_motor(wheel_name), names.spin_joint(wheel_name), o.drive_torque_limit
        )
    return spec


def _new_spec(p: VehicleParameters, o: VehicleOptions, name: str) -> mujoco.MjSpec:
    """An empty spec with the compiler, solver and contact options and the default classes."""
    if o.tyre_half_width >= 0.5 * p.wheel_radius:
        raise ParameterError("tyre_half_width: must be < half the wheel radius")
    return new_rolling_spec(
        name,
        timestep=o.timestep,
        integrator=o.integrator,
        impratio=o.impratio,
        tolerance=o.solver_tolerance,
        iterations=o.solver_iterations,
        gravity=np.array([0.0, 0.0, -o.gravity]),
    )


def steer_inertia(p: VehicleParameters, steer: str) -> float:
    """Inertia about a steer axis of what it turns [kg m²]: a wheel about its vertical
    diameter, or (articulation) the front unit and its wheels about the hinge."""
    if steer != names.ARTICULATION:
        return p.wheel_inertia_diameter
    arm = p.wheelbase - p.hitch_x
    unit = p.front_izz + p.front_mass * (p.front_com_x - p.hitch_x) ** 2
    wheels = 2.0 * (p.wheel_inertia_diameter + p.wheel_mass * (arm**2 + (0.5 * p.track) ** 2))
    return unit + wheels


def _inertial(
    body: mujoco.MjsBody, mass: float, com: list[float], principal: tuple[float, float, float]
) -> None:
    """Explicit inertial; ``com`` in MuJoCo axes, principal moments along the body axes
    (a diagonal tensor is the same in the paper's and MuJoCo's axes)."""
    body.explicitinertial = True
    body.mass = mass
    body.ipos = com
    body.inertia = list(principal)


def _box(
    body: mujoco.MjsBody, cls: mujoco.MjsDefault, name: str, x0: float, x1: float, width: float, height: float
) -> None:
    """A visual slab from x0 to x1 (body frame), ``width`` wide, centred at ``height``."""
    body.add_geom(
        default=cls,
        name=name,
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[0.5 * (x1 - x0), 0.5 * width, 0.05],
        pos=[0.5 * (x0 + x1), 0.0, height],
        rgba=[0.55, 0.6, 0.7, 0.6],
    )


def _add_wheel(
    spec: mujoco.MjSpec,
    parent: mujoco.MjsBody,
    p: VehicleParameters,
    o: VehicleOptions,
    name: str,
    centre: object,
    steered: bool,
) -> None:
    """A wheel centred at ``centre`` (parent frame, MuJoCo axes), spinning about +y."""
    wheel = parent.add_body(name=names.wheel_body(name), pos=np.asarray(centre, dtype=float))
    if steered:
        wheel.add_joint(name=names.steer_joint(name), type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0.0, 0.0, -1.0])
    wheel.add_joint(name=names.spin_joint(name), type=mujoco.mjtJoint.mjJNT_HINGE, axis=WHEEL_AXIS_MUJOCO)
    d = p.wheel_inertia_diameter
    _inertial(wheel, p.wheel_mass, [0.0, 0.0, 0.0], (d, p.wheel_inertia_axle, d))
    r, half = p.wheel_radius, 0.5 * p.wheel_width
    wheel.add_geom(
        default=spec.find_default("tyre"), name=names.tyre_geom(name), size=[r, o.tyre_half_width, r]
    )
    wheel.add_geom(
        default=spec.find_default("visual"),
        name=f"{name}_rim",
        type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[0.98 * r, 0.0, 0.0],
        fromto=[0.0, -half, 0.0, 0.0, half, 0.0],
        rgba=[0.2, 0.2, 0.2, 0.5],
    )
    wheel.add_geom(
        default=spec.find_default("visual"),
        name=f"{name}_spoke",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[0.9 * r, 0.52 * half + 0.002, 0.02],
        rgba=[0.9, 0.6, 0.2, 1.0],
    )


def add_vehicle_scene(
    spec: mujoco.MjSpec, params: VehicleParameters, options: VehicleOptions | None = None
) -> None:
    """Add the floor, light, a top camera and the tyre–floor contact pairs (friction f)."""
    o = options or VehicleOptions()
    spec.modelname = f"{params.kind} scene"
    _add_floor(spec, params)
    for wheel in params.wheel_names:
        _add_pair(spec, params, o, wheel)


def _add_floor(spec: mujoco.MjSpec, p: VehicleParameters) -> None:
    world = add_floor(spec, names.FLOOR, light_height=10.0)
    world.add_camera(
        name=names.TOP_CAMERA, pos=[0.5 * p.wheelbase, 0.0, 12.0], xyaxes=[1.0, 0.0, 0.0, 0.0, 1.0, 0.0]
    )


def _add_pair(spec: mujoco.MjSpec, p: VehicleParameters, o: VehicleOptions, wheel: str) -> None:
    """The explicit tyre–floor contact of one wheel: condim 3, Coulomb friction ``p.friction``."""
    f = p.friction
    spec.add_pair(
        name=f"{names.tyre_geom(wheel)}_floor",
        geomname1=names.tyre_geom(wheel),
        geomname2=names.FLOOR,
        condim=3,
        friction=[f, f, 0.0, 0.0, 0.0],
        solref=[o.solref_normal, 1.0],
        solreffriction=[o.friction_timeconst, 1.0],
    )


def build_wheel_rig_spec(params: VehicleParameters, options: VehicleOptions | None = None) -> mujoco.MjSpec:
    """One of the vehicle's wheels alone, kept upright: the energy experiment of seed §VI.C.

    A lone rolling wheel falls over (its lean is unstable at 2 m/s), so the wheel carries
    an ideal guide: its body has slides along world x, y and z and a hinge about the
    vertical, then its spin hinge — it can move, bounce and turn freely, but it cannot
    lean or pitch, as if its axle were held by a massless carrier that stays vertical.
    The guide adds no mass and does no work.  Floor, light and the tyre–floor pair as
    :func:`add_vehicle_scene` (friction ``params.friction``).
    """
    p, o = params, options or VehicleOptions()
    spec = _new_spec(p, o, "wheel rig")
    wheel = spec.worldbody.add_body(name=names.wheel_body(names.WHEEL_RIG), pos=[0.0, 0.0, p.wheel_radius])
    for name, kind, axis in (
        ("rig_x", mujoco.mjtJoint.mjJNT_SLIDE, [1.0, 0.0, 0.0]),
        ("rig_y", mujoco.mjtJoint.mjJNT_SLIDE, [0.0, 1.0, 0.0]),
        ("rig_z", mujoco.mjtJoint.mjJNT_SLIDE, [0.0, 0.0, 1.0]),
        ("rig_yaw", mujoco.mjtJoint.mjJNT_HINGE, [0.0, 0.0, -1.0]),
    ):
        wheel.add_joint(name=name, type=kind, axis=axis)
    wheel.add_joint(
        name=names.spin_joint(names.WHEEL_RIG), type=mujoco.mjtJoint.mjJNT_HINGE, axis=WHEEL_AXIS_MUJOCO
    )
    d = p.wheel_inertia_diameter
    _inertial(wheel, p.wheel_mass, [0.0, 0.0, 0.0], (d, p.wheel_inertia_axle, d))
    r = p.wheel_radius
    wheel.add_geom(
        default=spec.find_default("tyre"),
        name=names.tyre_geom(names.WHEEL_RIG),
        size=[r, o.tyre_half_width, r],
    )
    _add_floor(spec, p)
    _add_pair(spec, p, o, names.WHEEL_RIG)
    return spec


def build_vehicle_scene_spec(
    params: VehicleParameters, options: VehicleOptions | None = None
) -> mujoco.MjSpec:
    """The vehicle plus its scene (what :class:`~bikesim.vehicles.sim.VehicleSimulation` compiles)."""
    spec = build_vehicle_spec(params, options)
    add_vehicle_scene(spec, params, options)
    return spec


def vehicle_xml(params: VehicleParameters, options: VehicleOptions | None = None) -> str:
    """``<kind>.xml`` with every parameter-derived number at full double precision.

    :func:`bikesim.model.full_precision_xml` rewrites bodies, inertials, joints and tyres;
    the actuator gains, bias terms and control ranges and the plain geoms' sizes and
    positions (which ``MjSpec.to_xml`` prints with 6 digits) are rewritten here.
    """
    spec = build_vehicle_spec(params, options)
    root = ET.fromstring(full_precision_xml(spec))
    for geom_el in root.iter("geom"):
        name = geom_el.get("name")
        geom = spec.geom(name) if name else None
        if geom is not None and np.isnan(geom.fromto[0]):
            geom_el.set("size", format_vector(np.trim_zeros(np.asarray(geom.size), "b")))
            if "pos" in geom_el.attrib:
                geom_el.set("pos", format_vector(geom.pos))
        elif geom is not None:  # written back as fromto (to_xml turns it into a rounded quat)
            geom_el.attrib.pop("quat", None)
            geom_el.set("size", format_vector(geom.size[0:1]))
            geom_el.set("fromto", format_vector(geom.fromto))
    for act_el in root.iter("general"):
        act = spec.actuator(act_el.get("name"))
        act_el.set("ctrlrange", format_vector(act.ctrlrange))
        for attr in ("gainprm", "biasprm"):
            if attr in act_el.attrib:
                act_el.set(attr, format_vector(np.trim_zeros(np.asarray(getattr(act, attr)), "b")))
    option = root.find("option")
    if option is not None:
        option.set("timestep", format_vector(spec.option.timestep))
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="unicode") + "\n"


def vehicle_scene_xml(params: VehicleParameters, options: VehicleOptions | None = None) -> str:
    """``scene_<kind>.xml``: includes ``<kind>.xml`` and adds what :func:`add_vehicle_scene` adds."""
    spec = build_vehicle_scene_spec(params, options)
    return scene_xml_of(spec, names.vehicle_file(params.kind).name, f"{params.kind} scene")


def write_vehicle_assets(
    presets: dict[str, VehicleParameters], folder: str | Path, options: VehicleOptions | None = None
) -> list[Path]:
    """Write ``<kind>.xml`` and ``scene_<kind>.xml`` for each preset; return the paths."""
    folder = Path(folder)
    out = []
    for kind in KINDS:
        if kind not in presets:
            continue
        p = presets[kind]
        vehicle = folder / names.vehicle_file(kind).name
        scene = folder / names.scene_file(kind).name
        vehicle.write_text(vehicle_xml(p, options), encoding="utf-8")
        scene.write_text(vehicle_scene_xml(p, options), encoding="utf-8")
        out += [vehicle, scene]
    return out
