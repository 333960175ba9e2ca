"""Which XLA flags let a large batched step finish on JAX's CPU backend.

Each case runs, in a process of its own with a timeout, a jitted, vmapped ``Bicycle-v0``
step (balance at 5 m/s, zero actions from seeded resets) of ``--batch`` envs for
``--steps`` consecutive steps, under one of: XLA's defaults; single-threaded Eigen
(``--xla_cpu_multi_thread_eigen=false``); synchronous dispatch
(``JAX_CPU_ENABLE_ASYNC_DISPATCH=false``); and the concurrency-optimized scheduler off
(:data:`bikesim.mjx.cpu.SCHEDULER_FLAG`).  A case that gives no result within
``--timeout`` seconds stalled: with XLA's default scheduler every thread of such a process
sleeps (``docs/mjx.md``).

    python scripts/bench/mjx_cpu_stall.py     # → docs/results/mjx_cpu_stall.{json,md}
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # scripts/: common.py
from common import splice  # noqa: E402

from bikesim.mjx.cpu import SCHEDULER_FLAG  # noqa: E402

#: (name, environment variables added to the worker's).
SETTINGS: tuple[tuple[str, dict[str, str]], ...] = (
    ("XLA defaults", {}),
    ("single-threaded Eigen", {"XLA_FLAGS": "--xla_cpu_multi_thread_eigen=false"}),
    ("synchronous dispatch", {"JAX_CPU_ENABLE_ASYNC_DISPATCH": "false"}),
    ("concurrency-optimized scheduler off", {"XLA_FLAGS": SCHEDULER_FLAG}),
)


def worker(mode: str, batch: int, steps: int) -> None:
    """In this process: ``steps`` steps of ``batch`` envs; each step's wall time on stdout."""
    import jax
    import jax.numpy as jnp

    from bikesim.mjx.env import BatchedBicycleEnv

    env = BatchedBicycleEnv(mode=mode, task="balance", target_speed=5.0, solver_tolerance=1e-6)
    state = jax.jit(jax.vmap(env.reset))(jax.random.split(jax.random.PRNGKey(0), batch))
    step = jax.jit(jax.vmap(env.step))
    action = jnp.zeros((batch, env.action_size), env.dtype)
    for k in range(steps):
        start = time.perf_counter()
        state = jax.block_until_ready(step(state, action))
        print(json.dumps({"step": k, "wall_s": time.perf_counter() - start}), flush=True)


def run_case(
    setting: str, extra: dict[str, str], dtype: str, mode: str, batch: int, steps: int, timeout: float
) -> dict[str, Any]:
    """One case in a fresh process: how many steps it finished, and whether it timed out."""
    env = {k: v for k, v in os.environ.items() if k not in ("XLA_FLAGS", "JAX_CPU_ENABLE_ASYNC_DISPATCH")}
    env.update(extra, JAX_ENABLE_X64="1" if dtype == "float64" else "0")
    command = [sys.executable, __file__, "--worker", mode, str(batch), str(steps)]
    start = time.monotonic()
    try:
        out = subprocess.run(command, env=env, capture_output=True, text=True, cwd=ROOT, timeout=timeout)
        stdout, returncode, timed_out = out.stdout, out.returncode, False
    except subprocess.TimeoutExpired as expired:
        raw = expired.stdout or b""
        stdout, returncode, timed_out = raw.decode() if isinstance(raw, bytes) else raw, None, True
    done = [json.loads(line) for line in stdout.splitlines() if line.startswith("{")]
    return {
        "setting": setting,
        "env": extra,
        "dtype": dtype,
        "mode": mode,
        "batch": batch,
        "steps": steps,
        "steps_done": len(done),
        "finished": returncode == 0,
        "timed_out": timed_out,
        "returncode": returncode,
        "wall_s": time.monotonic() - start,
        "median_step_s": sorted(d["wall_s"] for d in done)[len(done) // 2] if done else None,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batch", type=int, default=1024)
    parser.add_argument("--steps", type=int, default=10)
    parser.add_argument("--timeout", type=float, default=300.0, help="per case [s]")
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "results" / "mjx_cpu_stall")
    parser.add_argument("--worker", nargs=3, metavar=("MODE", "BATCH", "STEPS"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        worker(args.worker[0], int(args.worker[1]), int(args.worker[2]))
        return
    rows = []
    for setting, extra in SETTINGS:
        for dtype in ("float32", "float64"):
            rows.append(run_case(setting, extra, dtype, "exact", args.batch, args.steps, args.timeout))
            print(json.dumps(rows[-1]), flush=True)
    import jax

    result = {"jax": jax.__version__, "cores": os.cpu_count(), "rows": rows}
    args.out.with_suffix(".json").write_text(json.dumps(result, indent=2) + "\n")
    lines = [
        "# A batched step on JAX's CPU backend: which XLA settings finish",
        "",
        f"`python scripts/bench/mjx_cpu_stall.py` (jax {jax.__version__}, {os.cpu_count()} cores): "
        f"{args.steps} consecutive jitted, vmapped `Bicycle-v0` steps of {args.batch} envs "
        f"(exact mode), each case in its own process, {args.timeout:g} s allowed.",
        "",
        "| setting | dtype | steps done | finished | median step [s] |",
        "|---|---|---|---|---|",
    ]
    for r in rows:
        median = f"{r['median_step_s']:.2f}" if r["median_step_s"] is not None else "—"
        if r["finished"]:
            verdict = "yes"
        elif r["timed_out"]:
            verdict = f"no: no result in {r['wall_s']:.0f} s (stalled)"
        else:
            verdict = f"no: exit status {r['returncode']}"
        done = f"{r['steps_done']} / {r['steps']}"
        lines.append(f"| {r['setting']} | {r['dtype']} | {done} | {verdict} | {median} |")
    args.out.with_suffix(".md").write_text("\n".join(lines) + "\n")
    splice(ROOT / "docs" / "mjx.md", "mjx-cpu-stall", "\n".join(lines), Path(__file__))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
