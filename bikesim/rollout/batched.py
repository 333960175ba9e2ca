"""The batched path of open-loop rollouts: ``mujoco.rollout`` in chunks that end with the
episode, each chunk's states put through the env's own outcome.

See the package docstring (:mod:`bikesim.rollout`, "Batched path") for what it does and why
its arrays are bit-identical to the stepping loop's.
"""

from __future__ import annotations

import dataclasses
import os
import sys
from collections import deque
from collections.abc import Generator
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from bikesim.rollout.episodes import RolloutRun, action_bounds, bicycle_env, step_episode, step_limit

if TYPE_CHECKING:
    import mujoco

FloatArray = NDArray[np.float64]

#: Control steps of a chunk: an episode's physics runs on at most AHEAD chunks past its end
#: (rolled ahead while it was replayed); a ``mujoco.rollout`` call costs about 3 % of a chunk.
CHUNK = 8
#: Episodes replayed at once (each in its own env, its physics on its own worker thread).
LANES = 2
#: Chunks queued beyond the one being replayed.
AHEAD = 2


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


class _Physics:
    """One trajectory's physics on ``mujoco.rollout`` in a worker thread (the rollout releases
    the GIL): its own ``MjData`` carries the warm start from one chunk to the next, so the
    chunks continue bit for bit.  Its arrays are made here to the rollout's layout, so the
    rollout runs without its checks (``skip_checks``: they cost 8 % of a chunk)."""

    def __init__(self, model: mujoco.MjModel, engine: Any) -> None:
        import mujoco

        self.model, self.data, self.engine = model, mujoco.MjData(model), engine
        self.nstate = mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        self.state, self.warmstart = np.zeros((1, self.nstate)), np.zeros((1, model.nv))

    def start(self, state: FloatArray, warmstart: FloatArray) -> None:
        self.state[0], self.warmstart[0] = state, warmstart
        self.data.warning.number[:] = 0

    def chunk(self, control: FloatArray, frame_skip: int) -> tuple[FloatArray, int]:
        """Roll ``control`` (physics steps × nu) on from the last state: the states, and the
        first control step of the chunk a warning may have touched (``sys.maxsize`` if none)."""
        import mujoco

        nstep = len(control)
        time0 = float(self.state[0, 0])
        states = np.empty((1, nstep, self.nstate))
        sensordata = np.empty((1, nstep, self.model.nsensordata))
        self.engine.rollout(
            [self.model],
            [self.data],
            self.state,
            np.ascontiguousarray(control[None]),
            control_spec=mujoco.mjtState.mjSTATE_CTRL.value,
            skip_checks=True,
            nstep=nstep,
            initial_warmstart=self.warmstart,
            state=states,
            sensordata=sensordata,
            chunk_size=1,
        )
        bad = _first_bad_step(states[0], time0, frame_skip)
        if self.data.warning.number.any():  # a warning in the last step shows no frozen state
            bad = min(bad, nstep // frame_skip - 1)
        self.state[0], self.warmstart[0] = states[0, -1], self.data.qacc_warmstart
        return states[0], bad


@dataclass
class _Lane:
    """An env that replays one episode at a time, its worker thread and its physics; an
    episode ends only once its chunks rolled ahead are done or cancelled (:func:`_drain`)."""

    run: RolloutRun
    pool: ThreadPoolExecutor
    physics: _Physics
    episode: Generator[Future[Any], None, bool] | None = None
    waiting: Future[Any] | None = None
    index: int = -1


def batched_episodes(run: RolloutRun, seeds: list[int]) -> None:
    """All episodes of an open-loop policy, on :data:`LANES` lanes (the run's env and copies of
    it made from its spec): each episode reset once in its lane's env, rolled chunk by chunk
    by the lane's worker and replayed as the chunks come, until it ends."""
    import gymnasium as gym
    from mujoco import rollout

    engine = rollout.Rollout(nthread=0)  # each call runs in its (worker) thread
    order = list(enumerate(seeds))
    if run.video is not None:
        step_episode(run, *order.pop(0))  # its frames are drawn step by step anyway
    copies = max(0, min(LANES, len(order), os.cpu_count() or 1) - 1)
    envs = [run.env] + [gym.make(run.env.spec, render_mode=None) for _ in range(copies)]  # type: ignore[arg-type]
    lanes = [
        _Lane(
            dataclasses.replace(run, env=env, video=None),
            ThreadPoolExecutor(max_workers=1, thread_name_prefix="bikesim-rollout"),
            _Physics(bicycle_env(env).sim.model, engine),
        )
        for env in envs
    ]
    run.nthread = len(lanes)
    try:
        for lane in lanes:
            _next_episode(lane, order)
        while any(lane.episode is not None for lane in lanes):
            waiting = {lane.waiting: lane for lane in lanes if lane.waiting is not None}
            done, _ = wait(list(waiting), return_when=FIRST_COMPLETED)
            for future in done:
                lane = waiting[future]
                assert lane.episode is not None
                try:
                    lane.waiting = lane.episode.send(None)
                except StopIteration as end:
                    if not end.value:  # a warning may have touched it: the stepping loop
                        step_episode(lane.run, lane.index, seeds[lane.index])
                    _next_episode(lane, order)
    finally:
        for lane in lanes:
            lane.pool.shutdown(cancel_futures=True)
            if lane.run.env is not run.env:
                lane.run.env.close()
        engine.close()


def _next_episode(lane: _Lane, order: list[tuple[int, int]]) -> None:
    """Start the next episode of ``order`` on ``lane`` (or mark the lane done)."""
    if not order:
        lane.episode = lane.waiting = None
        return
    lane.index, seed = order.pop(0)
    lane.episode = _episode(lane.run, lane.pool, lane.physics, lane.index, seed)
    lane.waiting = next(lane.episode)


def _episode(
    run: RolloutRun, pool: ThreadPoolExecutor, physics: _Physics, i: int, seed: int
) -> Generator[Future[Any], None, bool]:
    """Episode ``i``: reset once, its actions planned, its physics rolled in chunks and each
    control step's state put through ``env.outcome`` as ``env.step`` would.  Yields each
    chunk's future before it takes its result; returns False (row cleared) if the episode
    reaches a step that a warning may have touched before it ends."""
    import mujoco

    env, rec = run.env, run.recorder
    u = bicycle_env(env)
    sim = u.sim
    m, d = sim.model, sim.data
    fs = u.frame_skip
    full = mujoco.mjtState.mjSTATE_FULLPHYSICS
    limit = step_limit(env)
    n = run.steps if limit is None else min(run.steps, limit)
    obs, info = env.reset(seed=seed)
    state0 = np.empty(mujoco.mj_stateSize(m, full))
    mujoco.mj_getState(m, d, state0, full)
    physics.start(state0, d.qacc_warmstart.copy())
    plan = run.policy.plan(env, seed, n)
    low, high = action_bounds(u)
    clipped = np.clip(plan, low, high)
    control = np.repeat(u.control_vector(clipped), fs, axis=0)
    rec.clear(i)
    rec.start(i, obs, info)
    bounds = _chunks(n)
    # AHEAD chunks queued beyond the one replayed: the worker never waits for the next.
    pending = deque(pool.submit(physics.chunk, control[b0 * fs : b1 * fs], fs) for b0, b1 in bounds[:AHEAD])
    terminated = truncated = False
    for c, (k0, k1) in enumerate(bounds):
        yield pending[0]
        states, bad = pending.popleft().result()
        if c + AHEAD < len(bounds):
            b0, b1 = bounds[c + AHEAD]
            pending.append(pool.submit(physics.chunk, control[b0 * fs : b1 * fs], fs))
        for k in range(k0, k1):
            if k - k0 >= bad:
                yield from _drain(pending)
                rec.clear(i)
                return False
            mujoco.mj_setState(m, d, states[(k - k0 + 1) * fs - 1], full)
            d.ctrl[:] = control[k * fs]
            sim.forward()
            obs, reward, terminated, info = u.outcome(clipped[k])
            truncated = limit is not None and k + 1 >= limit
            rec.step(i, k, plan[k], obs, reward, info)
            if terminated or truncated:
                break
        if terminated or truncated:
            break
    yield from _drain(pending)
    rec.end(i, terminated, truncated)
    run.bar.update(run.steps)
    run.batched.append(i)
    return True


def _chunks(n: int) -> list[tuple[int, int]]:
    """[k0, k1) control-step ranges of :data:`CHUNK` steps covering n steps."""
    return [(k, min(n, k + CHUNK)) for k in range(0, n, CHUNK)]


def _drain(pending: deque[Future[Any]]) -> Generator[Future[Any], None, None]:
    """Cancel the chunks rolled ahead that the episode did not need, and yield those already
    running: the lane's env (a reset may move its cargo) and physics serve the next episode
    only once they are done."""
    for future in pending:
        if not future.cancel():
            yield future
