"""What an environment step returns — observation, reward, termination, info — computed from
the simulation's motion rows (:data:`bikesim.sim.layout.MOTION`): one row after each
``env.step``, or a chunk of rows at once for the batched rollouts (:mod:`bikesim.rollout`).

Both evaluate the task formulas of :mod:`bikesim.envs.tasks` and
:func:`~bikesim.envs.observations.bicycle_observation` — on Python floats for a step, on numpy
arrays for a chunk — and give the same numbers bit for bit: the array path uses only
operations that round alike in both (``+ - * / %``, comparisons), and Python's ``math`` for the
rest (``hypot``, ``atan2``: numpy's differ from them in the last bit).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bikesim.envs.observations import bicycle_observation
from bikesim.envs.tasks import Task, fell, reward_terms
from bikesim.sim.layout import MOTION
from bikesim.states import BicycleMotion

FloatArray = NDArray[np.float64]
#: ``info`` key of each reward term.
REWARD_KEYS = {k: f"reward_{k}" for k in ("alive", "lean", "speed", "heading", "progress", "effort")}
#: ``info``'s physical entries (NaN after a diverged step).
INFO_KEYS = ("lean", "steer", "speed", "heading_error", "slip", "energy")

_TIME, _ENERGY, _ON_GROUND = (MOTION.offsets[k] for k in ("time", "energy", "on_ground"))
_SLIP = MOTION.offsets["slip"]
#: The platform's entries of the unmanned bicycle's observation: u, B, u̇, Ḃ (of u, w, B, u̇, ẇ, Ḃ).
PLATFORM_OBSERVATION = tuple(MOTION.offsets["platform"] + i for i in (0, 2, 3, 5))


@dataclass
class StepOutcome:
    """The outcome of one env's steps from its motion rows: the task it advances, the
    targets and bounds it checks against, and the row entries appended to the observation."""

    task: Task
    target_speed: float
    fall_lean: float
    speed_tolerance: float
    action_scale: list[float]
    """The action bounds (the effort term's scale)."""
    obs_low: FloatArray
    obs_high: FloatArray
    extra: tuple[int, ...] = ()
    """Row entries appended to the bicycle's observation (:data:`PLATFORM_OBSERVATION`)."""

    def __post_init__(self) -> None:
        self._bounds = (self.obs_low.tolist(), self.obs_high.tolist())  # as floats: a faster test
        terms = reward_terms(self.task.name, self.task.weights, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        if [REWARD_KEYS[k] for k in terms] != list(REWARD_KEYS.values()):  # one() unpacks them in order
            raise AssertionError(f"reward terms {list(terms)} are not in the order of REWARD_KEYS")

    def first(self, row: list[float], rng: np.random.Generator) -> tuple[FloatArray, dict[str, Any]]:
        """The observation and info of a reset to the state of ``row``; resets the task
        (drawing its targets from ``rng``)."""
        state = BicycleMotion(*row[:9])
        self.task.reset(rng, state)
        heading_error = self.task.heading_error(state)
        return np.array(self._entries(state, heading_error, row)), self._info(state, row, heading_error)

    def one(
        self, row: list[float], action: Sequence[float] | FloatArray
    ) -> tuple[FloatArray, float, bool, dict[str, Any]]:
        """Observation, reward, whether it fell, info — for the state of ``row`` reached with
        the (clipped) ``action``; advances the task."""
        state = BicycleMotion(*row[:9])
        task = self.task
        task.update(state, row[_TIME])
        effort = 0.0
        values = action.tolist() if isinstance(action, np.ndarray) else action
        for u, h in zip(values, self.action_scale, strict=True):
            q = u / h
            effort += q * q
        terms = task.reward_terms(state, effort)
        heading_error = task.heading_error(state)
        entries = self._entries(state, heading_error, row)
        low, high = self._bounds
        outside = False
        for x, lo, hi in zip(entries, low, high, strict=True):
            if x < lo or x > hi:
                outside = True
                break
        obs = np.array(entries)
        if outside:  # stepped on past a fall: the observation kept in its space, the episode ended
            obs = np.minimum(np.maximum(obs, self.obs_low), self.obs_high)
        ground, error = row[_ON_GROUND] != 0.0, state.speed - self.target_speed
        fallen = outside or fell(state.lean, self.fall_lean, ground, error, self.speed_tolerance)
        alive, lean, speed, heading, progress, effort_term = terms.values()  # REWARD_KEYS' order
        rear, front = row[_SLIP], row[_SLIP + 1]
        info = {
            "lean": state.lean, "steer": state.steer, "speed": state.speed, "heading_error": heading_error,
            "slip": max(rear, front), "energy": row[_ENERGY], "diverged": False, "time": row[_TIME],
            "reward_alive": alive, "reward_lean": lean, "reward_speed": speed, "reward_heading": heading,
            "reward_progress": progress, "reward_effort": effort_term,
        }  # fmt: skip
        reward = 0.0 + alive + lean + speed + heading + progress + effort_term  # the terms' sum, in order
        return obs, reward, bool(fallen), info

    def many(
        self, rows: FloatArray, actions: FloatArray
    ) -> tuple[FloatArray, FloatArray, NDArray[np.bool_], dict[str, FloatArray]]:
        """:meth:`one` over consecutive steps at once: ``rows`` (steps × the row) reached with
        the clipped ``actions`` (steps × actions); observations, rewards, falls and the info
        entries as arrays of the steps, equal to :meth:`one`'s bit for bit."""
        columns = rows.T
        state = BicycleMotion(*columns[:9])
        heading_error, distance, progress = self.task.chunk(state, columns[_TIME])
        effort: Any = 0
        for j, h in enumerate(self.action_scale):
            q = actions[:, j] / h
            effort = effort + q * q
        terms = reward_terms(
            self.task.name, self.task.weights, state.lean, state.speed, self.target_speed,
            heading_error, progress, effort,
        )  # fmt: skip
        entries = bicycle_observation(state, self.target_speed, heading_error, distance)
        obs = np.stack([*entries, *(columns[i] for i in self.extra)], axis=1)
        outside = np.any((obs < self.obs_low) | (obs > self.obs_high), axis=1)
        obs = np.where(outside[:, None], np.minimum(np.maximum(obs, self.obs_low), self.obs_high), obs)
        ground, error = columns[_ON_GROUND] != 0.0, state.speed - self.target_speed
        fallen = outside | fell(state.lean, self.fall_lean, ground, error, self.speed_tolerance)
        info: dict[str, Any] = {
            "lean": state.lean, "steer": state.steer, "speed": state.speed, "heading_error": heading_error,
            "slip": np.maximum(columns[_SLIP], columns[_SLIP + 1]), "energy": columns[_ENERGY],
            "diverged": np.zeros(len(rows)), "time": columns[_TIME],
        }  # fmt: skip
        reward: Any = 0
        for k, v in terms.items():
            info[REWARD_KEYS[k]] = v
            reward = reward + v
        return obs, reward, fallen, info

    def _entries(self, s: BicycleMotion, heading_error: float, row: list[float]) -> list[float]:
        """The observation's entries of a state: the bicycle's, then the row's :attr:`extra`."""
        entries = list(bicycle_observation(s, self.target_speed, heading_error, self.task.target_distance(s)))
        if self.extra:
            entries += [row[i] for i in self.extra]
        return entries

    def _info(self, s: BicycleMotion, row: list[float], heading_error: float) -> dict[str, Any]:
        """A reset's info: the physical entries (:meth:`one` writes them with the reward terms
        in one literal, on the step's hot path)."""
        rear, front = row[_SLIP], row[_SLIP + 1]
        return {
            "lean": s.lean, "steer": s.steer, "speed": s.speed, "heading_error": heading_error,
            "slip": max(rear, front), "energy": row[_ENERGY], "diverged": False, "time": row[_TIME],
        }  # fmt: skip


def nan_info(time: float) -> dict[str, Any]:
    """The info of a diverged step: its physical entries NaN, its reward terms zero."""
    info = {"diverged": True, "time": time, **dict.fromkeys(INFO_KEYS, math.nan)}
    info.update(dict.fromkeys(REWARD_KEYS.values(), 0.0))
    return info
