"""How far the float32 MJX bicycle drifts from the C one over a 10 s episode, and at what speed.

For each contact mode and each Newton-solver setting, 8 seeded ``Bicycle-v0`` episodes of
500 control steps (10 s) run in the gymnasium env (MuJoCo C, float64) and, from the same
reset states with the same actions, in :class:`bikesim.mjx.env.BatchedBicycleEnv` in
float32 (this process runs JAX without 64-bit mode).  Two action sequences: zero torque
(the benchmark bicycle is self-stable at 5 m/s) and seeded random torques of ±10 % of the
action box.  Reported: the largest |Δ lean| and |Δ steer| while both episodes run, the
episodes whose termination step differs, and the float32 control steps per second of the 8
(jit + vmap, after compiling).

    python scripts/bench/mjx_float32_drift.py     # → docs/results/mjx_float32.{json,md}
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

os.environ.setdefault("JAX_ENABLE_X64", "0")

import jax
import jax.numpy as jnp
import numpy as np

from bikesim.envs.bicycle import BicycleEnv
from bikesim.mjx.env import BatchedBicycleEnv

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # scripts/: common.py
from common import splice  # noqa: E402

SEEDS, STEPS = 8, 500
#: (mode, solver tolerance): the models' own 1e-10, and 1e-6 (reachable in float32).
SETTINGS = (("exact", None), ("exact", 1e-6), ("fast", None), ("fast", 1e-6))


def measure(mode: str, tolerance: float | None) -> list[dict[str, Any]]:
    """Both action sequences for one setting (one compile)."""
    kwargs: dict[str, Any] = {"mode": mode, "task": "balance", "target_speed": 5.0}
    batched = BatchedBicycleEnv(solver_tolerance=tolerance, **kwargs)

    def episode(s: Any, a: Any) -> Any:
        def body(carry: Any, action: Any) -> Any:
            nxt = batched.step(carry, action)
            return nxt, (nxt.obs, nxt.done)

        return jax.lax.scan(body, s, a)[1]

    run = jax.jit(jax.vmap(episode))
    return [compare(batched, kwargs, run, amplitude) for amplitude in (0.0, 0.1)]


def compare(batched: BatchedBicycleEnv, kwargs: dict[str, Any], run: Any, amplitude: float) -> dict[str, Any]:
    actions = (
        np.random.default_rng(11).uniform(-amplitude, amplitude, (SEEDS, STEPS, 2)) * batched.action_high
    )
    lean = np.full((SEEDS, STEPS), np.nan)
    steer = np.full((SEEDS, STEPS), np.nan)
    starts, end64 = [], np.full(SEEDS, STEPS)
    for seed in range(SEEDS):
        env = BicycleEnv(**kwargs)
        env.reset(seed=seed)
        starts.append(batched.from_gymnasium(env))
        for k in range(STEPS):
            obs, _, terminated, _, _ = env.step(actions[seed, k])
            lean[seed, k], steer[seed, k] = obs[0], obs[1]
            if terminated:
                end64[seed] = k
                break
    state = jax.tree_util.tree_map(lambda *x: jnp.stack(x), *starts)
    inputs = (state, jnp.asarray(actions, jnp.float32))
    compiled = run.lower(*inputs).compile()  # once per setting: jit's cache keeps it
    start = time.perf_counter()
    obs32, done32 = jax.block_until_ready(compiled(*inputs))
    wall = time.perf_counter() - start
    obs32, done32 = np.asarray(obs32, float), np.asarray(done32) > 0.5
    # The step at which each episode ends (STEPS: it ran the 10 s); compared up to the earlier.
    end32 = np.where(done32.any(axis=1), done32.argmax(axis=1), STEPS)
    both = np.arange(STEPS)[None, :] <= np.minimum(end32, end64)[:, None]
    both &= ~np.isnan(lean)
    return {
        "mode": batched.physics.mode,
        "solver_tolerance": float(batched.physics.mj_model.opt.tolerance),
        "action_amplitude": amplitude,
        "max_abs_lean_error": float(np.max(np.abs(obs32[..., 0] - lean)[both])),
        "max_abs_steer_error": float(np.max(np.abs(obs32[..., 1] - steer)[both])),
        "termination_differs": int(np.sum(end32 != end64)),
        "terminated_c": int(np.sum(end64 < STEPS)),
        "control_steps_per_s": SEEDS * STEPS / wall,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "results" / "mjx_float32")
    args = parser.parse_args()
    assert not jax.config.read("jax_enable_x64"), "run without JAX_ENABLE_X64: this measures float32"
    rows = []
    for mode, tol in SETTINGS:
        rows += measure(mode, tol)
        print(json.dumps(rows[-2:]), flush=True)
    meta = {"device": jax.devices()[0].device_kind, "jax": jax.__version__, "seeds": SEEDS, "steps": STEPS}
    args.out.with_suffix(".json").write_text(json.dumps({"meta": meta, "rows": rows}, indent=2) + "\n")
    lines = [
        "# float32 MJX against MuJoCo C (float64): drift over a 10 s episode",
        "",
        f"`python scripts/bench/mjx_float32_drift.py` on {meta['device']} (jax {meta['jax']}): "
        f"{SEEDS} seeded",
        f"`Bicycle-v0` balance episodes at 5 m/s, {STEPS} control steps (10 s), the same reset states",
        "and actions in both; errors while both episodes run.",
        "",
        "| mode | solver tolerance | actions | max abs lean error [rad] | max abs steer error [rad] "
        "| terminations (C) | differing | float32 control steps/s (8 envs) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        actions = "zero" if r["action_amplitude"] == 0 else f"random ±{r['action_amplitude']:.0%}"
        lines.append(
            f"| {r['mode']} | {r['solver_tolerance']:g} | {actions} | {r['max_abs_lean_error']:.2e} "
            f"| {r['max_abs_steer_error']:.2e} | {r['terminated_c']} | {r['termination_differs']} "
            f"| {r['control_steps_per_s']:.0f} |"
        )
    args.out.with_suffix(".md").write_text("\n".join(lines) + "\n")
    splice(ROOT / "docs" / "mjx.md", "mjx-float32", "\n".join(lines), Path(__file__))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
