"""Speed as a user gets it: environment steps, physics steps and simulated seconds per wall
second, measured in interleaved rounds (benchmarks, not tests: machines here are noisy, so
compare ratios measured in one run).

Works on any gymnasium MuJoCo environment (bikesim's or gymnasium's own) without importing
gymnasium: an environment is stepped through its public API, its model and data are found on
``env.unwrapped`` (``sim.model``/``sim.data`` for bikesim's, ``model``/``data`` for
gymnasium's).
"""

from __future__ import annotations

import os
import statistics
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np


@dataclass(frozen=True)
class Spread:
    """Median, min and max of repeated measurements."""

    median: float
    min: float
    max: float

    @classmethod
    def of(cls, values: list[float]) -> Spread:
        return cls(statistics.median(values), min(values), max(values))


def model_and_data(env: Any) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """The MuJoCo model and data that ``env`` steps."""
    u = getattr(env, "unwrapped", env)
    if hasattr(u, "sim"):
        return u.sim.model, u.sim.data
    return u.model, u.data


def control_period(env: Any) -> float:
    """Simulated seconds per env step [s]."""
    return float(getattr(env, "unwrapped", env).dt)


def frame_skip(env: Any) -> int:
    return int(getattr(env, "unwrapped", env).frame_skip)


@dataclass(frozen=True)
class StepTimes:
    """Seconds per env step of one measurement."""

    wall: float
    """Wall seconds per step, the resets on termination or truncation included."""
    cpu: float
    """CPU seconds per step (this process), resets included."""
    stepping: float
    """Wall seconds per step, resets excluded (it sizes the raw measurement of the round)."""


def env_step_seconds(env: Any, seconds: float, seed: int = 0) -> StepTimes:
    """Step ``env`` with zero action for about ``seconds``, resetting it on termination or
    truncation (as a user's training loop does)."""
    action = np.zeros(env.action_space.shape, dtype=env.action_space.dtype)
    env.reset(seed=seed)
    steps, resetting = 0, 0.0
    clock = time.perf_counter
    start, cpu = clock(), time.process_time()
    while clock() - start < seconds:
        for _ in range(20):
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                t0 = clock()
                env.reset()
                resetting += clock() - t0
        steps += 20
    wall = clock() - start
    return StepTimes(wall / steps, (time.process_time() - cpu) / steps, (wall - resetting) / steps)


def physics_step_seconds(env: Any, nstep: int) -> float:
    """Wall seconds per raw ``mj_step`` of the env's model, from a copy of its current state
    (its controls included, so that bikesim's native realizations run as in the env)."""
    m, d0 = model_and_data(env)
    d = mujoco.MjData(m)
    mujoco.mj_copyData(d, m, d0)
    start = time.perf_counter()
    mujoco.mj_step(m, d, nstep)
    return (time.perf_counter() - start) / nstep


def paired_overhead(env: Any, seconds: float, block: int = 20, seed: int = 0) -> float:
    """Env overhead with the machine's speed held alike for both sides: blocks of ``block``
    zero-action env steps, each followed by the same physics stepped raw (``block`` ×
    frame_skip ``mj_step`` in one call, from a copy of the state the block began at); the
    env's time over the raw time, summed over the blocks (a block with a reset is left out)."""
    m, d0 = model_and_data(env)
    d, fs = mujoco.MjData(m), frame_skip(env)
    action = np.zeros(env.action_space.shape, dtype=env.action_space.dtype)
    env.reset(seed=seed)
    clock = time.perf_counter
    env_time = raw_time = 0.0
    start = clock()
    while clock() - start < seconds or raw_time == 0.0:
        mujoco.mj_copyData(d, m, d0)
        t0, done = clock(), False
        for _ in range(block):
            _, _, terminated, truncated, _ = env.step(action)
            done = done or terminated or truncated
            if terminated or truncated:
                env.reset()
        t1 = clock()
        mujoco.mj_step(m, d, block * fs)
        t2 = clock()
        if not done:
            env_time, raw_time = env_time + (t1 - t0), raw_time + (t2 - t1)
    return env_time / raw_time


@dataclass(frozen=True)
class EnvSpeed:
    """An environment's speed: per env step and per simulated second."""

    env_step: Spread
    """Wall seconds per env step, resets included."""
    cpu_step: Spread
    """CPU seconds per env step, resets included."""
    stepping: Spread
    """Wall seconds per env step, resets excluded."""
    physics_step: Spread
    """Wall seconds per raw ``mj_step``."""
    dt: float
    """Simulated seconds per env step."""
    frame_skip: int
    overheads: Spread
    """Env overhead of each round (:func:`paired_overhead`: env steps and the same physics
    stepped raw, in alternating blocks, since the machine's speed drifts within seconds)."""

    @property
    def sim_seconds_per_wall_second(self) -> Spread:
        e = self.env_step
        return Spread(self.dt / e.median, self.dt / e.max, self.dt / e.min)

    @property
    def env_steps_per_second(self) -> float:
        return 1.0 / self.env_step.median

    @property
    def physics_steps_per_second(self) -> float:
        return 1.0 / self.physics_step.median

    @property
    def overhead(self) -> float:
        """Env step time (resets excluded) over frame_skip × raw ``mj_step`` time of the same
        model and state (1: no cost beyond the physics): the median of the rounds'
        :func:`paired_overhead`."""
        return self.overheads.median

    @property
    def cpu_seconds_per_sim_second(self) -> float:
        return self.cpu_step.median / self.dt

    def as_dict(self) -> dict[str, float]:
        s = self.sim_seconds_per_wall_second
        return {
            "sim_s_per_wall_s": s.median,
            "sim_s_per_wall_s_min": s.min,
            "sim_s_per_wall_s_max": s.max,
            "env_steps_per_s": self.env_steps_per_second,
            "physics_steps_per_s": self.physics_steps_per_second,
            "cpu_s_per_sim_s": self.cpu_seconds_per_sim_second,
            "env_overhead": self.overhead,
            "env_overhead_min": self.overheads.min,
            "env_overhead_max": self.overheads.max,
            "control_period_ms": self.dt * 1e3,
            "frame_skip": self.frame_skip,
        }


def measure_envs(
    envs: Mapping[str, Any], rounds: int, seconds: float, progress: Callable[[str], None] | None = None
) -> dict[str, EnvSpeed]:
    """:class:`EnvSpeed` of every env, each round measuring them all in turn (interleaved)."""
    times: dict[str, list[StepTimes]] = {k: [] for k in envs}
    raw: dict[str, list[float]] = {k: [] for k in envs}
    overheads: dict[str, list[float]] = {k: [] for k in envs}
    for r in range(rounds):
        for name, env in envs.items():
            measured = env_step_seconds(env, seconds)
            times[name].append(measured)
            nstep = max(200, round(0.2 * seconds / measured.stepping) * frame_skip(env))
            raw[name].append(physics_step_seconds(env, nstep))
            overheads[name].append(paired_overhead(env, seconds))
        if progress is not None:
            progress(f"round {r + 1}/{rounds}")
    return {
        name: EnvSpeed(
            Spread.of([t.wall for t in times[name]]),
            Spread.of([t.cpu for t in times[name]]),
            Spread.of([t.stepping for t in times[name]]),
            Spread.of(raw[name]),
            control_period(env),
            frame_skip(env),
            Spread.of(overheads[name]),
        )
        for name, env in envs.items()
    }


def idle_cores(seconds: float = 1.0) -> float:
    """How many cores were idle over ``seconds`` (from ``/proc/stat``; the 1-minute load
    average's complement where that is missing)."""
    cpus = os.cpu_count() or 1

    def sample() -> tuple[float, float] | None:
        try:
            with open("/proc/stat", encoding="ascii") as f:
                fields = [float(x) for x in f.readline().split()[1:]]
        except OSError:
            return None
        return fields[3] + fields[4], sum(fields)  # idle + iowait, total

    first = sample()
    time.sleep(seconds)
    second = sample()
    if first is None or second is None or second[1] == first[1]:
        return max(0.0, cpus - os.getloadavg()[0])
    return cpus * (second[0] - first[0]) / (second[1] - first[1])


def reset_seconds(env: Any, count: int = 200, seed: int = 0) -> float:
    """Wall seconds per ``env.reset()``: seeded once, then ``count`` resets, as a training
    loop calls them after its episodes."""
    env.reset(seed=seed)
    start = time.perf_counter()
    for _ in range(count):
        env.reset()
    return (time.perf_counter() - start) / count


def resident_bytes_per_env(make: Callable[[], Any], count: int = 20) -> float:
    """Resident memory [bytes] that each env made by ``make()`` and reset adds to the process
    (its resident set from ``/proc/self/statm``, before and after ``count`` envs; NaN where
    that file is missing)."""

    def resident() -> float:
        try:
            with open("/proc/self/statm", encoding="ascii") as f:
                return float(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
        except OSError:
            return float("nan")

    make().close()  # imports, caches and the native library, once
    before = resident()
    envs = [make() for _ in range(count)]
    for env in envs:
        env.reset(seed=0)
    grown = resident() - before
    for env in envs:
        env.close()
    return grown / count


def evaluations_per_second(evaluate: Callable[[], Any], seconds: float) -> float:
    """How many times per wall second ``evaluate()`` runs, over about ``seconds``."""
    evaluate()
    count, start = 0, time.perf_counter()
    while (elapsed := time.perf_counter() - start) < seconds:
        evaluate()
        count += 1
    return count / elapsed
