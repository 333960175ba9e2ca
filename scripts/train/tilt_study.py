"""Does the mechanism help?  The tilt study: what ``UnmannedBicycle-v1``'s load position does
(the scenario results of ``scripts/train/mechanism_tasks.py``) and what ``-v0``'s tilt torque did,
rerun, at 1.5 m/s under six policies.

    python scripts/train/mechanism_tasks.py                        # first, the v1 scenarios
    python scripts/train/tilt_study.py [--episodes 100] [--out docs/rl/unmanned]

The v0 task (``scripts/train/train_ppo.py``'s ``TILT_TASK``): ``UnmannedBicycle-v0`` at its defaults
(exact mode, 5 ms × 4), ``balance`` at 1.5 m/s — below the riderless bicycle's self-stable
range — from an initial lean drawn uniformly in ±0.2 rad (speed exact, other states zero).
Success: upright for the whole 10 s episode.  The policies:

* ``ppo_tilt`` — PPO with all three torques (pedal, steer, tilt);
* ``ppo_tilt, tilt zeroed`` — the same policy with its tilt action ignored (``zero_tilt=True``);
* ``ppo_no_tilt`` — PPO trained with the tilt action ignored (the ablation);
* ``lqr_tilt`` — :class:`bikesim.control.MechanismLQRPolicy`: one discrete LQR on steer and
  tilt, designed on the analytic reference linearized with the tilt torque as an input;
* ``lqr_steer`` — the same design with the steer alone (same model);
* ``zero`` — no torque.

For each: success over ``--episodes`` seeded episodes (seeds 10000 + i), and the largest
initial lean it holds (:func:`bikesim.control.evaluation.largest_held_lean`: every start lean
±φ₀ ≤ L from upright running at 1.5 m/s stays up for the 10 s; a 0.02 rad grid, then
bisection to 0.5 mrad).  Writes ``tilt_study.json`` and ``tilt_study.md``, and the table into
README.md.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import bikesim  # noqa: F401  (registers the environments)
from bikesim.control import MechanismLQRPolicy, ZeroPolicy
from bikesim.control.evaluation import evaluate_policy, largest_held_lean
from bikesim.rollout.trained import load_policy

sys.path.insert(0, str(Path(__file__).resolve().parent))
from train_ppo import PRESETS, TILT_TASK

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "docs" / "rl" / "unmanned"
README = ROOT / "README.md"
ENV_ID = "bikesim/UnmannedBicycle-v0"


def learning_milestone(monitor_csv: Path, window: int = 100, level: float = 0.95) -> dict[str, float | None]:
    """Environment steps and wall time [s] at which ``level`` of the last ``window`` training
    episodes first ran their whole length (the training curve's success), from stable-baselines3's
    monitor file; None if never."""
    data = np.genfromtxt(monitor_csv, delimiter=",", skip_header=2, ndmin=2)
    lengths, wall = data[:, 1], data[:, 2]
    full = (lengths >= np.max(lengths)).astype(float)
    steps = np.cumsum(lengths)
    for i in range(window, len(full) + 1):
        if full[i - window : i].mean() >= level:
            return {"steps": float(steps[i - 1]), "wall_seconds": float(wall[i - 1])}
    return {"steps": None, "wall_seconds": None}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--out", type=Path, default=OUT)
    parser.add_argument(
        "--report-only", action="store_true", help="rewrite the reports from an existing tilt_study.json"
    )
    args = parser.parse_args(argv)
    if args.report_only:
        write_reports(json.loads((args.out / "tilt_study.json").read_text()), args.out)
        return 0
    started = time.perf_counter()
    env = gym.make(ENV_ID, **TILT_TASK)
    policies: dict[str, tuple[gym.Env, Callable[[Any], Any], dict[str, Any]]] = {}
    for name, preset in (("ppo_tilt", "unmanned-tilt"), ("ppo_no_tilt", "unmanned-no-tilt")):
        p = PRESETS[preset]
        policy = load_policy(p.out / f"{p.name}.zip")
        milestone = learning_milestone(p.out / f"{p.name}.monitor.csv")
        extra = {"file": f"{p.name}.zip", "training": policy.training, "training_95_percent": milestone}
        policies[name] = (policy.make_env(), policy, extra)
        if name == "ppo_tilt":
            policies["ppo_tilt, tilt zeroed"] = (
                policy.make_env(zero_tilt=True),
                policy,
                {"file": f"{p.name}.zip"},
            )
    lqr_tilt, lqr_steer = MechanismLQRPolicy(env), MechanismLQRPolicy(env, inputs=("steer",))
    for name, lqr in (("lqr_tilt", lqr_tilt), ("lqr_steer", lqr_steer)):
        spectral = float(np.max(np.abs(np.linalg.eigvals(lqr.closed_loop))))
        policies[name] = (env, lqr, {"gain": lqr.gain.tolist(), "closed_loop_spectral_radius": spectral})
    policies["zero"] = (env, ZeroPolicy(3), {})

    results: dict[str, Any] = {}
    for name, (penv, act, extra) in policies.items():
        t0 = time.perf_counter()
        stats = evaluate_policy(penv, act, args.episodes)
        stats["largest_held_lean"] = largest_held_lean(penv, act, grid=0.02, tol=5e-4)
        stats["seconds"] = time.perf_counter() - t0
        results[name] = {**stats, **extra}
        held = stats["largest_held_lean"]
        print(f"{name}: {100 * stats['success_rate']:.0f} %, largest held lean {held:.4f} rad")
    out = {
        "task": {"env_id": ENV_ID, "env_kwargs": TILT_TASK, "episodes": args.episodes, "seeds": "10000 + i"},
        "policies": results,
        "wall_seconds": time.perf_counter() - started,
        "cpus": os.cpu_count(),
    }
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "tilt_study.json").write_text(json.dumps(out, indent=2) + "\n")
    write_reports(out, args.out)
    return 0


def write_reports(out: dict[str, Any], folder: Path) -> None:
    """``tilt_study.md`` and the README's table between its ``tilt-study`` markers."""
    text = report(out)
    (folder / "tilt_study.md").write_text(text)
    start, end = "<!-- tilt-study:start -->", "<!-- tilt-study:end -->"
    readme = README.read_text()
    if start in readme and end in readme:
        head, rest = readme.split(start, 1)
        README.write_text(head + start + "\n" + v0_report(out) + end + rest.split(end, 1)[1])
    print(text)


def v1_summary() -> list[str]:
    """The v1 scenarios' table from ``mechanism_tasks.json`` (``scripts/train/mechanism_tasks.py``'s
    own summary table)."""
    from mechanism_tasks import RESULTS, summary_table

    if not RESULTS.is_file():
        return ["(`scripts/train/mechanism_tasks.py` has not been run: no v1 results.)", ""]
    table = summary_table(json.loads(RESULTS.read_text()), title=False)
    return [
        "## v1: the load's lateral position",
        "",
        "`scripts/train/mechanism_tasks.py`, [mechanism_tasks.md](mechanism_tasks.md): success over 100 "
        "seeded episodes, PPO as the mean (± spread) over its training seeds.",
        "",
        table,
    ]


def report(out: dict[str, Any]) -> str:
    """The whole page: the v1 summary, then v0's study."""
    return "\n".join(
        ["# The tilt study", "", *v1_summary(), "## v0: the tilt torque at 1.5 m/s", "", v0_report(out)]
    )


def v0_report(out: dict[str, Any]) -> str:
    res = out["policies"]
    lines = [
        f"Unmanned bicycle, balance at {TILT_TASK['target_speed']} m/s from a lean uniform in "
        f"±{TILT_TASK['initial_lean_range']} rad (exact mode, 5 ms × 4); {out['task']['episodes']} seeded "
        "episodes of 10 s each; `scripts/train/tilt_study.py`.",
        "",
        "| policy | inputs | success | mean length [steps] | largest held initial lean [rad] |",
        "|---|---|---|---|---|",
    ]
    inputs = {"ppo_tilt": "pedal, steer, tilt", "ppo_tilt, tilt zeroed": "pedal, steer (its tilt ignored)",
              "ppo_no_tilt": "pedal, steer (tilt ignored)", "lqr_tilt": "pedal, steer, tilt",
              "lqr_steer": "pedal, steer", "zero": "none"}  # fmt: skip
    for name, r in res.items():
        lines.append(
            f"| {name} | {inputs[name]} | {100 * r['success_rate']:.0f} % | {r['mean_length']:.0f} | "
            f"{r['largest_held_lean']:.4f} |"
        )
    lines.append("")
    for name in ("ppo_tilt", "ppo_no_tilt"):
        t = res[name]["training"]
        m = res[name]["training_95_percent"]
        reached = (
            "never reached"
            if m["steps"] is None
            else f"reached after {m['steps']:.0f} steps, {m['wall_seconds'] / 60:.1f} min"
        )
        lines.append(
            f"{name}: {t['timesteps']} steps in {t['wall_seconds'] / 60:.1f} min wall, "
            f"{t['cpu_seconds'] / 60:.1f} CPU-min (one torch thread, seed {t['seed']}); 95 % of 100 "
            f"consecutive training episodes upright {reached}."
        )
    widen = [res[a]["largest_held_lean"] - res[b]["largest_held_lean"]
             for a, b in (("ppo_tilt", "ppo_no_tilt"), ("lqr_tilt", "lqr_steer"))]  # fmt: skip
    lines.append(
        f"\nTilt minus no tilt, largest held lean: PPO {widen[0]:+.4f} rad, LQR {widen[1]:+.4f} rad. "
        "v0's tilt torque turns the platform, which moves the load's centre of gravity by the load's "
        "height above the platform times the rotation only, and a held torque ends with the platform "
        "at rest: the frame feels it only while the platform turns. The v0 policy keeps its success "
        f"with its tilt action zeroed ({100 * res['ppo_tilt, tilt zeroed']['success_rate']:.0f} %): it "
        "balances by steering. v1 moves the load itself."
    )
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    sys.exit(main())
