"""Gymnasium environments of the bicycles and their task specification.

* :mod:`~bikesim.envs.observations` and :mod:`~bikesim.envs.tasks` — the task
  specification: the observation tables, the tasks (balance, heading, path), their targets
  and reward terms (no gymnasium, no mujoco: controllers read them too);
* :mod:`~bikesim.envs.bicycle` — :class:`BicycleEnv`, ``bikesim/Bicycle-v0``;
* :mod:`~bikesim.envs.unmanned` — :class:`UnmannedBicycleEnv`, ``bikesim/UnmannedBicycle-v1``
  (and :class:`UnmannedBicycleEnvV0`, ``-v0``), :func:`make_scenario`;
* :mod:`~bikesim.envs.scenarios` — the unmanned bicycle's scenarios (task, disturbances,
  success criterion); :mod:`~bikesim.envs.disturbances` — lateral pushes, an off-centre cargo;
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
    "UnmannedBicycleEnvV0": "unmanned",
    "make_scenario": "unmanned",
    "SCENARIOS": "scenarios",
    "LateralPushes": "disturbances",
    "Cargo": "disturbances",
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
    "SCENARIOS",
    "TASKS",
    "UNMANNED_OBSERVATION",
    "BicycleEnv",
    "Cargo",
    "LateralPushes",
    "RewardWeights",
    "UnmannedBicycleEnv",
    "UnmannedBicycleEnvV0",
    "make_scenario",
    "observation_index",
    "register_envs",
]

if TYPE_CHECKING:
    from bikesim.envs.bicycle import BicycleEnv
    from bikesim.envs.disturbances import Cargo, LateralPushes
    from bikesim.envs.observations import OBSERVATION, UNMANNED_OBSERVATION, observation_index
    from bikesim.envs.registration import ENV_IDS, register_envs
    from bikesim.envs.scenarios import SCENARIOS
    from bikesim.envs.tasks import TASKS, RewardWeights
    from bikesim.envs.unmanned import UnmannedBicycleEnv, UnmannedBicycleEnvV0, make_scenario
