"""``Bicycle-v0`` on MJX as a Brax environment, for Brax's trainers (``pip install brax``).

:class:`BraxBicycleEnv` wraps a :class:`~bikesim.mjx.env.BatchedBicycleEnv` in Brax's
:class:`brax.envs.base.Env` interface, so that ``brax.training.agents.ppo.train.train`` (and
Brax's ``VmapWrapper``, ``EpisodeWrapper``, ``AutoResetWrapper``) can drive it.  Each
``reset`` / ``step`` converts our :class:`~bikesim.mjx.state.State` to Brax's
``envs.base.State`` and back, field for field.  Our ``pipeline_state`` (the MJX data and the
task's own state) travels inside Brax's state unchanged, so the auto-reset wrapper restores
both the bicycle and its task when it resets a finished episode.

Actions: Brax's agents act in the box [-1, 1] (their policies end in ``tanh``).  The adapter
maps each component to the environment's action box (the actuators' ``ctrlrange``, ±50 N m
pedal and ±20 N m steer torque for ``Bicycle-v0``)::

    action = low + (a + 1) / 2 * (high - low)

(:func:`scale_action`; clipped to the box by the wrapped environment's ``step``).  A policy
trained here must be scaled the same way when it drives the gymnasium environment.

Episodes are not time-limited here (``BatchedBicycleEnv`` is not): the trainer's
``episode_length`` sets the limit through Brax's ``EpisodeWrapper``.  Brax's wrappers keep
their bookkeeping in ``State.info`` (and the evaluator a ``reward`` entry in ``State.metrics``);
:meth:`BraxBicycleEnv.step` carries those entries over and updates ours (``time``,
``diverged``, the reward terms).

Brax 0.14.2's trainers call ``jax.device_put_replicated``, which JAX 0.10 no longer exports
(``AttributeError: jax.device_put_replicated is deprecated; use jax.device_put instead``):
:func:`patch_jax_for_brax` puts JAX's own implementation back before training.
"""

from __future__ import annotations

from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
from brax.envs.base import Env
from brax.envs.base import State as BraxState

from bikesim.mjx.env import BatchedBicycleEnv
from bikesim.mjx.state import State


def patch_jax_for_brax() -> None:
    """Restore ``jax.device_put_replicated`` (JAX's implementation, still in ``jax._src.api``)
    where this JAX has dropped the public name that Brax's trainers use; a no-op otherwise."""
    try:
        jax.device_put_replicated  # noqa: B018
    except AttributeError:
        from jax._src import api

        jax.device_put_replicated = api.device_put_replicated


def scale_action(a: Any, low: Any, high: Any) -> Any:
    """Map ``a`` in [-1, 1] to the box [``low``, ``high``]: ``low + (a + 1) / 2 (high - low)``.

    Works on numpy and JAX arrays alike (the arithmetic of the inputs' type)."""
    return low + (a + 1.0) / 2.0 * (high - low)


class BraxBicycleEnv(Env):
    """A :class:`~bikesim.mjx.env.BatchedBicycleEnv` as a Brax ``Env`` with actions in [-1, 1].

    Parameters
    ----------
    env:
        The batched environment to wrap; if ``None``, one is built from ``kwargs``.
    **kwargs:
        The arguments of :class:`~bikesim.mjx.env.BatchedBicycleEnv` (``dtype``, the
        solver settings and the arguments of ``bikesim/Bicycle-v0``), used when ``env`` is
        ``None``.

    ``reset`` and ``step`` act on one bicycle (unbatched), as Brax's trainers expect of an
    environment before they wrap it in ``VmapWrapper``.
    """

    def __init__(self, env: BatchedBicycleEnv | None = None, **kwargs: Any) -> None:
        if env is not None and kwargs:
            raise ValueError("pass either a BatchedBicycleEnv or its arguments, not both")
        self.env = env if env is not None else BatchedBicycleEnv(**kwargs)
        dtype = self.env.dtype
        self.action_low = jnp.asarray(self.env.action_low, dtype)
        self.action_high = jnp.asarray(self.env.action_high, dtype)

    # -- Brax's Env interface ----------------------------------------------------------

    @property
    def observation_size(self) -> int:
        return self.env.observation_size

    @property
    def action_size(self) -> int:
        return self.env.action_size

    @property
    def backend(self) -> str:
        return "mjx"

    @property
    def dt(self) -> float:
        """The control step [s]."""
        return float(self.env.dt)

    def reset(self, rng: jax.Array) -> BraxState:
        """A new episode drawn from ``rng`` (:meth:`BatchedBicycleEnv.reset`)."""
        return to_brax(self.env.reset(rng))

    def step(self, state: BraxState, action: jax.Array) -> BraxState:
        """One control step with ``action`` in [-1, 1], scaled to the action box."""
        torque = scale_action(jnp.asarray(action, self.env.dtype), self.action_low, self.action_high)
        new = self.env.step(from_brax(state), torque)
        # Brax's wrappers keep their bookkeeping in ``info`` (steps, truncation, first states,
        # episode metrics) and in ``metrics`` (the evaluator's ``reward``), and scan over the
        # state: keep their entries, with ours updated.
        return to_brax(new.replace(info={**state.info, **new.info}, metrics={**state.metrics, **new.metrics}))

    def scale(self, a: Any) -> np.ndarray:
        """``a`` in [-1, 1] as torques [N m] (numpy), as :meth:`step` scales it."""
        return np.asarray(scale_action(np.asarray(a), self.env.action_low, self.env.action_high))


def _convert(cls: Any, state: Any) -> Any:
    """``state`` (ours or Brax's: the same six fields) as a ``cls``."""
    return cls(
        pipeline_state=state.pipeline_state,
        obs=state.obs,
        reward=state.reward,
        done=state.done,
        metrics=dict(state.metrics),
        info=dict(state.info),
    )


def to_brax(state: State) -> BraxState:
    """Our :class:`~bikesim.mjx.state.State` as Brax's ``envs.base.State`` (same fields)."""
    return _convert(BraxState, state)


def from_brax(state: BraxState) -> State:
    """Brax's ``envs.base.State`` holding our pipeline state as our :class:`~bikesim.mjx.state.State`."""
    return _convert(State, state)
