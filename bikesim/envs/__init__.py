"""Gymnasium environments of the bicycles and their task specification.

* :mod:`~bikesim.envs.observations` and :mod:`~bikesim.envs.tasks` — the task
  specification: the observation tables, the tasks (balance, heading, path), their targets
  and reward terms (no gymnasium, no mujoco: controllers read them too);
* :mod:`~bikesim.envs.bicycle` — :class:`BicycleEnv`, ``bikesim/Bicycle-v0``;
* :mod:`~bikesim.envs.unmanned` — :class:`UnmannedBicycleEnv`, ``bikesim/UnmannedBicycle-v0``;
* :mod:`~bikesim.envs.registration` — the ids and their registration with gymnasium.

The environments import :mod:`bikesim.sim` for their physics and never :mod:`bikesim.control`.
Names are imported from their submodules on first use.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from bikesim._lazy import lazy_exports

_EXPORTS = {
    "BicycleEnv": "bicycle",
    "UnmannedBicycleEnv": "unmanned",
    "OBSERVATION": "observations",
    "UNMANNED_OBSERVATION": "observations",
    "observation_index": "observations",
    "TASKS": "tasks",
    "RewardWeights": "tasks",
    "ENV_IDS": "registration",
    "register_envs": "registration",
}
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
__all__ = [
    "ENV_IDS",
    "OBSERVATION",
    "TASKS",
    "UNMANNED_OBSERVATION",
    "BicycleEnv",
    "RewardWeights",
    "UnmannedBicycleEnv",
    "observation_index",
    "register_envs",
]

if TYPE_CHECKING:
    from bikesim.envs.bicycle import BicycleEnv
    from bikesim.envs.observations import OBSERVATION, UNMANNED_OBSERVATION, observation_index
    from bikesim.envs.registration import ENV_IDS, register_envs
    from bikesim.envs.tasks import TASKS, RewardWeights
    from bikesim.envs.unmanned import UnmannedBicycleEnv
