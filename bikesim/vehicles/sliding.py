"""The planar single-track vehicle with Coulomb sliding of Feve & Huret (1998), §V.

The seed's model (§V.A.1–V.A.6, equations reconstructed here from the physics; the PDF's
text garbles them): a four-wheeler with two steered front wheels, reduced to two wheels —
one average front wheel B and one average rear wheel A — on flat ground; a rigid chassis
of mass m and yaw inertia I about its centre of mass G; massless, free-rolling wheels
(no drive or braking torque, §V.A.1), so the ground force on a wheel lies in the vertical
plane of its axle: it is purely *lateral* in the wheel frame; static loads from the
moment balance about G, ``N_f = m g b / (a + b)``, ``N_r = m g a / (a + b)`` (§V.A.3.a);
a constant Coulomb coefficient f (§V.A.6.a): a wheel that does not slide carries any
lateral force up to ``f N``, a sliding wheel carries ``f N`` against its sliding velocity.

Here a is the distance from G to the front axle and b from G to the rear axle (the shared
``bikesim.vehicles`` convention: ``b = com_x``; the seed names them the other way round
and writes the same split).  Beyond the seed, the rear axle may carry a longitudinal
force D (a drive force, or braking if negative) with the friction circle
``F_r² + D² ≤ (f N_r)²``; D = 0 is the seed's model.

Axes: the chassis frame at G, x forward, y right, z down (paper axes seen from above);
yaw ψ and steer δ positive to the right.  State: ground position (X, Y) of G, ψ, and the
chassis-frame velocity (u, v) of G with the yaw rate r.  With F_f the front lateral force
(along the front wheel's axis ``(−sin δ, cos δ)``) and F_r the rear one::

    m (u̇ − r v) = D − F_f sin δ
    m (v̇ + r u) = F_r + F_f cos δ                          (§V.A.4, in the chassis frame)
    I ṙ          = a F_f cos δ − b F_r                       (§V.A.5, about G)
    Ẋ = u cos ψ − v sin ψ,   Ẏ = u sin ψ + v cos ψ

The lateral slip velocities of the two contact points are
``s_f = −u sin δ + (v + a r) cos δ`` and ``s_r = v − b r``.  The four cases of §V.A.6.b:

* **no sliding**: ``s_f = s_r = 0`` (the kinematic bicycle: ``r = u tan δ / L``,
  ``v = b r``); F_f, F_r are the constraint forces, valid while ``|F_f| < f N_f`` and
  ``|F_r| < √((f N_r)² − D²)``;
* **front only** slides: ``s_r = 0`` holds, ``F_f = −f N_f sign(s_f)``;
* **rear only** slides: ``s_f = 0`` holds, ``F_r = −√((f N_r)² − D²) sign(s_r)``;
* **both** slide: both forces at their limits against the slips.

On a circle of constant steer δ with the speed ramped at u̇ = α (D constant, no sliding,
κ = tan δ / L, lateral acceleration ``a_y = u r = κ u²``) the constraint forces are::

    F_f cos δ = κ [m b u² + α (I + m b²)] / L,    F_r = κ [m a u² + α (m a b − I)] / L,
    D = α [m (1 + b² κ²) + I κ²]                  (the power D u = dT/dt)

so the front starts to slide at ``a_y = f g cos δ − |κ| α (I + m b²) / (m b)`` and the rear at
``a_y = √((f g)² − (D L / (m a))²) − |κ| α (b − I / (m a))``.  In the slow-ramp limit
(α → 0) these are ``f g cos δ`` and ``f g``: with the static load split the friction demand
per unit load is the same at both axles except for the front's 1/cos δ, so **the front
always slides first** and the vehicle understeers.  The rear slides first — oversteer —
only when it also carries enough traction: more than ``f N_r sin δ`` from the friction
circle alone, more still because the ramp's own yaw acceleration loads the front axle
(:func:`balanced_ramp` gives the ramp at which both onsets coincide).

Reference
---------
S. Feve, A. Huret, *Vehicle steering study*, degree project, ENIM / Georgia Institute of
Technology, 1998, §V "Planar studies, with slipping".
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import brentq

from bikesim.parameters import ParameterError

FloatArray = NDArray[np.float64]

#: State layout of :func:`bikesim.vehicles.sliding_sim.simulate`.
STATE = ("X", "Y", "psi", "u", "v", "r")
#: Axles, in the order of every per-axle array.
AXLES = ("front", "rear")
#: Mode of one axle: 0 rolls (no lateral slip), ±1 slides with the lateral slip of that sign.
ROLLING = 0
#: The four cases of §V.A.6.b, as (front sliding, rear sliding).
CASES = {
    (False, False): "no sliding",
    (True, False): "front only",
    (False, True): "rear only",
    (True, True): "both",
}

Schedule = float | Callable[[float], float]


@dataclass(frozen=True, kw_only=True)
class SingleTrackParameters:
    """The §V single-track vehicle (SI units).  Validated; errors name the field."""

    mass: float
    """m, the whole vehicle [kg]."""
    yaw_inertia: float
    """I, about the vertical axis through the centre of mass [kg m²]."""
    a: float
    """Centre of mass to the front axle [m]."""
    b: float
    """Centre of mass to the rear axle [m]."""
    friction: float
    """Coulomb coefficient f between the tyres and the ground (§V.A.6.a)."""
    g: float = 9.81
    """Gravitational acceleration [m/s²]."""

    def __post_init__(self) -> None:
        for name in ("mass", "yaw_inertia", "a", "b", "friction", "g"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0.0):
                raise ParameterError(f"{name}: must be finite and > 0, got {value!r}")

    @property
    def wheelbase(self) -> float:
        """L = a + b [m]."""
        return self.a + self.b

    @property
    def front_load(self) -> float:
        """N_f = m g b / (a + b) [N] (static, §V.A.3.a)."""
        return self.mass * self.g * self.b / self.wheelbase

    @property
    def rear_load(self) -> float:
        """N_r = m g a / (a + b) [N]."""
        return self.mass * self.g * self.a / self.wheelbase

    def rear_lateral_limit(self, drive: float) -> float:
        """Largest rear lateral force with the longitudinal force ``drive`` [N] (friction circle)."""
        limit = self.friction * self.rear_load
        if abs(drive) >= limit:
            raise ValueError(
                f"drive: |D| = {abs(drive):.6g} N reaches the rear friction limit f N_r = {limit:.6g} N "
                "(the massless rear wheels would spin or lock)"
            )
        return math.sqrt(limit**2 - drive**2)


# -- closed form: the onset of sliding on a circle -------------------------------------


@dataclass(frozen=True)
class CircleOnset:
    """Where each axle starts to slide on a circle of constant steer, speed ramped at α."""

    steer: float
    """δ [rad]."""
    ramp: float
    """α = u̇ before the onset [m/s²]."""
    drive: float
    """The rear longitudinal force D that produces α without sliding [N]."""
    front_lateral_acceleration: float
    """|a_y| = |u r| at which the front starts to slide [m/s²] (either turning direction)."""
    rear_lateral_acceleration: float
    """|a_y| = |u r| at which the rear starts to slide [m/s²]."""
    first: str
    """``"front"`` (understeer) or ``"rear"`` (oversteer); the axle with the lower onset."""

    def speed(self, p: SingleTrackParameters, axle: str) -> float:
        """Forward speed u [m/s] at the onset of ``axle``: a_y = κ u²."""
        ay = self.front_lateral_acceleration if axle == "front" else self.rear_lateral_acceleration
        return math.sqrt(ay * p.wheelbase / abs(math.tan(self.steer)))

    @property
    def behaviour(self) -> str:
        """``"understeer"`` when the front slides first, else ``"oversteer"``."""
        return "understeer" if self.first == "front" else "oversteer"


def ramp_drive(p: SingleTrackParameters, steer: float, ramp: float) -> float:
    """D [N] that ramps the no-slip circle's speed at ``ramp`` [m/s²]: α [m (1 + b²κ²) + I κ²]."""
    kappa = math.tan(steer) / p.wheelbase
    return ramp * (p.mass * (1.0 + (p.b * kappa) ** 2) + p.yaw_inertia * kappa**2)


def circle_onset(p: SingleTrackParameters, steer: float, ramp: float = 0.0) -> CircleOnset:
    """Closed-form onset of front and rear sliding on a circle of steer ``steer`` ≠ 0.

    ``ramp`` = 0 is the slow-ramp limit (a steady circle with slowly increasing speed):
    front at ``f g cos δ``, rear at ``f g``.  See the module docstring for the derivation.
    """
    if not (math.isfinite(steer) and 0.0 < abs(steer) < math.pi / 2):
        raise ValueError(f"steer: must be finite with 0 < |steer| < 90° (got {steer!r} rad)")
    if not (math.isfinite(ramp) and ramp >= 0.0):
        raise ValueError(f"ramp: must be finite and >= 0 (got {ramp!r} m/s²)")
    kappa = abs(math.tan(steer)) / p.wheelbase
    m, inertia, a, b, f, g = p.mass, p.yaw_inertia, p.a, p.b, p.friction, p.g
    drive = ramp_drive(p, steer, ramp)
    front = f * g * math.cos(steer) - kappa * ramp * (inertia + m * b**2) / (m * b)
    rear = p.rear_lateral_limit(drive) * p.wheelbase / (m * a) - kappa * ramp * (b - inertia / (m * a))
    if front <= 0.0 or rear <= 0.0:
        raise ValueError(f"ramp: {ramp!r} m/s² is so fast that an axle slides from standstill")
    return CircleOnset(
        steer=steer,
        ramp=ramp,
        drive=drive,
        front_lateral_acceleration=front,
        rear_lateral_acceleration=rear,
        first="front" if front <= rear else "rear",
    )


def balanced_ramp(p: SingleTrackParameters, steer: float) -> float:
    """The ramp α [m/s²] above which the rear slides first (both onsets equal there)."""

    def gap(ramp: float) -> float:
        onset = circle_onset(p, steer, ramp)
        return onset.rear_lateral_acceleration - onset.front_lateral_acceleration

    hi = 1e-3
    while True:
        try:
            if gap(hi) < 0.0:
                break
        except ValueError as exc:
            raise ValueError(f"steer: no ramp makes the rear slide first at {steer!r} rad") from exc
        hi *= 2.0
    return float(brentq(gap, 0.0, hi, xtol=1e-14, rtol=1e-14))


# -- the equations of motion -------------------------------------------------------------


@dataclass(frozen=True)
class Dynamics:
    """Accelerations and contact quantities of one state in one mode."""

    accelerations: FloatArray
    """(u̇, v̇, ṙ)."""
    forces: FloatArray
    """(F_f, F_r) lateral forces [N]."""
    slips: FloatArray
    """(s_f, s_r) lateral slip velocities [m/s]."""
    slip_rates: FloatArray
    """(ṡ_f, ṡ_r) [m/s²]."""
    limits: FloatArray
    """(f N_f, √((f N_r)² − D²)) [N]."""


def slip_jacobians(p: SingleTrackParameters, steer: float) -> FloatArray:
    """Rows J_k with s_k = J_k · (u, v, r); Jᵀ maps the lateral forces to (x, y, moment)."""
    s, c = math.sin(steer), math.cos(steer)
    return np.array([[-s, c, p.a * c], [0.0, 1.0, -p.b]])


def dynamics(
    p: SingleTrackParameters,
    velocity: FloatArray,
    steer: float,
    steer_rate: float,
    drive: float,
    mode: tuple[int, int],
) -> Dynamics:
    """The §V equations in ``mode`` (per axle: 0 rolls, ±1 slides with slip of that sign).

    Rolling axles are constraints ``J_k q̈ = −J̇_k q̇`` solved with the accelerations
    (Lagrange multipliers = the lateral forces); sliding axles carry their friction limit
    against the slip.  The simulator's tolerances keep the constraint drift at round-off,
    and every switch to rolling projects the velocity back onto the constraint.
    """
    u, v, r = (float(x) for x in velocity)
    M = np.array([p.mass, p.mass, p.yaw_inertia])
    h = np.array([p.mass * r * v + drive, -p.mass * r * u, 0.0])
    J = slip_jacobians(p, steer)
    q = np.array([u, v, r])
    slips = J @ q
    # J̇ q̇: only the front row moves, with δ̇.
    jdot_q = np.array([-steer_rate * (u * math.cos(steer) + (v + p.a * r) * math.sin(steer)), 0.0])
    limits = np.array([p.friction * p.front_load, p.rear_lateral_limit(drive)])
    forces = np.zeros(2)
    rolling = [k for k in range(2) if mode[k] == ROLLING]
    for k in range(2):
        if mode[k] != ROLLING:
            forces[k] = -limits[k] * mode[k]
    a_free = (h + J.T @ forces) / M
    if rolling:
        Jr = J[rolling]
        A = (Jr / M) @ Jr.T
        rhs = -jdot_q[rolling] - Jr @ a_free
        lam = np.linalg.solve(A, rhs)
        forces[rolling] = lam
        a_free = a_free + (Jr.T @ lam) / M
    return Dynamics(
        accelerations=a_free,
        forces=forces,
        slips=slips,
        slip_rates=J @ a_free + jdot_q,
        limits=limits,
    )


def kinetic_energy(p: SingleTrackParameters, velocity: FloatArray) -> float:
    """½ m (u² + v²) + ½ I r² [J]."""
    u, v, r = velocity
    return 0.5 * p.mass * (u * u + v * v) + 0.5 * p.yaw_inertia * r * r


def rolling_velocity(p: SingleTrackParameters, speed: float, steer: float) -> FloatArray:
    """(u, v, r) of the no-slip motion at forward speed ``speed``: r = u tan δ / L, v = b r."""
    r = speed * math.tan(steer) / p.wheelbase
    return np.array([speed, p.b * r, r])
