"""The arrays of a batch of episodes as they are recorded, and their units."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

#: (unit, meaning) of the fixed arrays.
ARRAY_UNITS: dict[str, tuple[str, str]] = {
    "times": ("s", "simulation time; index 0 is the reset, k+1 follows action k"),
    "observations": ("see observation_units", "env observations; index 0 is the reset"),
    "actions": ("N m", "[pedal, steer] torques as given to env.step (the env clips them)"),
    "rewards": ("1", "reward of each step"),
    "lengths": ("steps", "control steps actually run"),
    "terminated": ("bool", "the env terminated the episode (a fall or a divergence)"),
    "truncated": ("bool", "the env's TimeLimit truncated the episode"),
}
#: Units of the info entries (``info_<key>``); reward terms are dimensionless.
INFO_UNITS = {
    "lean": "rad",
    "steer": "rad",
    "speed": "m/s",
    "heading_error": "rad",
    "slip": "m/s",
    "energy": "J",
    "diverged": "1 (0.0 or 1.0)",
    "time": "s",
}


class Recorder:
    """The arrays of N episodes of at most T steps, NaN-padded.  Episodes may be recorded from
    several threads at once, each its own rows (the batched rollouts' lanes): an info array is
    made with ``dict.setdefault``, atomic, so that two threads cannot each make their own."""

    def __init__(self, episodes: int, steps: int, obs_dim: int, nu: int) -> None:
        self.N, self.T = episodes, steps
        self.times = np.full((episodes, steps + 1), np.nan)
        self.observations = np.full((episodes, steps + 1, obs_dim), np.nan)
        self.actions = np.full((episodes, steps, nu), np.nan)
        self.rewards = np.full((episodes, steps), np.nan)
        self.lengths = np.zeros(episodes, dtype=np.int64)
        self.terminated = np.zeros(episodes, dtype=bool)
        self.truncated = np.zeros(episodes, dtype=bool)
        self.info: dict[str, FloatArray] = {}
        self._keys: tuple[str, ...] = ()
        self._numbers: list[tuple[str, FloatArray]] = []

    def clear(self, i: int) -> None:
        for array in (self.times, self.observations, self.actions, self.rewards, *self.info.values()):
            array[i] = np.nan
        self.lengths[i], self.terminated[i], self.truncated[i] = 0, False, False

    def start(self, i: int, obs: FloatArray, info: Mapping[str, Any]) -> None:
        self.observations[i, 0] = obs
        self.times[i, 0] = info["time"]

    def step(
        self, i: int, k: int, action: FloatArray, obs: FloatArray, reward: float, info: Mapping[str, Any]
    ) -> None:
        self.actions[i, k] = action
        self.observations[i, k + 1] = obs
        self.rewards[i, k] = reward
        self.times[i, k + 1] = info["time"]
        keys, numbers = tuple(info), self._numbers
        if keys != self._keys:  # a new layout of info (the first step, a diverged step)
            numbers = [
                (key, self._info_array(key))
                for key, value in info.items()
                if isinstance(value, bool | int | float | np.bool_ | np.integer | np.floating)
            ]
            self._keys, self._numbers = keys, numbers
        for key, array in numbers:
            array[i, k] = info[key]  # numbers only (the layout's types are fixed by its env)
        self.lengths[i] = k + 1

    def steps(
        self,
        i: int,
        k0: int,
        actions: FloatArray,
        obs: FloatArray,
        rewards: FloatArray,
        info: Mapping[str, FloatArray],
        count: int,
    ) -> None:
        """:meth:`step` of ``count`` steps from ``k0`` at once: their actions, observations and
        rewards (``count`` rows each), and the info entries as arrays of at least ``count``."""
        k1 = k0 + count
        self.actions[i, k0:k1] = actions
        self.observations[i, k0 + 1 : k1 + 1] = obs
        self.rewards[i, k0:k1] = rewards
        self.times[i, k0 + 1 : k1 + 1] = info["time"][:count]
        for key, values in info.items():
            self._info_array(key)[i, k0:k1] = values[:count]
        self.lengths[i] = k1

    def _info_array(self, key: str) -> FloatArray:
        array = self.info.get(key)
        if array is None:
            array = self.info.setdefault(key, np.full((self.N, self.T), np.nan))
        return array

    def end(self, i: int, terminated: bool, truncated: bool) -> None:
        self.terminated[i], self.truncated[i] = terminated, truncated

    def arrays(self) -> dict[str, np.ndarray]:
        out: dict[str, np.ndarray] = {
            "times": self.times,
            "observations": self.observations,
            "actions": self.actions,
            "rewards": self.rewards,
            "lengths": self.lengths,
            "terminated": self.terminated,
            "truncated": self.truncated,
        }
        out.update({f"info_{key}": value for key, value in self.info.items()})
        return out
