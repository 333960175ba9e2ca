"""What an environment is, as data: its arguments, its action map and bounds, its
observation table, its control period and its episode rules — one frozen, self-checking
:class:`EnvDefinition` that the gymnasium env exposes (``env.definition``) and its batched
twin (:mod:`bikesim.mjx.env`) is built from, so that neither reads the other's internals —
and :class:`EnvBuild`, the definition with the compiled model and task that both are made of."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bikesim.envs.disturbances import LateralPushes
from bikesim.envs.observations import Entry
from bikesim.envs.tasks import Task
from bikesim.mechanism.servo import PlatformServo
from bikesim.model import ModelOptions
from bikesim.parameters import WhippleParameters
from bikesim.sim.exact import CompiledScene

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ActionMap:
    """Which actuator (``data.ctrl`` index) each action entry drives, the action box (the
    actuators' ``ctrlrange``), and the actuators held at zero whatever the action (a locked or
    free steer, an ablated mechanism); every other control is zero."""

    actuators: tuple[int, ...]
    low: tuple[float, ...]
    high: tuple[float, ...]
    nu: int
    """The model's number of actuators."""
    zeroed: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        n = len(self.actuators)
        if not (len(self.low) == len(self.high) == n) or n == 0:
            raise ValueError(
                f"actions: {n} actuators with {len(self.low)} lower and {len(self.high)} upper bounds"
            )
        if len(set(self.actuators)) != n or not all(
            0 <= a < self.nu for a in (*self.actuators, *self.zeroed)
        ):
            raise ValueError(
                f"actions: actuators {self.actuators} (zeroed {self.zeroed}) must be distinct, "
                f"in [0, {self.nu})"
            )
        for lo, hi in zip(self.low, self.high, strict=True):
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise ValueError(f"actions: each bound must be finite with low < high, got [{lo}, {hi}]")

    @property
    def is_ctrl(self) -> bool:
        """Whether an action is ``data.ctrl`` itself (each actuator in order, none held)."""
        return self.actuators == tuple(range(self.nu)) and not self.zeroed

    def ctrl(self, action: Any) -> FloatArray:
        """``data.ctrl`` for (clipped) actions of shape (..., n): each on its actuator, the
        held ones and any other control zero."""
        action = np.asarray(action, dtype=float)
        out = np.zeros((*action.shape[:-1], self.nu))
        self.write(out, action)
        return out

    def write(self, ctrl: FloatArray, action: Any) -> None:
        """Write :meth:`ctrl` of ``action`` into ``ctrl`` in place (e.g. ``data.ctrl``, each step)."""
        ctrl.fill(0.0)
        if ctrl.ndim == 1:  # one step's: a few scalar stores cost less than two index arrays
            for i, value in zip(self.actuators, action, strict=True):
                ctrl[i] = value
            for i in self.zeroed:
                ctrl[i] = 0.0
            return
        ctrl[..., self._actuator_index] = action
        ctrl[..., self._zeroed_index] = 0.0

    @cached_property
    def _actuator_index(self) -> NDArray[np.intp]:
        return np.array(self.actuators, dtype=np.intp)

    @cached_property
    def _zeroed_index(self) -> NDArray[np.intp]:
        return np.array(self.zeroed, dtype=np.intp)


@dataclass(frozen=True)
class EnvDefinition:
    """An environment as data (see the module docstring)."""

    env_class: str
    """The gymnasium env's class name (``BicycleEnv``, ``UnmannedBicycleEnv``, …)."""
    arguments: Mapping[str, Any]
    """The constructor arguments it was made with (read-only; the env re-made from them is
    the same env)."""
    actions: ActionMap
    observations: tuple[Entry, ...]
    timestep: float
    """The physics timestep [s]."""
    frame_skip: int
    """Physics steps per env step."""
    target_speed: float
    initial_speed: float
    reset_noise_scale: float
    fall_lean: float
    speed_tolerance: float
    """The episode ends when the speed is more than this from the target [m/s] (inf: never)."""
    between_steps: tuple[str, ...] = field(default=())
    """What acts between the physics steps of an env step beyond the action (``pushes``,
    ``speed_hold``): a backend that cannot apply them refuses the definition."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "arguments", MappingProxyType(dict(self.arguments)))
        if not (self.timestep > 0 and isinstance(self.frame_skip, int) and self.frame_skip >= 1):
            raise ValueError(
                f"definition: timestep {self.timestep} and frame_skip {self.frame_skip} must be positive"
            )
        for entry in self.observations:
            if not entry.low < entry.high:
                raise ValueError(
                    f"definition: observation {entry.key!r} has bounds [{entry.low}, {entry.high}]"
                )
        if len({entry.key for entry in self.observations}) != len(self.observations):
            raise ValueError("definition: observation keys must be unique")
        if not 0 < self.fall_lean < math.pi / 2:
            raise ValueError(f"definition: fall_lean {self.fall_lean} must be in (0, pi/2)")

    @property
    def dt(self) -> float:
        """The control period: ``frame_skip`` × ``timestep`` [s]."""
        return self.timestep * self.frame_skip

    @property
    def observation_low(self) -> FloatArray:
        return np.array([entry.low for entry in self.observations])

    @property
    def observation_high(self) -> FloatArray:
        return np.array([entry.high for entry in self.observations])


@dataclass(frozen=True)
class EnvBuild:
    """What an environment is made of before anything is simulated: its arguments checked,
    its compiled model and its definition (``BicycleEnv.build``).  The gymnasium env wraps
    :attr:`scene` in a :class:`~bikesim.sim.Simulation`; its batched twin (:mod:`bikesim.mjx.env`)
    hands the model to MJX, with nothing native compiled or loaded."""

    config: Any
    """The arguments as built (a ``BicycleEnvConfig``; ``UnmannedBicycle-v0``'s translated into
    the ``UnmannedEnvConfig`` it is built as)."""
    definition: EnvDefinition
    scene: CompiledScene
    """The compiled model in its contact mode, and the constraints its exact mode enforces."""
    params: WhippleParameters
    mode: str
    """The contact mode, ``"exact"`` or ``"fast"``."""
    options: ModelOptions
    """The model options it was built with."""
    task: Task
    """A fresh task with its reward weights (its state is an episode's)."""
    pushes: LateralPushes | None = None
    servo: PlatformServo | None = None
    """The unmanned bicycle's mechanism servo (its mechanism action's), or None."""
