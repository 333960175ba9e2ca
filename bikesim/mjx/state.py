"""The state of a batched environment: a pytree, field for field Brax's ``envs.State``."""

from __future__ import annotations

import dataclasses
from typing import Any

import jax
from mujoco import mjx


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class PipelineState:
    """What an episode carries between steps: the MJX data and the task's own state
    (heading target and its schedule; waypoints, index and last distance), kept together so
    that an auto-reset restores both."""

    data: mjx.Data
    task: dict[str, jax.Array]

    def replace(self, **changes: Any) -> PipelineState:
        return dataclasses.replace(self, **changes)


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class State:
    """One environment's state after a reset or a step (batched: every leaf gains a
    leading axis).  ``done`` and ``reward`` are floats, as Brax has them."""

    pipeline_state: PipelineState
    obs: jax.Array
    reward: jax.Array
    done: jax.Array
    metrics: dict[str, jax.Array] = dataclasses.field(default_factory=dict)
    info: dict[str, Any] = dataclasses.field(default_factory=dict)

    def replace(self, **changes: Any) -> State:
        return dataclasses.replace(self, **changes)
