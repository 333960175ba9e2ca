"""Batched stepping speed: MJX (on whatever device JAX sees) beside MuJoCo C ``mujoco.rollout``.

For each contact mode at the env defaults (``Bicycle-v0``: exact 5 ms × 4, fast 0.25 ms × 80
per 20 ms control step), each dtype and each batch size from 1 to 65,536, the environment
steps per wall second of ``jax.jit(jax.vmap(BatchedBicycleEnv.step))`` (zero actions from
seeded resets; the median of consecutive rounds after compiling), with the physics steps
and simulated seconds per wall second it means, and beside them ``mujoco.rollout`` of the
same model on every core (the exact mode with its native callback), the same physics.
A batch is skipped once the previous one took longer than ``--max-call`` seconds per call
(it is then recorded as skipped, with the reason).  Each MJX measurement runs in a
subprocess of its own, since JAX's 64-bit mode is chosen per process; one that gives no
result within ``--timeout`` seconds, or fails (out of memory), is recorded as such.

The workers run with ``XLA_FLAGS=--xla_cpu_enable_concurrency_optimized_scheduler=false``
(:mod:`bikesim.mjx.cpu`; ``--keep-xla-scheduler`` leaves XLA's default): without it a step
of 1024 envs or more can hang on the CPU, a race in XLA's runtime
(``docs/results/mjx_cpu_stall.md``).  The flag concerns the CPU backend only.

    python scripts/bench/bench_batched.py                 # → docs/results/bench_batched.{json,md}
    python scripts/bench/bench_batched.py --sizes 1 1024 65536 --max-call 60   # an accelerator
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # scripts/: common.py
from common import splice  # noqa: E402

from bikesim.mjx.cpu import SCHEDULER_FLAG, disable_concurrency_optimized_scheduler  # noqa: E402
from bikesim.validation.speed import idle_cores  # noqa: E402

SIZES = (1, 64, 1024, 4096, 16384, 65536)
MODES = ("exact", "fast")


def measure_mjx(dtype: str, mode: str, n: int, rounds: int) -> dict[str, Any]:
    """In this process (its JAX mode set for ``dtype``): env steps/s of one batch size."""
    import jax
    import jax.numpy as jnp

    from bikesim.mjx.env import BatchedBicycleEnv

    env = BatchedBicycleEnv(mode=mode, task="balance", target_speed=5.0, solver_tolerance=1e-6)
    reset, step = jax.jit(jax.vmap(env.reset)), jax.jit(jax.vmap(env.step))
    start = time.perf_counter()
    state = jax.block_until_ready(reset(jax.random.split(jax.random.PRNGKey(0), n)))
    action = jnp.zeros((n, env.action_size), env.dtype)
    state = jax.block_until_ready(step(state, action))
    compile_s = time.perf_counter() - start
    rates = []
    for _ in range(rounds):
        start = time.perf_counter()
        state = jax.block_until_ready(step(state, action))
        rates.append(n / (time.perf_counter() - start))
    rate = statistics.median(rates)
    return {
        "engine": "mjx",
        "dtype": dtype,
        "mode": mode,
        "batch": n,
        "compile_s": compile_s,
        "env_steps_per_s": rate,
        "physics_steps_per_s": rate * env.frame_skip,
        "sim_s_per_s": rate * env.dt,
        "rounds": rounds,
        "device": jax.devices()[0].device_kind,
    }


def run_mjx(
    dtype: str, sizes: list[int], rounds: int, max_call: float, timeout: float, keep_scheduler: bool
) -> list[dict[str, Any]]:
    """Each (mode, batch size) in a subprocess of its own (JAX's 64-bit mode is chosen per
    process; a run that stalls is killed after ``timeout`` s and recorded)."""
    rows: list[dict[str, Any]] = []
    env = {**os.environ, "JAX_ENABLE_X64": "1" if dtype == "float64" else "0"}
    if not keep_scheduler:
        disable_concurrency_optimized_scheduler(env)
    for mode in MODES:
        reason = None
        for n in sizes:
            row: dict[str, Any] = {"engine": "mjx", "dtype": dtype, "mode": mode, "batch": n}
            if reason:
                rows.append({**row, "skipped": reason})
                continue
            command = [sys.executable, __file__, "--worker", dtype, mode, str(n), "--rounds", str(rounds)]
            try:
                out = subprocess.run(
                    command, env=env, check=True, capture_output=True, text=True, cwd=ROOT, timeout=timeout
                )
            except subprocess.TimeoutExpired:
                rows.append({**row, "skipped": f"no result within {timeout:g} s (stalled or too slow)"})
                reason = "a smaller batch did not finish"
                continue
            except subprocess.CalledProcessError as error:
                last = (error.stderr or "").strip().splitlines()[-1:] or [f"exit status {error.returncode}"]
                rows.append({**row, "skipped": f"failed: {last[0][:120]}"})
                reason = "a smaller batch failed"
                continue
            rows.append(json.loads(out.stdout.strip().splitlines()[-1]))
            print(json.dumps(rows[-1]), file=sys.stderr, flush=True)
            if n / rows[-1]["env_steps_per_s"] > max_call:
                reason = f"the previous batch took over {max_call:g} s per call"
    return rows


def measure_c(sizes: list[int], rounds: int, max_call: float) -> list[dict[str, Any]]:
    """``mujoco.rollout`` on every core: one control step (frame_skip physics steps) per env."""
    import mujoco
    import numpy as np
    from mujoco import rollout

    from bikesim.envs.bicycle import BicycleEnv

    nthread = os.cpu_count() or 1
    rows = []
    for mode in MODES:
        env = BicycleEnv(mode=mode, task="balance", target_speed=5.0)
        env.reset(seed=0)
        m, d = env.sim.model, env.sim.data
        spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        state = np.zeros(mujoco.mj_stateSize(m, spec))
        mujoco.mj_getState(m, d, state, spec)
        datas = [mujoco.MjData(m) for _ in range(nthread)]
        too_slow = False
        with rollout.Rollout(nthread=nthread) as runner:
            for n in sizes:
                row: dict[str, Any] = {
                    "engine": "mujoco.rollout",
                    "dtype": "float64",
                    "mode": mode,
                    "batch": n,
                }
                if too_slow:
                    rows.append({**row, "skipped": f"the previous batch took over {max_call:g} s per call"})
                    continue
                initial = np.tile(state, (n, 1))
                control = np.zeros((n, env.frame_skip, m.nu))
                rates = []
                for _ in range(rounds):
                    start = time.perf_counter()
                    runner.rollout(m, datas, initial, control)
                    rates.append(n / (time.perf_counter() - start))
                rate = statistics.median(rates)
                too_slow = n / rate > max_call
                rows.append(
                    {
                        **row,
                        "env_steps_per_s": rate,
                        "physics_steps_per_s": rate * env.frame_skip,
                        "sim_s_per_s": rate * env.dt,
                        "rounds": rounds,
                        "threads": nthread,
                    }
                )
                print(json.dumps(rows[-1]), file=sys.stderr, flush=True)
    return rows


def table(rows: list[dict[str, Any]]) -> list[str]:
    lines = [
        "| engine | dtype | mode | batch | env steps/s | physics steps/s | simulated s / wall s "
        "| compile [s] |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        if "skipped" in r:
            head = f"| {r['engine']} | {r['dtype']} | {r['mode']} | {r['batch']}"
            lines.append(f"{head} | skipped: {r['skipped']} | | | |")
            continue
        compile_s = f"{r['compile_s']:.0f}" if "compile_s" in r else "—"
        lines.append(
            f"| {r['engine']} | {r['dtype']} | {r['mode']} | {r['batch']} | {r['env_steps_per_s']:,.0f} "
            f"| {r['physics_steps_per_s']:,.0f} | {r['sim_s_per_s']:,.1f} | {compile_s} |"
        )
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=list(SIZES))
    parser.add_argument("--dtypes", nargs="+", default=["float32", "float64"], choices=["float32", "float64"])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--max-call", type=float, default=20.0, help="skip larger batches past this [s]")
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "results" / "bench_batched")
    parser.add_argument("--timeout", type=float, default=900.0, help="per MJX measurement [s]")
    parser.add_argument(
        "--keep-xla-scheduler",
        action="store_true",
        help=f"run MJX without {SCHEDULER_FLAG} (large batches stalled on the CPU without it)",
    )
    parser.add_argument("--worker", nargs=3, metavar=("DTYPE", "MODE", "BATCH"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:  # a subprocess: one measurement, its row as JSON on stdout
        dtype, mode, n = args.worker
        print(json.dumps(measure_mjx(dtype, mode, int(n), args.rounds)))
        return
    idle = idle_cores()
    rows: list[dict[str, Any]] = []
    for dtype in args.dtypes:
        rows += run_mjx(dtype, args.sizes, args.rounds, args.max_call, args.timeout, args.keep_xla_scheduler)
    rows += measure_c(args.sizes, args.rounds, args.max_call)
    import jax

    meta = {
        "jax_device": str(jax.devices()[0].device_kind),
        "cpu_count": os.cpu_count(),
        "idle_cores_before": round(idle, 1),
        "jax": jax.__version__,
        "solver_tolerance_mjx": 1e-6,
        "xla_flags": "" if args.keep_xla_scheduler else SCHEDULER_FLAG,
        "rounds": args.rounds,
    }
    args.out.with_suffix(".json").write_text(json.dumps({"meta": meta, "rows": rows}, indent=2) + "\n")
    lines = [
        "# Batched stepping: MJX beside MuJoCo C",
        "",
        f"`python scripts/bench/bench_batched.py` — JAX device: {meta['jax_device']}; "
        f"{meta['cpu_count']} cores, "
        f"{meta['idle_cores_before']} idle before the run (/proc/stat over 1 s); jax {meta['jax']}.",
        "`Bicycle-v0` defaults per mode (exact 5 ms × 4, fast 0.25 ms × 80 per 20 ms env step); MJX with",
        f"the Newton tolerance 1e-6 (its float32 accuracy: `docs/results/mjx_float32.md`); medians of "
        f"{args.rounds} rounds after compiling"
        + ("; XLA's default flags." if args.keep_xla_scheduler else f"; `XLA_FLAGS={SCHEDULER_FLAG}`."),
        "",
        *table(rows),
    ]
    args.out.with_suffix(".md").write_text("\n".join(lines) + "\n")
    splice(ROOT / "docs" / "mjx.md", "mjx-bench", "\n".join(lines), Path(__file__))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
