"""The unmanned bicycle at standstill, steer locked: linearized lean dynamics with the platform
shifting (:class:`StandstillLeanModel`) or shifting and rotating (:class:`StandstillTiltModel`),
and the largest leans from which each can be recovered.

Both are Lagrange's equations about the upright nominal pose, derived here (the seed gives
none), with the mechanism's body positions and rotations from the closed-form kinematics of
:mod:`bikesim.reference.unmanned` and :mod:`bikesim.mechanism`.  Paper axes (x forward,
y right, z down).  The controllers designed on them are in :mod:`bikesim.control.unmanned`.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from bikesim.mechanism import MechanismParameters, Pose
from bikesim.mechanism.servo import PlatformServo, shift_servo
from bikesim.parameters import WhippleParameters
from bikesim.reference.linear import canonical_matrices
from bikesim.reference.unmanned import bicycle_masses, body_rotations, mechanism_masses, own_inertia_tensors

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class StandstillLeanModel:
    """Linearized lean of the unmanned bicycle at rest, steer locked, while the platform
    shifts sideways by u (w = B = 0; the branch bars follow by the kinematics).

    Lagrange's equations of q = (φ, u) about the upright nominal pose (derived here; the
    seed gives none):

        M φ̈ + k ü = g (Σmh φ + m_y u),        k φ̈ + m_u ü = F + g m_y φ,

    with M the inertia about the contact line, Σmh the mass-weighted height, m_y = ∂(Σ m y)/∂u
    the lateral mass moment per unit shift, k = Σ (m H ∂y/∂u + I ∂α/∂u) the inertial coupling
    (α: a body's rotation in the frame) and m_u the shift's own inertia; F is the
    mechanism's generalized force along u (its u-stiffness from the bars' heights, second
    order in their small motion, is left to F).  With e = M φ + k u,

        ë = λ² e + g β u,     λ² = g Σmh / M,     β = m_y − Σmh k / M,

    so the unstable mode ė + λ e obeys d/dt (ė + λ e) = λ (ė + λ e) + g β u and can only be
    turned around if |ė + λ e| < g |β| U / λ with |u| ≤ U: from rest at lean φ₀ with the
    load centred, φ₀ < |β| U / Σmh (:meth:`recoverable_lean`).  β is small when the load
    sits near the equivalent pendulum length M / Σmh: shifting it then moves the lean by
    reaction about as much as gravity moves it back.
    """

    inertia: float
    """M, the moment of inertia about the contact line [kg m²]."""
    mass_height: float
    """Σmh, total mass times centre-of-mass height [kg m]."""
    shift_moment: float
    """m_y, lateral mass moment per metre of platform shift [kg]."""
    coupling: float
    """k, inertial coupling of lean and shift [kg m]."""
    shift_inertia: float
    """m_u, the shift's own inertia [kg]."""
    g: float

    @property
    def growth_rate(self) -> float:
        """λ [1/s], the rate at which a lean grows with the load held still."""
        return math.sqrt(self.g * self.mass_height / self.inertia)

    @property
    def beta(self) -> float:
        """β [kg]: how strongly a load shift turns the unstable mode (sign included)."""
        return self.shift_moment - self.mass_height * self.coupling / self.inertia

    def recoverable_lean(self, travel: float) -> float:
        """The largest initial lean [rad] from which any control with |u| ≤ ``travel`` [m]
        can bring the bicycle back (at rest, load centred, steer locked)."""
        return abs(self.beta) * travel / self.mass_height

    def matrices(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Mass, stiffness and force-input matrices of q = (φ, u): M q̈ = K q + b F."""
        mass = np.array([[self.inertia, self.coupling], [self.coupling, self.shift_inertia]])
        stiffness = self.g * np.array([[self.mass_height, self.shift_moment], [self.shift_moment, 0.0]])
        return mass, stiffness, np.array([0.0, 1.0])


def standstill_lean_model(p: WhippleParameters, m: MechanismParameters) -> StandstillLeanModel:
    """:class:`StandstillLeanModel` about the nominal pose; the derivatives along u are
    central differences of the closed-form kinematics (step 1 µm)."""
    nominal = Pose(0.0, 0.0, 0.0)
    mechanism = mechanism_masses(m, nominal)
    # Each body's own inertia about the forward axis (the bodies turn about it with the lean).
    own = {name: float(tensor[0, 0]) for name, tensor in own_inertia_tensors(m, nominal).items()}
    step = 1e-6
    plus = {b.name: b for b in mechanism_masses(m, Pose(step, 0.0, 0.0))}
    minus = {b.name: b for b in mechanism_masses(m, Pose(-step, 0.0, 0.0))}
    turn_plus, turn_minus = body_rotations(m, Pose(step, 0.0, 0.0)), body_rotations(m, Pose(-step, 0.0, 0.0))
    shift_moment = coupling = shift_inertia = 0.0
    for b in mechanism:
        dr = (plus[b.name].com - minus[b.name].com) / (2 * step)
        dalpha = (turn_plus[b.name] - turn_minus[b.name]) / (2 * step)
        shift_moment += b.mass * dr[1]
        coupling += b.mass * (-b.com[2]) * dr[1] + own[b.name] * dalpha
        shift_inertia += b.mass * float(dr @ dr) + own[b.name] * dalpha**2
    inertia = canonical_matrices(p).M[0, 0] + sum(
        b.mass * (b.com[1] ** 2 + b.com[2] ** 2) + own[b.name] for b in mechanism
    )
    return StandstillLeanModel(
        inertia=inertia,
        mass_height=-sum(b.mass * b.com[2] for b in bicycle_masses(p) + mechanism),
        shift_moment=shift_moment,
        coupling=coupling,
        shift_inertia=shift_inertia,
        g=p.g,
    )


@dataclass(frozen=True)
class StandstillTiltModel:
    """Linearized lean of the unmanned bicycle at rest, steer locked, with the platform free to
    shift (u) and rotate (B) and its height held (w = 0): q = (φ, u, B) about the upright
    nominal pose, at rest,

        M q̈ = K q + (0, F_u, M_B),

    with F_u, M_B the mechanism's generalized forces along u and B (the platform wrench; by
    virtual work, :func:`bikesim.mechanism.wrench_from_efforts`).  Paper axes (x forward, y
    right, z down); a body i at (yᵢ, zᵢ) in the frame, turned by αᵢ in the sense of the lean:

    * M₀₀ the inertia about the contact line; M₀ⱼ = Σ m (y ∂z/∂qⱼ − z ∂y/∂qⱼ) + I ∂α/∂qⱼ;
      Mᵢⱼ = Σ m ∂r/∂qᵢ · ∂r/∂qⱼ + I ∂α/∂qᵢ ∂α/∂qⱼ (i, j ∈ {u, B});
    * K₀₀ = g Σmh; K₀ⱼ = g ∂(Σ m y)/∂qⱼ; Kᵢⱼ = g Σ m ∂²z/∂qᵢ∂qⱼ (the load above the platform
      makes K_BB > 0: it tips the platform over unless the mechanism holds it).

    The (φ, u) block is :func:`standstill_lean_model`'s (whose
    coupling omits the y ∂z/∂u term of the branch bars, 4e-4 relative); the B row and column
    extend it to the platform rotation, which is what the tilt torque of
    ``UnmannedBicycle-v0`` drives (the environment holds u with a task-space PD).  As there,
    with e = Σⱼ M₀ⱼ qⱼ, ë = λ² e + g Σⱼ βⱼ qⱼ (j = u, B) with βⱼ = K₀ⱼ/g − Σmh M₀ⱼ / M₀₀, so
    with u held at zero no tilt command recovers, from rest, a lean above
    |β_B| B_max / Σmh (:meth:`recoverable_lean`).
    """

    mass: FloatArray
    """M (3×3): the mass matrix of (φ, u, B), SI units (kg m² for φ and B, kg for u)."""
    stiffness: FloatArray
    """K (3×3): the gravity stiffness of (φ, u, B) (generalized force per unit coordinate)."""
    g: float

    @property
    def mass_height(self) -> float:
        """Σmh [kg m]."""
        return float(self.stiffness[0, 0] / self.g)

    @property
    def growth_rate(self) -> float:
        """λ [1/s]: the lean's growth rate with the platform held still."""
        return math.sqrt(self.stiffness[0, 0] / self.mass[0, 0])

    @property
    def beta(self) -> FloatArray:
        """(β_u [kg], β_B [kg m/rad]): how strongly a platform shift or rotation turns the
        unstable mode (sign included)."""
        return np.asarray(
            self.stiffness[0, 1:] / self.g - self.mass_height * self.mass[0, 1:] / self.mass[0, 0]
        )

    def recoverable_lean(self, rotation_travel: float) -> float:
        """The largest initial lean [rad] from which a platform rotation |B| ≤ ``rotation_travel``
        [rad] (u held at zero) can bring the bicycle back (at rest, steer locked)."""
        return float(abs(self.beta[1]) * rotation_travel / self.mass_height)

    def system(self, servo: PlatformServo) -> tuple[FloatArray, FloatArray]:
        """(A 6×6, b 6) of ẋ = A x + b c on x = (φ, u, B, φ̇, u̇, Ḃ) with the platform driven by
        ``servo`` (:class:`~bikesim.mechanism.servo.PlatformServo`, as the environments
        realize the mechanism command c): F_u and M_B of its law, linear in the pose, its
        rates and c (w held at zero, the servo's weight feed-forward carrying the load)."""
        k, d = np.array(servo.stiffness), np.array(servo.damping)
        stiffness = self.stiffness - np.diag([0.0, k[0], k[2]])
        damping = -np.diag([0.0, d[0], d[2]])
        drive = np.array(servo.command_force) + k * np.array(servo.command_target)
        inverse = np.linalg.inv(self.mass)
        A = np.block([[np.zeros((3, 3)), np.eye(3)], [inverse @ stiffness, inverse @ damping]])
        b = np.concatenate([np.zeros(3), inverse @ np.array([0.0, drive[0], drive[2]])])
        return A, b


@functools.lru_cache(maxsize=32)  # every unmanned env's servo asks for them: its mechanism's
def platform_inertias(m: MechanismParameters, step: float = 1e-4) -> tuple[tuple[float, float, float], float]:
    """The mechanism's own inertia along each platform coordinate (u [kg], w [kg], B [kg m²]),
    frame held still at the nominal pose: Σ m |∂r/∂q|² + I (∂α/∂q)² over the six bodies (the
    diagonal of the mass matrix of (u, w, B)), and Σ m ∂²z/∂B² [kg m²] (paper axes, z down),
    which times g is the platform rotation's gravity stiffness K_BB = −∂²V/∂B² [N m/rad]
    (positive: the load above the platform tips it over); central differences of step
    ``step`` [m, rad]."""
    nominal = Pose(0.0, 0.0, 0.0)
    own = {name: float(tensor[0, 0]) for name, tensor in own_inertia_tensors(m, nominal).items()}
    masses = {b.name: b.mass for b in mechanism_masses(m, nominal)}
    inertia = []
    for axis in range(3):
        delta = np.zeros(3)
        delta[axis] = step
        plus = {b.name: b.com for b in mechanism_masses(m, Pose(*delta))}
        minus = {b.name: b.com for b in mechanism_masses(m, Pose(*(-delta)))}
        turn_plus, turn_minus = body_rotations(m, Pose(*delta)), body_rotations(m, Pose(*(-delta)))
        total = 0.0
        for name, mass in masses.items():
            dr = (plus[name] - minus[name]) / (2 * step)
            da = (turn_plus[name] - turn_minus[name]) / (2 * step)
            total += mass * float(dr @ dr) + own[name] * da**2
        inertia.append(total)

    def moment_z(B: float) -> float:
        return sum(b.mass * b.com[2] for b in mechanism_masses(m, Pose(0.0, 0.0, B)))

    tipping = (moment_z(step) - 2 * moment_z(0.0) + moment_z(-step)) / step**2
    return (inertia[0], inertia[1], inertia[2]), tipping


def load_shift_servo(p: WhippleParameters, m: MechanismParameters, **gains: float) -> PlatformServo:
    """The load-position servo (:func:`bikesim.mechanism.servo.shift_servo`) with its gains
    from the mechanism's own inertias and the load's tipping stiffness
    (:func:`platform_inertias`, g from ``p``); ``gains``: ``frequency``, ``damping_ratio``."""
    inertia, tipping = platform_inertias(m)
    return shift_servo(m, p.g, inertia, p.g * tipping, **gains)


def standstill_tilt_model(
    p: WhippleParameters, m: MechanismParameters, step: float = 1e-4
) -> StandstillTiltModel:
    """:class:`StandstillTiltModel` about the nominal pose: the lean inertia and Σmh of
    :func:`standstill_lean_model`, the mechanism terms by central
    differences (``step`` [m, rad]) of its closed-form body positions and rotations."""
    base = standstill_lean_model(p, m)
    nominal = Pose(0.0, 0.0, 0.0)
    own = {name: float(tensor[0, 0]) for name, tensor in own_inertia_tensors(m, nominal).items()}
    directions = (np.array([step, 0.0]), np.array([0.0, step]))  # along (u, B)

    def bodies(d: FloatArray) -> tuple[dict[str, FloatArray], dict[str, float]]:
        pose = Pose(float(d[0]), 0.0, float(d[1]))
        return {b.name: b.com for b in mechanism_masses(m, pose)}, body_rotations(m, pose)

    masses = {b.name: (b.mass, b.com) for b in mechanism_masses(m, nominal)}
    slopes = []  # per coordinate: body → (∂r/∂q, ∂α/∂q)
    for d in directions:
        (r_plus, a_plus), (r_minus, a_minus) = bodies(d), bodies(-d)
        slopes.append(
            {
                n: ((r_plus[n] - r_minus[n]) / (2 * step), (a_plus[n] - a_minus[n]) / (2 * step))
                for n in masses
            }
        )
    mass, stiffness = np.zeros((3, 3)), np.zeros((3, 3))
    mass[0, 0], stiffness[0, 0] = base.inertia, base.mass_height
    for i in range(2):
        for name, (mb, com) in masses.items():
            dr, da = slopes[i][name]
            mass[0, i + 1] += mb * (com[1] * dr[2] - com[2] * dr[1]) + own[name] * da
            stiffness[0, i + 1] += mb * dr[1]
            for j in range(2):
                dr_j, da_j = slopes[j][name]
                mass[i + 1, j + 1] += mb * float(dr @ dr_j) + own[name] * da * da_j

    def moment_z(d: FloatArray) -> float:
        return sum(mb * com[2] for (mb, _), com in zip(masses.values(), bodies(d)[0].values(), strict=True))

    for i, di in enumerate(directions):
        for j, dj in enumerate(directions):
            stiffness[i + 1, j + 1] = (
                moment_z(di + dj) - moment_z(di - dj) - moment_z(-di + dj) + moment_z(-di - dj)
            ) / (4 * step * step)
    mass[1:, 0], stiffness[1:, 0] = mass[0, 1:], stiffness[0, 1:]
    return StandstillTiltModel(mass=mass, stiffness=p.g * stiffness, g=p.g)
