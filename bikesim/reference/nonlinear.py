"""Nonlinear Whipple–Carvallo bicycle with holonomic and nonholonomic wheel–ground constraints.

The formulation follows Chen, Dao & Yang (2005), "Turning dynamics and equilibrium of
two-wheeled vehicles", J. Mech. Sci. Tech. 19(1) 377–387 (the seed
``turning_dynamics_two_wheeled_vehicles_chen2005.txt``), in the axes and symbols of
Meijaard et al. (2007): x forward, y right, z down.

Configuration (seed eq. 1, and the expanded vector of §3.3)::

    q = [X, Y, Z, ψ, φ, θ, δ, θ_R, θ_F, α_R, α_F]

(X, Y, Z) is the reference point — chosen here as the rear wheel centre —, ψ, φ, θ the
yaw, roll (lean) and pitch of the rear frame, δ the steer angle, θ_R, θ_F the wheel
angles relative to their frames, and α_R, α_F the contact-point angles: the angle in
each wheel plane from the frame's z axis to the contact point (seed: "the included
angle between R_r and k_c"), algebraic variables without inertia.

Constraints (seed §3): per wheel one contact-on-ground holonomic constraint (eqs. 10,
20), one tangency constraint — the rim is tangent to the ground at the contact, i.e.
the contact radius is perpendicular to the wheel's ground line (eqs. 13, 22) — and two
no-slip nonholonomic constraints on the velocity of the wheel's material point at the
contact (eqs. 16–17, 24–25); the third velocity component (eqs. 18, 26) is the time
derivative of the holonomic ones, as the seed shows.  Together: ``B q̇ = 0`` with the
8×11 constraint Jacobian B (eq. 27).

Dynamics (seed eqs. 28–30): Lagrange's equations with multipliers,
``J q̈ = Q + Bᵀ λ``, the multipliers eliminated by the orthogonal complement T of B
(``T Bᵀ = 0``): ``T (J q̈ − Q) = 0`` together with ``B q̈ = −Ḃ q̇``.  T is chosen as the
transpose of the velocity map ``q̇ = Tᵀ u`` of the independent speeds
``u = (φ̇, δ̇, θ̇_R)``, which makes ``T(J q̈ − Q) = 0`` Kane's equations.  The mass matrix J
and the velocity-product terms are assembled from body Jacobians and bias accelerations
(Newton–Euler), equivalent to differentiating the kinetic energy of eq. (5), and exact
to round-off for any parameter set without a symbolic engine.

Reconstructions and deviations from the seed (its equations are garbled in the text):

* The rear frame orientation is yaw–roll–pitch, ``R = Rz(ψ) Rx(φ) Ry(θ)`` (Meijaard
  2007, Moore 2012), not the seed's 3-2-1 sequence, so that φ is the lean of the linear
  model and the rear wheel's contact depends on ψ and φ only.
* The generalized speeds are the coordinate rates, not the seed's body-frame
  quasi-velocities (its eqs. 6–8); the two are related by the seed's matrix W and give
  the same motion.
* The constraint equations are written in vector form (contact point
  ``p = c + r R_K (sin α, 0, cos α)``, tangency ``(R_K (cos α, 0, −sin α))_z = 0``,
  no-slip ``(v_c + ω_wheel × (p − c))_{x,y} = 0``) rather than expanded in Euler angles.

The module is one cohesive formula set — kinematics, constraints, their Jacobian and bias,
mass matrix and forces of one model, each used by the next — and is kept in one file on
purpose (its integration, steady turns and benchmarks are separate modules).

References
----------
C.-K. Chen, T.-S. Dao, C.-K. Yang, J. Mech. Sci. Tech. 19 (2005) 377–387,
doi:10.1007/BF02916158.
J. P. Meijaard et al., Proc. R. Soc. A 463 (2007) 1955–1982, doi:10.1098/rspa.2007.1857.
P. Basu-Mandal, A. Chatterjee, J. M. Papadopoulos, Proc. R. Soc. A 463 (2007) 1983–2003.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from bikesim.parameters import WhippleParameters
from bikesim.reference.compiled import CompiledWhipple, WhippleConstants, compiled_whipple

FloatArray = NDArray[np.float64]

#: The eleven coordinates (seed §3.3), in order.
COORDINATES = ("X", "Y", "Z", "psi", "phi", "theta", "delta", "thetaR", "thetaF", "alphaR", "alphaF")
#: Coordinates integrated as states; the others follow from the holonomic constraints.
INDEPENDENT_COORDINATES = (0, 1, 3, 4, 6, 7, 8)
DEPENDENT_COORDINATES = (2, 5, 9, 10)
#: Independent speeds u = (φ̇, δ̇, θ̇_R).
INDEPENDENT_SPEEDS = (4, 6, 7)
DEPENDENT_SPEEDS = (0, 1, 2, 3, 5, 8, 9, 10)
(X, Y, Z, PSI, PHI, THETA, DELTA, THETA_R, THETA_F, ALPHA_R, ALPHA_F) = range(11)

_I3 = np.eye(3)
_EX = np.array([1.0, 0.0, 0.0])
_EY = np.array([0.0, 1.0, 0.0])
_EZ = np.array([0.0, 0.0, 1.0])


def rear_frame_rotation(psi: float, phi: float, theta: float) -> FloatArray:
    """``Rz(ψ) Rx(φ) Ry(θ)`` (world ← rear frame), multiplied out."""
    cps, sps = math.cos(psi), math.sin(psi)
    cph, sph = math.cos(phi), math.sin(phi)
    cth, sth = math.cos(theta), math.sin(theta)
    return np.array(
        [
            [cps * cth - sps * sph * sth, -sps * cph, cps * sth + sps * sph * cth],
            [sps * cth + cps * sph * sth, cps * cph, sps * sth - cps * sph * cth],
            [-cph * sth, sph, cph * cth],
        ]
    )


def _skew(a: FloatArray) -> FloatArray:
    x, y, z = a.tolist()  # Python floats: much faster than numpy scalars for 3-vectors
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def _c(a: Sequence[float], b: Sequence[float]) -> tuple[float, float, float]:
    """Cross product of two 3-sequences of Python floats."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _ax(s: float, a: Sequence[float], b: Sequence[float]) -> tuple[float, float, float]:
    """s a + b for 3-sequences of Python floats."""
    return (s * a[0] + b[0], s * a[1] + b[1], s * a[2] + b[2])


def _cross(a: FloatArray, b: FloatArray) -> FloatArray:
    a0, a1, a2 = a.tolist()
    b0, b1, b2 = b.tolist()
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


@dataclass(frozen=True)
class Torques:
    """Applied torques [N m] (generalized forces of φ, δ and θ_R)."""

    lean: float = 0.0
    """T_φ, between the rear frame and the world about the lean axis (Meijaard 2007)."""
    steer: float = 0.0
    """T_δ, between the rear frame and the front frame about the steer axis."""
    pedal: float = 0.0
    """On the rear wheel about its axle, reacting on the rear frame (positive drives
    θ_R positive, i.e. backwards: v = −r_R θ̇_R)."""


#: Body order in the stacked arrays: rear frame, rear wheel, front frame, front wheel.
BODIES = ("B", "R", "H", "F")
_B, _R, _H, _F = range(4)


@dataclass
class Pose:
    """Configuration-dependent kinematics; body arrays stacked in the order of BODIES.

    Jacobians are 3×9 in the rates of the nine physical coordinates q[:9].
    """

    R: FloatArray
    """(4, 3, 3) body orientations (the wheels' tensors are axisymmetric, so the
    carrier frame's orientation is used for them)."""
    Jv: FloatArray
    """(4, 3, 9) centre-of-mass velocity Jacobians."""
    Jw: FloatArray
    """(4, 3, 9) angular velocity Jacobians."""
    com: FloatArray
    """(4, 3) centres of mass."""
    n1: FloatArray
    n2: FloatArray
    a_w: FloatArray
    hF: FloatArray
    r_S: FloatArray
    r_com: FloatArray
    """(4, 3) lever arms used by the bias accelerations (B from c, -, H and F from S)."""
    contact_dirs: tuple[tuple[FloatArray, FloatArray], tuple[FloatArray, FloatArray]]


@dataclass
class Motion:
    """Velocity-dependent kinematics: angular velocities and bias accelerations (q̈ = 0)."""

    omega: FloatArray
    """(4, 3)."""
    alpha_bias: FloatArray
    """(4, 3)."""
    a_bias: FloatArray
    """(4, 3) centre-of-mass accelerations with q̈ = 0."""


class WhippleModel:
    """The nonlinear constrained bicycle for one parameter set (numeric, no mujoco)."""

    def __init__(self, p: WhippleParameters) -> None:
        self.p = p
        sl, cl = math.sin(p.lam), math.cos(p.lam)
        # Constant vectors (rear frame axes, origin at the rear wheel centre; front frame
        # origin at the steer axis' nominal ground point S).
        self.b_B = np.array([p.xB, 0.0, p.zB + p.rR])
        self.s = np.array([p.w + p.c, 0.0, p.rR])
        self.axis = np.array([sl, 0.0, cl])  # steer axis, pointing down
        self.h_H = np.array([p.xH - p.w - p.c, 0.0, p.zH])
        self.d_F = np.array([-p.c, 0.0, -p.rF])
        self._axis_k = _skew(self.axis)
        self._axis_k2 = self._axis_k @ self._axis_k
        self.mass = {"B": p.mB, "R": p.mR, "H": p.mH, "F": p.mF}
        self._mass_stack = np.array([p.mB, p.mR, p.mH, p.mF])
        self.inertia = {
            "B": np.array([[p.IBxx, 0.0, p.IBxz], [0.0, p.IByy, 0.0], [p.IBxz, 0.0, p.IBzz]]),
            "R": np.diag([p.IRxx, p.IRyy, p.IRxx]),
            "H": np.array([[p.IHxx, 0.0, p.IHxz], [0.0, p.IHyy, 0.0], [p.IHxz, 0.0, p.IHzz]]),
            "F": np.diag([p.IFxx, p.IFyy, p.IFxx]),
        }
        self._inertia_stack = np.stack([self.inertia[b] for b in BODIES])

    # -- configuration ---------------------------------------------------------------

    def rotations(self, q: FloatArray) -> tuple[FloatArray, FloatArray]:
        """R_B (rear frame) and R_H (front frame), world ← body."""
        RB = rear_frame_rotation(q[PSI], q[PHI], q[THETA])
        return RB, RB @ self.steer_rotation(q[DELTA])

    def steer_rotation(self, delta: float) -> FloatArray:
        """Rotation of the front frame relative to the rear frame by δ about the steer axis."""
        return _I3 + math.sin(delta) * self._axis_k + (1.0 - math.cos(delta)) * self._axis_k2

    def holonomic_residuals(self, q: FloatArray) -> FloatArray:
        """Seed eqs. (10), (13), (20), (22): contact heights [m] and tangency conditions."""
        p = self.p
        RB, RH = self.rotations(q)
        c = q[X:PSI]
        cF = c + RB @ (self.s + self.steer_rotation(q[DELTA]) @ self.d_F)
        out = np.empty(4)
        for k, (R, centre, r, a) in enumerate(((RB, c, p.rR, q[ALPHA_R]), (RH, cF, p.rF, q[ALPHA_F]))):
            e = R @ np.array([math.sin(a), 0.0, math.cos(a)])
            e_t = R @ np.array([math.cos(a), 0.0, -math.sin(a)])
            out[2 * k] = centre[2] + r * e[2]
            out[2 * k + 1] = e_t[2]
        return out

    def complete(self, q: FloatArray, theta_guess: float | None = None) -> FloatArray:
        """The eleven coordinates with Z, θ, α_R, α_F solved from the holonomic constraints.

        Rear wheel: its axle depends on ψ and φ only, so the lowest rim point gives
        Z = −r_R cos φ and α_R in closed form.  Front wheel: Newton on the pitch θ
        (analytic derivative) for zero height of its lowest rim point.  α_F, α_R are
        the angles of those lowest points (tangency, eqs. 13, 22).  Compiled
        (:mod:`bikesim.reference.compiled`) where a C compiler is; :meth:`complete_numpy`.
        """
        q = np.array(q, dtype=float)
        theta = float(q[THETA] if theta_guess is None else theta_guess)
        compiled = self.compiled
        if compiled is None:
            return self.complete_numpy(q, theta)
        done = compiled.complete(q, theta)
        if done is None:
            raise ValueError("no pitch angle puts both wheels on the ground (front contact lost)")
        return done

    def complete_numpy(self, q: FloatArray, theta_guess: float | None = None) -> FloatArray:
        """:meth:`complete` from this module's formulas."""
        p = self.p
        q = np.array(q, dtype=float)
        theta = float(q[THETA] if theta_guess is None else theta_guess)
        cph, sph = math.cos(q[PHI]), math.sin(q[PHI])
        rd = self.steer_rotation(q[DELTA])
        (o0, o1, o2) = (self.s + rd @ self.d_F).tolist()  # front wheel centre, rear frame axes
        (c00, c10, c20), (c02, c12, c22) = rd[:, 0].tolist(), rd[:, 2].tolist()
        z_rear = -p.rR * cph

        def height(th: float) -> tuple[float, float]:
            # Only the third row of R_B matters: (−cos φ sin θ, sin φ, cos φ cos θ).
            cth, sth = math.cos(th), math.sin(th)
            r0, r1, r2 = -cph * sth, sph, cph * cth
            d0, d2 = -cph * cth, -cph * sth  # d/dθ of that row (the middle entry is constant)
            h0, h2 = r0 * c00 + r1 * c10 + r2 * c20, r0 * c02 + r1 * c12 + r2 * c22  # row 3 of R_H
            g0, g2 = d0 * c00 + d2 * c20, d0 * c02 + d2 * c22
            rim = math.hypot(h0, h2)
            f = z_rear + r0 * o0 + r1 * o1 + r2 * o2 + p.rF * rim
            df = d0 * o0 + d2 * o2 + p.rF * (h0 * g0 + h2 * g2) / rim
            return f, df

        f, df = height(theta)
        for _ in range(30):
            if abs(f) < 1e-16:
                break
            step = f / df
            theta -= step
            f, df = height(theta)
            if abs(step) < 1e-15:  # converged to round-off
                break
        if not abs(f) < 1e-12:
            raise ValueError("no pitch angle puts both wheels on the ground (front contact lost)")
        q[THETA] = theta
        RB, RH = self.rotations(q)
        q[Z] = z_rear
        q[ALPHA_R] = math.atan2(RB[2, 0], RB[2, 2])
        q[ALPHA_F] = math.atan2(RH[2, 0], RH[2, 2])
        return q

    # -- kinematics ------------------------------------------------------------------

    def pose(self, q: FloatArray) -> Pose:
        """Rotations, Jacobians and contact directions at the configuration q."""
        RB, RH = self.rotations(q)
        n1 = np.array([math.cos(q[PSI]), math.sin(q[PSI]), 0.0])  # Rz(ψ) e_x
        n2 = RB[:, 1]  # Rz(ψ) Rx(φ) e_y: Ry(θ) leaves e_y alone; also the rear axle
        a_w = RB @ self.axis
        hF = RH[:, 1]
        Jw = np.zeros((4, 3, 9))
        Jw[:, :, PSI] = _EZ
        Jw[:, :, PHI] = n1
        Jw[:, :, THETA] = n2
        Jw[_R, :, THETA_R] = n2
        Jw[_H:, :, DELTA] = a_w
        Jw[_F, :, THETA_F] = hF
        r_B, r_S, r_H, r_F = RB @ self.b_B, RB @ self.s, RH @ self.h_H, RH @ self.d_F
        Jv = np.zeros((4, 3, 9))
        Jv[:, :, X:PSI] = np.eye(3)
        Jv[_B] -= _skew(r_B) @ Jw[_B]
        J_S = Jv[_R] - _skew(r_S) @ Jw[_B]
        Jv[_H] = J_S - _skew(r_H) @ Jw[_H]
        Jv[_F] = J_S - _skew(r_F) @ Jw[_H]
        c = q[X:PSI]
        contact_dirs = []
        for R, a in ((RB, q[ALPHA_R]), (RH, q[ALPHA_F])):
            sa, ca = math.sin(a), math.cos(a)
            contact_dirs.append((R[:, 0] * sa + R[:, 2] * ca, R[:, 0] * ca - R[:, 2] * sa))
        return Pose(
            R=np.array([RB, RB, RH, RH]),
            Jv=Jv,
            Jw=Jw,
            com=np.array([c + r_B, c, c + r_S + r_H, c + r_S + r_F]),
            n1=n1,
            n2=n2,
            a_w=a_w,
            hF=hF,
            r_S=r_S,
            r_com=np.array([r_B, np.zeros(3), r_H, r_F]),
            contact_dirs=(contact_dirs[0], contact_dirs[1]),
        )

    def motion(self, pose: Pose, qd: FloatArray) -> Motion:
        """Angular velocities and the accelerations of the bodies with q̈ = 0.

        The 3-vector algebra runs on Python floats (``_c``, ``_ax``): for vectors this
        small it is several times faster than numpy's per-call overhead.
        """
        omega = pose.Jw @ qd[:9]  # (4, 3)
        psid, phid, thetad = float(qd[PSI]), float(qd[PHI]), float(qd[THETA])
        deltad, thRd, thFd = float(qd[DELTA]), float(qd[THETA_R]), float(qd[THETA_F])
        n1, n2, a_w, hF = pose.n1.tolist(), pose.n2.tolist(), pose.a_w.tolist(), pose.hF.tolist()
        w_B, w_H = omega[_B].tolist(), omega[_H].tolist()
        w_yaw = (0.0, 0.0, psid)
        # α_B = φ̇ (ψ̇ e_z × n1) + θ̇ ((ψ̇ e_z + φ̇ n1) × n2): the Euler-axis rates turning.
        al_B = _ax(phid, _c(w_yaw, n1), _ax(thetad, _c(_ax(phid, n1, w_yaw), n2), (0.0, 0.0, 0.0)))
        al_H = _ax(deltad, _c(w_B, a_w), al_B)
        al_R = _ax(thRd, _c(w_B, n2), al_B)
        al_F = _ax(thFd, _c(w_H, hF), al_H)

        def carry(r: list[float], w: Sequence[float], al: Sequence[float]) -> tuple[float, ...]:
            # a_P − a_O = α × r + ω × (ω × r) for a point P of a body through O.
            return _ax(1.0, _c(al, r), _c(w, _c(w, r)))

        a_S = carry(pose.r_S.tolist(), w_B, al_B)
        r_com = pose.r_com.tolist()
        a_bias = np.array(
            [
                carry(r_com[_B], w_B, al_B),
                (0.0, 0.0, 0.0),
                _ax(1.0, a_S, carry(r_com[_H], w_H, al_H)),
                _ax(1.0, a_S, carry(r_com[_F], w_H, al_H)),
            ]
        )
        return Motion(omega=omega, alpha_bias=np.array([al_B, al_R, al_H, al_F]), a_bias=a_bias)

    # -- constraints -----------------------------------------------------------------

    def constraint_jacobian(self, pose: Pose) -> FloatArray:
        """B (8×11), seed eq. (27): rows contact height, tangency (each differentiated)
        and the two no-slip components, rear wheel then front wheel."""
        p = self.p
        B = np.zeros((8, 11))
        for k, (carrier, wheel, r, col) in enumerate(((_B, _R, p.rR, ALPHA_R), (_H, _F, p.rF, ALPHA_F))):
            e, e_t = pose.contact_dirs[k]
            J_c = pose.Jv[wheel]  # the wheel centre is the wheel's centre of mass
            Jw_K, Jw_W = pose.Jw[carrier], pose.Jw[wheel]
            # Contact on the ground (eqs. 10, 20): (c + r e)_z = 0, e = R_K (sin α, 0, cos α).
            B[2 * k, :9] = J_c[2] - r * (_skew(e) @ Jw_K)[2]
            B[2 * k, col] = r * e_t[2]
            # Tangency (eqs. 13, 22): e_t,z = 0, e_t = R_K (cos α, 0, −sin α).
            B[2 * k + 1, :9] = -(_skew(e_t) @ Jw_K)[2]
            B[2 * k + 1, col] = -e[2]
            # No slip (eqs. 16–17, 24–25): (v_c + ω_wheel × r e)_{x,y} = 0.
            B[4 + 2 * k : 6 + 2 * k, :9] = (J_c - r * _skew(e) @ Jw_W)[:2]
        return B

    def constraint_bias(self, pose: Pose, motion: Motion, qd: FloatArray) -> FloatArray:
        """γ = Ḃ q̇, so that B q̈ = −γ."""
        p = self.p
        gamma = np.zeros(8)
        omega, alpha, acc = motion.omega.tolist(), motion.alpha_bias.tolist(), motion.a_bias.tolist()
        for k, (carrier, wheel, r, col) in enumerate(((_B, _R, p.rR, ALPHA_R), (_H, _F, p.rF, ALPHA_F))):
            e, e_t = (v.tolist() for v in pose.contact_dirs[k])
            ald = float(qd[col])
            a_c = acc[wheel]
            w_K, al_K, w_W, al_W = omega[carrier], alpha[carrier], omega[wheel], alpha[wheel]
            e_dot = _ax(ald, e_t, _c(w_K, e))
            et_dot = _ax(-ald, e, _c(w_K, e_t))
            gamma[2 * k] = a_c[2] + r * _ax(ald, et_dot, _ax(1.0, _c(al_K, e), _c(w_K, e_dot)))[2]
            gamma[2 * k + 1] = _ax(-ald, e_dot, _ax(1.0, _c(al_K, e_t), _c(w_K, et_dot)))[2]
            slip = _ax(r, _ax(1.0, _c(al_W, e), _c(w_W, e_dot)), a_c)
            gamma[4 + 2 * k], gamma[5 + 2 * k] = slip[0], slip[1]
        return gamma

    def speed_map(self, B: FloatArray) -> FloatArray:
        """Tᵀ (11×3): q̇ = Tᵀ u for the independent speeds u = (φ̇, δ̇, θ̇_R); T Bᵀ = 0."""
        Tt = np.zeros((11, 3))
        Tt[list(INDEPENDENT_SPEEDS), :] = np.eye(3)
        Tt[list(DEPENDENT_SPEEDS), :] = -np.linalg.solve(B[:, DEPENDENT_SPEEDS], B[:, INDEPENDENT_SPEEDS])
        return Tt

    def velocities(self, q: FloatArray, u: FloatArray) -> FloatArray:
        """All eleven coordinate rates from the independent speeds (nonholonomic + holonomic)."""
        return self.speed_map(self.constraint_jacobian(self.pose(q))) @ np.asarray(u, dtype=float)

    # -- dynamics --------------------------------------------------------------------

    def mass_and_bias(self, pose: Pose, motion: Motion) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Mass matrix J (9×9), velocity-product forces h and gravity forces G (9,)."""
        Iw = pose.R @ self._inertia_stack @ pose.R.transpose(0, 2, 1)  # (4, 3, 3) world-frame
        Jv = pose.Jv.reshape(12, 9)
        Jw = pose.Jw.reshape(12, 9)
        Jv_m = (pose.Jv * self._mass_stack[:, None, None]).reshape(12, 9)
        IwJw = (Iw @ pose.Jw).reshape(12, 9)
        M = Jv.T @ Jv_m + Jw.T @ IwJw
        Iw_w = (Iw @ motion.omega[:, :, None])[:, :, 0]
        moments = (Iw @ motion.alpha_bias[:, :, None])[:, :, 0]
        for k in range(4):  # gyroscopic ω × I ω
            moments[k] += _cross(motion.omega[k], Iw_w[k])
        h = Jv_m.T @ motion.a_bias.reshape(12) + Jw.T @ moments.reshape(12)
        G = self.p.g * (self._mass_stack @ pose.Jv[:, 2, :])  # gravity acts along +z (down)
        return M, h, G

    def _solve(
        self,
        q: FloatArray,
        qd: FloatArray,
        torques: Torques | None,
        pose: Pose | None = None,
        B: FloatArray | None = None,
        Tt: FloatArray | None = None,
    ) -> FloatArray:
        t = torques or Torques()
        pose = pose if pose is not None else self.pose(q)
        B = B if B is not None else self.constraint_jacobian(pose)
        Tt = Tt if Tt is not None else self.speed_map(B)
        motion = self.motion(pose, qd)
        gamma = self.constraint_bias(pose, motion, qd)
        M9, h9, G9 = self.mass_and_bias(pose, motion)
        T9 = Tt[:9].T
        force = G9 - h9
        force[PHI] += t.lean
        force[DELTA] += t.steer
        force[THETA_R] += t.pedal
        A = np.zeros((11, 11))
        A[:8] = B
        A[8:, :9] = T9 @ M9
        return np.linalg.solve(A, np.concatenate([-gamma, T9 @ force]))

    def accelerations(self, q: FloatArray, qd: FloatArray, torques: Torques | None = None) -> FloatArray:
        """q̈ (11) from seed eq. (30) with B q̈ = −γ: T(J q̈ − Q) = 0 (J q̈ includes h)."""
        return self._solve(q, qd, torques)

    def state_derivative(
        self, q: FloatArray, u: FloatArray, torques: Torques | None = None
    ) -> tuple[FloatArray, FloatArray]:
        """(q̇, q̈) at the configuration q (holonomic constraints satisfied) and speeds u: the
        formulas of :meth:`state_derivative_numpy`, compiled (:mod:`bikesim.reference.compiled`;
        those formulas themselves without a C compiler)."""
        compiled = self.compiled
        if compiled is not None:
            return compiled.state_derivative(q, u, torques)
        return self.state_derivative_numpy(q, u, torques)

    def sample_state(self, q: FloatArray, u: FloatArray) -> tuple[FloatArray, float, float, float, float]:
        """What a sampled trajectory records of the state (q, u): q̇, the kinetic and potential
        energy [J] (:meth:`energy`), the largest holonomic residual [m] and |B q̇| [m/s];
        compiled (:mod:`bikesim.reference.compiled`), or from the formulas without a compiler."""
        compiled = self.compiled
        if compiled is not None:
            return compiled.sample(q, u)
        B = self.constraint_jacobian(self.pose(q))
        qd = self.speed_map(B) @ np.asarray(u, dtype=float)
        kinetic, potential = self.energy(q, qd)
        holonomic = float(np.max(np.abs(self.holonomic_residuals(q))))
        return qd, kinetic, potential, holonomic, float(np.max(np.abs(B @ qd)))

    @cached_property
    def compiled(self) -> CompiledWhipple | None:
        """This model's compiled functions (made on first use), or None without a C compiler:
        :meth:`state_derivative`, :meth:`complete` and :meth:`sample_state` then run the formulas."""
        return compiled_whipple(self.compiled_constants())

    def compiled_constants(self) -> WhippleConstants:
        """This model's constants for the compiled code."""
        vectors = {"axis": self.axis, "b_B": self.b_B, "s": self.s, "h_H": self.h_H, "d_F": self.d_F}
        return WhippleConstants.of(self.p, vectors, self._mass_stack, self._inertia_stack)

    def state_derivative_numpy(
        self, q: FloatArray, u: FloatArray, torques: Torques | None = None
    ) -> tuple[FloatArray, FloatArray]:
        """(q̇, q̈) at the configuration q (holonomic constraints satisfied) and speeds u, from
        the formulas of this module (the definition that the compiled path follows)."""
        pose = self.pose(q)
        B = self.constraint_jacobian(pose)
        Tt = self.speed_map(B)
        qd = Tt @ u
        return qd, self._solve(q, qd, torques, pose, B, Tt)

    def inverse_dynamics(self, q: FloatArray, qd: FloatArray, u_dot: FloatArray) -> FloatArray:
        """Generalized forces (T_φ, T_δ, T_pedal) [N m] that produce u̇ = (φ̈, δ̈, θ̈_R)."""
        pose = self.pose(q)
        motion = self.motion(pose, qd)
        B = self.constraint_jacobian(pose)
        gamma = self.constraint_bias(pose, motion, qd)
        M9, h9, G9 = self.mass_and_bias(pose, motion)
        T = self.speed_map(B).T
        qdd = np.zeros(11)
        qdd[list(INDEPENDENT_SPEEDS)] = u_dot
        qdd[list(DEPENDENT_SPEEDS)] = np.linalg.solve(
            B[:, DEPENDENT_SPEEDS], -gamma - B[:, INDEPENDENT_SPEEDS] @ np.asarray(u_dot, dtype=float)
        )
        return T[:, :9] @ (M9 @ qdd[:9] + h9 - G9)

    def energy(self, q: FloatArray, qd: FloatArray) -> tuple[float, float]:
        """(kinetic, potential) energy [J]; potential zero at the ground, z down."""
        pose = self.pose(q)
        M9, _, _ = self.mass_and_bias(pose, self.motion(pose, qd))
        kinetic = 0.5 * float(qd[:9] @ M9 @ qd[:9])
        potential = -self.p.g * float(self._mass_stack @ pose.com[:, 2])
        return kinetic, potential
