"""The batched path of open-loop rollouts: episodes on two lanes — the run's env and a copy of
it, each driven by its own thread — in chunks that end with the episode, rolled in C with each
step's motion row and put through the env's outcome a chunk at once (the exact mode), or
rolled on ``mujoco.rollout`` and its states replayed through ``env.outcome`` one by one (the
fast mode).  Both release the GIL while they roll, so one lane's physics runs while the
other's Python does.

Why not ``mujoco.rollout`` in the exact mode too: its states would have to be set back into an
``MjData`` and forwarded again for each step's row, and its chunks stop only at their ends;
that path ran at 1.2–1.5× the stepping loop, where the C roll, which computes each row in
place and stops at a fall, runs at 1.5–2.3× (``docs/benchmarks.md``).

See the package docstring (:mod:`bikesim.rollout`, "Batched path") for what it does and why
its arrays are bit-identical to the stepping loop's.
"""

from __future__ import annotations

import dataclasses
import os
import sys
import threading
from collections import deque
from concurrent.futures import ThreadPoolExecutor
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from bikesim.rollout.episodes import RolloutRun, action_bounds, bicycle_env, step_episode, step_limit
from bikesim.sim.layout import USERDATA

if TYPE_CHECKING:
    import gymnasium as gym
    import mujoco

    from bikesim.envs.bicycle import BicycleEnv

FloatArray = NDArray[np.float64]
#: ``userdata``'s status slot: a failure the native callback recorded (singular constraints).
_STATUS = USERDATA.offsets["status"]

#: Control steps of a chunk on ``mujoco.rollout`` (the fast mode): a chunk past a fall is
#: rolled to its end; a ``mujoco.rollout`` call costs about 3 % of a chunk.
CHUNK = 8
#: Control steps of a chunk rolled in C: it stops at a fall, so a long chunk costs no physics
#: past the end; it is long enough that the per-chunk Python is a few percent of the physics.
NATIVE_CHUNK = 64
#: Envs whose episodes run at once (each driven by its own thread).
LANES = 2


class _Stopped(Exception):
    """Another lane failed, or the run was interrupted: this lane stops between chunks."""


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
    """One trajectory's physics on ``mujoco.rollout`` in its lane's thread (the rollout releases
    the GIL): its own ``MjData`` carries the warm start from one chunk to the next, so the
    chunks continue bit for bit.  Its arrays are made here to the rollout's layout, so the
    rollout runs without its checks (``skip_checks``: they cost 8 % of a chunk).  The states
    are replayed through ``env.outcome`` (:func:`_replayed_episode`)."""

    def __init__(self, model: mujoco.MjModel, engine: Any) -> None:
        import mujoco

        self.model, self.data, self.engine = model, mujoco.MjData(model), engine
        self.nstate = mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        self.state, self.warmstart = np.zeros((1, self.nstate)), np.zeros((1, model.nv))

    def start(self, state: FloatArray, warmstart: FloatArray) -> None:
        self.state[0], self.warmstart[0] = state, warmstart
        self.data.warning.number[:] = 0
        if self.model.nuserdata > _STATUS:
            self.data.userdata[_STATUS] = 0.0

    def chunk(self, control: FloatArray, frame_skip: int) -> tuple[FloatArray, int]:
        """Roll ``control`` (physics steps × nu) on from the last state: the states, and the
        first control step of the chunk a warning (or a failure the native callback recorded,
        of unknown step: 0) may have touched (``sys.maxsize`` if none)."""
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
        if self.model.nuserdata > _STATUS and self.data.userdata[_STATUS]:
            bad = 0
        self.state[0], self.warmstart[0] = states[0, -1], self.data.qacc_warmstart
        return states[0], bad


def batched_episodes(run: RolloutRun, seeds: list[int]) -> None:
    """All episodes of an open-loop policy, on :data:`LANES` lanes: the run's env and copies of
    it made from its spec, each lane's thread taking the next episode as it finishes one —
    reset once, rolled chunk by chunk, its outcome computed as the chunks come.  An episode
    that diverges is run again with the stepping loop in its lane."""
    import gymnasium as gym
    from mujoco import rollout

    engine = rollout.Rollout(nthread=0)  # each call runs in its (lane's) thread
    order = deque(enumerate(seeds))
    if run.video is not None:
        step_episode(run, *order.popleft())  # its frames are drawn step by step anyway
    copies = max(0, min(LANES, len(order), os.cpu_count() or 1) - 1)
    lock, stop = threading.Lock(), threading.Event()

    def next_episode() -> tuple[int, int] | None:
        with lock:
            return None if stop.is_set() or not order else order.popleft()

    def drive(env: gym.Env) -> None:
        lane = dataclasses.replace(run, env=env, video=None)
        u = bicycle_env(env)
        physics = None if u.sim.native_rows else _Physics(u.sim.model, engine)
        try:
            while (job := next_episode()) is not None:
                if physics is None:
                    done = _native_episode(lane, *job, stop)
                else:
                    done = _replayed_episode(lane, physics, *job, stop)
                if not done:  # it diverged before its end: the stepping loop reports it
                    step_episode(lane, *job)
        except _Stopped:
            pass
        except BaseException:
            stop.set()
            raise

    made: list[gym.Env] = []
    pool = ThreadPoolExecutor(max_workers=1 + copies, thread_name_prefix="bikesim-rollout")
    try:
        lanes = [pool.submit(drive, run.env)]
        for _ in range(copies):  # made while the first lane rolls its first episode
            made.append(gym.make(run.env.spec, render_mode=None))  # type: ignore[arg-type]
            lanes.append(pool.submit(drive, made[-1]))
        run.nthread = len(lanes)
        for lane in lanes:
            lane.result()
    finally:
        stop.set()
        pool.shutdown(wait=True, cancel_futures=True)
        for env in made:
            env.close()
        engine.close()


def _start(run: RolloutRun, i: int, seed: int) -> tuple[BicycleEnv, int | None, int, FloatArray, FloatArray]:
    """Episode ``i``'s reset and plan, recorded: its env, step limit, steps, planned and clipped actions."""
    env, rec = run.env, run.recorder
    u = bicycle_env(env)
    limit = step_limit(env)
    n = run.steps if limit is None else min(run.steps, limit)
    obs, info = env.reset(seed=seed)
    plan = run.policy.plan(env, seed, n)
    low, high = action_bounds(u)
    rec.clear(i)
    rec.start(i, obs, info)
    return u, limit, n, plan, np.clip(plan, low, high)


def _finish(run: RolloutRun, i: int, terminated: bool, truncated: bool) -> bool:
    run.recorder.end(i, terminated, truncated)
    run.bar.update(run.steps)
    run.batched.append(i)
    return True


def _replayed_episode(run: RolloutRun, physics: _Physics, i: int, seed: int, stop: threading.Event) -> bool:
    """Episode ``i`` on ``mujoco.rollout``: reset once, its actions planned, its physics rolled
    in chunks of :data:`CHUNK` steps and each control step's state put through
    ``env.outcome`` as ``env.step`` would.  Returns False (row cleared) if the episode reaches
    a step that a warning may have touched before it ends."""
    import mujoco

    u, limit, n, plan, clipped = _start(run, i, seed)
    sim, fs, rec = u.sim, u.frame_skip, run.recorder
    m, d = sim.model, sim.data
    full = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state0 = np.empty(mujoco.mj_stateSize(m, full))
    mujoco.mj_getState(m, d, state0, full)
    physics.start(state0, d.qacc_warmstart.copy())
    control = np.repeat(u.control_vector(clipped), fs, axis=0)
    terminated = truncated = False
    for k0, k1 in _chunks(n, CHUNK):
        if stop.is_set():
            raise _Stopped
        states, bad = physics.chunk(control[k0 * fs : k1 * fs], fs)
        for k in range(k0, k1):
            if k - k0 >= bad:
                rec.clear(i)
                return False
            mujoco.mj_setState(m, d, states[(k - k0 + 1) * fs - 1], full)
            d.ctrl[:] = control[k * fs]
            sim.forward()
            obs, reward, terminated, info = u.outcome(clipped[k])
            truncated = limit is not None and k + 1 >= limit
            rec.step(i, k, plan[k], obs, reward, info)
            if terminated or truncated:
                return _finish(run, i, terminated, truncated)
    return _finish(run, i, terminated, truncated)


def _native_episode(run: RolloutRun, i: int, seed: int, stop: threading.Event) -> bool:
    """Episode ``i`` rolled in C: reset once, its actions planned, its env's own physics and
    motion rows rolled in chunks of :data:`NATIVE_CHUNK` steps
    (:meth:`bikesim.sim.Simulation.roll`: each step as ``env.step`` computes it, stopping at a
    fall or a divergence) and each chunk's rows put through ``env.outcomes`` at once.  Returns
    False (row cleared) if the episode diverges before it ends."""
    u, limit, n, plan, clipped = _start(run, i, seed)
    control = np.ascontiguousarray(u.control_vector(clipped), dtype=np.float64)
    fall = (u.fall_lean, u.target_speed, u.speed_tolerance)
    for k0, k1 in _chunks(n, NATIVE_CHUNK):
        if stop.is_set():
            raise _Stopped
        rows, status = u.sim.roll(control[k0:k1], u.frame_skip, fall)
        done = len(rows)
        obs, rewards, fallen, info = u.outcomes(rows, clipped[k0 : k0 + done])
        ends = fallen | (np.arange(k0 + 1, k0 + done + 1) >= (sys.maxsize if limit is None else limit))
        end = int(np.argmax(ends)) if ends.any() else None
        if end is None and status:  # diverged before the end (a fall by its row ends it)
            run.recorder.clear(i)
            return False
        count = done if end is None else end + 1
        run.recorder.steps(i, k0, plan[k0 : k0 + count], obs[:count], rewards[:count], info, count)
        if end is not None:
            truncated = limit is not None and k0 + end + 1 >= limit
            return _finish(run, i, bool(fallen[end]), truncated)
    return _finish(run, i, False, False)


def _chunks(n: int, size: int) -> list[tuple[int, int]]:
    """[k0, k1) control-step ranges of ``size`` steps covering n steps."""
    return [(k, min(n, k + size)) for k in range(0, n, size)]
