"""Speed of bikesim's environments at their defaults, next to gymnasium's Hopper-v5 and
InvertedPendulum-v5, in one run — simulated seconds per wall second first.

    python scripts/bench/bench.py [--rounds 7] [--seconds 0.3]

Every environment is made with ``gymnasium.make(id)`` (its defaults; the plain bicycle's
former fast-mode default is added for comparison) and stepped with zero action, reset on
termination or truncation, as a training loop does. Each round measures every environment
once in turn (interleaved); the tables give the median of the rounds with min–max. Per
environment: simulated seconds per wall second, env steps/s, raw ``mj_step`` steps/s of the
same model and state, CPU seconds per simulated second, the env overhead (env step time,
resets excluded, over frame skip × raw ``mj_step`` time, in alternating blocks), and —
beside the speed — the accuracy at that setting: the lean error against the analytic
reference (bikesim), none for gymnasium's (no reference). Parallel rows (``mujoco.rollout``
on several threads, a gymnasium ``AsyncVectorEnv``) are measured only when at least two
cores are idle; the idle cores are printed either way. Then, around the step
(:func:`around_the_step`, its own interleaved rounds): reset time against Hopper-v5's,
memory per env, batched rollouts against the ``env.step`` loop with random and zero actions,
the reference's state derivative evaluations per second, and (unless ``--no-compare``) the
wall time of each ``bikesim compare`` run and of the Fig. 4 ``simulate`` run on both
sources. Writes ``docs/benchmarks.md`` and ``docs/results/bench.json``.
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import platform
import subprocess
import sys
import time
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
from mujoco import rollout

import bikesim
from bikesim.mechanism import MechanismParameters, Pose
from bikesim.model import ModelOptions
from bikesim.parameters import BENCHMARK, CRESCENDO
from bikesim.reference.simulate import ReferenceSimulator
from bikesim.reference.unmanned_simulate import UnmannedReferenceSimulator
from bikesim.rollout import run_rollouts
from bikesim.states import UprightState
from bikesim.validation.regression import TRAJECTORY_CASES, compare_trajectory
from bikesim.validation.speed import (
    EnvSpeed,
    Spread,
    evaluations_per_second,
    idle_cores,
    measure_envs,
    model_and_data,
    reset_seconds,
    resident_bytes_per_env,
)
from bikesim.validation.unmanned import RIDE_START, PlatformMotion, compare_ride

ROOT = Path(__file__).resolve().parents[2]
#: label → (env id, gymnasium.make keyword arguments).
ENVS: dict[str, tuple[str, dict[str, Any]]] = {
    "bikesim/Bicycle-v0": ("bikesim/Bicycle-v0", {}),
    "bikesim/UnmannedBicycle-v1": ("bikesim/UnmannedBicycle-v1", {}),
    "Hopper-v5": ("Hopper-v5", {}),
    "InvertedPendulum-v5": ("InvertedPendulum-v5", {}),
    "bikesim/Bicycle-v0, fast mode (former default)": ("bikesim/Bicycle-v0", {"mode": "fast"}),
}
HOPPER = "Hopper-v5"
BIKESIM = ("bikesim/Bicycle-v0", "bikesim/UnmannedBicycle-v1")
#: The rollouts timed: (policy, episodes, steps) — random actions fall in about 90 steps.
ROLLOUTS = (("random", 12, 500), ("zero", 4, 500))


def accuracy(label: str, env: gym.Env) -> str:
    """The lean error of the env's setting against the reference, as text."""
    u: Any = env.unwrapped
    if not hasattr(u, "sim"):
        return "— (no reference)"
    mode, options = u.sim.mode, ModelOptions.for_timestep(u.sim.timestep)
    if "Unmanned" in label:
        period = max(u.sim.timestep, 0.001)
        ride = compare_ride(
            CRESCENDO,
            MechanismParameters(),
            RIDE_START,
            PlatformMotion(),
            3.0,
            mode,
            period=period,
            options=options,
        )
        return f"{ride.lean_error:.1e} rad (5.5 m/s kick, 3 s, vs the 18-coordinate reference)"
    fig4 = compare_trajectory(BENCHMARK, TRAJECTORY_CASES[0], mode, options)
    return f"{fig4.lean_error:.1e} rad (Fig. 4 run, 5 s, vs the nonlinear reference)"


def rollout_speed(env: gym.Env, nthread: int, rounds: int, nstep: int = 2000, nbatch: int = 8) -> Spread:
    """Simulated seconds per wall second of ``mujoco.rollout`` on ``nthread`` threads:
    ``nbatch`` copies of the env's reset state, zero controls, ``nstep`` steps each."""
    m, d = model_and_data(env)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state = np.zeros(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, d, state, spec)
    datas = [mujoco.MjData(m) for _ in range(nthread)]
    initial = np.tile(state, (nbatch, 1))
    control = np.zeros((nbatch, nstep, m.nu))
    rates = []
    with rollout.Rollout(nthread=nthread) as runner:
        for _ in range(rounds):
            start = time.perf_counter()
            runner.rollout(m, datas, initial, control)
            rates.append(nbatch * nstep * m.opt.timestep / (time.perf_counter() - start))
    return Spread.of(rates)


def vector_speed(env_id: str, kwargs: dict[str, Any], workers: int, rounds: int, steps: int = 300) -> Spread:
    """Total simulated seconds per wall second of an ``AsyncVectorEnv`` of ``workers`` envs."""
    vec = gym.vector.AsyncVectorEnv([lambda: gym.make(env_id, **kwargs) for _ in range(workers)])
    try:
        dt = float(vec.get_attr("dt")[0])
        vec.reset(seed=0)
        action = np.zeros(vec.action_space.shape or (), dtype=np.float32)
        rates = []
        for _ in range(rounds):
            start = time.perf_counter()
            for _ in range(steps):
                vec.step(action)
            rates.append(workers * steps * dt / (time.perf_counter() - start))
        return Spread.of(rates)
    finally:
        vec.close()


def rollout_seconds(env_id: str, policy: str, batch: bool, episodes: int, steps: int) -> tuple[float, int]:
    """(wall seconds, control steps run) of ``bikesim.rollout.run_rollouts`` at the env's
    defaults: the batched path, or (``batch=False``) the ``env.step`` loop."""
    start = time.perf_counter()
    result = run_rollouts(env_id, policy=policy, episodes=episodes, steps=steps, seed=0, batch=batch)
    return time.perf_counter() - start, int(result.arrays["lengths"].sum())


#: The commands timed (``--compare``): the regression report per parameter set and mode, and
#: the Fig. 4 run of ``simulate`` on both sources at their defaults.
FIG4_RUN = ("--params", "benchmark", "--speed", "4.6", "--lean-rate", "0.5", "--duration", "5", "--json")
COMMANDS: tuple[tuple[str, ...], ...] = (
    *(("compare", "--params", p, "--mode", m) for p in ("benchmark", "unmanned") for m in ("fast", "exact")),
    ("simulate", "--source", "reference", *FIG4_RUN),
    ("simulate", "--source", "mujoco", *FIG4_RUN),
)


def command_seconds() -> list[dict[str, Any]]:
    """Wall seconds of each of :data:`COMMANDS` (``bikesim ...``, a fresh process each, once: a
    run takes seconds to a minute), and whether it exited 0."""
    rows = []
    for args in COMMANDS:
        start = time.perf_counter()
        done = subprocess.run(
            [sys.executable, "-m", "bikesim", *args], capture_output=True, text=True, check=False
        )
        seconds = time.perf_counter() - start
        rows.append(
            {"command": "bikesim " + " ".join(args), "seconds": seconds, "passed": done.returncode == 0}
        )
        print(f"{rows[-1]['command']}: {seconds:.1f} s")
    return rows


def around_the_step(rounds: int, seconds: float) -> dict[str, Any]:
    """Resets, memory, batched rollouts against the ``env.step`` loop and the reference's
    evaluations, each round measuring every case in turn (interleaved)."""
    reset_envs = {eid: gym.make(eid) for eid in (*BIKESIM, HOPPER)}
    resets: dict[str, list[float]] = {eid: [] for eid in reset_envs}
    cases = [(eid, policy, episodes, steps) for eid in BIKESIM for policy, episodes, steps in ROLLOUTS]
    rollouts: dict[str, dict[str, list[float]]] = {
        f"{eid} {policy}": {"loop": [], "batched": []} for eid, policy, _, _ in cases
    }
    reference = reference_evaluations()
    derivatives: dict[str, list[float]] = {name: [] for name in reference}
    runs = fig4_runs()
    run_seconds: dict[str, list[float]] = {name: [] for name in runs}
    for r in range(rounds):
        for eid, env in reset_envs.items():
            resets[eid].append(reset_seconds(env))
        for eid, policy, episodes, steps in cases:
            for path in ("loop", "batched"):
                wall, done = rollout_seconds(eid, policy, path == "batched", episodes, steps)
                rollouts[f"{eid} {policy}"][path].append(done / wall)
        for name, evaluate in reference.items():
            derivatives[name].append(evaluations_per_second(evaluate, seconds))
        for name, simulate in runs.items():
            started = time.perf_counter()
            simulate()
            run_seconds[name].append(time.perf_counter() - started)
        print(f"around the step: round {r + 1}/{rounds}")
    for env in reset_envs.values():
        env.close()
    makers: dict[str, tuple[str, dict[str, Any]]] = {eid: (eid, {}) for eid in (*BIKESIM, HOPPER)}
    rendering = {"render_mode": "rgb_array"}
    makers["bikesim/Bicycle-v0, render_mode='rgb_array'"] = ("bikesim/Bicycle-v0", rendering)
    memory = {label: env_memory(eid, kw) for label, (eid, kw) in makers.items()}
    hopper = Spread.of(resets[HOPPER]).median
    return {
        "resets": [
            {
                "env": eid,
                **_spread("ms", [1e3 * t for t in times]),
                "vs_hopper": Spread.of(times).median / hopper,
            }
            for eid, times in resets.items()
        ],
        "memory": memory,
        "rollouts": [
            {
                "case": case,
                **_spread("loop", paths["loop"]),
                **_spread("batched", paths["batched"]),
                "ratio": Spread.of(
                    [b / a for a, b in zip(paths["loop"], paths["batched"], strict=True)]
                ).median,
            }
            for case, paths in rollouts.items()
        ],
        "reference": [{"function": name, **_spread("per_s", rates)} for name, rates in derivatives.items()],
        "fig4_run": [{"source": name, **_spread("seconds", times)} for name, times in run_seconds.items()],
    }


def env_memory(env_id: str, kwargs: dict[str, Any]) -> dict[str, float]:
    """Megabytes an env costs: the process's resident set grown per env (40 made and reset), and
    the compiled model's and data's own buffers (``nbuffer``; the arena is reserved, not touched)."""
    make: Any = functools.partial(gym.make, env_id, **kwargs)
    env = make()
    m, d = model_and_data(env)
    buffers = (m.nbuffer + d.nbuffer) / 1e6
    resident = resident_bytes_per_env(make, count=40) / 1e6
    env.close()
    return {"resident_mb": resident, "model_data_mb": buffers}


def _spread(name: str, values: list[float]) -> dict[str, float]:
    s = Spread.of(values)
    return {name: s.median, f"{name}_min": s.min, f"{name}_max": s.max}


def reference_evaluations() -> dict[str, Any]:
    """The reference's state derivative, of the Whipple model (11 coordinates) and of the unmanned
    bicycle (18), at an upright state at 5 m/s leaning 0.1 rad, compiled and as numpy formulas:
    callables to time."""
    whipple = ReferenceSimulator(BENCHMARK)
    x = whipple.initial(UprightState(speed=5.0, lean=0.1))
    q = whipple.configuration(x)
    unmanned = UnmannedReferenceSimulator(CRESCENDO, MechanismParameters())
    qu, _ = unmanned.state(unmanned.initial(UprightState(speed=5.0, lean=0.1), Pose(0.0, 0.0, 0.0)))
    xu = unmanned.initial(UprightState(speed=5.0, lean=0.1), Pose(0.0, 0.0, 0.0))
    return {
        "WhippleModel.state_derivative": lambda: whipple.model.state_derivative(q, x[7:]),
        "UnmannedBicycleModel.state_derivative": lambda: unmanned.model.state_derivative(qu, xu[10:]),
        # The numpy formulas the compiled path follows (what runs without a C compiler).
        "WhippleModel.state_derivative_numpy": lambda: whipple.model.state_derivative_numpy(q, x[7:]),
        "UnmannedBicycleModel.state_derivative_numpy": lambda: unmanned.model.state_derivative_numpy(
            qu, xu[10:]
        ),
    }


def fig4_runs() -> dict[str, Any]:
    """The Fig. 4 run (5 s from 4.6 m/s and a lean rate of 0.5 rad/s, sampled every 10 ms) in
    this process on both sources at their defaults — the reference (DOP853 at 1e-12) and
    MuJoCo's exact mode at the envs' 5 ms: callables to time."""
    from bikesim.envs.defaults import BICYCLE
    from bikesim.sim.simulation import Simulation

    start = UprightState(speed=4.6, lean_rate=0.5)

    def reference() -> None:
        ReferenceSimulator(BENCHMARK).run(start, 5.0)

    def exact() -> None:
        sim = Simulation(
            BENCHMARK, mode="exact", options=ModelOptions.for_timestep(BICYCLE.timestep("exact"))
        )
        sim.set_upright(start)
        sim.run(None, 5.0, 0.01)

    return {"reference": reference, "MuJoCo exact": exact}


def run(rounds: int, seconds: float, compare: bool = True) -> dict[str, Any]:
    started = time.perf_counter()
    idle_before = idle_cores()
    envs = {label: gym.make(env_id, **kwargs) for label, (env_id, kwargs) in ENVS.items()}
    speeds: dict[str, EnvSpeed] = measure_envs(envs, rounds, seconds, progress=print)
    hopper = speeds[HOPPER].sim_seconds_per_wall_second.median
    rows = []
    for label, env in envs.items():
        s = speeds[label]
        rows.append(
            {
                "env": label,
                **s.as_dict(),
                "vs_hopper": s.sim_seconds_per_wall_second.median / hopper,
                "timestep_ms": model_and_data(env)[0].opt.timestep * 1e3,
                "accuracy": accuracy(label, env),
            }
        )
    idle_after = idle_cores()
    parallel: dict[str, Any] = {"idle_cores": idle_after, "rows": []}
    if idle_after >= 1.9:
        for label in BIKESIM:
            one, two = (rollout_speed(envs[label], n, rounds) for n in (1, 2))
            parallel["rows"].append(
                {"env": label, "kind": "mujoco.rollout, 2 threads vs 1", "one": one.median, "two": two.median}
            )
            env_id, kwargs = ENVS[label]
            one, two = (vector_speed(env_id, kwargs, n, rounds) for n in (1, 2))
            parallel["rows"].append(
                {"env": label, "kind": "AsyncVectorEnv, 2 workers vs 1", "one": one.median, "two": two.median}
            )
    for env in envs.values():
        env.close()
    around = around_the_step(rounds, seconds)
    around["commands"] = command_seconds() if compare else []
    return {
        "machine": f"{platform.machine()} ({platform.processor() or 'unknown CPU'})",
        "cpus": os.cpu_count(),
        "idle_cores_before": idle_before,
        "versions": {
            "bikesim": bikesim.__version__,
            "mujoco": mujoco.__version__,
            "gymnasium": gym.__version__,
            "numpy": np.__version__,
            "python": platform.python_version(),
        },
        "date": datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "rounds": rounds,
        "seconds_per_measurement": seconds,
        "rows": rows,
        "parallel": parallel,
        **around,
        "run_time_s": time.perf_counter() - started,
    }


def markdown(r: dict[str, Any]) -> str:
    v = r["versions"]
    lines = [
        "# Benchmarks",
        "",
        "<!-- generated by scripts/bench/bench.py; do not edit -->",
        "",
        "What a user of the environments gets: **simulated seconds per wall second** at each env's "
        "defaults (`gymnasium.make(id)`), zero action, reset on termination or truncation, in one "
        f"run of `python scripts/bench/bench.py` (raw numbers in "
        f"[`results/bench.json`](results/bench.json)).  "
        f"Median of {r['rounds']} interleaved rounds (min–max); machines here are noisy, so compare "
        "the ratios, which come from the same run.",
        "",
        f"* machine: `{r['machine']}`, {r['cpus']} cores; idle cores before the run "
        f"{r['idle_cores_before']:.1f}, after it {r['parallel']['idle_cores']:.1f}",
        f"* bikesim {v['bikesim']}, mujoco {v['mujoco']}, gymnasium {v['gymnasium']}, numpy {v['numpy']}, "
        f"Python {v['python']}; {r['date']}; run time {r['run_time_s']:.0f} s",
        "",
        "| env (defaults) | sim s / wall s | × Hopper-v5 | accuracy at this setting |",
        "|---|---:|---:|---|",
    ]
    for row in r["rows"]:
        lines.append(
            f"| {row['env']} | **{row['sim_s_per_wall_s']:.0f}** ({row['sim_s_per_wall_s_min']:.0f}–"
            f"{row['sim_s_per_wall_s_max']:.0f}) | {row['vs_hopper']:.2f} | {row['accuracy']} |"
        )
    lines += [
        "",
        "## Per step",
        "",
        "Env overhead = env step time (resets excluded) / (frame skip × raw `mj_step` time of the same "
        "model from the same state), measured in alternating blocks of 20 env steps and the same "
        "physics stepped raw in one call (`bikesim.validation.speed.paired_overhead`: the machine's "
        "speed drifts within seconds); the median of the rounds (min–max); 1 would be no cost beyond "
        "the physics.  CPU time is this process's.",
        "",
        "| env | timestep [ms] | frame skip | control period [ms] | env steps/s | physics steps/s | "
        "CPU s / sim s | env overhead |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for row in r["rows"]:
        lines.append(
            f"| {row['env']} | {row['timestep_ms']:g} | {row['frame_skip']} | {row['control_period_ms']:g} | "
            f"{row['env_steps_per_s']:,.0f} | {row['physics_steps_per_s']:,.0f} | "
            f"{row['cpu_s_per_sim_s']:.4f} | {row['env_overhead']:.2f} "
            f"({row['env_overhead_min']:.2f}–{row['env_overhead_max']:.2f}) |"
        )
    lines += ["", "## Parallel", ""]
    par = r["parallel"]
    if not par["rows"]:
        lines.append(
            f"Not measured: {par['idle_cores']:.1f} idle cores after the single-core rounds (two are needed "
            "for a meaningful 2-thread or 2-worker figure)."
        )
    else:
        lines += [
            f"Measured with {par['idle_cores']:.1f} idle cores; simulated seconds per wall second in total.",
            "",
            "| env | kind | one | two | speed-up |",
            "|---|---|---:|---:|---:|",
        ]
        for row in par["rows"]:
            lines.append(
                f"| {row['env']} | {row['kind']} | {row['one']:.0f} | {row['two']:.0f} | "
                f"{row['two'] / row['one']:.2f}× |"
            )
    lines += around_markdown(r)
    lines += [
        "",
        "The defaults and the measurement that chose them: "
        "[`results/env_defaults.md`](results/env_defaults.md); error versus timestep of both contact "
        "modes: [`rolling_contact.md`](rolling_contact.md).",
    ]
    return "\n".join(lines) + "\n"


def around_markdown(r: dict[str, Any]) -> list[str]:
    """The sections of :func:`around_the_step`."""
    lines = [
        "",
        "## Resets",
        "",
        f"`env.reset()` after a seeded first reset, median of {r['rounds']} interleaved rounds of 200 "
        "(min–max).",
        "",
        "| env | ms per reset | × Hopper-v5 |",
        "|---|---:|---:|",
    ]
    for row in r["resets"]:
        lines.append(
            f"| {row['env']} | {row['ms']:.3f} ({row['ms_min']:.3f}–{row['ms_max']:.3f}) | "
            f"{row['vs_hopper']:.2f} |"
        )
    lines += [
        "",
        "## Memory",
        "",
        "Per env: the resident set the process grows by per env (40 made and reset; the allocator "
        "makes it noisy) and the compiled model's and data's own buffers (`nbuffer`; MuJoCo's arena "
        "is reserved address space, not touched).  Textures are built only for a render mode.",
        "",
        "| env | resident MB / env | model + data buffers MB |",
        "|---|---:|---:|",
    ]
    for label, mem in r["memory"].items():
        lines.append(f"| {label} | {mem['resident_mb']:.2f} | {mem['model_data_mb']:.3f} |")
    lines += [
        "",
        "## Rollouts",
        "",
        "`bikesim.rollout.run_rollouts` at the env's defaults: control steps per wall second of the "
        "batched path against the `env.step` loop (`batch=False`), both recording every array; "
        "random actions fall in about 90 steps, zero actions ride out the 500.  Ratio: the median of "
        "the rounds' ratios.",
        "",
        "| env, policy | loop steps/s | batched steps/s | batched / loop |",
        "|---|---:|---:|---:|",
    ]
    for row in r["rollouts"]:
        lines.append(
            f"| {row['case']} | {row['loop']:,.0f} ({row['loop_min']:,.0f}–{row['loop_max']:,.0f}) | "
            f"{row['batched']:,.0f} ({row['batched_min']:,.0f}–{row['batched_max']:,.0f}) | "
            f"{row['ratio']:.2f} |"
        )
    raw = {
        row["env"]: row["two"] for row in r["parallel"]["rows"] if row["kind"].startswith("mujoco.rollout")
    }
    periods = {row["env"]: row["control_period_ms"] for row in r["rows"]}
    beside = [
        f"{row['case']} {row['batched'] / (1e3 * raw[env] / periods[env]):.2f}×"
        for row in r["rollouts"]
        for env in [row["case"].rsplit(" ", 1)[0]]
        if env in raw and env in periods
    ]
    if beside:
        lines += [
            "",
            "Against raw `mujoco.rollout` of the same model on two threads (the Parallel table: env "
            "steps per second, no outcome, no resets): " + ", ".join(beside) + ".",
        ]
    lines += [
        "",
        "## The reference",
        "",
        "Evaluations per second of the reference's state derivative at an upright state (5 m/s, "
        "0.1 rad of lean): compiled (`bikesim/reference/native/whipple.c`, the default) and the "
        "numpy formulas it follows (`state_derivative_numpy`, what runs without a C compiler).",
        "",
        "| function | evaluations / s |",
        "|---|---:|",
    ]
    for row in r["reference"]:
        lines.append(
            f"| `{row['function']}` | {row['per_s']:,.0f} ({row['per_s_min']:,.0f}–{row['per_s_max']:,.0f}) |"
        )
    if r.get("fig4_run"):
        lines += [
            "",
            "The Fig. 4 run (5 s, sampled every 10 ms) in the process, without start-up: the "
            "reference (DOP853, tolerances 1e-12) against MuJoCo's exact mode at 5 ms.",
            "",
            "| source | seconds |",
            "|---|---:|",
        ]
        for row in r["fig4_run"]:
            spread = f"{row['seconds_min']:.3f}–{row['seconds_max']:.3f}"
            lines.append(f"| {row['source']} | {row['seconds']:.3f} ({spread}) |")
    if r["commands"]:
        lines += [
            "",
            "## Commands",
            "",
            "One run each in a fresh process (wall seconds, start-up included): the regression "
            "report per parameter set and mode, and the Fig. 4 run (5 s) on both sources at "
            "their defaults (MuJoCo: the exact mode at 5 ms).",
            "",
            "| command | seconds | exit 0 |",
            "|---|---:|---|",
        ]
        for row in r["commands"]:
            passed = "yes" if row["passed"] else "NO"
            lines.append(f"| `{row['command']}` | {row['seconds']:.1f} | {passed} |")
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--seconds", type=float, default=0.3, help="wall time of one measurement [s]")
    parser.add_argument("--no-compare", action="store_true", help="skip timing the bikesim commands")
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "benchmarks.md")
    parser.add_argument("--json", type=Path, default=ROOT / "docs" / "results" / "bench.json")
    args = parser.parse_args(argv)
    result = run(args.rounds, args.seconds, compare=not args.no_compare)
    args.json.write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
    text = markdown(result)
    args.out.write_text(text, encoding="utf-8")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
