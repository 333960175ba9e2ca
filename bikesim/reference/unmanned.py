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

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from bikesim.mechanism import MechanismParameters, Pose, inverse_kinematics, platform_joints
from bikesim.parameters import WhippleParameters

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class PointMass:
    """A body's mass [kg] and centre of mass (x, y, z) [m], paper axes."""

    name: str
    mass: float
    com: FloatArray


def mechanism_masses(m: MechanismParameters, pose: Pose) -> list[PointMass]:
    """The six mechanism bodies (branch bars, platform, load) at a platform pose, upright bicycle."""
    joints = inverse_kinematics(m, pose)
    mount = np.array([m.mount_x, 0.0, -m.mount_height])

    def paper(planar: FloatArray) -> FloatArray:
        return mount + np.array([0.0, planar[0], -planar[1]])

    bodies = []
    bases = (np.array([-m.b / 2, 0.0]), np.array([m.b / 2, 0.0]))
    directions = (
        np.array([math.cos(joints.psi1), math.sin(joints.psi1)]),
        np.array([-math.cos(joints.psi2), math.sin(joints.psi2)]),
    )
    for i, (base, direction, delta) in enumerate(
        zip(bases, directions, (joints.delta1, joints.delta2), strict=True), start=1
    ):
        # The lower bar (length L/2) turns at the base; the upper bar slides by δ along it.
        bodies.append(PointMass(f"branch{i}_lower", m.m_lower, paper(base + m.L / 4 * direction)))
        upper = base + (0.75 * m.L + delta) * direction
        bodies.append(PointMass(f"branch{i}_upper", m.m_upper, paper(upper)))
    p1, p2 = platform_joints(m, pose)
    centre = 0.5 * (p1 + p2)
    normal = np.array([math.sin(pose.B), math.cos(pose.B)])  # up from the platform line
    bodies.append(PointMass("platform", m.m_platform, paper(centre)))
    bodies.append(PointMass("load", m.m_load, paper(centre + m.load_height * normal)))
    return bodies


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
