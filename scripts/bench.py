"""Speed of bikesim side by side with gymnasium's MuJoCo envs, measured in one run.

    python scripts/bench.py [--repeats 5] [--scale 1.0] [--vector-steps 2000] [--vector-repeats 5]
        [--rollout-nstep 20000] [--out docs/benchmarks.md] [--json docs/results/bench.json]

Five measurements, each rate the best of ``repeats`` timings taken in interleaved rounds
(machines here are noisy: compare the ratios, which are measured within the same run):

1. raw ``mj_step`` rate, one thread, of bikesim's fast and exact models, of the unmanned
   bicycle's fast model and of the models of Hopper-v5 and InvertedPendulum-v5 (taken from
   ``env.unwrapped``);
2. env ``step`` rate of ``bikesim/Bicycle-v0`` and ``bikesim/UnmannedBicycle-v0`` (zero action)
   on ``env.unwrapped`` and through ``gymnasium.make``'s wrappers, and the overhead ratio
   ``env step time / (frame_skip × raw mj_step time)``, the raw time measured on the same
   env's model right after each env timing;
3. the same for Hopper-v5, InvertedPendulum-v5 and bikesim at Hopper's frame skip (4);
4. ``gymnasium.vector`` scaling: AsyncVectorEnv with 1 and 2 workers (and 1 worker pinned with
   this process to one CPU), SyncVectorEnv with 2;
5. ``mujoco.rollout`` throughput of the fast model on 1 and 2 threads.

The exact mode is measured last: its ``mjcb_control`` callback is process-global (inert
for other models, but called on every step of every model once installed).
``--scale`` multiplies the step counts of 1–3 (e.g. 0.1 for a smoke test).
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import mujoco
import mujoco.rollout
import numpy as np

import bikesim  # noqa: F401  (registers bikesim/Bicycle-v0)
from bikesim.sim import Simulation, UprightState

BIKE = "bikesim/Bicycle-v0"
UNMANNED = "bikesim/UnmannedBicycle-v0"
HOPPER = "Hopper-v5"
PENDULUM = "InvertedPendulum-v5"
STATE = mujoco.mjtState.mjSTATE_INTEGRATION


def _machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return f"{cpu} ({line.split(':', 1)[1].strip()})"
    except OSError:
        pass
    return cpu


def _idle_cpus(seconds: float = 1.0) -> float | None:
    """CPUs left idle by other processes over ``seconds`` (from /proc/stat; None where unavailable)."""

    def sample() -> tuple[int, int]:
        fields = [int(x) for x in Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:]]
        return fields[3] + fields[4], sum(fields[:8])  # idle + iowait, total

    try:
        idle0, total0 = sample()
        time.sleep(seconds)
        idle1, total1 = sample()
    except (OSError, ValueError, IndexError):
        return None
    return (os.cpu_count() or 1) * (idle1 - idle0) / max(1, total1 - total0)


def _model_data(env: gym.Env[Any, Any]) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """The MjModel/MjData an env steps: bikesim keeps them on ``env.sim``, gymnasium on the env."""
    u: Any = env.unwrapped
    sim = getattr(u, "sim", None)
    return (sim.model, sim.data) if sim is not None else (u.model, u.data)


#: One timing of a benchmark round: (name, seconds, extra facts about that timing).
Timing = tuple[str, float, dict[str, Any]]


def interleave(timers: Sequence[Callable[[int], list[Timing]]], rounds: int) -> dict[str, Timing]:
    """Best (shortest) timing of each name over ``rounds`` rounds.

    Every round calls every timer once (with the round number), in an order rotated from
    round to round, so slow phases of a noisy machine hit all measurements alike.
    """
    best: dict[str, Timing] = {}
    for r in range(rounds):
        k = r % len(timers)
        for timer in [*timers[k:], *timers[:k]]:
            for timing in timer(r):
                if timing[0] not in best or timing[1] < best[timing[0]][1]:
                    best[timing[0]] = timing
    return best


def _raw_seconds(model: mujoco.MjModel, data: mujoco.MjData, nstep: int) -> float:
    """Seconds of one ``mj_step(model, data, nstep)`` call from the current state, which is restored."""
    state = np.empty(mujoco.mj_stateSize(model, STATE))
    mujoco.mj_getState(model, data, state, STATE)
    start = time.perf_counter()
    mujoco.mj_step(model, data, nstep)
    elapsed = time.perf_counter() - start
    mujoco.mj_setState(model, data, state, STATE)
    return elapsed


def _env_seconds(env: gym.Env[Any, Any], nsteps: int, seed: int) -> tuple[float, float, int]:
    """(total seconds, seconds in resets, number of resets) of ``nsteps`` zero-action steps from
    ``reset(seed)``, resetting whenever the episode terminates or is truncated."""
    action = np.zeros_like(env.action_space.sample())
    env.reset(seed=seed)
    resets, in_reset = 0, 0.0
    clock = time.perf_counter
    start = clock()
    for _ in range(nsteps):
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            t = clock()
            env.reset()
            in_reset += clock() - t
            resets += 1
    return clock() - start, in_reset, resets


class EnvBench:
    """One env configuration: its raw ``mj_step`` timing (section 1) and its env timings (2–3)."""

    def __init__(self, env_id: str, kwargs: dict[str, Any], nsteps: int, raw_nstep: int) -> None:
        self.env_id, self.kwargs, self.nsteps, self.raw_nstep = env_id, kwargs, nsteps, raw_nstep
        self.name = env_id + "".join(f",{k}={v}" for k, v in kwargs.items())
        self.wrapped = gym.make(env_id, **kwargs)
        self.unwrapped: gym.Env[Any, Any] = self.wrapped.unwrapped
        self.frame_skip = int(getattr(self.unwrapped, "frame_skip", 1))
        self.model, self.data = _model_data(self.unwrapped)

    def _raw(self, seed: int, nstep: int) -> float:
        self.unwrapped.reset(seed=seed)
        self.data.ctrl[:] = 0.0
        return _raw_seconds(self.model, self.data, nstep)

    def raw_timer(self, r: int) -> list[Timing]:
        """Section 1: ``raw_nstep`` raw steps from the ``reset(seed=0)`` state, zero controls."""
        return [(f"{self.name}:raw", self._raw(0, self.raw_nstep), {})]

    def env_timer(self, r: int) -> list[Timing]:
        """``nsteps`` steps of ``env.unwrapped``, then ``frame_skip × nsteps`` raw ``mj_step`` on the
        same model from the same reset state, then ``nsteps`` steps of the ``gymnasium.make`` env."""
        t, in_reset, resets = _env_seconds(self.unwrapped, self.nsteps, seed=r)
        raw = self._raw(r, self.frame_skip * self.nsteps)
        tw, _, resets_w = _env_seconds(self.wrapped, self.nsteps, seed=r)
        return [
            (f"{self.name}:env", t, {"reset_s": in_reset, "resets": resets}),
            (f"{self.name}:env_raw", raw, {}),
            (f"{self.name}:wrapped", tw, {"resets": resets_w}),
        ]

    def raw_result(self, best: dict[str, Timing]) -> dict[str, Any]:
        return {
            "env": self.env_id,
            "kwargs": self.kwargs,
            "timestep_s": float(self.model.opt.timestep),
            "nv": int(self.model.nv),
            "nstep": self.raw_nstep,
            "steps_per_s": self.raw_nstep / best[f"{self.name}:raw"][1],
        }

    def env_result(self, best: dict[str, Timing]) -> dict[str, Any]:
        _, t, extra = best[f"{self.name}:env"]
        _, tw, extra_w = best[f"{self.name}:wrapped"]
        n, fs = self.nsteps, self.frame_skip
        env_step, wrapped_step = t / n, tw / n
        raw_step = best[f"{self.name}:env_raw"][1] / (fs * n)
        return {
            "env": self.env_id,
            "kwargs": self.kwargs,
            "frame_skip": fs,
            "timestep_s": float(self.model.opt.timestep),
            "nsteps": n,
            "steps_per_s": 1.0 / env_step,
            "steps_per_s_excl_resets": n / (t - extra["reset_s"]),
            "resets": extra["resets"],
            "raw_mj_steps_per_s": 1.0 / raw_step,
            "overhead_ratio": env_step / (fs * raw_step),
            "wrapped_steps_per_s": 1.0 / wrapped_step,
            "wrapped_resets": extra_w["resets"],
            "wrapped_overhead_ratio": wrapped_step / (fs * raw_step),
            "realtime_factor": float(self.model.opt.timestep) * fs / env_step,
        }

    def close(self) -> None:
        self.wrapped.close()


class VectorBench:
    """Section 4: ``make_vec(BIKE, num_envs, vectorization_mode=mode)``, zero actions.

    ``cpus``: pin the workers, and this process while it steps them, to these CPUs.
    """

    def __init__(self, name: str, mode: str, num_envs: int, steps: int, cpus: set[int] | None = None) -> None:
        self.name, self.mode, self.num_envs, self.steps, self.cpus = name, mode, num_envs, steps, cpus
        self.envs = gym.make_vec(BIKE, num_envs=num_envs, vectorization_mode=mode)
        if cpus is not None:
            for process in getattr(self.envs, "processes", []):
                os.sched_setaffinity(process.pid, cpus)
        self.action = np.zeros_like(self.envs.action_space.sample())
        self.envs.reset(seed=0)
        for _ in range(50):  # warm-up (worker start, first-step checks)
            self.envs.step(self.action)

    def timer(self, r: int) -> list[Timing]:
        affinity = os.sched_getaffinity(0)
        if self.cpus is not None:
            os.sched_setaffinity(0, self.cpus)
        try:
            start = time.perf_counter()
            for _ in range(self.steps):
                self.envs.step(self.action)
            elapsed = time.perf_counter() - start
        finally:
            os.sched_setaffinity(0, affinity)
        return [(self.name, elapsed, {})]

    def result(self, best: dict[str, Timing]) -> dict[str, Any]:
        t = best[self.name][1]
        return {
            "mode": self.mode,
            "num_envs": self.num_envs,
            "cpus": sorted(self.cpus) if self.cpus is not None else None,
            "vector_steps": self.steps,
            "vector_steps_per_s": self.steps / t,
            "env_steps_per_s": self.num_envs * self.steps / t,
        }

    def close(self) -> None:
        self.envs.close()


def measure_rollout(nbatch: int, nstep: int, threads: tuple[int, ...], rounds: int) -> dict[str, Any]:
    """Section 5: ``mujoco.rollout`` physics steps/s of the fast model (zero controls, 5 m/s kicked
    state), and single-thread ``mj_step`` of the same model from the same state, interleaved."""
    sim = Simulation(mode="fast")
    sim.set_upright(UprightState(speed=5.0, lean_rate=0.5))
    model, data = sim.model, sim.data
    data.ctrl[:] = 0.0
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    x0 = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, x0, spec)
    initial = np.tile(x0, (nbatch, 1))
    control = np.zeros((nbatch, nstep, model.nu))
    out = np.empty((nbatch, nstep, x0.size))
    finite: dict[int, bool] = {}

    def rollout_timer(n: int) -> Callable[[int], list[Timing]]:
        datas = [mujoco.MjData(model) for _ in range(n)]

        def timer(r: int) -> list[Timing]:
            start = time.perf_counter()
            mujoco.rollout.rollout(model, datas, initial, control, state=out)
            elapsed = time.perf_counter() - start
            finite[n] = finite.get(n, True) and bool(np.all(np.isfinite(out[:, -1])))
            return [(f"rollout{n}", elapsed, {})]

        return timer

    def mj_step_timer(r: int) -> list[Timing]:
        return [("mj_step", _raw_seconds(model, data, nstep), {})]

    best = interleave([*(rollout_timer(n) for n in threads), mj_step_timer], rounds)
    return {
        "nbatch": nbatch,
        "nstep": nstep,
        "threads": {
            str(n): {
                "steps_per_s": nbatch * nstep / best[f"rollout{n}"][1],
                "final_state_finite": finite[n],
            }
            for n in threads
        },
        "mj_step_steps_per_s": nstep / best["mj_step"][1],
    }


# -- report --------------------------------------------------------------------------------


def _label(entry: dict[str, Any]) -> str:
    kw = entry["kwargs"]
    if entry["env"] not in (BIKE, UNMANNED):
        return entry["env"]
    parts = [kw.get("mode", "fast")] + ([f"frame_skip={kw['frame_skip']}"] if "frame_skip" in kw else [])
    return f"{entry['env']} ({', '.join(parts)})"


def _status(value: float, floor: float | None, goal: float | None, higher: bool) -> str:
    def ok(bound: float) -> bool:
        return value >= bound if higher else value <= bound

    if floor is None or goal is None:
        return "—"
    return "goal met" if ok(goal) else ("floor met" if ok(floor) else "**below floor**")


def _idle(meta: dict[str, Any]) -> str:
    before, after = meta["idle_cpus_before"], meta["idle_cpus_after"]
    if before is None or after is None:
        return "idle CPUs not measured"
    return f"idle CPUs (1 s of /proc/stat) {before:.1f} just before the run, {after:.1f} just after"


def render(result: dict[str, Any]) -> str:
    meta = result["meta"]
    raw, envs, vec, ro = result["raw"], result["env"], result["vector"], result["rollout"]
    lines = [
        "# Benchmarks",
        "",
        "Speed of bikesim next to gymnasium's MuJoCo envs, all measured in one run of "
        "`python scripts/bench.py` (raw numbers in [`results/bench.json`](results/bench.json)).",
        "",
        f"* machine: `{meta['machine']}`, {meta['cpu_count']} CPUs "
        f"({meta['cpus_available']} available to the run); {_idle(meta)}",
        f"* mujoco {meta['mujoco']}, gymnasium {meta['gymnasium']}, numpy {meta['numpy']}, "
        f"Python {meta['python']}",
        f"* date: {meta['date']}; run time {meta['runtime_s']:.0f} s",
        f"* every rate is the best of {meta['repeats']} repeats (vector envs: {meta['vector_repeats']}); "
        "the repeats run in rounds, each timing every configuration of a section once in rotated order. "
        "Machines here are noisy and shared: compare the ratios, which come from the same run.",
    ]
    idle = [v for v in (meta["idle_cpus_before"], meta["idle_cpus_after"]) if v is not None]
    if idle and min(idle) < (meta["cpu_count"] or 1) - 0.3:
        lines.append(
            f"* **the machine was not idle**: other processes used up to {meta['cpu_count'] - min(idle):.1f} "
            "CPUs around the run, so the 2-worker and 2-thread ratios are bounded by the free cores; "
            "`mujoco.rollout` 2 vs 1 threads (pure C, no IPC) shows what two threads could get."
        )
    lines += [
        "",
        "## Headline ratios",
        "",
        "| ratio | value | issue floor | goal | status |",
        "|---|---:|---:|---:|---|",
    ]
    for row in result["headline"]:
        floor = "—" if row["floor"] is None else f"{row['cmp']} {row['floor']}"
        goal = "—" if row["goal"] is None else f"{row['cmp']} {row['goal']}"
        lines.append(
            f"| {row['name']} | {row['value']:.2f} | {floor} | {goal} | "
            f"{_status(row['value'], row['floor'], row['goal'], row['cmp'] == '≥')} |"
        )
    lines += [
        "",
        "## 1. Raw `mj_step`, one thread",
        "",
        "`mujoco.mj_step(model, data, nstep)` from the env's `reset(seed=0)` state, zero controls "
        "(model and data from `env.unwrapped`; bikesim keeps them on `env.unwrapped.sim`).",
        "",
        "| model | timestep [ms] | nv | steps | steps/s | µs/step |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for r in raw:
        lines.append(
            f"| {_label(r)} | {1e3 * r['timestep_s']:g} | {r['nv']} | {r['nstep']} | "
            f"{r['steps_per_s']:,.0f} | {1e6 / r['steps_per_s']:.2f} |"
        )
    lines += [
        "",
        "## 2–3. Env `step` rate and overhead over raw physics",
        "",
        "Zero action; each repeat steps `env.unwrapped` N times from `reset(seed=k)`, resetting "
        "whenever the episode terminates (the unwrapped env has no time limit), then runs "
        "`frame_skip × N` raw `mj_step` on the same model from the same reset state, then steps the "
        "`gymnasium.make` env (TimeLimit, OrderEnforcing, PassiveEnvChecker) N times, resetting on "
        "termination or truncation. **Rates include the resets**; the *excl. resets* column subtracts "
        "the timed `reset()` calls of the unwrapped run. Overhead = env step time / (frame_skip × "
        "raw `mj_step` time). Real-time factor = simulated seconds per wall-clock second "
        "(unwrapped).",
        "",
        "| env | frame_skip | N | steps/s | resets | steps/s excl. resets | raw mj_step/s | overhead "
        "| `gymnasium.make` steps/s | overhead (wrapped) | real-time factor |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for e in envs:
        lines.append(
            f"| {_label(e)} | {e['frame_skip']} | {e['nsteps']} | {e['steps_per_s']:,.0f} | "
            f"{e['resets']} | {e['steps_per_s_excl_resets']:,.0f} | {e['raw_mj_steps_per_s']:,.0f} | "
            f"{e['overhead_ratio']:.3f} | {e['wrapped_steps_per_s']:,.0f} | "
            f"{e['wrapped_overhead_ratio']:.3f} | {e['realtime_factor']:,.0f}× |"
        )
    lines += [
        "",
        "Same frame skip is not the same simulated time: bikesim's timestep is 0.25 ms, Hopper's "
        "2 ms, so one bikesim step at frame_skip 4 advances 1 ms against Hopper's 8 ms.",
        "",
        f"`{UNMANNED}` realizes its tilt torque in Python at every physics step "
        "(`bikesim.sim.unmanned.TiltTorqueController`: the platform pose from the forward kinematics, "
        "its rates through the Jacobian's pseudo-inverse, minimum-norm efforts of the four mechanism "
        "actuators), also under a zero action (the mechanism holds the load), so its env step costs "
        "frame_skip × (raw `mj_step` + that Python) and its overhead ratio is far above the plain "
        "bicycle's; for the same reason it is never batched through `mujoco.rollout`.",
        "",
        "| comparison | unwrapped | `gymnasium.make` |",
        "|---|---:|---:|",
    ]
    for c in result["comparisons"]:
        lines.append(f"| {c['name']} | {c['unwrapped']:.2f}× | {c['wrapped']:.2f}× |")
    lines += [
        "",
        f"## 4. Vector envs ({BIKE}, fast, frame_skip 40)",
        "",
        f'`gymnasium.make_vec("{BIKE}", num_envs=n, vectorization_mode=...)`, one env per async '
        f"worker, zero actions, default autoreset (next step); {vec['async1']['vector_steps']} vector steps "
        "per repeat after 50 warm-up steps.",
        "",
        "| vector env | envs | CPUs | vector steps/s | total env steps/s | µs per vector step | "
        "vs one in-process env |",
        "|---|---:|---|---:|---:|---:|---:|",
    ]
    single = envs[0]["steps_per_s"]
    for v in vec.values():
        kind = "AsyncVectorEnv" if v["mode"] == "async" else "SyncVectorEnv"
        cpus = "all" if v["cpus"] is None else f"pinned to {v['cpus']}"
        lines.append(
            f"| {kind} | {v['num_envs']} | {cpus} | {v['vector_steps_per_s']:,.0f} | "
            f"{v['env_steps_per_s']:,.0f} | {1e6 / v['vector_steps_per_s']:,.0f} | "
            f"{v['env_steps_per_s'] / single:.2f}× |"
        )
    by = {name: v["env_steps_per_s"] for name, v in vec.items()}
    lines += [
        "",
        f"Async 2 vs 1 workers: **{by['async2'] / by['async1']:.2f}×**; against one worker pinned with "
        f"the main process to one CPU: **{by['async2'] / by['async1_one_cpu']:.2f}×**; async 2 vs sync 2: "
        f"{by['async2'] / by['sync2']:.2f}×. *vs one in-process env* compares with the unwrapped fast "
        f"env of section 2 ({single:,.0f} steps/s, {1e6 / single:,.0f} µs per step).",
        "",
        "With one worker the main process and the worker take turns, so each vector step pays the "
        "pipe round trips and process wake-ups in series with the env step; two workers share that "
        "per-vector-step cost between two envs. In this run one worker pinned with the main process "
        f"to a single CPU ran at {by['async1_one_cpu'] / by['async1']:.2f}× the unpinned rate"
        + (
            " (a wake-up across idle vCPUs of this VM is slow), so the unpinned 2-vs-1 ratio overstates "
            "the scaling and the pinned baseline is the conservative one."
            if by["async1_one_cpu"] > 1.1 * by["async1"]
            else "."
        ),
        "",
        "## 5. `mujoco.rollout` (fast model)",
        "",
        f"`mujoco.rollout.rollout(model, [MjData] * nthread, initial_state, control, state=out)`, "
        f"nbatch {ro['nbatch']} × nstep {ro['nstep']}, zero controls, from the 5 m/s state with a "
        "0.5 rad/s lean-rate kick; compared with one-thread `mj_step` of the same model and state.",
        "",
        "| threads | physics steps/s (total) | vs 1 thread | vs `mj_step` | final states finite |",
        "|---:|---:|---:|---:|---|",
    ]
    one = ro["threads"]["1"]["steps_per_s"]
    for n, t in ro["threads"].items():
        finite = "yes" if t["final_state_finite"] else "NO"
        lines.append(
            f"| {n} | {t['steps_per_s']:,.0f} | {t['steps_per_s'] / one:.2f}× | "
            f"{t['steps_per_s'] / ro['mj_step_steps_per_s']:.2f}× | {finite} |"
        )
    lines += ["", f"One-thread `mj_step`: {ro['mj_step_steps_per_s']:,.0f} steps/s.", ""]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--scale", type=float, default=1.0, help="multiplies the step counts of 1–3")
    parser.add_argument("--vector-steps", type=int, default=2000)
    parser.add_argument("--vector-repeats", type=int, default=5)
    parser.add_argument("--rollout-nbatch", type=int, default=8)
    parser.add_argument("--rollout-nstep", type=int, default=20000)
    parser.add_argument("--out", type=Path, default=Path("docs/benchmarks.md"))
    parser.add_argument("--json", type=Path, default=Path("docs/results/bench.json"))
    args = parser.parse_args(argv)
    reps = args.repeats

    def n(count: int) -> int:
        return max(1, round(count * args.scale))

    idle_before = _idle_cpus()
    start = time.perf_counter()
    fast, exact = {"mode": "fast"}, {"mode": "exact"}
    # Sections 1–3, fast mode and peers, interleaved.
    benches = [
        EnvBench(BIKE, fast, n(1000), n(20000)),
        EnvBench(BIKE, {**fast, "frame_skip": 4}, n(5000), n(20000)),
        EnvBench(HOPPER, {}, n(5000), n(20000)),
        EnvBench(PENDULUM, {}, n(10000), n(20000)),
        EnvBench(UNMANNED, fast, n(200), n(20000)),
    ]
    raw_benches = [benches[0], benches[2], benches[3], benches[4]]
    best = interleave([*(b.raw_timer for b in raw_benches), *(b.env_timer for b in benches)], reps)
    raw = [b.raw_result(best) for b in raw_benches]
    envs = [b.env_result(best) for b in benches]
    for b in benches:
        b.close()
    print("1-3. raw mj_step and env steps (fast, peers) done", flush=True)
    one_cpu = {min(os.sched_getaffinity(0))}
    vbenches = [
        VectorBench("async1", "async", 1, args.vector_steps),
        VectorBench("async1_one_cpu", "async", 1, args.vector_steps, cpus=one_cpu),
        VectorBench("async2", "async", 2, args.vector_steps),
        VectorBench("sync2", "sync", 2, args.vector_steps),
    ]
    best = interleave([v.timer for v in vbenches], args.vector_repeats)
    vec = {v.name: v.result(best) for v in vbenches}
    for v in vbenches:
        v.close()
    print("4. vector envs done", flush=True)
    ro = measure_rollout(args.rollout_nbatch, args.rollout_nstep, (1, 2), reps)
    print("5. rollout done", flush=True)
    # Exact mode last: installing its mjcb_control callback affects every later mj_step in the process.
    bench = EnvBench(BIKE, exact, n(1000), n(20000))
    best = interleave([bench.raw_timer, bench.env_timer], reps)
    raw.insert(1, bench.raw_result(best))
    envs.insert(1, bench.env_result(best))
    bench.close()
    print("exact mode done", flush=True)

    bike4, hopper, unmanned = envs[2], envs[3], envs[5]
    by = {name: v["env_steps_per_s"] for name, v in vec.items()}
    ro1, ro2 = ro["threads"]["1"]["steps_per_s"], ro["threads"]["2"]["steps_per_s"]
    headline = [
        {"name": "env step overhead, fast (unwrapped)", "value": envs[0]["overhead_ratio"]},
        {"name": "env step overhead, exact (unwrapped)", "value": envs[1]["overhead_ratio"]},
        {"name": "env step overhead, fast (`gymnasium.make`)", "value": envs[0]["wrapped_overhead_ratio"]},
        {"name": f"env step overhead, `{UNMANNED}` fast (unwrapped)", "value": unmanned["overhead_ratio"]},
    ]
    for row in headline:
        row.update(cmp="≤", floor=1.5, goal=1.15)
    headline += [
        {
            "name": "bikesim / Hopper-v5 env steps/s, frame_skip 4 (`gymnasium.make`)",
            "value": bike4["wrapped_steps_per_s"] / hopper["wrapped_steps_per_s"],
            "cmp": "≥",
            "floor": 1.0,
            "goal": 1.5,
        },
        {
            "name": "AsyncVectorEnv 2 vs 1 workers (total env steps/s)",
            "value": by["async2"] / by["async1"],
            "cmp": "≥",
            "floor": 1.5,
            "goal": 1.9,
        },
        {
            "name": "AsyncVectorEnv 2 workers vs 1 worker pinned to one CPU",
            "value": by["async2"] / by["async1_one_cpu"],
            "cmp": "≥",
            "floor": 1.5,
            "goal": 1.9,
        },
        {
            "name": "`mujoco.rollout` 2 vs 1 threads",
            "value": ro2 / ro1,
            "cmp": "≥",
            "floor": None,
            "goal": None,
        },
    ]
    comparisons = [
        {
            "name": f"bikesim (fast, frame_skip 4) / Hopper-v5 (frame_skip {hopper['frame_skip']})",
            "unwrapped": bike4["steps_per_s"] / hopper["steps_per_s"],
            "wrapped": bike4["wrapped_steps_per_s"] / hopper["wrapped_steps_per_s"],
        },
        {
            "name": "bikesim (fast, frame_skip 40, default) / Hopper-v5",
            "unwrapped": envs[0]["steps_per_s"] / hopper["steps_per_s"],
            "wrapped": envs[0]["wrapped_steps_per_s"] / hopper["wrapped_steps_per_s"],
        },
        {
            "name": f"bikesim (fast, frame_skip 40, default) / InvertedPendulum-v5 "
            f"(frame_skip {envs[4]['frame_skip']})",
            "unwrapped": envs[0]["steps_per_s"] / envs[4]["steps_per_s"],
            "wrapped": envs[0]["wrapped_steps_per_s"] / envs[4]["wrapped_steps_per_s"],
        },
        {
            "name": f"`{UNMANNED}` / `{BIKE}` (fast, frame_skip 40)",
            "unwrapped": unmanned["steps_per_s"] / envs[0]["steps_per_s"],
            "wrapped": unmanned["wrapped_steps_per_s"] / envs[0]["wrapped_steps_per_s"],
        },
    ]
    result: dict[str, Any] = {
        "meta": {
            "machine": _machine(),
            "cpu_count": os.cpu_count(),
            "cpus_available": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None,
            "mujoco": mujoco.__version__,
            "gymnasium": gym.__version__,
            "numpy": np.__version__,
            "python": platform.python_version(),
            "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC"),
            "repeats": reps,
            "vector_repeats": args.vector_repeats,
            "scale": args.scale,
            "runtime_s": time.perf_counter() - start,
            "idle_cpus_before": idle_before,
            "idle_cpus_after": _idle_cpus(),
        },
        "headline": headline,
        "raw": raw,
        "env": envs,
        "comparisons": comparisons,
        "vector": vec,
        "rollout": ro,
    }
    for row in headline:
        print(f"{row['name']}: {row['value']:.3f}")
    print(f"run time {result['meta']['runtime_s']:.0f} s")
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(result, indent=2) + "\n")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(render(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
