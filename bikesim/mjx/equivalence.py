"""The batched env against the gymnasium env: the same episodes in both, their largest differences.

:func:`compare_envs` runs seeded episodes of a gymnasium bicycle env and of its batched twin
(``jax.jit(jax.vmap(...))`` over the seeds) from the gymnasium env's reset states with the
same seeded actions, and returns the largest differences of observation and reward while
the gymnasium episode runs, and the episodes whose termination step differs.  Used by
``tests/mjx/test_equivalence.py`` (in float64) and ``scripts/checks/mjx_equivalence.py``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from bikesim.envs.bicycle import BicycleEnv
from bikesim.envs.unmanned import UnmannedBicycleEnv, UnmannedBicycleEnvV0
from bikesim.mjx.env import BatchedBicycleEnv, BatchedUnmannedBicycleEnv, BatchedUnmannedBicycleEnvV0
from bikesim.mjx.state import State

#: The bicycles: (gymnasium env, batched env); ``unmanned`` is ``UnmannedBicycle-v1``.
BICYCLES: dict[str, tuple[type[BicycleEnv], type[BatchedBicycleEnv]]] = {
    "plain": (BicycleEnv, BatchedBicycleEnv),
    "unmanned": (UnmannedBicycleEnv, BatchedUnmannedBicycleEnv),
    "unmanned-v0": (UnmannedBicycleEnvV0, BatchedUnmannedBicycleEnvV0),
}


@dataclass(frozen=True)
class Agreement:
    """The largest differences over the compared steps (batched − gymnasium)."""

    bicycle: str
    mode: str
    task: str
    seeds: int
    steps: int
    solver_tolerance: float
    """The Newton tolerance both engines solved to."""
    max_obs_error: float
    max_reward_error: float
    termination_differs: int
    """Episodes whose termination step differs."""
    terminated: int
    """Gymnasium episodes that ended before ``steps``."""

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def stack_states(states: list[State]) -> State:
    """One batched :class:`State` from single ones."""
    return jax.tree_util.tree_map(lambda *x: jnp.stack(x), *states)


def compare_envs(
    bicycle: str,
    mode: str,
    task: str,
    seeds: int = 8,
    steps: int = 200,
    amplitude: float = 0.3,
    solver_tolerance: float | None = None,
    **kwargs: Any,
) -> Agreement:
    """Run ``seeds`` episodes of ``steps`` control steps in both backends (random torques
    uniform in ± ``amplitude`` × the action box, seeded) and compare them; with
    ``solver_tolerance``, both engines' Newton solvers stop at that tolerance instead of the
    model's (``None``)."""
    gym_class, batched_class = BICYCLES[bicycle]
    kwargs = {"mode": mode, "task": task, "target_speed": 5.0, **kwargs}
    batched = batched_class(solver_tolerance=solver_tolerance, **kwargs)
    actions = np.random.default_rng(7).uniform(-amplitude, amplitude, (seeds, steps, batched.action_size))
    actions *= batched.action_high
    obs = np.full((seeds, steps, batched.observation_size), np.nan)
    rewards = np.full((seeds, steps), np.nan)
    end = np.full(seeds, steps)
    starts = []
    for seed in range(seeds):
        env = gym_class(**kwargs)
        if solver_tolerance is not None:
            env.sim.model.opt.tolerance = solver_tolerance
        env.reset(seed=seed)
        starts.append(batched.from_gymnasium(env))
        for k in range(steps):
            obs[seed, k], rewards[seed, k], terminated, _, _ = env.step(actions[seed, k])
            if terminated:
                end[seed] = k
                break

    def episode(state: State, episode_actions: jax.Array) -> tuple[jax.Array, ...]:
        def body(carry: State, action: jax.Array) -> tuple[State, tuple[jax.Array, ...]]:
            nxt = batched.step(carry, action)
            return nxt, (nxt.obs, nxt.reward, nxt.done)

        return jax.lax.scan(body, state, episode_actions)[1]

    got_obs, got_reward, got_done = (
        np.asarray(x) for x in jax.jit(jax.vmap(episode))(stack_states(starts), jnp.asarray(actions))
    )
    done = got_done > 0.5
    got_end = np.where(done.any(axis=1), done.argmax(axis=1), steps)
    ran = ~np.isnan(rewards)
    return Agreement(
        bicycle=bicycle,
        mode=mode,
        task=task,
        seeds=seeds,
        steps=steps,
        solver_tolerance=float(batched.physics.mj_model.opt.tolerance),
        max_obs_error=float(np.max(np.abs(got_obs[ran] - obs[ran]))),
        max_reward_error=float(np.max(np.abs(got_reward[ran] - rewards[ran]))),
        termination_differs=int(np.sum(got_end != end)),
        terminated=int(np.sum(end < steps)),
    )
