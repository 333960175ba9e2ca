"""Closed-form planar kinematics of wheeled vehicles without slip (Feve & Huret 1998, §IV).

Conventions (the shared ``bikesim.vehicles`` axes): the chassis frame and the ground frame
are both paper axes seen from above — x forward, y right, z down — so a yaw rate ψ̇ > 0
turns the vehicle to the right (clockwise seen from above) and a steer angle > 0 points a
wheel to the right.  The chassis origin is the centre of the rear axle (for the
articulated vehicle, of the rear unit's axle).  Angles are in rad, lengths in m.

A wheel is its ground-contact point ``(x, y)`` in the chassis frame and its heading
``steer`` (the angle of the wheel's ground line from the chassis x axis); its *axis* is the
ground line through the contact point perpendicular to the heading.  With heading
``h = (cos s, sin s)`` and axis direction ``n = (−sin s, cos s)``:

* a chassis turning at ψ̇ about a point ``I`` moves a point ``c`` at ``ψ̇ (−(c−I)_y, (c−I)_x)``
  (ẑ × (x, y) = (−y, x) with z down), so the contact point rolls without slip exactly
  when ``h · (I − c) = 0``: the axis passes through ``I`` (seed §IV.B — the equation of the
  PDF is garbled; this is its content reconstructed from the rigid-body velocity field);
* the required rolling speed of the wheel is ``h · v_c = ψ̇ (c−I) × h`` (planar cross
  product), so wheels at different distances from ``I`` turn at different rates — the
  "differential requirement" of §IV.C–E;
* the slip velocity of the material contact point of a free-rolling wheel is its lateral
  component ``n · v_c``.

The least-squares instant rotation centre (IRC) minimises ``Σ (h_i · (p − c_i))²``; its
RMS value is the *residual*, zero (to round-off) when a common point exists.

One cohesive formula set — the wheel layouts of §IV.C–F and the relations above applied to
them — kept in one file on purpose; nothing here imports mujoco.

Reference
---------
S. Feve, A. Huret, *Vehicle steering study*, degree project, ENIM / Georgia Institute of
Technology, 1998 (supervisor H. Lipkin): §IV.B (axes must meet), §IV.C three-wheeler,
§IV.D articulated four-wheeler, §IV.E front-steered car (parallel vs Ackermann),
§IV.F four-wheel steering.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:  # the bicycle helper only; keeps the import of this module light
    from bikesim.reference.steady_turn import SteadyTurn, SteadyTurnSolver

FloatArray = NDArray[np.float64]
ArrayLike2D = Sequence[Sequence[float]] | FloatArray

#: Wheel names of the four-wheelers, in the order of the vehicle helpers' lists (the
#: order of :attr:`bikesim.vehicles.parameters.VehicleParameters.wheel_names`; left is −y).
CAR_WHEELS = ("rear_left", "rear_right", "front_left", "front_right")
#: Wheel names of the three-wheeler (one steered front wheel), in list order.
THREE_WHEELER_WHEELS = ("rear_left", "rear_right", "front")

#: Below this |sin| of the angle between two headings, axes count as parallel.
_PARALLEL_TOL = 1e-12


@dataclass(frozen=True)
class Wheel:
    """One wheel of a planar vehicle, in the chassis frame (paper axes, seen from above)."""

    name: str
    x: float
    """Contact point, forward of the chassis origin [m]."""
    y: float
    """Contact point, to the right of the chassis origin [m]."""
    steer: float = 0.0
    """Heading of the wheel's ground line from the chassis x axis [rad]; positive right."""

    def __post_init__(self) -> None:
        for field in ("x", "y", "steer"):
            if not math.isfinite(getattr(self, field)):
                raise ValueError(f"Wheel {self.name!r}: {field} must be finite (got {getattr(self, field)})")

    @property
    def position(self) -> FloatArray:
        """Contact point (x, y) [m]."""
        return np.array([self.x, self.y])

    @property
    def heading(self) -> FloatArray:
        """Unit vector along the wheel's rolling direction."""
        return np.array([math.cos(self.steer), math.sin(self.steer)])

    @property
    def axis(self) -> FloatArray:
        """Unit vector along the wheel axis on the ground (the heading turned +90°, i.e. to the right)."""
        return np.array([-math.sin(self.steer), math.cos(self.steer)])


@dataclass(frozen=True)
class RotationCentre:
    """The least-squares common point of the wheel axes (chassis frame)."""

    point: FloatArray | None
    """(x, y) [m]; ``None`` when all axes are parallel (straight motion, the IRC at infinity)."""
    residual: float
    """RMS distance of ``point`` from the wheel axes [m]; 0 when the no-slip condition can hold."""
    distances: FloatArray
    """Signed distance of ``point`` from each wheel's axis, ``h_i · (p − c_i)`` [m] (0 when straight)."""


def _check_wheels(wheels: Sequence[Wheel]) -> None:
    if len(wheels) < 2:
        raise ValueError(f"wheels: a planar vehicle needs at least 2 wheels (got {len(wheels)})")


def instant_centre(wheels: Sequence[Wheel]) -> RotationCentre:
    """Least-squares instant rotation centre of the wheel axes (seed §IV.B).

    Solves ``min_p Σ (h_i · (p − c_i))²``.  When all headings are parallel the axes are
    parallel lines: the chassis can only translate along the common heading, and that
    motion satisfies the no-slip condition, so ``point`` is ``None`` with residual 0.
    """
    _check_wheels(wheels)
    H = np.array([w.heading for w in wheels])
    b = np.array([w.heading @ w.position for w in wheels])
    # Axes are all parallel iff every heading is ± the first one.
    cross = H[:, 0] * H[0, 1] - H[:, 1] * H[0, 0]
    if np.all(np.abs(cross) < _PARALLEL_TOL):
        return RotationCentre(point=None, residual=0.0, distances=np.zeros(len(wheels)))
    point, *_ = np.linalg.lstsq(H, b, rcond=None)
    distances = H @ point - b
    return RotationCentre(point=point, residual=float(np.sqrt(np.mean(distances**2))), distances=distances)


def contact_velocities(
    wheels: Sequence[Wheel], chassis_velocity: Sequence[float], yaw_rate: float
) -> FloatArray:
    """Velocity (vx, vy) [m/s] of the chassis point at each contact, chassis frame.

    ``chassis_velocity`` is (vx, vy) of the chassis origin [m/s], ``yaw_rate`` ψ̇ [rad/s].
    """
    vx, vy = (float(c) for c in chassis_velocity)
    P = np.array([w.position for w in wheels])
    return np.column_stack([vx - yaw_rate * P[:, 1], vy + yaw_rate * P[:, 0]])


def wheel_speeds(wheels: Sequence[Wheel], centre_point: Sequence[float], yaw_rate: float) -> FloatArray:
    """Each wheel's required rolling speed [m/s] for a chassis turning about ``centre_point``.

    Signed along each heading (positive rolling forward): ``ψ̇ (c − I) × h``.  A wheel
    whose axis does not pass through the point also slips (see :func:`slip_velocities`);
    this is the rolling component only.  For straight motion use
    :func:`contact_velocities` with ``yaw_rate = 0``.
    """
    _check_wheels(wheels)
    centre = np.asarray(centre_point, dtype=float)
    if centre.shape != (2,) or not np.all(np.isfinite(centre)):
        raise ValueError(f"centre_point: must be a finite (x, y) pair (got {centre_point!r})")
    # Velocity of the origin of a chassis turning about I: ψ̇ ẑ × (0 − I).
    v0 = (yaw_rate * centre[1], -yaw_rate * centre[0])
    V = contact_velocities(wheels, v0, yaw_rate)
    return np.array([w.heading @ v for w, v in zip(wheels, V, strict=True)])


def slip_velocities(
    wheels: Sequence[Wheel],
    chassis_velocity: Sequence[float],
    yaw_rate: float,
    rolling_speeds: Sequence[float] | None = None,
) -> FloatArray:
    """Slip of each wheel's material contact point [m/s], shape (n, 2): (lateral, longitudinal).

    Lateral: the component of the contact velocity along the wheel axis (positive to the
    wheel's right).  Longitudinal: the component along the heading minus the wheel's
    rolling speed ``r_w ω_w``; ``rolling_speeds=None`` means free-rolling wheels, whose
    longitudinal slip is 0.
    """
    _check_wheels(wheels)
    V = contact_velocities(wheels, chassis_velocity, yaw_rate)
    lateral = np.array([w.axis @ v for w, v in zip(wheels, V, strict=True)])
    along = np.array([w.heading @ v for w, v in zip(wheels, V, strict=True)])
    if rolling_speeds is None:
        longitudinal = np.zeros(len(wheels))
    else:
        rs = np.asarray(rolling_speeds, dtype=float)
        if rs.shape != (len(wheels),):
            raise ValueError(f"rolling_speeds: need one per wheel ({len(wheels)}), got shape {rs.shape}")
        longitudinal = along - rs
    return np.column_stack([lateral, longitudinal])


def ackermann_angles(
    wheels_xy: ArrayLike2D, steered_mask: Sequence[bool], centre_point: Sequence[float]
) -> FloatArray:
    """Steer angles [rad] that put every wheel axis through ``centre_point`` (no slip).

    ``wheels_xy`` is (n, 2) contact points; steered wheels get the heading perpendicular to
    ``I − c`` that points forward (|steer| ≤ π/2); fixed wheels keep 0 and must already
    have ``centre_point`` on their axis (the line x = x_i), else ``ValueError``.
    """
    P = np.asarray(wheels_xy, dtype=float)
    mask = np.asarray(steered_mask, dtype=bool)
    centre = np.asarray(centre_point, dtype=float)
    if P.ndim != 2 or P.shape[1] != 2:
        raise ValueError(f"wheels_xy: must have shape (n, 2) (got {P.shape})")
    if mask.shape != (P.shape[0],):
        raise ValueError(f"steered_mask: need one flag per wheel ({P.shape[0]}), got shape {mask.shape}")
    if centre.shape != (2,) or not np.all(np.isfinite(centre)):
        raise ValueError(f"centre_point: must be a finite (x, y) pair (got {centre_point!r})")
    scale = max(1.0, float(np.max(np.abs(P))), float(np.max(np.abs(centre))))
    angles = np.zeros(P.shape[0])
    for i, (c, steered) in enumerate(zip(P, mask, strict=True)):
        d = centre - c
        if not steered:
            if abs(d[0]) > 1e-12 * scale:
                raise ValueError(
                    f"centre_point: not on the axis of fixed wheel {i} "
                    f"(x = {c[0]:g} m, centre x = {centre[0]:g} m)"
                )
            continue
        if math.hypot(d[0], d[1]) <= 1e-12 * scale:
            raise ValueError(f"centre_point: coincides with the contact point of steered wheel {i}")
        # h · d = 0 with h = (cos s, sin s) pointing forward: tan s = −d_x / d_y, |s| ≤ π/2.
        angles[i] = math.atan(-d[0] / d[1]) if d[1] != 0.0 else math.copysign(math.pi / 2, -d[0])
    return angles


def _check_dims(**dims: float) -> None:
    for name, value in dims.items():
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(f"{name}: must be finite and > 0 (got {value})")


def _check_steer(name: str, value: float, limit: float = math.pi / 2) -> None:
    if not (math.isfinite(value) and abs(value) < limit):
        raise ValueError(f"{name}: must be finite with |{name}| < {math.degrees(limit):g}° (got {value} rad)")


def ackermann_for_steer(wheelbase: float, track: float, mean_steer: float) -> tuple[float, float]:
    """(left, right) front steer angles [rad] of Ackermann steering (seed §IV.E.2.b).

    ``mean_steer`` is the angle of the virtual centre-line front wheel (the bicycle
    equivalent): the IRC lies on the rear axle line at ``y = L / tan(mean_steer)``, and
    ``cot δ_l − cot δ_r = t / L`` (the Ackermann condition).  0 gives (0, 0).
    """
    _check_dims(wheelbase=wheelbase, track=track)
    _check_steer("mean_steer", mean_steer)
    if mean_steer == 0.0:
        return 0.0, 0.0
    R = wheelbase / math.tan(mean_steer)
    xy = [(wheelbase, -track / 2), (wheelbase, track / 2)]
    left, right = ackermann_angles(xy, [True, True], (0.0, R))
    return float(left), float(right)


def three_wheeler(wheelbase: float, track: float, steer: float) -> list[Wheel]:
    """Seed §IV.C: two fixed rear wheels on one axle, one steered front wheel on the centre line."""
    _check_dims(wheelbase=wheelbase, track=track)
    _check_steer("steer", steer)
    return [
        Wheel("rear_left", 0.0, -track / 2),
        Wheel("rear_right", 0.0, track / 2),
        Wheel("front", wheelbase, 0.0, steer),
    ]


def articulated(
    wheelbase: float, track: float, articulation: float, joint_x: float | None = None
) -> list[Wheel]:
    """Seed §IV.D: two units, each with one fixed axle, joined by a vertical hinge.

    The chassis frame is the rear unit's (origin at its axle centre).  The hinge is at
    ``(joint_x, 0)`` (default: half the wheelbase); the front unit is turned by
    ``articulation`` (positive right) about it and its axle centre lies
    ``wheelbase − joint_x`` ahead of the hinge along the front unit's axis.  All four
    wheels are "unsteered" in their own unit, so the front pair's heading is the
    articulation angle.  With the hinge midway the IRC is at ``(0, (L/2) cot(γ/2))``.
    """
    _check_dims(wheelbase=wheelbase, track=track)
    _check_steer("articulation", articulation)
    jx = wheelbase / 2 if joint_x is None else joint_x
    if not (math.isfinite(jx) and 0.0 < jx < wheelbase):
        raise ValueError(
            f"joint_x: must lie strictly between the axles, 0 < joint_x < {wheelbase} (got {jx})"
        )
    lf = wheelbase - jx
    c, s = math.cos(articulation), math.sin(articulation)
    fx, fy = jx + lf * c, lf * s
    half = track / 2
    return [
        Wheel("rear_left", 0.0, -half),
        Wheel("rear_right", 0.0, half),
        Wheel("front_left", fx + half * s, fy - half * c, articulation),
        Wheel("front_right", fx - half * s, fy + half * c, articulation),
    ]


Steering = Literal["ackermann", "parallel"]


def front_steered_car(
    wheelbase: float, track: float, steer: float, steering: Steering = "ackermann"
) -> list[Wheel]:
    """Seed §IV.E: a four-wheeler with a fixed rear axle and two steered front wheels.

    ``steering="ackermann"``: the angles of :func:`ackermann_for_steer` (``steer`` is the
    centre-line angle), all axes meet on the rear axle line.  ``"parallel"``: both front
    wheels at ``steer``; no common point exists (see :func:`parallel_steering_slip`).
    """
    _check_dims(wheelbase=wheelbase, track=track)
    _check_steer("steer", steer)
    if steering == "ackermann":
        left, right = ackermann_for_steer(wheelbase, track, steer)
    elif steering == "parallel":
        left = right = steer
    else:
        raise ValueError(f"steering: must be 'ackermann' or 'parallel' (got {steering!r})")
    half = track / 2
    return [
        Wheel("rear_left", 0.0, -half),
        Wheel("rear_right", 0.0, half),
        Wheel("front_left", wheelbase, -half, left),
        Wheel("front_right", wheelbase, half, right),
    ]


FourWheelMode = Literal["counter-phase", "parallel", "in-phase"]


def four_wheel_steering(
    wheelbase: float, track: float, front_steer: float, mode: FourWheelMode = "counter-phase"
) -> FloatArray:
    """Steer angles (front_left, front_right, rear_left, rear_right) [rad] of seed §IV.F.

    The order is that of the ``car-4ws`` steer inputs
    (:attr:`bikesim.vehicles.parameters.VehicleParameters.steer_names`).

    * ``"counter-phase"`` (§IV.F.2.b, "non parallel"): the rear wheels steer opposite to
      the front ones, every axis through one point on the lateral line midway between
      the axles, ``I = (L/2, (L/2) / tan(front_steer))`` — ``front_steer`` is the angle
      of the virtual centre-line front wheel, its rear twin is at ``−front_steer``.
    * ``"parallel"`` (§IV.F.2.a): the same counter-phase centre-line angles, but the two
      wheels of each axle parallel (front both ``+front_steer``, rear both
      ``−front_steer``); the front axes meet the rear axes at two points, so at least two
      wheels slip (the seed's I₁, I₂).  The least-squares point is ``I`` above and every
      wheel is ``(t/2)|sin front_steer|`` from it.
    * ``"in-phase"`` (a particular case of §IV.F.3): all four at ``front_steer``; the
      chassis translates ("crab" motion) along that heading with no slip.
    """
    _check_dims(wheelbase=wheelbase, track=track)
    _check_steer("front_steer", front_steer)
    s = front_steer
    if mode == "in-phase":
        return np.full(4, s)
    if mode == "parallel":
        return np.array([s, s, -s, -s])
    if mode != "counter-phase":
        raise ValueError(f"mode: must be 'counter-phase', 'parallel' or 'in-phase' (got {mode!r})")
    if s == 0.0:
        return np.zeros(4)
    half_l, half_t = wheelbase / 2, track / 2
    xy = [(wheelbase, -half_t), (wheelbase, half_t), (0.0, -half_t), (0.0, half_t)]
    return ackermann_angles(xy, [True] * 4, (half_l, half_l / math.tan(s)))


def four_wheel_steered_car(
    wheelbase: float, track: float, front_steer: float, mode: FourWheelMode = "counter-phase"
) -> list[Wheel]:
    """Seed §IV.F: the four wheels of a four-wheel-steered car (angles of :func:`four_wheel_steering`)."""
    fl, fr, rl, rr = (float(a) for a in four_wheel_steering(wheelbase, track, front_steer, mode))
    half = track / 2
    return [
        Wheel("rear_left", 0.0, -half, rl),
        Wheel("rear_right", 0.0, half, rr),
        Wheel("front_left", wheelbase, -half, fl),
        Wheel("front_right", wheelbase, half, fr),
    ]


@dataclass(frozen=True)
class ParallelSteeringSlip:
    """Which wheel of a parallel-steered car (seed §IV.E.2.a) must slip, and how much.

    The rear wheels share one axis (the rear axle line x = 0), so if they roll the IRC is
    on it.  The two front axes are parallel lines ``axis_separation = t |sin δ|`` apart
    and meet the rear axle line at ``y = L cot δ ∓ t/2`` (outer wheel −, inner +, for a
    right turn).  No point is on both: either the inner front wheel rolls (IRC at
    ``inner_rolling_centre``) and the *outer* one slips sideways, or the reverse; in every
    case the two front lateral slip speeds add up to at least ``|ψ̇| · axis_separation``.
    """

    inner_rolling_centre: FloatArray
    """IRC (x, y) [m] when the rear and the inner front wheel roll; the outer front wheel slips."""
    outer_rolling_centre: FloatArray
    """IRC (x, y) [m] when the rear and the outer front wheel roll; the inner front wheel slips."""
    axis_separation: float
    """Distance between the two parallel front axes, ``t |sin δ|`` [m]."""
    slip_angle_outer: float
    """Signed angle (positive right) from the outer wheel's heading to its contact velocity when
    the inner one rolls [rad]: towards the outside of the turn (the outer wheel slips outwards)."""
    slip_angle_inner: float
    """The same for the inner wheel when the outer one rolls [rad]: towards the inside of the turn."""

    def slip_speed(self, yaw_rate: float) -> float:
        """Lateral slip speed [m/s] of the one slipping front wheel (the other rolling)."""
        return abs(yaw_rate) * self.axis_separation


def parallel_steering_slip(wheelbase: float, track: float, steer: float) -> ParallelSteeringSlip:
    """The slip forced by parallel front steering at ``steer`` ≠ 0 (seed §IV.E.2.a)."""
    _check_dims(wheelbase=wheelbase, track=track)
    _check_steer("steer", steer)
    if steer == 0.0:
        raise ValueError("steer: parallel steering slips only when steer ≠ 0 (got 0)")
    L, half = wheelbase, track / 2
    cot = 1.0 / math.tan(steer)
    side = math.copysign(1.0, steer)  # +1: turning right, the inner wheel is the right one
    y_outer_axis = L * cot - side * half  # where the outer wheel's axis meets x = 0
    y_inner_axis = L * cot + side * half
    front_left, front_right = front_steered_car(L, track, steer, "parallel")[2:]
    outer, inner = (front_left, front_right) if side > 0 else (front_right, front_left)

    def slip_angle(w: Wheel, centre: FloatArray) -> float:
        d = w.position - centre
        v = np.array([-d[1], d[0]]) * side  # direction of motion for ψ̇ of the sign of steer
        return math.atan2(w.heading[0] * v[1] - w.heading[1] * v[0], w.heading @ v)

    inner_c, outer_c = np.array([0.0, y_inner_axis]), np.array([0.0, y_outer_axis])
    return ParallelSteeringSlip(
        inner_rolling_centre=inner_c,
        outer_rolling_centre=outer_c,
        axis_separation=track * abs(math.sin(steer)),
        slip_angle_outer=slip_angle(outer, inner_c),
        slip_angle_inner=slip_angle(inner, outer_c),
    )


def bicycle_wheels(solver: SteadyTurnSolver, turn: SteadyTurn) -> list[Wheel]:
    """The Whipple bicycle of a steady turn as a two-wheel planar vehicle.

    Frame: origin at the rear contact point, x along the rear wheel's ground line (its
    heading at the contact), y to the right — the "chassis frame" of the bicycle.  Each
    wheel is its contact point and the heading of its ground line at the contact
    (horizontal, perpendicular to the wheel's axle), from the nonlinear reference model.
    The IRC of these two lines is the common centre of the contact-path circles
    (``tests/test_vehicle_kinematics.py`` checks it against the contact velocities).
    """
    q, _ = solver.state(turn.lean, turn.steer, turn.speed)
    pose = solver.model.pose(q)
    p = solver.p
    points, headings = [], []
    for k, (body, radius) in enumerate(((1, p.rR), (3, p.rF))):  # rear wheel R, front wheel F
        e, e_t = pose.contact_dirs[k]
        points.append((pose.com[body] + radius * e)[:2])
        headings.append(e_t[:2] / np.linalg.norm(e_t[:2]))
    origin, ex = points[0], headings[0]
    ey = np.array([-ex[1], ex[0]])
    out = []
    for name, pt, h in zip(("rear", "front"), points, headings, strict=True):
        d = pt - origin
        out.append(Wheel(name, float(d @ ex), float(d @ ey), math.atan2(float(h @ ey), float(h @ ex))))
    return out
