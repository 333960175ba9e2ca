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

A wheel lying flat has no lowest rim point to roll on: a wheel takes part only while
``|d| ≥`` :data:`FLAT` and its contact point is within :data:`ENGAGE_HEIGHT` of the ground
(a released wheel that lands hard and sinks deeper is pushed back up by MuJoCo's tyre
contact first, not by a violent position feedback).  The Whipple model's contact is
bilateral (the ground holds the wheel down if need be, as in the reference models);
``unilateral=True`` makes it one-sided: a wheel is then also released when the solve asks
the ground to pull it (normal multiplier < 0), as a falling bicycle's wheels do near the
end of a fast fall.  Joint limits of the model (the tilt mechanism's) join the solve as
one-sided rows while a joint is at or beyond its bound.  A released wheel is left to
MuJoCo's own tyre contact, which the exact mode detects only beyond :data:`TYRE_GAP` of
penetration (a negative pair margin): deeper than any engaged wheel's ellipsoid ever
sinks.  The native
callback (``native/callback.c``) computes the same; this module is its cross-check.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import mujoco
import numpy as np
from numpy.typing import NDArray

from bikesim.model import names
from bikesim.sim.layout import EMPTY_ROW, RowKind

FloatArray = NDArray[np.float64]

_UP = np.array([0.0, 0.0, 1.0])

#: A wheel whose ``|−n + (n·a) a|`` (the cosine of its plane's angle to the vertical) is below
#: this lies flat and is released: its plane within 5.7° of the ground.
FLAT = 0.1
#: A wheel's rolling constraints act while its lowest rim point is within this of the ground
#: (above or below) [m].
ENGAGE_HEIGHT = 1e-3
#: The exact mode's tyre–floor pairs act only deeper than this [m] (a pair margin of −TYRE_GAP).
TYRE_GAP = 1e-3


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
        limits: Sequence[tuple[int, int, float, float]] = (),
        unilateral: bool = False,
    ) -> None:
        self.model = model
        self.tau = float(baumgarte_timeconst)
        self.bodies = [model.body(b).id for b in (names.REAR_WHEEL, names.FRONT_WHEEL)]
        self.radii = [float(model.geom(g).size[0]) for g in (names.REAR_TYRE, names.FRONT_TYRE)]
        self.connects = [
            (int(a), np.asarray(pa, float), int(b), np.asarray(pb, float)) for a, pa, b, pb in connects
        ]
        """Loop closures (body a, anchor in a, body b, anchor in b) enforced with the wheels."""
        self.limits = [(int(q), int(v), float(lo), float(hi)) for q, v, lo, hi in limits]
        """Joint limits (qpos address, dof address, lower, upper) enforced as one-sided rows."""
        self.unilateral = bool(unilateral)
        """Release a wheel that the ground would have to pull down (else bilateral, as Whipple's)."""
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
        self.flatness = np.zeros(2)
        """|−n + (n·a) a| of each wheel: 1 upright, 0 lying flat."""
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
            self.flatness[i] = norm
            if norm < FLAT:  # lying flat: no lowest rim point (the wheel is released)
                self.J[3 * i : 3 * i + 3] = 0.0
                self.bias[3 * i : 3 * i + 3] = self.velocity[3 * i : 3 * i + 3] = 0.0
                self.heights[i] = 0.0
                continue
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

    def lowest_points(self, xpos: FloatArray, xmat: FloatArray) -> list[tuple[float, float, float] | None]:
        """Each wheel's lowest rim point p [m] (the module docstring's formula, in scalar
        arithmetic: the position-only part of :meth:`evaluate`, without its arrays), None for
        a wheel lying flat; ``xpos``, ``xmat``: the data's (``mj_kinematics`` current)."""
        points: list[tuple[float, float, float] | None] = []
        for body, radius in zip(self.bodies, self.radii, strict=True):
            _, ax, _, _, ay, _, _, az, _ = xmat[body].tolist()  # the axle: column 1
            dx, dy, dz = az * ax, az * ay, az * az - 1.0
            norm = math.sqrt(dx * dx + dy * dy + dz * dz)
            if norm < FLAT:
                points.append(None)
                continue
            cx, cy, cz = xpos[body].tolist()
            points.append((cx + radius * dx / norm, cy + radius * dy / norm, cz + radius * dz / norm))
        return points

    def contact_jacobian(
        self,
        data: mujoco.MjData,
        points: list[tuple[float, float, float] | None],
        out: FloatArray,
        jacr: FloatArray,
    ) -> FloatArray:
        """The six wheel rows of J alone at the :meth:`lowest_points` ``points`` (the position
        stage current; ``jacr`` a 3×nv scratch): ``out`` (6×nv) filled and returned, a wheel
        lying flat with zero rows."""
        for i, (body, point) in enumerate(zip(self.bodies, points, strict=True)):
            if point is None:
                out[3 * i : 3 * i + 3] = 0.0
            else:
                mujoco.mj_jac(self.model, data, out[3 * i : 3 * i + 3], jacr, np.array(point), body)
        return out

    def engaged(self) -> NDArray[np.bool_]:
        """Which wheels may take part: not lying flat, contact point within
        :data:`ENGAGE_HEIGHT` of the ground (call :meth:`evaluate` first)."""
        return (self.flatness >= FLAT) & (np.abs(self.heights) <= ENGAGE_HEIGHT)

    def accelerations(self, data: mujoco.MjData, a_free: FloatArray) -> FloatArray:
        """Constrained accelerations q̈ from the unconstrained ones (call :meth:`evaluate`
        first): the active-set solve of the module docstring, as the native callback does."""
        nv, nw = self.model.nv, 6
        rows = [self.J]
        kinds = [RowKind.WHEEL_TANGENT, RowKind.WHEEL_TANGENT, RowKind.WHEEL_NORMAL] * 2 + [
            RowKind.CONNECT
        ] * (len(self.J) - nw)
        bias: list[float] = [float(x) for x in self.bias]
        velocity: list[float] = [float(x) for x in self.velocity]
        position = [0.0] * nw + [float(x) for x in self.loop_residuals.reshape(-1)]
        for qadr, dof, lower, upper in self.limits:
            unit = np.zeros((1, nv))
            unit[0, dof] = 1.0
            q = float(data.qpos[qadr])
            rows.append(unit)
            kinds.append(RowKind.LOWER if q <= lower else RowKind.UPPER)
            bias.append(0.0)
            velocity.append(float(data.qvel[dof]))
            position.append(q - lower if q <= lower else q - upper)
        J_all = np.vstack(rows)
        active = np.ones(len(J_all), dtype=bool)
        active[:nw] = np.repeat(self.engaged(), 3)
        for j, (qadr, _, lower, upper) in enumerate(self.limits, start=len(self.J)):
            active[j] = not lower < data.qpos[qadr] < upper
        tau = self.tau
        for _ in range(len(J_all) + 1):
            index = np.flatnonzero(active)
            if index.size == 0:
                return np.asarray(a_free, dtype=float).copy()
            J = J_all[index]
            X = np.empty_like(J)
            mujoco.mj_solveM(self.model, data, X, J)  # rows of X: M⁻¹ Jᵀ, transposed
            A = J @ X.T
            rhs = -np.array([bias[k] for k in index]) - J @ a_free
            for r, k in enumerate(index.tolist()):
                # Holonomic rows (wheel normals, loop closures, limits): feedback on velocity
                # and position; the no-slip rows: on velocity only.
                holonomic = kinds[k] != RowKind.WHEEL_TANGENT
                rhs[r] -= (2.0 if holonomic else 1.0) * velocity[k] / tau
                if kinds[k] == RowKind.WHEEL_NORMAL:
                    rhs[r] -= self.heights[k // 3] / tau**2
                elif holonomic:
                    rhs[r] -= position[k] / tau**2
            # A row that vanishes identically (the out-of-plane row of a planar loop closure)
            # carries no constraint: unit pivot, no multiplier (as the native callback does).
            empty = np.diag(A) < EMPTY_ROW * np.max(np.diag(A))
            A[empty, :] = 0.0
            A[:, empty] = 0.0
            A[empty, empty] = 1.0
            rhs[empty] = 0.0
            lam = np.linalg.solve(A, rhs)
            released = False
            for r, k in enumerate(index.tolist()):
                if (
                    kinds[k] == RowKind.WHEEL_NORMAL and self.unilateral and lam[r] < 0
                ):  # the ground would pull
                    active[3 * (k // 3) : 3 * (k // 3) + 3] = False
                    released = True
                elif (kinds[k] == RowKind.LOWER and lam[r] < 0) or (kinds[k] == RowKind.UPPER and lam[r] > 0):
                    active[k] = False
                    released = True
            if not released:
                return np.asarray(a_free + X.T @ lam)
        raise AssertionError("the active set did not settle")  # each round releases a row

    def slip_speeds(self) -> FloatArray:
        """Horizontal speed of each tyre's material point at its contact [m/s], shape (2,)."""
        v = self.velocity[:6].reshape(2, 3)
        return np.hypot(v[:, 0], v[:, 1])
