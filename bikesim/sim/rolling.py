"""Exact knife-edge rolling constraints, enforced by bikesim on a MuJoCo model.

MuJoCo has no nonholonomic constraint type, so the *exact* contact mode removes
the tyre–floor contacts and adds the constraint forces itself.  For each wheel
(centre c, unit axle a, radius r, ground normal n = +z) the knife-edge contact
point is the lowest point of the rim::

    d = -n + (n·a) a,    u = d / |d|,    p = c + r u.

Rolling without slip is the vanishing of the velocity of the wheel's material
point at p: ``J q̇ = 0`` with J the 3×nv point Jacobian (``mj_jac``).  Its normal
row is the time derivative of the holonomic constraint ``p_z = 0`` (the envelope
theorem: p is the lowest point), its two tangential rows are the nonholonomic
no-slip constraints.  Differentiating, with ṗ the velocity of the *geometric*
contact point (it slides along the rim)::

    J q̈ + J̇_mat q̇ + ω × (ṗ − J q̇) = 0,

where ``J̇_mat q̇`` is the acceleration of the material point at p with q̈ = 0
(``mj_jacDot``).  The last term is the one a "material point" derivation misses;
without it a straight-rolling wheel would feel a spurious v²/r lift.

The constraint forces are Lagrange multipliers (Gauss's principle):
``q̈ = a_free + M⁻¹ Jᵀ λ`` with ``(J M⁻¹ Jᵀ) λ = b − J a_free``, where b adds
Baumgarte feedback on the residuals (``-2/τ J q̇ - p_z/τ²`` for the normal rows,
``-J q̇ / τ`` for the tangential rows) so that round-off cannot accumulate.
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np
from numpy.typing import NDArray

from bikesim.model import names

FloatArray = NDArray[np.float64]

_UP = np.array([0.0, 0.0, 1.0])


class KnifeEdgeConstraints:
    """The six rolling constraint rows of a two-wheeled model (3 per wheel).

    Parameters
    ----------
    model:
        A compiled bikesim model (its wheel bodies carry the tyre geoms).
    baumgarte_timeconst:
        Time constant τ of the residual feedback [s].
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        baumgarte_timeconst: float,
        connects: Sequence[tuple[int, FloatArray, int, FloatArray]] = (),
    ) -> None:
        self.model = model
        self.tau = float(baumgarte_timeconst)
        self.bodies = [model.body(b).id for b in (names.REAR_WHEEL, names.FRONT_WHEEL)]
        self.radii = [float(model.geom(g).size[0]) for g in (names.REAR_TYRE, names.FRONT_TYRE)]
        self.connects = [
            (int(a), np.asarray(pa, float), int(b), np.asarray(pb, float)) for a, pa, b, pb in connects
        ]
        """Loop closures (body a, anchor in a, body b, anchor in b) enforced with the wheels."""
        nv, n = model.nv, 6 + 3 * len(self.connects)
        self.J = np.zeros((n, nv))
        self._jacr = np.zeros((3, nv))
        self._jdot = np.zeros((3, nv))
        self._jrdot = np.zeros((3, nv))
        self._jtmp = np.zeros((3, nv))
        self.points = np.zeros((2, 3))
        self.bias = np.zeros(n)
        self.velocity = np.zeros(n)
        """J q̇: wheel material-point velocities, then the loop closures' relative velocities."""
        self.heights = np.zeros(2)
        self.loop_residuals = np.zeros((len(self.connects), 3))
        """Position error of each loop closure, p_a − p_b [m]."""
        self.point_velocities = np.zeros((2, 3))
        """Velocities of the geometric contact points (they slide along the rims) [m/s]."""

    def evaluate(self, data: mujoco.MjData) -> None:
        """Contact points, Jacobian J, residuals and the bias term at the current state.

        Needs the position and velocity stages of ``mj_forward`` to be current.
        """
        m, qvel = self.model, data.qvel
        for i, (body, radius) in enumerate(zip(self.bodies, self.radii, strict=True)):
            centre = data.xpos[body]
            axle = data.xmat[body].reshape(3, 3)[:, 1]
            na = axle[2]
            down = na * axle - _UP
            norm = np.sqrt(down @ down)
            u = down / norm
            point = centre + radius * u
            rows = slice(3 * i, 3 * i + 3)
            jacp = self.J[rows]
            mujoco.mj_jac(m, data, jacp, self._jacr, point, body)
            mujoco.mj_jacDot(m, data, self._jdot, self._jrdot, point, body)
            omega = self._jacr @ qvel
            v_point = jacp @ qvel
            # Velocity of the geometric contact point p = c + r u(a).
            axle_dot = np.cross(omega, axle)
            down_dot = axle_dot[2] * axle + na * axle_dot
            u_dot = (down_dot - (u @ down_dot) * u) / norm
            p_dot = v_point - np.cross(omega, point - centre) + radius * u_dot
            self.bias[rows] = self._jdot @ qvel + np.cross(omega, p_dot - v_point)
            self.velocity[rows] = v_point
            self.points[i] = point
            self.point_velocities[i] = p_dot
            self.heights[i] = point[2]
        for k, (body_a, anchor_a, body_b, anchor_b) in enumerate(self.connects):
            rows = slice(6 + 3 * k, 9 + 3 * k)
            p_a = data.xpos[body_a] + data.xmat[body_a].reshape(3, 3) @ anchor_a
            p_b = data.xpos[body_b] + data.xmat[body_b].reshape(3, 3) @ anchor_b
            mujoco.mj_jac(m, data, self.J[rows], self._jacr, p_a, body_a)
            mujoco.mj_jac(m, data, self._jtmp, self._jacr, p_b, body_b)
            self.J[rows] -= self._jtmp
            mujoco.mj_jacDot(m, data, self._jdot, self._jrdot, p_a, body_a)
            bias = self._jdot @ qvel
            mujoco.mj_jacDot(m, data, self._jdot, self._jrdot, p_b, body_b)
            self.bias[rows] = bias - self._jdot @ qvel
            # In body a's axes: the out-of-plane row of a planar loop then vanishes
            # identically (exact on the manifold; see the native callback).
            R = data.xmat[body_a].reshape(3, 3)
            self.J[rows] = R.T @ self.J[rows]
            self.bias[rows] = R.T @ self.bias[rows]
            self.velocity[rows] = self.J[rows] @ qvel
            self.loop_residuals[k] = R.T @ (p_a - p_b)

    def accelerations(self, data: mujoco.MjData, a_free: FloatArray) -> FloatArray:
        """Constrained accelerations q̈ from the unconstrained ones (call :meth:`evaluate` first)."""
        X = np.empty_like(self.J)
        mujoco.mj_solveM(self.model, data, X, self.J)  # rows of X: M⁻¹ Jᵀ, transposed
        A = self.J @ X.T
        rhs = -self.bias - self.J @ a_free
        tau = self.tau
        # Holonomic rows (wheel normals, loop closures): feedback on velocity and position;
        # the no-slip rows: on velocity only.
        gain = np.ones(len(rhs))
        gain[2:6:3] = 2.0
        gain[6:] = 2.0
        rhs -= gain * self.velocity / tau
        rhs[2:6:3] -= self.heights / tau**2
        rhs[6:] -= self.loop_residuals.reshape(-1) / tau**2
        # A row that vanishes identically (the out-of-plane row of a planar loop closure)
        # carries no constraint: unit pivot, no multiplier (as the native callback does).
        empty = np.diag(A) < 1e-14
        A[empty, :] = 0.0
        A[:, empty] = 0.0
        A[empty, empty] = 1.0
        rhs[empty] = 0.0
        lam = np.linalg.solve(A, rhs)
        return a_free + X.T @ lam

    def slip_speeds(self) -> FloatArray:
        """Horizontal speed of each tyre's material point at its contact [m/s], shape (2,)."""
        v = self.velocity[:6].reshape(2, 3)
        return np.hypot(v[:, 0], v[:, 1])
