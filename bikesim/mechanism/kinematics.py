"""The 2-RHR parallel tilt mechanism of Liu, Jia & Han (2009): closed-form kinematics.

Geometry (reconstructed from the seed ``unmanned_bicycle_parallel_mechanism_liu2009.txt``,
whose equations are garbled; its eq. (18) writes the right branch direction with the
angle π − ψ₂ and uses the base length b, the platform length a and the initial branch
length L):

The mechanism is planar, in the rear frame's lateral plane at the mounting point on the
crossbar.  Planar coordinates (p, q): p to the right, q up, origin at the middle of the
base support.  Base joints (R) at B₁ = (−b/2, 0) (left) and B₂ = (+b/2, 0) (right); each
branch turns at its base joint by ψᵢ and changes length by δᵢ (the seed's "H" joint,
modelled as a slide along the branch — exact for this planar mechanism, whose helical
joint only sets the branch length), so that the platform joints (R) are

    P₁ = B₁ + (L + δ₁) (cos ψ₁, sin ψ₁),    P₂ = B₂ + (L + δ₂) (−cos ψ₂, sin ψ₂).

The platform (length a between P₁ and P₂) carries the load.  Its pose is (u, w, B): the
platform centre at (u, h₀ + w), with h₀ = √(L² − ((b − a)/2)²) its height at the nominal
(symmetric, δ = 0) pose, and the rotation B positive when its right end goes down — the
same sense as the bicycle's lean (a rotation about the forward axis).  Four joint
variables for a three-degree-of-freedom platform: the loop closure |P₂ − P₁| = a ties
them, and the actuation (τ_ψ₁, τ_ψ₂, F_δ₁, F_δ₂, seed eq. 46) is redundant by one.

Kinematics are in closed form: :func:`inverse_kinematics`, :func:`forward_kinematics`,
the velocity Jacobian ``J = ∂(ψ₁, ψ₂, δ₁, δ₂)/∂(u, w, B)`` and the force map
``wrench = Jᵀ efforts`` (virtual work), with a weighted minimum-norm inverse for the
redundancy (:func:`efforts_for_wrench`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from bikesim.mechanism.parameters import MechanismParameters

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Pose:
    """Platform pose: displacement (u, w) [m] from the nominal centre and rotation B [rad]."""

    u: float
    w: float
    B: float


@dataclass(frozen=True)
class Joints:
    """Branch rotations ψ₁, ψ₂ [rad] and length changes δ₁, δ₂ [m]."""

    psi1: float
    psi2: float
    delta1: float
    delta2: float

    def as_array(self) -> FloatArray:
        return np.array([self.psi1, self.psi2, self.delta1, self.delta2])


def platform_joints(m: MechanismParameters, pose: Pose) -> tuple[FloatArray, FloatArray]:
    """P₁, P₂ (planar (p, q)) of a platform pose."""
    centre = np.array([pose.u, m.nominal_height + pose.w])
    e = np.array([math.cos(pose.B), -math.sin(pose.B)])  # left → right along the platform
    return centre - 0.5 * m.a * e, centre + 0.5 * m.a * e


def inverse_kinematics(m: MechanismParameters, pose: Pose) -> Joints:
    """Joint variables of a platform pose (closed form)."""
    p1, p2 = platform_joints(m, pose)
    d1 = p1 - np.array([-m.b / 2, 0.0])
    d2 = p2 - np.array([m.b / 2, 0.0])
    return Joints(
        psi1=math.atan2(d1[1], d1[0]),
        psi2=math.atan2(d2[1], -d2[0]),
        delta1=math.hypot(*d1) - m.L,
        delta2=math.hypot(*d2) - m.L,
    )


def forward_kinematics(m: MechanismParameters, joints: Joints) -> tuple[Pose, float]:
    """Platform pose of the joint variables, and the loop-closure residual |P₂ − P₁| − a [m].

    With consistent joints (residual 0) this inverts :func:`inverse_kinematics`; with
    inconsistent ones the pose is that of the segment's midpoint and direction.
    """
    l1, l2 = m.L + joints.delta1, m.L + joints.delta2
    p1 = np.array([-m.b / 2 + l1 * math.cos(joints.psi1), l1 * math.sin(joints.psi1)])
    p2 = np.array([m.b / 2 - l2 * math.cos(joints.psi2), l2 * math.sin(joints.psi2)])
    d = p2 - p1
    centre = 0.5 * (p1 + p2)
    pose = Pose(u=float(centre[0]), w=float(centre[1] - m.nominal_height), B=math.atan2(-d[1], d[0]))
    return pose, float(math.hypot(*d) - m.a)


def velocity_jacobian(m: MechanismParameters, pose: Pose) -> FloatArray:
    """J (4×3) = ∂(ψ₁, ψ₂, δ₁, δ₂)/∂(u, w, B), so that joint rates = J · (u̇, ẇ, Ḃ)."""
    out = np.empty((4, 3))
    c, s = math.cos(pose.B), math.sin(pose.B)
    # ∂P₁/∂(u, w, B) and ∂P₂/∂(u, w, B): translation, and ±(a/2) ∂e/∂B with e = (cos B, −sin B).
    de = np.array([-s, -c])
    dP = (
        np.column_stack([[1.0, 0.0], [0.0, 1.0], -0.5 * m.a * de]),
        np.column_stack([[1.0, 0.0], [0.0, 1.0], 0.5 * m.a * de]),
    )
    p1, p2 = platform_joints(m, pose)
    for i, (p, base, sign) in enumerate(((p1, -m.b / 2, 1.0), (p2, m.b / 2, -1.0))):
        d = p - np.array([base, 0.0])
        length = math.hypot(*d)
        radial = d / length
        # ψ₁ = atan2(d_q, d_p); ψ₂ = atan2(d_q, −d_p): dψ = (sign·d_p dd_q − d_q sign·dd_p)/|d|².
        tangential = np.array([-d[1], d[0]]) / length**2 * sign
        out[i] = tangential @ dP[i]
        out[2 + i] = radial @ dP[i]
    return out


def wrench_from_efforts(m: MechanismParameters, pose: Pose, efforts: FloatArray) -> FloatArray:
    """Platform wrench (F_p [N], F_q [N], M [N m]) from the actuator efforts
    (τ_ψ₁, τ_ψ₂ [N m], F_δ₁, F_δ₂ [N]): ``Jᵀ efforts`` (virtual work).  M is the moment
    about the platform centre, positive in the sense of B."""
    return velocity_jacobian(m, pose).T @ np.asarray(efforts, dtype=float)


def effort_limits(m: MechanismParameters) -> FloatArray:
    """(τ_ψ₁, τ_ψ₂, F_δ₁, F_δ₂) limits [N m, N m, N, N]."""
    return np.array([m.torque_limit, m.torque_limit, m.force_limit, m.force_limit])


def platform_state(
    m: MechanismParameters, positions: FloatArray, rates: FloatArray
) -> tuple[Pose, FloatArray, FloatArray]:
    """Platform pose, its rates (u̇ [m/s], ẇ [m/s], Ḃ [rad/s]) and the velocity Jacobian J
    there, from joint positions and rates (ψ₁, ψ₂, δ₁, δ₂); the rates solve J ṗ = q̇ in the
    least-squares sense (exactly for consistent rates)."""
    pose, _ = forward_kinematics(m, Joints(*positions))
    J = velocity_jacobian(m, pose)
    return pose, np.linalg.pinv(J) @ np.asarray(rates, dtype=float), J


def min_norm_efforts(
    m: MechanismParameters, pose: Pose, wrench: FloatArray, jacobian: FloatArray | None = None
) -> FloatArray:
    """Actuator efforts giving ``wrench``, resolving the redundancy by the minimum of
    Σ (effortᵢ / limitᵢ)² (each actuator loaded in proportion to its limit); no limit check.
    ``jacobian``: J at ``pose`` if the caller has it."""
    J = velocity_jacobian(m, pose) if jacobian is None else jacobian
    limits = effort_limits(m)
    # efforts = W y with W = diag(limits): minimize |y|² subject to (J W)ᵀ y = wrench.
    A = (J * limits[:, None]).T  # 3×4
    return np.asarray(limits * (A.T @ np.linalg.solve(A @ A.T, np.asarray(wrench, dtype=float))))


def efforts_for_wrench(m: MechanismParameters, pose: Pose, wrench: FloatArray) -> FloatArray:
    """:func:`min_norm_efforts`, raising ``ValueError`` if the result exceeds a limit (the
    wrench is not available at that pose)."""
    efforts = min_norm_efforts(m, pose, wrench)
    limits = effort_limits(m)
    if np.any(np.abs(efforts) > limits * (1 + 1e-12)):
        raise ValueError(
            f"wrench {np.asarray(wrench).tolist()} needs efforts {efforts.tolist()} "
            f"beyond the limits {limits.tolist()}"
        )
    return efforts


def available_tilt_torque(m: MechanismParameters, pose: Pose, vertical_force: float) -> float:
    """The largest |M| [N m] such that the wrench (0, ``vertical_force``, ±M) is within every
    actuator limit at ``pose`` (minimum-norm efforts): the tilt torque the mechanism can
    exert while holding its platform and load up."""
    limits = effort_limits(m)
    hold = min_norm_efforts(m, pose, np.array([0.0, vertical_force, 0.0]))
    per_newton_metre = min_norm_efforts(m, pose, np.array([0.0, 0.0, 1.0]))
    if np.any(np.abs(hold) >= limits):
        return 0.0
    # |hold ± M e| ≤ limits for every actuator, both signs.
    with np.errstate(divide="ignore"):
        room = (limits - np.abs(hold)) / np.abs(per_newton_metre)
    return float(np.min(room))


def in_workspace(m: MechanismParameters, pose: Pose, min_singular_value: float = 1e-3) -> bool:
    """Whether the pose is reachable within the joint ranges and away from singularities
    (the smallest singular value of J, in rad/m or 1/rad units, above the threshold)."""
    j = inverse_kinematics(m, pose)
    psi0 = m.nominal_angle
    within = (
        abs(j.psi1 - psi0) <= m.psi_range
        and abs(j.psi2 - psi0) <= m.psi_range
        and abs(j.delta1) <= m.stroke
        and abs(j.delta2) <= m.stroke
    )
    if not within:
        return False
    return bool(np.linalg.svd(velocity_jacobian(m, pose), compute_uv=False)[-1] > min_singular_value)


def workspace_travel(m: MechanismParameters, coordinate: str = "B", tol: float = 1e-9) -> float:
    """The largest platform shift |u| [m] (``coordinate="u"``) or rotation |B| [rad] (``"B"``), the
    other pose coordinates zero, inside the workspace (:func:`in_workspace`:
    joint ranges, away from singularities) in both directions; bisection, assuming the
    reachable values form one interval about zero."""
    if coordinate not in ("u", "B"):
        raise ValueError(f"coordinate: must be 'u' or 'B', got {coordinate!r}")

    def pose(value: float) -> Pose:
        return Pose(value, 0.0, 0.0) if coordinate == "u" else Pose(0.0, 0.0, value)

    low, high = 0.0, 1.0 if coordinate == "u" else math.pi / 2
    while high - low > tol:
        mid = 0.5 * (low + high)
        if in_workspace(m, pose(mid)) and in_workspace(m, pose(-mid)):
            low = mid
        else:
            high = mid
    return low
