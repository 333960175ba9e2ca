"""Parameters of the four wheeled vehicles of the steering study (Fève & Huret 1998, §IV).

One :class:`VehicleParameters` object is the single source of truth of a vehicle: it
generates the MuJoCo model (:mod:`bikesim.vehicles.model`) and the wheel layout of the
closed-form kinematics (:meth:`VehicleParameters.wheels`, :mod:`bikesim.vehicles.kinematics`).

Axes (paper axes, as in :mod:`bikesim.conventions`): the chassis frame has its origin at
the centre of the rear axle on the ground (for the articulated vehicle: of the rear
unit's axle), x forward, y right, z down; steer angles and yaw are positive to the right
(clockwise seen from above).  SI units; angles in radians.

The kinds (§IV.C–F of the seed):

* ``three-wheeler`` — two rear wheels on one axle, one steered front wheel on the
  centre line (§IV.C);
* ``articulated`` — a rear unit and a front unit, each on one axle of two wheels,
  joined by a vertical hinge (the articulation) at ``hitch_x``; steering is the
  articulation angle (§IV.D);
* ``car`` — a rigid four-wheeler, rear axle fixed, two independently steered front
  wheels (parallel or Ackermann angles, §IV.E);
* ``car-4ws`` — the same chassis with all four wheels steered (§IV.F).

Every wheel has a vertical steer (kingpin) axis through its contact point, so steering
a wheel turns it about its contact point and leaves (x, y) of the contact unchanged.

References
----------
S. Fève, A. Huret, "Vehicle steering study", degree project, École Nationale
d'Ingénieurs de Metz and Georgia Institute of Technology, 1998 (supervisor H. Lipkin).
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass

from bikesim.conventions import FloatArray
from bikesim.parameters import ParameterError
from bikesim.vehicles.kinematics import Wheel, ackermann_for_steer, four_wheel_steering

__all__ = [
    "KINDS",
    "STEERING_MODES",
    "VEHICLE_PRESETS",
    "VehicleParameters",
    "box_inertia",
    "cylinder_inertia",
]

#: The vehicle kinds, in the order of the seed's §IV.C–F.
KINDS = ("three-wheeler", "articulated", "car", "car-4ws")
#: Steering laws of :meth:`VehicleParameters.steer_angles`.
STEERING_MODES = ("ackermann", "parallel")
#: Fields that only the articulated vehicle uses (zero for the other kinds).
_ARTICULATED_FIELDS = ("hitch_x", "front_mass", "front_com_x", "front_ixx", "front_iyy", "front_izz")
#: Relative slack of the inertia triangle inequality (a thin disk sits on its limit).
_TRIANGLE_RTOL = 1e-12


@dataclass(frozen=True, kw_only=True)
class VehicleParameters:
    """A wheeled vehicle on a rigid chassis (no suspension), paper axes, SI units.

    Construction validates every rule and raises :class:`~bikesim.parameters.ParameterError`
    naming the field; nothing is clamped.  Make variants with :func:`dataclasses.replace`.
    """

    kind: str
    """One of :data:`KINDS`."""
    wheelbase: float
    """Rear axle to front axle (three-wheeler: to the front wheel's contact; articulated:
    rear unit's axle to front unit's axle with the articulation straight) [m]; > 0."""
    track: float
    """Distance between the left and right contact points of an axle [m]; > wheel_width."""
    wheel_radius: float
    """Radius of every wheel (§IV.A: all wheels have the same radius) [m]; > 0."""
    wheel_width: float
    """Width of a wheel (its inertia and the drawing; the contact is a point) [m]; > 0."""
    wheel_mass: float
    """Mass of one wheel [kg]; > 0."""
    wheel_inertia_axle: float
    """Moment of inertia of a wheel about its axle [kg m²]; > 0, <= 2 wheel_inertia_diameter."""
    wheel_inertia_diameter: float
    """Moment of inertia of a wheel about a diameter, through its centre [kg m²]; > 0."""
    chassis_mass: float
    """Chassis mass without the wheels (articulated: the rear unit's) [kg]; > 0."""
    chassis_ixx: float
    """Chassis principal moment of inertia about its centre of mass, x (roll) [kg m²]."""
    chassis_iyy: float
    """Chassis principal moment of inertia, y (pitch) [kg m²]."""
    chassis_izz: float
    """Chassis principal moment of inertia, z (yaw) [kg m²]."""
    com_x: float
    """Chassis centre of mass ahead of the rear axle, ``b`` of §V (``a = wheelbase - com_x``
    to the front axle) [m]; 0 < com_x < wheelbase (articulated: 0 < com_x < hitch_x)."""
    com_height: float
    """Chassis centre of mass above the ground [m]; > 0."""
    friction: float
    """Coulomb friction coefficient ``f`` between tyres and ground (§V.A.6.a); > 0."""
    hitch_x: float = 0.0
    """Articulated only: the articulation hinge ahead of the rear axle [m];
    wheel_radius < hitch_x < wheelbase - wheel_radius.  Zero for the other kinds."""
    front_mass: float = 0.0
    """Articulated only: mass of the front unit without its wheels [kg]; > 0."""
    front_com_x: float = 0.0
    """Articulated only: the front unit's centre of mass ahead of the rear axle, articulation
    straight [m]; hitch_x < front_com_x < wheelbase.  Its height is ``com_height``."""
    front_ixx: float = 0.0
    """Articulated only: front unit principal moment of inertia, x [kg m²]."""
    front_iyy: float = 0.0
    """Articulated only: front unit principal moment of inertia, y [kg m²]."""
    front_izz: float = 0.0
    """Articulated only: front unit principal moment of inertia, z [kg m²]."""

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ParameterError(f"kind: must be one of {', '.join(KINDS)}, got {self.kind!r}")
        for f in dataclasses.fields(self):
            if f.name == "kind":
                continue
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                raise ParameterError(f"{f.name}: must be a real number, got {type(value).__name__} {value!r}")
            number = float(value)
            if not math.isfinite(number):
                raise ParameterError(f"{f.name}: must be finite, got {value!r}")
            object.__setattr__(self, f.name, number)
        self._validate()

    # -- validation ---------------------------------------------------------------------

    def _validate(self) -> None:
        positive = [
            "wheelbase", "track", "wheel_radius", "wheel_width", "wheel_mass", "chassis_mass",
            "com_height", "friction",
        ]  # fmt: skip
        for name in positive:
            if not getattr(self, name) > 0.0:
                raise ParameterError(f"{name}: must be > 0, got {getattr(self, name)!r}")
        _check_inertia(
            "wheel_inertia_diameter, wheel_inertia_axle",
            (self.wheel_inertia_diameter, self.wheel_inertia_axle, self.wheel_inertia_diameter),
        )
        _check_inertia(
            "chassis_ixx, chassis_iyy, chassis_izz", (self.chassis_ixx, self.chassis_iyy, self.chassis_izz)
        )
        if not self.track > self.wheel_width:
            raise ParameterError(
                f"track: the wheels of an axle overlap: track ({self.track!r} m) must be > wheel_width "
                f"({self.wheel_width!r} m)"
            )
        if self.kind == "articulated":
            self._validate_articulated()
        else:
            for name in _ARTICULATED_FIELDS:
                if getattr(self, name) != 0.0:
                    raise ParameterError(
                        f"{name}: applies only to kind 'articulated'; must be 0 for {self.kind!r}"
                    )
            if not self.wheelbase > 2.0 * self.wheel_radius:
                raise ParameterError(
                    f"wheelbase: the front and rear wheels overlap: wheelbase ({self.wheelbase!r} m) must be "
                    f"> 2 wheel_radius ({2.0 * self.wheel_radius!r} m)"
                )
            if not 0.0 < self.com_x < self.wheelbase:
                raise ParameterError(
                    f"com_x: the centre of mass must lie between the axles, 0 < com_x < wheelbase "
                    f"({self.wheelbase!r} m), got {self.com_x!r}"
                )

    def _validate_articulated(self) -> None:
        r = self.wheel_radius
        if not r < self.hitch_x < self.wheelbase - r:
            raise ParameterError(
                f"hitch_x: the articulation must clear both axles' wheels, wheel_radius < hitch_x < "
                f"wheelbase - wheel_radius ({r!r} .. {self.wheelbase - r!r} m), got {self.hitch_x!r}"
            )
        if not self.front_mass > 0.0:
            raise ParameterError(f"front_mass: must be > 0 for kind 'articulated', got {self.front_mass!r}")
        _check_inertia("front_ixx, front_iyy, front_izz", (self.front_ixx, self.front_iyy, self.front_izz))
        if not 0.0 < self.com_x < self.hitch_x:
            raise ParameterError(
                f"com_x: the rear unit's centre of mass must lie between its axle and the articulation, "
                f"0 < com_x < hitch_x ({self.hitch_x!r} m), got {self.com_x!r}"
            )
        if not self.hitch_x < self.front_com_x < self.wheelbase:
            raise ParameterError(
                f"front_com_x: the front unit's centre of mass must lie between the articulation and its "
                f"axle, hitch_x < front_com_x < wheelbase ({self.hitch_x!r} .. {self.wheelbase!r} m), "
                f"got {self.front_com_x!r}"
            )

    # -- layout -------------------------------------------------------------------------

    @property
    def wheel_names(self) -> tuple[str, ...]:
        """The wheels, in the order of :meth:`wheels` and of every per-wheel array."""
        if self.kind == "three-wheeler":
            return ("rear_left", "rear_right", "front")
        return ("rear_left", "rear_right", "front_left", "front_right")

    @property
    def steer_names(self) -> tuple[str, ...]:
        """The steer inputs, in the order of ``steer_angles``: a wheel's name for a steered
        wheel, ``articulation`` for the articulated vehicle's hinge."""
        return {
            "three-wheeler": ("front",),
            "articulated": ("articulation",),
            "car": ("front_left", "front_right"),
            "car-4ws": ("front_left", "front_right", "rear_left", "rear_right"),
        }[self.kind]

    @property
    def driven_wheels(self) -> tuple[str, ...]:
        """The wheels with a drive motor: the rear axle's (an open differential: equal torques)."""
        return ("rear_left", "rear_right")

    @property
    def total_mass(self) -> float:
        """Chassis (both units) plus wheels [kg]."""
        return self.chassis_mass + self.front_mass + len(self.wheel_names) * self.wheel_mass

    def wheels(self, steer_angles: Sequence[float] | FloatArray | None = None) -> list[Wheel]:
        """The wheels' contact points and headings in the chassis frame, for ``steer_angles``.

        ``steer_angles`` follows :attr:`steer_names` [rad] (default all zero).  For the
        articulated vehicle the front unit's wheels are turned with the hinge: their
        positions and headings follow the articulation angle.
        """
        angles = self._check_steer(steer_angles)
        half = 0.5 * self.track
        L = self.wheelbase
        if self.kind == "articulated":
            (gamma,) = angles
            c, s = math.cos(gamma), math.sin(gamma)
            out = [Wheel("rear_left", 0.0, -half), Wheel("rear_right", 0.0, half)]
            for name, dy in (("front_left", -half), ("front_right", half)):
                dx = L - self.hitch_x
                out.append(Wheel(name, self.hitch_x + c * dx - s * dy, s * dx + c * dy, gamma))
            return out
        base = {
            "rear_left": (0.0, -half),
            "rear_right": (0.0, half),
            "front_left": (L, -half),
            "front_right": (L, half),
            "front": (L, 0.0),
        }
        steer = dict(zip(self.steer_names, angles, strict=True))
        return [Wheel(name, *base[name], steer.get(name, 0.0)) for name in self.wheel_names]

    def steer_angles(self, steer: float, steering: str = "ackermann") -> tuple[float, ...]:
        """The steer inputs (:attr:`steer_names` order) [rad] for a commanded steer angle.

        ``steer`` [rad] is the three-wheeler's front wheel angle, the articulation angle,
        or, for the cars, the angle of the virtual centre-line front wheel (the bicycle
        equivalent).  ``steering``:

        * ``"ackermann"``: every wheel axis through one point (§IV.E.2.b, §IV.F.2.b) —
          :func:`~bikesim.vehicles.kinematics.ackermann_for_steer` (car; the point on the
          rear axle line) and the counter-phase
          :func:`~bikesim.vehicles.kinematics.four_wheel_steering` (car-4ws; the point on
          the lateral line midway between the axles);
        * ``"parallel"``: the wheels of each steered axle parallel (§IV.E.2.a, §IV.F.2.a):
          car (steer, steer); car-4ws (steer, steer, -steer, -steer).  Only for the cars:
          the three-wheeler and the articulated vehicle have one steer input.
        """
        if steering not in STEERING_MODES:
            raise ParameterError(f"steering: must be one of {', '.join(STEERING_MODES)}, got {steering!r}")
        if not (math.isfinite(steer) and abs(steer) < 0.5 * math.pi):
            raise ParameterError(f"steer: must be finite with |steer| < pi/2, got {steer!r}")
        if self.kind in ("three-wheeler", "articulated"):
            if steering == "parallel":
                raise ParameterError(
                    f"steering: 'parallel' applies only to kinds car and car-4ws; {self.kind!r} has one "
                    "steer input, so its axes always meet (ackermann)"
                )
            return (float(steer),)
        if self.kind == "car":
            if steering == "parallel":
                return (float(steer), float(steer))
            return ackermann_for_steer(self.wheelbase, self.track, steer)
        if steering == "ackermann":
            angles = four_wheel_steering(self.wheelbase, self.track, steer, "counter-phase")
        else:
            angles = four_wheel_steering(self.wheelbase, self.track, steer, "parallel")
        return tuple(float(a) for a in angles)

    def _check_steer(self, steer_angles: Sequence[float] | FloatArray | None) -> tuple[float, ...]:
        n = len(self.steer_names)
        if steer_angles is None:
            return (0.0,) * n
        angles = tuple(float(a) for a in steer_angles)
        if len(angles) != n:
            raise ParameterError(
                f"steer_angles: {self.kind!r} takes {n} ({', '.join(self.steer_names)}), got {len(angles)}"
            )
        for name, a in zip(self.steer_names, angles, strict=True):
            if not (math.isfinite(a) and abs(a) < 0.5 * math.pi):
                raise ParameterError(f"steer_angles: {name} must be finite with |angle| < pi/2, got {a!r}")
        return angles


def _check_inertia(fields: str, principal: tuple[float, float, float]) -> None:
    """Positive principal moments that obey the triangle inequality."""
    moments = sorted(principal)
    if not moments[0] > 0.0:
        raise ParameterError(
            f"{fields}: principal moments must be > 0, got {', '.join(map(repr, principal))}"
        )
    if moments[0] + moments[1] < moments[2] * (1.0 - _TRIANGLE_RTOL):
        raise ParameterError(
            f"{fields}: principal moments {', '.join(f'{p:.6g}' for p in principal)} kg m² break the "
            "triangle inequality (each must be <= the sum of the other two)"
        )


def cylinder_inertia(mass: float, radius: float, width: float) -> tuple[float, float]:
    """(about the axle, about a diameter) of a solid cylinder [kg m²]:
    ``m r²/2`` and ``m (3 r² + w²)/12``."""
    return 0.5 * mass * radius**2, mass * (3.0 * radius**2 + width**2) / 12.0


def box_inertia(mass: float, length: float, width: float, height: float) -> tuple[float, float, float]:
    """Principal moments (x, y, z) of a solid box with sides along x, y, z [kg m²]."""
    return (
        mass * (width**2 + height**2) / 12.0,
        mass * (length**2 + height**2) / 12.0,
        mass * (length**2 + width**2) / 12.0,
    )


# -- presets ------------------------------------------------------------------------------

#: The seed's wheel (§VI.C): radius 0.2 m, friction coefficient 1, rolled at 2 m/s.
_WHEEL_RADIUS = 0.2
_FRICTION = 1.0
#: Chosen (not in the seed): a 0.08 m wide, 4 kg solid wheel.
_WHEEL_WIDTH = 0.08
_WHEEL_MASS = 4.0
#: Chosen: a small vehicle on the seed's wheels — wheelbase 1.6 m, track 1.2 m.
_WHEELBASE = 1.6
_TRACK = 1.2
#: Chosen: a 150 kg chassis drawn as a 2.0 × 1.1 × 0.3 m solid box, centre of mass
#: 0.7 m ahead of the rear axle (front load share b/(a+b) = 0.4375) and 0.35 m high.
_CHASSIS_MASS = 150.0
_CHASSIS_BOX = (2.0, 1.1, 0.3)
_COM_X = 0.7
_COM_HEIGHT = 0.35


def _preset(kind: str, **changes: float) -> VehicleParameters:
    axle, diameter = cylinder_inertia(_WHEEL_MASS, _WHEEL_RADIUS, _WHEEL_WIDTH)
    mass = changes.pop("chassis_mass", _CHASSIS_MASS)
    box = (changes.pop("box_length", _CHASSIS_BOX[0]), _CHASSIS_BOX[1], _CHASSIS_BOX[2])
    ixx, iyy, izz = box_inertia(mass, *box)
    values: dict[str, float] = {
        "wheelbase": _WHEELBASE,
        "track": _TRACK,
        "wheel_radius": _WHEEL_RADIUS,
        "wheel_width": _WHEEL_WIDTH,
        "wheel_mass": _WHEEL_MASS,
        "wheel_inertia_axle": axle,
        "wheel_inertia_diameter": diameter,
        "chassis_mass": mass,
        "chassis_ixx": ixx,
        "chassis_iyy": iyy,
        "chassis_izz": izz,
        "com_x": _COM_X,
        "com_height": _COM_HEIGHT,
        "friction": _FRICTION,
    }
    values.update(changes)
    return VehicleParameters(kind=kind, **values)


def _articulated() -> VehicleParameters:
    # Two 100 kg units, each drawn as a 1.2 × 1.1 × 0.3 m box centred 0.6 m from the
    # 1.0 m-long articulation arm ends: wheelbase 2.0 m, hinge midway.
    unit_mass, unit_box = 100.0, (1.2, _CHASSIS_BOX[1], _CHASSIS_BOX[2])
    fxx, fyy, fzz = box_inertia(unit_mass, *unit_box)
    return _preset(
        "articulated",
        wheelbase=2.0,
        chassis_mass=unit_mass,
        box_length=unit_box[0],
        com_x=0.4,
        hitch_x=1.0,
        front_mass=unit_mass,
        front_com_x=1.6,
        front_ixx=fxx,
        front_iyy=fyy,
        front_izz=fzz,
    )


VEHICLE_PRESETS: dict[str, VehicleParameters] = {
    "three-wheeler": _preset("three-wheeler", chassis_mass=120.0, com_x=0.6),
    "articulated": _articulated(),
    "car": _preset("car"),
    "car-4ws": _preset("car-4ws"),
}
"""The documented vehicles, keyed by kind.  From the seed: the wheel radius (0.2 m) and
the friction coefficient (1) of its Working Model runs (§VI.C–D).  Chosen for bikesim
(the seed gives no dimensions): a 1.6 m × 1.2 m small vehicle with 4 kg solid wheels and a
150 kg box chassis (three-wheeler 120 kg; articulated: two 100 kg units, 2.0 m wheelbase,
the articulation midway).  Inertias are computed from the solid shapes
(:func:`cylinder_inertia`, :func:`box_inertia`)."""
