"""Statics of the unmanned bicycle: where the mechanism's masses are, and the lean at which a
lateral load offset holds the bicycle at rest.

Axes are the paper's (:mod:`bikesim.conventions`): x forward, y right, z down, origin at the
rear contact point of the upright bicycle.  The mechanism's plane (p right, q up; see
:mod:`bikesim.mechanism`) maps to (y, −z) at the mounting point (x = mount_x,
z = −mount_height).

With the steer locked at zero and the bicycle at rest, both knife-edge contacts lie on the
x axis and a lean is a rotation about that line, so a point (x, y, z) of the bicycle moves
to the lateral position y cos φ − z sin φ.  The gravity moment about the contact line
vanishes where the mass-weighted lateral positions sum to zero:

    tan φ* = Σ mᵢ yᵢ / Σ mᵢ zᵢ,

exact (not linearized) for a rigid bicycle.  A load shifted to the right (y > 0) makes the
bicycle rest leaning left (φ* < 0).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from bikesim.mechanism import MechanismParameters, Pose, inverse_kinematics
from bikesim.parameters import WhippleParameters
from bikesim.reference.mechanism_dynamics import MECHANISM_BODIES, MechanismKinematics

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class PointMass:
    """A body's mass [kg] and centre of mass (x, y, z) [m], paper axes."""

    name: str
    mass: float
    com: FloatArray


def mechanism_masses(m: MechanismParameters, pose: Pose) -> list[PointMass]:
    """The six mechanism bodies (branch bars, platform, load) at a platform pose, upright
    bicycle (positions from :class:`~bikesim.reference.mechanism_dynamics.MechanismKinematics`)."""
    k = MechanismKinematics(m)
    com = k.bodies(k.coordinates(pose), np.zeros(7)).com
    mount = np.array([m.mount_x, 0.0, -m.mount_height])
    return [
        PointMass(name, float(mass), mount + np.array([0.0, c[0], -c[1]]))
        for name, mass, c in zip(MECHANISM_BODIES, k.masses, com, strict=True)
    ]


def bicycle_masses(p: WhippleParameters) -> list[PointMass]:
    """The four Whipple bodies, upright, steer zero."""
    return [
        PointMass("rear_wheel", p.mR, np.array([0.0, 0.0, -p.rR])),
        PointMass("rear_frame", p.mB, np.array([p.xB, 0.0, p.zB])),
        PointMass("front_frame", p.mH, np.array([p.xH, 0.0, p.zH])),
        PointMass("front_wheel", p.mF, np.array([p.w, 0.0, -p.rF])),
    ]


def static_balance_lean(p: WhippleParameters, m: MechanismParameters, pose: Pose) -> float:
    """φ* [rad]: the lean at which the bicycle, steer locked at zero and at rest, is in
    equilibrium with the platform held at ``pose`` (exact; see the module docstring)."""
    bodies = bicycle_masses(p) + mechanism_masses(m, pose)
    moment_y = sum(b.mass * b.com[1] for b in bodies)
    moment_z = sum(b.mass * b.com[2] for b in bodies)
    return math.atan2(-moment_y, -moment_z)  # = atan(Σ m y / Σ m z) with Σ m z < 0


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


def body_rotations(m: MechanismParameters, pose: Pose) -> dict[str, float]:
    """Each mechanism body's rotation in the frame, in the sense of the lean [rad]: the
    branches turn by −ψ₁ and +ψ₂ (planar angles ψ₁ and π − ψ₂), the platform by B."""
    j = inverse_kinematics(m, pose)
    return {
        "branch1_lower": -j.psi1,
        "branch1_upper": -j.psi1,
        "branch2_lower": j.psi2,
        "branch2_upper": j.psi2,
        "platform": pose.B,
        "load": pose.B,
    }


def standstill_lean_model(p: WhippleParameters, m: MechanismParameters) -> StandstillLeanModel:
    """:class:`StandstillLeanModel` about the nominal pose; the derivatives along u are
    central differences of the closed-form kinematics (step 1 µm)."""
    from bikesim.reference.linear import canonical_matrices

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


def own_inertia_tensors(m: MechanismParameters, pose: Pose) -> dict[str, FloatArray]:
    """Each mechanism body's inertia tensor about its centre, paper axes [kg m²]."""
    k = MechanismKinematics(m)
    axes = k.bodies(k.coordinates(pose), np.zeros(7)).axis
    tensors: dict[str, FloatArray] = {}
    for name, alpha, beta, (a_p, a_q) in zip(MECHANISM_BODIES, k.alpha, k.beta, axes, strict=True):
        a = np.array([0.0, a_p, -a_q])  # the body's symmetry axis, paper axes
        tensors[name] = alpha * np.eye(3) + beta * np.outer(a, a)
    return tensors


def frozen_parameters(p: WhippleParameters, m: MechanismParameters) -> WhippleParameters:
    """The Whipple parameters of the unmanned bicycle with the mechanism frozen at its nominal
    pose: the mechanism bodies lumped into the rear frame B (mass, centre of mass and
    inertia by the parallel-axis theorem).  The design model for controllers."""
    nominal = Pose(0.0, 0.0, 0.0)
    own = own_inertia_tensors(m, nominal)
    rear = PointMass("rear_frame", p.mB, np.array([p.xB, 0.0, p.zB]))
    bodies = [rear, *mechanism_masses(m, nominal)]
    inertias = {
        "rear_frame": np.array([[p.IBxx, 0.0, p.IBxz], [0.0, p.IByy, 0.0], [p.IBxz, 0.0, p.IBzz]]),
        **own,
    }
    mass = sum(b.mass for b in bodies)
    com = sum((b.mass * b.com for b in bodies), np.zeros(3)) / mass
    tensor = np.zeros((3, 3))
    for b in bodies:
        r = b.com - com
        tensor += inertias[b.name] + b.mass * (float(r @ r) * np.eye(3) - np.outer(r, r))
    return dataclasses.replace(
        p,
        mB=mass,
        xB=float(com[0]),
        zB=float(com[2]),
        IBxx=float(tensor[0, 0]),
        IByy=float(tensor[1, 1]),
        IBzz=float(tensor[2, 2]),
        IBxz=float(tensor[0, 2]),
    )
