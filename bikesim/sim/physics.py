"""One compiled MuJoCo model and its data, stepped with divergence detection.

:class:`Physics` is the skeleton that every bikesim simulation shares (the bicycle's
:class:`~bikesim.sim.Simulation`, the vehicles' :class:`~bikesim.vehicles.VehicleSimulation`
and :class:`~bikesim.vehicles.sim.WheelRig`): stepping that raises
:class:`SimulationDiverged` on a non-finite state or a MuJoCo warning, the derived
quantities recomputed only when an accessor needs them, and the complete integration
state saved and restored bit for bit.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
#: Most timesteps per native ``mj_step`` call (≈ 0.1–0.5 s of wall time at 5–25 µs a step).
STEP_SLICE = 20_000


def _no_log_file() -> None:
    """MuJoCo appends each warning to ``MUJOCO_LOG.TXT`` in the working directory, besides
    printing it; bikesim reports the warnings itself (:class:`SimulationDiverged` names them),
    and a library writes no file its user did not ask for, so the file log is turned off (the
    console message stays)."""
    config = getattr(mujoco, "MjLogConfig", None)
    if config is not None:
        current = config.get()
        current.logto_file = False
        config.set(current)


_no_log_file()


class SimulationDiverged(RuntimeError):
    """The simulation produced a non-finite state or MuJoCo raised a warning."""


def raise_if_diverged(data: mujoco.MjData) -> None:
    """Raise :class:`SimulationDiverged` if MuJoCo has raised a warning or the state is not
    finite (called when the fast check of :meth:`Physics.step` fails)."""
    counts = data.warning.number
    warned = [mujoco.mjtWarning(i).name for i in np.flatnonzero(counts)] if counts.any() else []
    if warned or not (np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.qvel))):
        raise SimulationDiverged(
            f"simulation diverged at t = {data.time:.6g} s"
            + (f" (MuJoCo warnings: {', '.join(warned)})" if warned else " (non-finite state)")
        )


def integration_state(model: mujoco.MjModel, data: mujoco.MjData) -> FloatArray:
    """The complete integration state (``mjSTATE_INTEGRATION``) of ``data``."""
    spec = mujoco.mjtState.mjSTATE_INTEGRATION
    state = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, state, spec)
    return state


def set_integration_state(model: mujoco.MjModel, data: mujoco.MjData, state: FloatArray) -> None:
    """Restore an :func:`integration_state` (bit for bit)."""
    mujoco.mj_setState(model, data, np.asarray(state, dtype=float), mujoco.mjtState.mjSTATE_INTEGRATION)


class Physics:
    """A compiled ``model`` and its ``data``.

    ``mj_step`` leaves the derived quantities (poses, contacts, energy) at the start of the
    last step; accessors of subclasses call :meth:`_sync`, which recomputes them
    (:meth:`forward`) once after a step.  That never changes the trajectory, bit for bit.
    """

    def __init__(self, model: mujoco.MjModel) -> None:
        self.model = model
        self.data = mujoco.MjData(model)
        self._stale = True
        # Views into the data (bound once: each attribute access builds a new array).
        self._warnings = self.data.warning.number
        self._qpos, self._qvel, self._xmat = self.data.qpos, self.data.qvel, self.data.xmat

    @property
    def timestep(self) -> float:
        """The physics timestep [s]."""
        return float(self.model.opt.timestep)

    @property
    def time(self) -> float:
        """Simulation time [s]."""
        return float(self.data.time)

    def step(self, nstep: int = 1) -> None:
        """Advance ``nstep`` timesteps with the current controls, in native calls of at most
        :data:`STEP_SLICE` steps (the trajectory is the same bit for bit) so that Ctrl-C and
        SIGTERM, which Python handles only between calls, land within a fraction of a second.

        Raises :class:`SimulationDiverged` on a non-finite state or a MuJoCo warning.
        """
        m, d = self.model, self.data
        while nstep > STEP_SLICE:
            mujoco.mj_step(m, d, STEP_SLICE)
            nstep -= STEP_SLICE
            self._check()
        mujoco.mj_step(m, d, nstep)
        self._check()

    def _check(self) -> None:
        self._stale = True
        q, v = self._qpos, self._qvel
        # any() of a 7-list: ~0.2 µs against ndarray.any()'s ~2 µs, on every step
        if any(self._warnings.tolist()) or not math.isfinite(q @ q + v @ v):
            raise_if_diverged(self.data)

    def forward(self) -> None:
        """Recompute the derived quantities of the current state (the trajectory is unchanged)."""
        mujoco.mj_forward(self.model, self.data)
        self._stale = False

    def _sync(self) -> None:
        if self._stale:
            self.forward()

    def get_state(self) -> FloatArray:
        """The complete integration state (``mjSTATE_INTEGRATION``: time, qpos, qvel, act,
        warm start, controls, applied forces) — restoring it continues bit for bit."""
        return integration_state(self.model, self.data)

    def restore_state(self, state: FloatArray) -> None:
        """Restore a state from :meth:`get_state`."""
        set_integration_state(self.model, self.data, state)
        self.forward()
