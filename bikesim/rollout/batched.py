"""The batched path of open-loop rollouts: ``mujoco.rollout``, replayed through the env.

See the package docstring (:mod:`bikesim.rollout`, "Batched path") for what it does and why
its arrays are bit-identical to the stepping loop's.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from bikesim.rollout.episodes import (
    RolloutRun,
    action_bounds,
    bicycle_env,
    step_episode,
    step_limit,
)

FloatArray = NDArray[np.float64]

#: Memory for the states of one batch of rolled-out episodes [bytes].
BATCH_MEMORY = 256 * 2**20


def _first_bad_step(states: FloatArray, time0: float, frame_skip: int) -> int:
    """The first control step that a MuJoCo warning may have touched (``sys.maxsize`` if none).

    ``mujoco.rollout`` stops advancing a trajectory after a warning (the states repeat) and
    MuJoCo resets the data on a bad acceleration (the time drops), so the first physics
    step whose time does not increase, or whose state is not finite, marks it.
    """
    t = states[:, 0]
    previous = np.concatenate(([time0], t[:-1]))
    bad = ~np.all(np.isfinite(states), axis=1) | ~(t > previous)
    if not bad.any():
        return sys.maxsize
    b = int(np.argmax(bad))
    return 0 if b == 0 else (b - 1) // frame_skip


def batched_episodes(run: RolloutRun, seeds: Sequence[int]) -> None:
    """All episodes of an open-loop policy on ``mujoco.rollout``, replayed through the env."""
    import mujoco
    from mujoco import rollout as mj_rollout

    env, policy = run.env, run.policy
    u = bicycle_env(env)
    sim = u.sim
    m, d = sim.model, sim.data
    fs = u.frame_skip
    full = mujoco.mjtState.mjSTATE_FULLPHYSICS
    nstate = mujoco.mj_stateSize(m, full)
    limit = step_limit(env)
    n = run.steps if limit is None else min(run.steps, limit)
    nsub = n * fs + 1  # one more physics step shows a warning in the last one
    low, high = action_bounds(u)
    per_episode = 8 * nsub * (nstate + m.nu)
    chunk = max(1, min(len(seeds), BATCH_MEMORY // per_episode))
    datas = [mujoco.MjData(m) for _ in range(max(1, min(os.cpu_count() or 1, chunk)))]
    run.nthread = len(datas)
    for start in range(0, len(seeds), chunk):
        episodes = list(range(start, min(len(seeds), start + chunk)))
        state0 = np.empty((len(episodes), nstate))
        warm0 = np.empty((len(episodes), m.nv))
        plans = np.empty((len(episodes), n, len(low)))
        for j, i in enumerate(episodes):
            env.reset(seed=seeds[i])
            mujoco.mj_getState(m, d, state0[j], full)
            warm0[j] = d.qacc_warmstart
            plans[j] = policy.plan(env, seeds[i], n)
        clipped = np.clip(plans, low, high)
        control = np.zeros((len(episodes), nsub, m.nu))
        control[:, : n * fs] = np.repeat(u.control_vector(clipped), fs, axis=1)
        states, _ = mj_rollout.rollout(m, datas, state0, control, initial_warmstart=warm0)
        for j, i in enumerate(episodes):
            bad = _first_bad_step(states[j], float(state0[j, 0]), fs)
            if bad < n and (i == 0 and run.video is not None):
                step_episode(run, i, seeds[i])  # keep the video's frames in one pass
            elif not _replay(run, i, seeds[i], states[j], plans[j], clipped[j], bad, limit):
                step_episode(run, i, seeds[i])


def _replay(
    run: RolloutRun,
    i: int,
    seed: int,
    states: FloatArray,
    plan: FloatArray,
    clipped: FloatArray,
    bad: int,
    limit: int | None,
) -> bool:
    """Episode ``i`` from its rolled-out ``states``; False (row cleared) if it reaches a step
    that a warning may have touched before it ends."""
    import mujoco

    env, rec = run.env, run.recorder
    u = bicycle_env(env)
    sim = u.sim
    m, d = sim.model, sim.data
    fs = u.frame_skip
    full = mujoco.mjtState.mjSTATE_FULLPHYSICS
    obs, info = env.reset(seed=seed)  # the task's and the rng's state, as the stepping loop has them
    rec.clear(i)
    rec.start(i, obs, info)
    video = run.video if i == 0 else None
    if video is not None:
        video.add(env)
    terminated = truncated = False
    n = len(plan)
    for k in range(n):
        if k >= bad:
            rec.clear(i)
            return False
        mujoco.mj_setState(m, d, states[(k + 1) * fs - 1], full)
        d.ctrl[:] = u.control_vector(clipped[k])
        sim.forward()
        obs, reward, terminated, info = u.outcome(clipped[k])
        truncated = limit is not None and k + 1 >= limit
        rec.step(i, k, plan[k], obs, reward, info)
        if video is not None:
            video.add(env)
        if terminated or truncated:
            break
    rec.end(i, terminated, truncated)
    run.bar.update(run.steps)
    run.batched.append(i)
    return True
