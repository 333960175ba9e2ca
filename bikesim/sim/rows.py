"""The motion row an environment step reads, computed in C (``native/motion.c``): the rear
frame's motion in the Meijaard conventions, the time, the tyre slip, the energy, whether a
frame geom touches the floor and the platform (:data:`bikesim.sim.layout.MOTION`).

:class:`NativeRows` holds one model's parameters of ``motion.c`` and its output buffer and
calls it: a row after ``nstep`` physics steps (:meth:`~NativeRows.row`, what ``env.step``
calls), or control steps rolled in one call, each with its row (:meth:`~NativeRows.roll`,
the batched rollouts).  Its Python definition is :meth:`bikesim.sim.Simulation.motion_row_python`.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from bikesim.model import names
from bikesim.model.bicycle import FRAME_CONTYPE
from bikesim.sim.exact import KNIFE_EDGE_NUMERIC, SERVO_NUMERIC
from bikesim.sim.layout import MOTION, MOTION_SPEC
from bikesim.sim.native import native_motion
from bikesim.sim.native.build import read_knife_edge_layout
from bikesim.states import BicycleMotion

FloatArray = NDArray[np.float64]
#: Flags of the C ``bikesim_motion``: check for a divergence first; compute what the row reads
#: of the state first (its positions, contacts and mass matrix: half of an ``mj_forward``).
CHECK, FORWARD = 1, 2
assert tuple(name for name, _ in MOTION.fields[:9]) == BicycleMotion._fields


def _numeric(model: mujoco.MjModel, name: str) -> int:
    """Where the numeric ``name`` starts in ``numeric_data`` (-1 if the model has none)."""
    numeric = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_NUMERIC, name)
    return -1 if numeric < 0 else int(model.numeric_adr[numeric])


class NativeRows:
    """``motion.c`` for one model and data: the row of their state, or rolled steps' rows."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, rR: float, platform: bool) -> None:
        free = model.joint(names.FREE_JOINT).id
        steer, rear = model.joint(names.STEER).id, model.joint(names.REAR_WHEEL_JOINT).id
        wheels: tuple[tuple[int, float], ...] = ()
        flat = 0.0
        if _numeric(model, KNIFE_EDGE_NUMERIC) >= 0:  # the wheels as the callback reads them
            fields = read_knife_edge_layout(model.numeric(KNIFE_EDGE_NUMERIC).data)
            wheels, flat = fields.wheels[:2], fields.flat  # the row has two slip slots
        count, wheels = len(wheels), (*wheels, *[(-1, 0.0)] * (2 - len(wheels)))
        self.spec = np.array(
            MOTION_SPEC.pack({
                "free_q": [model.jnt_qposadr[free]], "free_v": [model.jnt_dofadr[free]],
                "steer_q": [model.jnt_qposadr[steer]], "steer_v": [model.jnt_dofadr[steer]],
                "rear_v": [model.jnt_dofadr[rear]], "rear_frame": [model.body(names.REAR_FRAME).id],
                "rR": [rR], "frame_contype": [FRAME_CONTYPE],
                "wheels": [count], "wheel_body": [body for body, _ in wheels],
                "wheel_radius": [radius for _, radius in wheels], "flat": [flat],
                "servo": [_numeric(model, SERVO_NUMERIC) if platform else -1],
            })
        )  # fmt: skip
        self.out = np.zeros(MOTION.size)
        """The last row computed by :meth:`row`."""
        self._row, self._roll = native_motion()
        self._nu = model.nu
        # The addresses the C functions take, found once (each lookup costs a microsecond).
        self._args = (model._address, data._address, self.spec.ctypes.data, self.out.ctypes.data)

    def row(self, nstep: int, flags: int) -> int:
        """``nstep`` physics steps, then the row of the state into :attr:`out` (flags
        :data:`CHECK`, :data:`FORWARD`).  Returns 0, or with :data:`CHECK` the divergence found
        (1: a MuJoCo warning or a non-finite state; 2: a failure the native callback recorded)."""
        status: int = self._row(*self._args, nstep, flags)
        return status

    def roll(
        self, control: FloatArray, frame_skip: int, fall: tuple[float, float, float]
    ) -> tuple[FloatArray, int]:
        """Control steps rolled in one call (``bikesim_roll``): see :meth:`bikesim.sim.Simulation.roll`."""
        control = np.ascontiguousarray(control, dtype=np.float64)
        if control.ndim != 2 or control.shape[1] != self._nu:
            raise ValueError(f"control: expected shape (steps, {self._nu}), got {control.shape}")
        rows, status = np.empty((len(control), MOTION.size)), np.zeros(1, dtype=np.intc)
        limits = np.array(fall, dtype=np.float64)
        args: tuple[Any, ...] = (
            *self._args[:3],
            control.ctypes.data,
            control.shape[1],
            len(control),
            frame_skip,
        )
        count = self._roll(*args, limits.ctypes.data, rows.ctypes.data, status.ctypes.data)
        return rows[:count], int(status[0])
