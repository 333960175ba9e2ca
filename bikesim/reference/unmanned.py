"""Statics of the unmanned bicycle: where the mechanism's masses are, the lean at which a
lateral load offset holds the bicycle at rest, and the bicycle with the mechanism frozen
(its linearized standstill dynamics are in :mod:`bikesim.reference.standstill`).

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
