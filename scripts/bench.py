"""Speed of bikesim's environments at their defaults, next to gymnasium's Hopper-v5 and
InvertedPendulum-v5, in one run — simulated seconds per wall second first.

    python scripts/bench.py [--rounds 7] [--seconds 0.3]

Every environment is made with ``gymnasium.make(id)`` (its defaults; the plain bicycle's
former fast-mode default is added for comparison) and stepped with zero action, reset on
termination or truncation, as a training loop does.  Each round measures every environment
once in turn (interleaved); the tables give the median of the rounds with min–max.  Per
environment: simulated seconds per wall second, env steps/s, raw ``mj_step`` steps/s of the
same model and state, CPU seconds per simulated second, the env overhead (env step time,
resets excluded, over frame skip × raw ``mj_step`` time), and — beside the speed — the
accuracy at that setting: the lean error against the analytic reference (bikesim), none
for gymnasium's (no reference).  Parallel rows (``mujoco.rollout`` on several threads, a
gymnasium ``AsyncVectorEnv``) are measured only when at least two cores are idle; the idle
cores are printed either way.  Writes ``docs/benchmarks.md`` and ``docs/results/bench.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
from mujoco import rollout

import bikesim
from bikesim.mechanism import MechanismParameters
from bikesim.model import ModelOptions
from bikesim.parameters import BENCHMARK, CRESCENDO
from bikesim.validation.regression import TRAJECTORY_CASES, compare_trajectory
from bikesim.validation.speed import EnvSpeed, Spread, idle_cores, measure_envs, model_and_data
from bikesim.validation.unmanned import RIDE_START, PlatformMotion, compare_ride

ROOT = Path(__file__).resolve().parent.parent
#: label → (env id, gymnasium.make keyword arguments).
ENVS: dict[str, tuple[str, dict[str, Any]]] = {
    "bikesim/Bicycle-v0": ("bikesim/Bicycle-v0", {}),
    "bikesim/UnmannedBicycle-v0": ("bikesim/UnmannedBicycle-v0", {}),
    "Hopper-v5": ("Hopper-v5", {}),
    "InvertedPendulum-v5": ("InvertedPendulum-v5", {}),
    "bikesim/Bicycle-v0, fast mode (former default)": ("bikesim/Bicycle-v0", {"mode": "fast"}),
}
HOPPER = "Hopper-v5"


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


def run(rounds: int, seconds: float) -> dict[str, Any]:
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
        for label in ("bikesim/Bicycle-v0", "bikesim/UnmannedBicycle-v0"):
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
        "run_time_s": time.perf_counter() - started,
    }


def markdown(r: dict[str, Any]) -> str:
    v = r["versions"]
    lines = [
        "# Benchmarks",
        "",
        "<!-- generated by scripts/bench.py; do not edit -->",
        "",
        "What a user of the environments gets: **simulated seconds per wall second** at each env's "
        "defaults (`gymnasium.make(id)`), zero action, reset on termination or truncation, in one "
        f"run of `python scripts/bench.py` (raw numbers in [`results/bench.json`](results/bench.json)).  "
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
        "model from the same state); 1 would be no cost beyond the physics.  CPU time is this process's.",
        "",
        "| env | timestep [ms] | frame skip | control period [ms] | env steps/s | physics steps/s | "
        "CPU s / sim s | env overhead |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for row in r["rows"]:
        lines.append(
            f"| {row['env']} | {row['timestep_ms']:g} | {row['frame_skip']} | {row['control_period_ms']:g} | "
            f"{row['env_steps_per_s']:,.0f} | {row['physics_steps_per_s']:,.0f} | "
            f"{row['cpu_s_per_sim_s']:.4f} | {row['env_overhead']:.2f} |"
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
    lines += [
        "",
        "The defaults and the measurement that chose them: "
        "[`results/env_defaults.md`](results/env_defaults.md); error versus timestep of both contact "
        "modes: [`rolling_contact.md`](rolling_contact.md).",
    ]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--seconds", type=float, default=0.3, help="wall time of one measurement [s]")
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "benchmarks.md")
    parser.add_argument("--json", type=Path, default=ROOT / "docs" / "results" / "bench.json")
    args = parser.parse_args(argv)
    result = run(args.rounds, args.seconds)
    args.json.write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
    text = markdown(result)
    args.out.write_text(text, encoding="utf-8")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
