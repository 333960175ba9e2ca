"""The whole unmanned bicycle as a constrained multibody: the nonlinear Whipple model of
:mod:`bikesim.reference.nonlinear` with the six bodies of the tilt mechanism riding on its
rear frame (Liu, Jia & Han 2009, §III; the seed's 16 generalized coordinates).

Coordinates (18): the seed's sixteen — the rear frame pose (X, Y, Z, ψ, φ, θ), steer δ,
wheel angles θ_R, θ_F, the mechanism's ψ₁, ψ₂, δ₁, δ₂, u, w, B — followed by the two
contact angles α_R, α_F of :mod:`bikesim.reference.nonlinear` (algebraic, no inertia)::

    q = [X, Y, Z, ψ, φ, θ, δ, θ_R, θ_F, ψ₁, ψ₂, δ₁, δ₂, u, w, B, α_R, α_F]

Constraints (12): the eight wheel–ground constraints of the bicycle (seed eqs. 8, 15–17)
and the four loop closures of the mechanism (:mod:`bikesim.reference.mechanism_dynamics`).
Six degrees of freedom; the independent speeds are (φ̇, δ̇, θ̇_R, u̇, ẇ, Ḃ).

Dynamics (seed eq. 47, Lagrange's equations with multipliers), with the multipliers
eliminated as in the bicycle model: ``T (M q̈ + h − G − Q) = 0`` and ``B q̈ = −γ``, T the
transpose of the independent-speed map.  A mechanism body k, at ρ_k(q_m) in the rear frame
(paper axes, origin at the rear wheel centre; the mechanism plane's p is the frame's y and
its q is −z at the mounting point), moves with::

    v_k = v_c + ω_B × R ρ_k + R ρ̇_k,             ω_k = ω_B − θ̇_k R e_x,
    a_k = ... + α_B × R ρ_k + ω_B × (ω_B × R ρ_k) + 2 ω_B × R ρ̇_k + R ρ̈_k,

(θ_k its planar rotation, counter-clockwise in (p, q), i.e. about −x), so its Jacobians in
the 16 physical coordinates follow from the rear frame's and from the planar ones.  The
efforts τ_ψ₁, τ_ψ₂, F_δ₁, F_δ₂ are the generalized forces of ψ₁, ψ₂, δ₁, δ₂; their
reactions on the rear frame are implied by the relative coordinates, so the only thing
tilting the bicycle is the mechanism itself.

No mujoco here.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bikesim.mechanism import MechanismParameters, Pose
from bikesim.parameters import WhippleParameters
from bikesim.reference.compiled import CompiledDerivative, MechanismConstants, compiled_unmanned
from bikesim.reference.mechanism_dynamics import MechanismKinematics
from bikesim.reference.nonlinear import Pose as BicyclePose
from bikesim.reference.nonlinear import Torques, WhippleModel, _cross

FloatArray = NDArray[np.float64]

#: The eighteen coordinates, in order (the seed's sixteen, then the two contact angles).
COORDINATES = (
    "X", "Y", "Z", "psi", "phi", "theta", "delta", "thetaR", "thetaF",
    "psi1", "psi2", "delta1", "delta2", "u", "w", "B", "alphaR", "alphaF",
)  # fmt: skip
(X, Y, Z, PSI, PHI, THETA, DELTA, THETA_R, THETA_F) = range(9)
MECHANISM = slice(9, 16)
ALPHA_R, ALPHA_F = 16, 17
#: Where the bicycle model's 11 coordinates sit among the 18.
BICYCLE = (0, 1, 2, 3, 4, 5, 6, 7, 8, ALPHA_R, ALPHA_F)
INDEPENDENT_SPEEDS = (PHI, DELTA, THETA_R, 13, 14, 15)
DEPENDENT_SPEEDS = tuple(i for i in range(18) if i not in INDEPENDENT_SPEEDS)
#: Integrated coordinates: the bicycle's seven independent ones and the platform pose.
INDEPENDENT_COORDINATES = (X, Y, PSI, PHI, DELTA, THETA_R, THETA_F, 13, 14, 15)

#: Planar (p, q) → rear frame (paper axes): p along y, q along −z.
_PLANE = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, -1.0]])


@dataclass(frozen=True)
class _MechanismBodies:
    """The six mechanism bodies' kinematic terms at a state, stacked (world paper axes)."""

    mass: FloatArray
    """(6,) [kg]."""
    offset: FloatArray
    """(6, 3): from the rear wheel centre [m]."""
    Jv: FloatArray
    """(6, 3, 16): centre-of-mass velocity Jacobians."""
    Jw: FloatArray
    """(6, 3, 16): angular velocity Jacobians."""
    a_bias: FloatArray
    alpha_bias: FloatArray
    omega: FloatArray
    inertia: FloatArray
    """(6, 3, 3): about each centre of mass, world axes."""


def _crosses(a: FloatArray, b: FloatArray) -> FloatArray:
    """Row-wise a × b of (n, 3) or (3,) arrays, broadcast (``np.cross`` costs 10x this here)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def _skews(r: FloatArray) -> FloatArray:
    """(n, 3, 3): the cross-product matrices of the rows of ``r`` (``_skews(r)[k] @ b = r[k] × b``)."""
    S = np.zeros((len(r), 3, 3))
    S[:, 0, 1], S[:, 0, 2], S[:, 1, 2] = -r[:, 2], r[:, 1], -r[:, 0]
    S[:, 1, 0], S[:, 2, 0], S[:, 2, 1] = r[:, 2], -r[:, 1], r[:, 0]
    return S


class UnmannedBicycleModel:
    """The constrained unmanned bicycle for one bicycle and one mechanism (numeric, no mujoco)."""

    def __init__(self, p: WhippleParameters, m: MechanismParameters) -> None:
        self.p, self.m = p, m
        self.bicycle = WhippleModel(p)
        self.mechanism = MechanismKinematics(m)
        self.mount = np.array([m.mount_x, 0.0, -(m.mount_height - p.rR)])

    def complete(self, q: FloatArray, theta_guess: float | None = None) -> FloatArray:
        """All 18 coordinates from the independent ones (Z, θ, α_R, α_F from the wheel
        constraints; ψ₁, ψ₂, δ₁, δ₂ from the platform pose by inverse kinematics)."""
        q = np.array(q, dtype=float)
        bicycle = self.bicycle.complete(q[list(BICYCLE)], theta_guess)
        q[list(BICYCLE)] = bicycle
        q[MECHANISM] = self.mechanism.coordinates(Pose(float(q[13]), float(q[14]), float(q[15])))
        return q

    def constraint_jacobian(self, q: FloatArray) -> tuple[FloatArray, BicyclePose]:
        """The 12×18 constraint Jacobian and the bicycle's Pose (for reuse)."""
        pose = self.bicycle.pose(q[list(BICYCLE)])
        out = np.zeros((12, 18))
        out[:8, list(BICYCLE)] = self.bicycle.constraint_jacobian(pose)
        out[8:, MECHANISM] = self.mechanism.closure_jacobian(q[MECHANISM])
        return out, pose

    def speed_map(self, B: FloatArray) -> FloatArray:
        """Tᵀ (18×6): q̇ = Tᵀ u for u = (φ̇, δ̇, θ̇_R, u̇, ẇ, Ḃ)."""
        Tt = np.zeros((18, 6))
        Tt[list(INDEPENDENT_SPEEDS), :] = np.eye(6)
        Tt[list(DEPENDENT_SPEEDS), :] = -np.linalg.solve(B[:, DEPENDENT_SPEEDS], B[:, INDEPENDENT_SPEEDS])
        return Tt

    def mass_and_forces(
        self, q: FloatArray, qd: FloatArray, pose: BicyclePose | None = None
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """M (16×16), velocity-product forces h, gravity forces G (16,) and the constraint
        bias γ (12,) (B q̈ = −γ)."""
        bike = self.bicycle
        qb, qdb = q[list(BICYCLE)], qd[list(BICYCLE)]
        bpose = bike.pose(qb) if pose is None else pose
        motion = bike.motion(bpose, qdb)
        M9, h9, G9 = bike.mass_and_bias(bpose, motion)
        M, h, G = np.zeros((16, 16)), np.zeros(16), np.zeros(16)
        M[:9, :9], h[:9], G[:9] = M9, h9, G9

        # Summed over the bodies and their three rows at once: Σ_k A_kᵀ B_k = A.reshape(18, 16)ᵀ …
        b = self._mechanism_bodies(q, qd, bpose, motion)
        Jv, Jw = b.Jv.reshape(18, 16), b.Jw.reshape(18, 16)
        mJv = (b.mass[:, None, None] * b.Jv).reshape(18, 16)
        IJw = (b.inertia @ b.Jw).reshape(18, 16)
        Iw = np.einsum("kij,kj->ki", b.inertia, b.omega)
        spin = np.einsum("kij,kj->ki", b.inertia, b.alpha_bias) + _crosses(b.omega, Iw)
        M += Jv.T @ mJv + Jw.T @ IJw
        h += mJv.T @ b.a_bias.reshape(18) + Jw.T @ spin.reshape(18)
        G += self.p.g * (b.mass @ b.Jv[:, 2, :])
        k = self.mechanism
        qm, qdm = q[MECHANISM], qd[MECHANISM]
        gamma = np.concatenate([bike.constraint_bias(bpose, motion, qdb), k.closure_bias(qm, qdm)])
        return M, h, G, gamma

    def _mechanism_bodies(
        self, q: FloatArray, qd: FloatArray, bpose: BicyclePose, motion: Any
    ) -> _MechanismBodies:
        """Each mechanism body's Jacobians (16 physical coordinates), bias accelerations, angular
        velocity, world inertia and world offset from the rear wheel centre (module docstring)."""
        k = self.mechanism
        qm, qdm = q[MECHANISM], qd[MECHANISM]
        bodies = k.bodies(qm, qdm)
        R = bpose.R[0]
        Jw_B = bpose.Jw[0]
        w_B, al_B = motion.omega[0], motion.alpha_bias[0]
        n_x = R[:, 0]
        RE = R @ _PLANE
        rho = self.mount + bodies.com @ _PLANE.T  # (6, 3) in the rear frame
        r = rho @ R.T  # (6, 3) world directions from the rear wheel centre
        rates = k.rotation_rates @ qdm  # θ̇_k
        Jv = np.zeros((6, 3, 16))
        Jv[:, :, 0:3] = np.eye(3)
        Jv[:, :, :9] -= _skews(r) @ Jw_B
        Jv[:, :, 9:16] = RE @ bodies.jacobian
        Jw = np.zeros((6, 3, 16))
        Jw[:, :, :9] = Jw_B
        Jw[:, :, 9:16] = -n_x[None, :, None] * k.rotation_rates[:, None, :]
        rho_dot = (bodies.jacobian @ qdm) @ RE.T
        a_bias = (
            _crosses(al_B, r)
            + _crosses(w_B, _crosses(w_B, r))
            + 2.0 * _crosses(w_B, rho_dot)
            + bodies.bias @ RE.T
        )
        a3 = bodies.axis @ RE.T
        inertia = k.alpha[:, None, None] * np.eye(3) + k.beta[:, None, None] * (
            a3[:, :, None] * a3[:, None, :]
        )
        return _MechanismBodies(
            mass=k.masses,
            offset=r,
            Jv=Jv,
            Jw=Jw,
            a_bias=a_bias,
            alpha_bias=al_B - rates[:, None] * _cross(w_B, n_x),
            omega=w_B - rates[:, None] * n_x,
            inertia=inertia,
        )

    def mechanism_wrench(
        self, q: FloatArray, qd: FloatArray, qdd: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """The force [N] and the moment about the mounting point [N m] that the mechanism
        exerts on the rear frame (world paper axes) in the motion (q, q̇, q̈): by Newton and
        Euler over its six bodies, minus what the rear frame must supply to move them as they
        move against gravity — F = −Σ m (a − g), M = −Σ [ρ × m (a − g) + I α + ω × I ω] with ρ
        from the mount (gravity along +z, paper axes)."""
        bpose = self.bicycle.pose(q[list(BICYCLE)])
        motion = self.bicycle.motion(bpose, qd[list(BICYCLE)])
        mount = bpose.R[0] @ self.mount
        g = np.array([0.0, 0.0, self.p.g])
        b = self._mechanism_bodies(q, qd, bpose, motion)
        pull = b.mass[:, None] * (b.Jv @ qdd[:16] + b.a_bias - g)
        alpha = b.Jw @ qdd[:16] + b.alpha_bias
        spin = np.einsum("kij,kj->ki", b.inertia, alpha) + _crosses(
            b.omega, np.einsum("kij,kj->ki", b.inertia, b.omega)
        )
        return -pull.sum(axis=0), -(_crosses(b.offset - mount, pull) + spin).sum(axis=0)

    def accelerations(
        self,
        q: FloatArray,
        qd: FloatArray,
        torques: Torques | None = None,
        efforts: FloatArray | None = None,
    ) -> FloatArray:
        """q̈ (18) under bicycle ``torques`` and mechanism ``efforts`` (τ_ψ₁, τ_ψ₂, F_δ₁, F_δ₂)."""
        B, pose = self.constraint_jacobian(q)
        return self._solve(q, qd, B, self.speed_map(B), pose, torques, efforts)

    def _solve(
        self,
        q: FloatArray,
        qd: FloatArray,
        B: FloatArray,
        Tt: FloatArray,
        pose: BicyclePose,
        torques: Torques | None,
        efforts: FloatArray | None,
    ) -> FloatArray:
        t = torques or Torques()
        M, h, G, gamma = self.mass_and_forces(q, qd, pose)
        force = G - h
        force[PHI] += t.lean
        force[DELTA] += t.steer
        force[THETA_R] += t.pedal
        if efforts is not None:
            force[9:13] += efforts
        T16 = Tt[:16].T
        A = np.zeros((18, 18))
        A[:12] = B
        A[12:, :16] = T16 @ M
        return np.linalg.solve(A, np.concatenate([-gamma, T16 @ force]))

    def state_derivative(
        self,
        q: FloatArray,
        u: FloatArray,
        torques: Torques | None = None,
        efforts: FloatArray | None = None,
    ) -> tuple[FloatArray, FloatArray]:
        """(q̇, q̈) at a completed configuration q and independent speeds u (6): the formulas
        of :meth:`state_derivative_numpy`, compiled (:mod:`bikesim.reference.compiled`; those
        formulas themselves without a C compiler)."""
        compiled = self.compiled
        if compiled is not None:
            return compiled(q, u, torques, efforts)
        return self.state_derivative_numpy(q, u, torques, efforts)

    @cached_property
    def compiled(self) -> CompiledDerivative | None:
        """The compiled state derivative (made on first use), or None without a C compiler."""
        m, k = self.m, self.mechanism
        lengths = {"b": m.b, "L": m.L, "a": m.a, "h0": k.h0, "load_height": m.load_height}
        mechanism = MechanismConstants.of(lengths, self.mount, k.masses, k.alpha, k.beta)
        return compiled_unmanned(self.bicycle.compiled_constants(), mechanism)

    def state_derivative_numpy(
        self,
        q: FloatArray,
        u: FloatArray,
        torques: Torques | None = None,
        efforts: FloatArray | None = None,
    ) -> tuple[FloatArray, FloatArray]:
        """(q̇, q̈) at a completed configuration q and independent speeds u (6), from the
        formulas of this module (the definition that the compiled path follows)."""
        B, pose = self.constraint_jacobian(q)
        Tt = self.speed_map(B)
        qd = Tt @ np.asarray(u, dtype=float)
        return qd, self._solve(q, qd, B, Tt, pose, torques, efforts)

    def energy(self, q: FloatArray, qd: FloatArray) -> tuple[float, float]:
        """(kinetic, potential) energy [J]; potential zero at the ground, z down."""
        M, _, _, _ = self.mass_and_forces(q, qd)
        bike_pose = self.bicycle.pose(q[list(BICYCLE)])
        R, c = bike_pose.R[0], q[0:3]
        com = self.mechanism.bodies(q[MECHANISM], qd[MECHANISM]).com
        z = c[2] + ((self.mount + com @ _PLANE.T) @ R.T)[:, 2]
        _, potential_bicycle = self.bicycle.energy(q[list(BICYCLE)], qd[list(BICYCLE)])
        potential = potential_bicycle - self.p.g * float(self.mechanism.masses @ z)
        return 0.5 * float(qd[:16] @ M @ qd[:16]), potential
