"""Dynamics of the 2-RHR tilt mechanism: its bodies' planar kinematics and, on a fixed base,
the constrained Lagrange equations of Liu, Jia & Han (2009), eq. (47).

Coordinates (seed §III, the mechanism's part of its 16 generalized coordinates)::

    q_m = [ψ₁, ψ₂, δ₁, δ₂, u, w, B]

the branch rotations and length changes (:mod:`bikesim.mechanism`) and the platform pose,
tied by four holonomic loop-closure equations: each platform joint Pᵢ, reached through its
branch, equals Pᵢ reached from the platform pose,

    Φ₁ = B₁ + (L + δ₁) d₁(ψ₁) − (c − (a/2) e(B)) = 0,
    Φ₂ = B₂ + (L + δ₂) d₂(ψ₂) − (c + (a/2) e(B)) = 0,

with d₁ = (cos ψ₁, sin ψ₁), d₂ = (−cos ψ₂, sin ψ₂), c = (u, h₀ + w), e = (cos B, −sin B),
planar axes (p right, q up) at the middle of the base support.  Seven coordinates, four
constraints: three degrees of freedom, the platform pose.

The six bodies (branch i lower bar, upper bar; platform; load) move in that plane: each
has a planar centre-of-mass position r_k(q_m), a planar rotation θ_k (counter-clockwise,
from p towards q: ψ₁ for branch 1, π − ψ₂ for branch 2, −B for the platform and the load)
and an inertia tensor α_k I + β_k a_k a_kᵀ about its centre, a_k the in-plane symmetry
axis (the bar, the platform line; the cube load is isotropic) — the tensors
:mod:`bikesim.model.unmanned` gives MuJoCo.

Eq. (47) is garbled in the seed's text; reconstructed, it is Lagrange's equations of the
first kind, ``d/dt ∂T/∂q̇ − ∂T/∂q + ∂V/∂q = Q + Φ_qᵀ λ``.  With T = ½ q̇ᵀ M q̇ assembled from
the body Jacobians (``M = Σ m_k J_kᵀ J_k + α_k J_θkᵀ J_θk``), the velocity-product terms
are ``h = Σ m_k J_kᵀ (J̇_k q̇)`` (the rotation rates are linear in q̇ with constant
coefficients, so they add none), and the multipliers λ are the loop-closure forces at the
platform joints [N].  Q holds the actuator efforts on their own coordinates
(τ_ψ₁, τ_ψ₂ [N m], F_δ₁, F_δ₂ [N]; seed eq. 46); each reacts on the body the joint is
cut from, which relative coordinates account for by themselves.

No mujoco here: this is the reference the MuJoCo mechanism is checked against.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from bikesim.mechanism import (
    MechanismParameters,
    Pose,
    inverse_kinematics,
    min_norm_efforts,
    velocity_jacobian,
)

FloatArray = NDArray[np.float64]

#: The mechanism's seven coordinates, in order.
MECHANISM_COORDINATES = ("psi1", "psi2", "delta1", "delta2", "u", "w", "B")
#: Its bodies, in order.
MECHANISM_BODIES = ("branch1_lower", "branch1_upper", "branch2_lower", "branch2_upper", "platform", "load")
#: Indices of the joint coordinates (dependent) and of the platform pose (independent).
JOINT_COORDINATES = (0, 1, 2, 3)
POSE_COORDINATES = (4, 5, 6)


@dataclass(frozen=True)
class PlanarBodies:
    """The six bodies' planar kinematics at one state (order of MECHANISM_BODIES)."""

    com: FloatArray
    """(6, 2) centres of mass (p, q) [m]."""
    jacobian: FloatArray
    """(6, 2, 7) ∂com/∂q_m."""
    bias: FloatArray
    """(6, 2) centre-of-mass accelerations with q̈_m = 0 (J̇ q̇) [m/s²]."""
    axis: FloatArray
    """(6, 2) in-plane unit symmetry axes (the inertia tensors' a_k)."""


class MechanismKinematics:
    """Body and loop-closure kinematics of one mechanism as functions of q_m."""

    def __init__(self, m: MechanismParameters) -> None:
        self.m = m
        self.h0 = m.nominal_height
        self.masses = np.array([m.m_lower, m.m_upper, m.m_lower, m.m_upper, m.m_platform, m.m_load])
        lower, upper = m.bar_inertia(m.m_lower), m.bar_inertia(m.m_upper)
        across, along = m.platform_inertia
        #: α_k, β_k of the tensors α I + β a aᵀ [kg m²]; α is also the moment about the
        #: forward axis (perpendicular to the plane).
        self.alpha = np.array([lower[0], upper[0], lower[0], upper[0], across, m.load_inertia])
        self.beta = np.array([lower[2] - lower[0], upper[2] - upper[0]] * 2 + [along - across, 0.0])
        #: θ̇_k = rotation_rates @ q̇_m (constant).
        self.rotation_rates = np.zeros((6, 7))
        self.rotation_rates[0:2, 0] = 1.0
        self.rotation_rates[2:4, 1] = -1.0
        self.rotation_rates[4:6, 6] = -1.0

    @staticmethod
    def _directions(psi1: float, psi2: float) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """d₁, d₁', d₂, d₂' (derivatives with respect to their own angle; d'' = −d)."""
        c1, s1, c2, s2 = math.cos(psi1), math.sin(psi1), math.cos(psi2), math.sin(psi2)
        return np.array([c1, s1]), np.array([-s1, c1]), np.array([-c2, s2]), np.array([s2, c2])

    def bodies(self, q: FloatArray, qd: FloatArray) -> PlanarBodies:
        m = self.m
        psi1, psi2, delta1, delta2, u, w, B = (float(v) for v in q)
        dpsi1, dpsi2, ddelta1, ddelta2, _, _, dB = (float(v) for v in qd)
        d1, d1p, d2, d2p = self._directions(psi1, psi2)
        base1, base2 = np.array([-m.b / 2, 0.0]), np.array([m.b / 2, 0.0])
        n = np.array([math.sin(B), math.cos(B)])  # the platform's up normal
        e = np.array([math.cos(B), -math.sin(B)])  # along the platform, left to right
        centre = np.array([u, self.h0 + w])
        com = np.empty((6, 2))
        J = np.zeros((6, 2, 7))
        bias = np.zeros((6, 2))
        quarter, upper1, upper2 = m.L / 4, 0.75 * m.L + delta1, 0.75 * m.L + delta2
        com[0], J[0, :, 0], bias[0] = base1 + quarter * d1, quarter * d1p, -quarter * dpsi1**2 * d1
        com[1], J[1, :, 0], J[1, :, 2] = base1 + upper1 * d1, upper1 * d1p, d1
        bias[1] = -upper1 * dpsi1**2 * d1 + 2 * dpsi1 * ddelta1 * d1p
        com[2], J[2, :, 1], bias[2] = base2 + quarter * d2, quarter * d2p, -quarter * dpsi2**2 * d2
        com[3], J[3, :, 1], J[3, :, 3] = base2 + upper2 * d2, upper2 * d2p, d2
        bias[3] = -upper2 * dpsi2**2 * d2 + 2 * dpsi2 * ddelta2 * d2p
        com[4], J[4, 0, 4], J[4, 1, 5] = centre, 1.0, 1.0
        com[5] = centre + m.load_height * n
        J[5, 0, 4] = J[5, 1, 5] = 1.0
        J[5, :, 6] = m.load_height * e  # ∂n/∂B = (cos B, −sin B)
        bias[5] = -m.load_height * dB**2 * n
        axis = np.array([d1, d1, d2, d2, e, e])
        return PlanarBodies(com=com, jacobian=J, bias=bias, axis=axis)

    def closure(self, q: FloatArray) -> FloatArray:
        """Φ (4,): the loop-closure residuals [m] (P₁ then P₂, p and q components)."""
        m = self.m
        psi1, psi2, delta1, delta2, u, w, B = (float(v) for v in q)
        d1, _, d2, _ = self._directions(psi1, psi2)
        centre, e = np.array([u, self.h0 + w]), np.array([math.cos(B), -math.sin(B)])
        p1 = np.array([-m.b / 2, 0.0]) + (m.L + delta1) * d1 - (centre - 0.5 * m.a * e)
        p2 = np.array([m.b / 2, 0.0]) + (m.L + delta2) * d2 - (centre + 0.5 * m.a * e)
        return np.concatenate([p1, p2])

    def closure_jacobian(self, q: FloatArray) -> FloatArray:
        """Φ_q (4×7)."""
        m = self.m
        psi1, psi2, delta1, delta2, _, _, B = (float(v) for v in q)
        _, d1p, _, d2p = self._directions(psi1, psi2)
        d1, _, d2, _ = self._directions(psi1, psi2)
        de = np.array([-math.sin(B), -math.cos(B)])
        out = np.zeros((4, 7))
        out[0:2, 0], out[0:2, 2] = (m.L + delta1) * d1p, d1
        out[2:4, 1], out[2:4, 3] = (m.L + delta2) * d2p, d2
        out[0:2, 4:6] = out[2:4, 4:6] = -np.eye(2)
        out[0:2, 6], out[2:4, 6] = 0.5 * m.a * de, -0.5 * m.a * de
        return out

    def closure_bias(self, q: FloatArray, qd: FloatArray) -> FloatArray:
        """γ = Φ̇_q q̇ (4,), so that Φ_q q̈ = −γ."""
        m = self.m
        psi1, psi2, delta1, delta2, _, _, B = (float(v) for v in q)
        dpsi1, dpsi2, ddelta1, ddelta2, _, _, dB = (float(v) for v in qd)
        d1, d1p, d2, d2p = self._directions(psi1, psi2)
        e = np.array([math.cos(B), -math.sin(B)])
        g1 = -(m.L + delta1) * dpsi1**2 * d1 + 2 * dpsi1 * ddelta1 * d1p - 0.5 * m.a * dB**2 * e
        g2 = -(m.L + delta2) * dpsi2**2 * d2 + 2 * dpsi2 * ddelta2 * d2p + 0.5 * m.a * dB**2 * e
        return np.concatenate([g1, g2])

    def coordinates(self, pose: Pose) -> FloatArray:
        """q_m of a platform pose (closed-form inverse kinematics)."""
        return np.concatenate([inverse_kinematics(self.m, pose).as_array(), [pose.u, pose.w, pose.B]])

    def speed_map(self, pose: Pose) -> FloatArray:
        """q̇_m = S (u̇, ẇ, Ḃ): S (7×3) stacks the velocity Jacobian on the identity."""
        return np.vstack([velocity_jacobian(self.m, pose), np.eye(3)])


@dataclass(frozen=True)
class MechanismTrajectory:
    """A fixed-base mechanism trajectory sampled at ``t``."""

    t: FloatArray
    q: FloatArray
    """(n, 7) coordinates (MECHANISM_COORDINATES)."""
    qd: FloatArray
    """(n, 7) rates."""
    energy: FloatArray
    """Kinetic + potential energy [J] (potential zero at the base line)."""
    closure_residual: FloatArray
    """max |Φ| [m] at each sample."""


class FixedBaseMechanism:
    """The mechanism on a fixed, upright base, gravity g along −q: seed eq. (47)."""

    def __init__(self, m: MechanismParameters, g: float = 9.81) -> None:
        self.kinematics = MechanismKinematics(m)
        self.m, self.g = m, float(g)

    def mass_and_forces(self, q: FloatArray, qd: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """M (7×7), velocity-product forces h and gravity forces G (7,)."""
        k = self.kinematics
        bodies = k.bodies(q, qd)
        J, masses = bodies.jacobian, k.masses
        M = np.einsum("k,kai,kaj->ij", masses, J, J) + np.einsum(
            "k,ki,kj->ij", k.alpha, k.rotation_rates, k.rotation_rates
        )
        h = np.einsum("k,kai,ka->i", masses, J, bodies.bias)
        G = -self.g * (masses @ J[:, 1, :])
        return M, h, G

    def accelerations(
        self, q: FloatArray, qd: FloatArray, efforts: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """(q̈_m, λ): ``M q̈ + h = G + Q + Φ_qᵀ λ`` with ``Φ_q q̈ = −γ`` (eq. 47); λ [N] are the
        loop-closure forces on the branches at P₁, P₂ (p, q components)."""
        k = self.kinematics
        M, h, G = self.mass_and_forces(q, qd)
        Phi = k.closure_jacobian(q)
        Q = np.zeros(7)
        Q[list(JOINT_COORDINATES)] = efforts
        A = np.zeros((11, 11))
        A[:7, :7], A[:7, 7:], A[7:, :7] = M, -Phi.T, Phi
        x = np.linalg.solve(A, np.concatenate([G + Q - h, -k.closure_bias(q, qd)]))
        return x[:7], x[7:]

    def energy(self, q: FloatArray, qd: FloatArray) -> float:
        """Kinetic + potential energy [J]."""
        k = self.kinematics
        M, _, _ = self.mass_and_forces(q, qd)
        com = k.bodies(q, qd).com
        return 0.5 * float(qd @ M @ qd) + self.g * float(k.masses @ com[:, 1])

    def holding_efforts(self, pose: Pose) -> FloatArray:
        """Minimum-norm efforts (:func:`~bikesim.mechanism.min_norm_efforts`) that hold the
        whole mechanism — bars, platform and load — at rest at ``pose``: the generalized
        gravity forces projected on the platform pose, ``Jᵀ e = −Sᵀ G``."""
        q = self.kinematics.coordinates(pose)
        _, _, G = self.mass_and_forces(q, np.zeros(7))
        S = self.kinematics.speed_map(pose)
        return min_norm_efforts(self.m, pose, -S.T @ G, jacobian=S[:4])

    def simulate(
        self,
        pose: Pose,
        efforts: Callable[[float, FloatArray, FloatArray], FloatArray],
        duration: float,
        sample: float = 0.01,
        period: float | None = None,
        rtol: float = 1e-11,
        atol: float = 1e-12,
    ) -> MechanismTrajectory:
        """Integrate from rest at ``pose`` for ``duration`` s under ``efforts(t, q, q̇)`` (4,).

        ``period``: the efforts are evaluated every ``period`` s and held in between (a
        sampled servo; ``sample`` must be a multiple of it); ``None``: continuously.  The
        integrated state is the platform pose and its rates; the joint coordinates and
        rates follow from the closed-form inverse kinematics, so the loop stays closed to
        round-off and eq. (47)'s accelerations are evaluated on the constraint manifold.
        """
        k = self.kinematics

        def full(x: FloatArray) -> tuple[FloatArray, FloatArray]:
            p = Pose(float(x[0]), float(x[1]), float(x[2]))
            return k.coordinates(p), k.speed_map(p) @ x[3:]

        def rhs(held: FloatArray | None) -> Callable[[float, FloatArray], FloatArray]:
            def f(t: float, x: FloatArray) -> FloatArray:
                q, qd = full(x)
                qdd, _ = self.accelerations(q, qd, efforts(t, q, qd) if held is None else held)
                return np.concatenate([x[3:], qdd[list(POSE_COORDINATES)]])

            return f

        def integrate(
            f: Callable[[float, FloatArray], FloatArray],
            t0: float,
            t1: float,
            x: FloatArray,
            t_eval: FloatArray | None = None,
        ) -> FloatArray:
            sol = solve_ivp(f, (t0, t1), x, method="DOP853", t_eval=t_eval, rtol=rtol, atol=atol)
            if sol.status < 0:
                raise RuntimeError(f"mechanism integration failed: {sol.message}")
            return np.asarray(sol.y.T)

        x0 = np.array([pose.u, pose.w, pose.B, 0.0, 0.0, 0.0])
        n = round(duration / sample)
        if period is None:
            xs = integrate(rhs(None), 0.0, n * sample, x0, np.linspace(0.0, n * sample, n + 1))
        else:
            every = round(sample / period)
            if every < 1 or not math.isclose(every * period, sample, rel_tol=1e-9):
                raise ValueError(f"sample: must be a multiple of period = {period!r} s, got {sample!r}")
            rows, x = [x0], x0
            for i in range(n * every):
                q, qd = full(x)
                x = integrate(rhs(efforts(i * period, q, qd)), i * period, (i + 1) * period, x)[-1]
                if (i + 1) % every == 0:
                    rows.append(x)
            xs = np.array(rows)
        qs, qds = zip(*(full(x) for x in xs), strict=True)
        q_arr, qd_arr = np.array(qs), np.array(qds)
        return MechanismTrajectory(
            t=np.arange(len(xs), dtype=float) * sample,
            q=q_arr,
            qd=qd_arr,
            energy=np.array([self.energy(q, qd) for q, qd in zip(q_arr, qd_arr, strict=True)]),
            closure_residual=np.array([float(np.max(np.abs(k.closure(q)))) for q in q_arr]),
        )
