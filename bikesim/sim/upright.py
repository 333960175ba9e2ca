"""The upright start of a bicycle model: its configuration and velocities on the knife-edge
constraint manifold from lean, steer, their rates and the speed (``Simulation.set_upright``).

Pitch θ and height z of the rear frame follow from the holonomic constraints — both wheels'
lowest rim points on the ground — by Newton's method.  A wheel with centre c, radius r and
unit axle a touches flat ground at height (the ``p_z`` of :mod:`bikesim.sim.rolling`)::

    h = c_z + r d_z / |d|,     d = (a_z a_x, a_z a_y, a_z² − 1),

so a height costs one ``mj_kinematics`` and a few flops: no Jacobians, no rolling-constraint
bias.  ∂h/∂z = 1 for both wheels (z translates the whole bicycle); ∂h/∂θ is the rise of
the contact point as the bicycle pitches about the rear axle (the envelope theorem).  The
dependent velocities then solve the six rolling rows ``J G u = 0`` with
(φ̇, δ̇, ω_R) given, as the JAX twin does (``bikesim.mjx.physics.Physics.upright``).

The same computation runs in C where bikesim's native library is built
(``bikesim/sim/native/upright.c``: a reset then costs about a third of Hopper-v5's more than
Hopper's own); this module's Python is its cross-check (equal to 1e-12 by test) and the
fallback without a C compiler.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray
from scipy.linalg.lapack import dgesv

from bikesim.conventions import (
    SCALAR,
    body_rate_from_yaw_roll_pitch_rates,
    quat_from_yaw_roll_pitch,
    yaw_roll_pitch_from_matrix,
)
from bikesim.parameters import ParameterError
from bikesim.sim.layout import UPRIGHT
from bikesim.sim.native import NativeBuildError, native_upright
from bikesim.sim.rolling import FLAT, KnifeEdgeConstraints
from bikesim.states import UprightState

FloatArray = NDArray[np.float64]

#: Newton stops once both heights are below this [m] (or a step below 1e-16) ...
CONVERGED = 1e-14
#: ... and fails unless they are below this [m].
ON_GROUND = 1e-12


class UprightPlacer:
    """Puts one model's bicycle upright (see the module docstring).

    ``free_qpos``: the rear frame's free joint's qpos address; ``steer_qpos``: the steer
    hinge's; ``dofs``: the (rear wheel, steer, front wheel) dof addresses; ``rR``: the rear
    wheel radius [m] (the starting height).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        constraints: KnifeEdgeConstraints,
        free_qpos: int,
        steer_qpos: int,
        dofs: tuple[int, int, int],
        rR: float,
        frame: int,
    ) -> None:
        self.model, self.data, self.constraints = model, data, constraints
        self._frame = frame
        self._fq, self._steer_q, self._rR = free_qpos, steer_qpos, float(rR)
        # qvel = G u, u = the unknowns (v_x, v_y, v_z, ψ̇, θ̇, ω_F), then the given (φ̇, δ̇, ω_R).
        rear, steer, front = dofs
        self._G = np.zeros((model.nv, 9))
        self._G[0:3, 0:3] = np.eye(3)
        self._G[front, 5] = self._G[steer, 7] = self._G[rear, 8] = 1.0
        self._J = np.zeros((6, model.nv))
        self._xpos, self._xmat = data.xpos, data.xmat  # views bound once
        self._rear = constraints.bodies[0]
        self._points: list[tuple[float, float, float] | None] = [None, None]
        self._jacr = np.zeros((3, model.nv))
        self._native = _native_functions()
        self._prm = np.zeros(UPRIGHT.size)
        fields: dict[str, list[float]] = {
            "free": [free_qpos], "steer": [steer_qpos], "rear": [constraints.bodies[0]],
            "front": [constraints.bodies[1]], "radii": list(constraints.radii), "z0": [rR],
            "converged": [CONVERGED], "on_ground": [ON_GROUND], "flat": [FLAT],
        }  # fmt: skip
        for name, value in fields.items():
            self._prm[UPRIGHT.slice(name)] = value
        self._steer_at = UPRIGHT.offsets["steer_angle"]
        self._q0_at = UPRIGHT.slice("q0")
        self._out = np.zeros(6)
        self._given = np.zeros(3)
        # The addresses the C functions take, found once (each lookup costs a microsecond).
        self._pose_args = (model._address, data._address, self._prm.ctypes.data, self._out.ctypes.data)
        self._velocity_args = (*self._pose_args, self._G.ctypes.data, self._given.ctypes.data)

    def place(self, state: UprightState, native: bool | None = None) -> None:
        """Reset ``data`` and set the upright state's qpos and qvel (position stage computed,
        the rest of ``mj_forward`` left to the caller).  ``native``: the C implementation
        (the default where it is built) or this module's Python."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        d.qpos[self._fq : self._fq + 2] = 0.0
        use_native = self._native is not None if native is None else native
        if use_native:
            pitch = self._native_pose(state)
        else:
            pitch = self._solve_pose(state)
            mujoco.mj_comPos(m, d)  # mj_kinematics ran at the solved pose
        G, angles = self._G, (state.yaw, state.lean, pitch)
        for column, unit in ((3, (1.0, 0.0, 0.0)), (6, (0.0, 1.0, 0.0)), (4, (0.0, 0.0, 1.0))):
            G[3:6, column] = body_rate_from_yaw_roll_pitch_rates(angles, unit, SCALAR)
        self._given[:] = state.lean_rate, state.steer_rate, state.speed / self._rR
        if use_native:
            assert self._native is not None
            if self._native[1](*self._velocity_args) != 0:
                raise _singular(state)
            return
        JG = self.constraints.contact_jacobian(d, self._points, self._J, self._jacr) @ G
        _, _, unknown, info = dgesv(JG[:, :6], -(JG[:, 6:] @ self._given))  # LAPACK: numpy's costs 4x
        if info != 0:
            raise _singular(state)
        d.qvel[:] = G[:, :6] @ unknown + G[:, 6:] @ self._given

    def _native_pose(self, state: UprightState) -> float:
        """:meth:`_solve_pose` in C (``bikesim_upright_pose``): the pitch [rad]."""
        assert self._native is not None
        prm = self._prm
        prm[self._steer_at] = state.steer
        prm[self._q0_at] = quat_from_yaw_roll_pitch(state.yaw, state.lean, 0.0, SCALAR)
        if self._native[0](*self._pose_args) != 0:
            raise _off_the_ground(state)
        return yaw_roll_pitch_from_matrix(self._xmat[self._frame].tolist())[2]

    def _solve_pose(self, state: UprightState) -> float:
        """Pitch [rad] with both contact heights zero; the pose and its kinematics left in
        ``data``."""
        pitch, z = 0.0, self._rR
        for _ in range(30):
            (h_rear, h_front), (a_rear, a_front) = self._heights(state, pitch, z)
            if max(abs(h_rear), abs(h_front)) < CONVERGED:
                break
            # [[a_rear, 1], [a_front, 1]] (Δθ, Δz) = −(h_rear, h_front)
            dpitch = (h_front - h_rear) / (a_rear - a_front)
            dz = -h_rear - a_rear * dpitch
            pitch, z = pitch + dpitch, z + dz
            if max(abs(dpitch), abs(dz)) < 1e-16:
                (h_rear, h_front), _ = self._heights(state, pitch, z)
                break
        if not max(abs(h_rear), abs(h_front)) < ON_GROUND:
            raise _off_the_ground(state)
        return pitch

    def _heights(
        self, state: UprightState, pitch: float, z: float
    ) -> tuple[tuple[float, float], tuple[float, float]]:
        """(rear, front) lowest-rim-point heights [m] at this pose (0 for a wheel lying flat,
        as :class:`~bikesim.sim.rolling.KnifeEdgeConstraints` has them) and their pitch
        derivatives; the points kept for the Jacobian."""
        d, fq = self.data, self._fq
        d.qpos[fq + 2] = z
        d.qpos[fq + 3 : fq + 7] = quat_from_yaw_roll_pitch(state.yaw, state.lean, pitch, SCALAR)
        d.qpos[self._steer_q] = state.steer
        mujoco.mj_kinematics(self.model, d)
        self._points = points = self.constraints.lowest_points(self._xpos, self._xmat)
        # Pitching turns the whole bicycle about the rear axle (through the rear wheel centre
        # c, direction a): by the envelope theorem a lowest point p rises at
        # (ω × (p − c))_z per unit pitch rate, ω = −a (MuJoCo's pitch is −θ about the axle).
        cx, cy, _ = self._xpos[self._rear].tolist()
        _, ax, _, _, ay, _, _, _, _ = self._xmat[self._rear].tolist()
        heights, slopes = [], []
        for point in points:
            if point is None:
                heights.append(0.0)
                slopes.append(0.0)
            else:
                heights.append(point[2])
                slopes.append(-ax * (point[1] - cy) + ay * (point[0] - cx))
        return (heights[0], heights[1]), (slopes[0], slopes[1])


def _native_functions() -> tuple[Any, Any] | None:
    """The C functions of ``upright.c``, or None where the native library cannot be built
    (no C compiler: the plain bicycle's fast mode still runs, on the Python)."""
    try:
        return native_upright()
    except NativeBuildError:
        return None


def _off_the_ground(state: UprightState) -> ParameterError:
    return ParameterError(
        f"state: no configuration with both wheels on the ground at lean {state.lean!r}, "
        f"steer {state.steer!r}"
    )


def _singular(state: UprightState) -> ParameterError:
    return ParameterError(
        f"state: the rolling constraints fix no velocities at lean {state.lean!r}, "
        f"steer {state.steer!r} (a singular constraint matrix)"
    )
