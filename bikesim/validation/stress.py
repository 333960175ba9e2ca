"""Random bounded actions for a long time: the environments keep their observation space and
never diverge (issue #13 items 4 and 5).

:func:`random_action_stress` steps one environment with uniform random actions (seeded),
resetting on termination or truncation, and counts what its contract forbids: observations
outside the declared ``observation_space``, diverged simulations (``info["diverged"]``:
a non-finite state or a MuJoCo warning, :class:`bikesim.sim.physics.SimulationDiverged`) and
MuJoCo's own warning counters (``data.warning``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np


@dataclass
class StressResult:
    env_id: str
    mode: str
    steps: int = 0
    episodes: int = 0
    falls: int = 0
    diverged: int = 0
    outside_space: int = 0
    mujoco_warnings: int = 0
    largest_ratio: dict[str, float] = field(default_factory=dict)
    """Per observation: the largest |value| / bound seen."""
    wall_seconds: float = 0.0

    def as_dict(self) -> dict[str, Any]:
        return dict(self.__dict__)


def random_action_stress(env_id: str, mode: str, steps: int, seed: int = 0) -> StressResult:
    """``steps`` env steps of ``env_id`` in ``mode`` under uniform random actions."""
    import gymnasium as gym

    import bikesim  # noqa: F401  (registers the environments)

    env = gym.make(env_id, mode=mode)
    base: Any = env.unwrapped
    space = env.observation_space
    assert isinstance(space, gym.spaces.Box)
    names = [entry.key for entry in base.observation_spec]
    bound = np.maximum(np.abs(space.low), np.abs(space.high))
    result = StressResult(env_id, mode, largest_ratio=dict.fromkeys(names, 0.0))
    env.action_space.seed(seed)
    started = time.perf_counter()
    obs, _ = env.reset(seed=seed)
    result.episodes = 1
    ratio = np.zeros(len(names))
    while result.steps < steps:
        obs, _, terminated, truncated, info = env.step(env.action_space.sample())
        result.steps += 1
        result.diverged += int(bool(info["diverged"]))
        result.outside_space += int(not space.contains(obs))
        ratio = np.maximum(ratio, np.abs(obs) / bound)
        if terminated or truncated:
            result.falls += int(terminated)
            result.mujoco_warnings += int(np.sum(base.sim.data.warning.number))
            obs, _ = env.reset(seed=seed + result.episodes)
            result.episodes += 1
    result.mujoco_warnings += int(np.sum(base.sim.data.warning.number))
    result.largest_ratio = {n: float(r) for n, r in zip(names, ratio, strict=True)}
    result.wall_seconds = time.perf_counter() - started
    env.close()
    return result
