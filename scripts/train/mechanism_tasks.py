"""Does the mechanism do what steering cannot?  The scenarios of ``UnmannedBicycle-v1`` with their
LQR baselines and trained PPO policies → ``docs/rl/unmanned/mechanism_tasks.md``.

    python scripts/train/train_ppo.py --preset standstill --seed 0      # … seeds 0–2, and -ablation
    python scripts/train/mechanism_tasks.py [--episodes 100] [--jobs 2] [--scenario NAME ...]
    python scripts/train/mechanism_tasks.py --report-only

For each scenario (:data:`bikesim.envs.scenarios.SCENARIOS`: ``standstill``, ``low-speed``,
``hands-free-heading``, ``hands-free-carry``), 100 seeded episodes (seeds 10000 + i) of:

* ``ppo`` — PPO with all inputs (pedal, steer, load position), each training seed;
* ``ppo, mechanism zeroed`` — the same policies with their mechanism action ignored
  (``zero_mechanism=True``: the load held centred);
* ``ablation`` — PPO trained with the mechanism action ignored, each training seed;
* ``lqr`` — :class:`bikesim.control.MechanismLQRPolicy` with the scenario's inputs (steer and
  load; hands-free: the load alone, the heading in its state, and with the cargo its integral);
* ``lqr, steer only`` — the same design with the steer alone (hands-free: no steer torque is
  applied, so it is the zero action);
* ``zero`` — no action.

Success is the scenario's criterion.  A scenario meets the issue's floor when every PPO seed
succeeds in ≥ 95 % and the zeroed policies, the ablations and the steer-only LQR in ≤ 50 %.
The runs missing from ``docs/rl/unmanned/`` are reported as missing, never filled in.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # scripts/: common.py
from common import splice

ROOT = Path(__file__).resolve().parents[2]
FOLDER = ROOT / "docs" / "rl" / "unmanned"
RESULTS = FOLDER / "mechanism_tasks.json"
REPORT = FOLDER / "mechanism_tasks.md"
SEEDS = (0, 1, 2)
FLOOR_POLICY, FLOOR_BASELINE = 0.95, 0.50


def _jobs(episodes: int, names: list[str]) -> list[tuple[str, str, str | None, int]]:
    """(scenario, kind, policy file or None, episodes) of every evaluation of ``names``."""
    jobs: list[tuple[str, str, str | None, int]] = []
    for name in names:
        slug = name.replace("-", "_")
        for seed in SEEDS:
            for kind, stem in (("ppo", f"ppo_{slug}"), ("ablation", f"ppo_{slug}_ablation")):
                path = FOLDER / f"{stem}_seed{seed}.zip"
                if path.is_file():
                    jobs.append((name, kind, str(path), episodes))
                    if kind == "ppo":
                        jobs.append((name, "ppo, mechanism zeroed", str(path), episodes))
        for kind in ("lqr", "lqr, steer only", "zero"):
            jobs.append((name, kind, None, episodes))
    return jobs


def evaluate(job: tuple[str, str, str | None, int]) -> dict[str, Any]:
    from bikesim.control import MechanismLQRPolicy, ZeroPolicy
    from bikesim.control.evaluation import run_episode
    from bikesim.envs import make_scenario
    from bikesim.envs.scenarios import scenario
    from bikesim.rollout.trained import load_policy

    name, kind, path, episodes = job
    s = scenario(name)
    heading = s.env_kwargs.get("task") == "heading"
    started = time.perf_counter()
    policy: Any
    if path is not None:
        policy = load_policy(path)
        env = policy.make_env(zero_mechanism=True) if kind == "ppo, mechanism zeroed" else policy.make_env()
    else:
        env = make_scenario(name)
        if kind == "lqr":
            policy = MechanismLQRPolicy(
                env, inputs=s.baseline_inputs, heading=heading, integral=s.baseline_integral
            )
        elif kind == "lqr, steer only":
            policy = MechanismLQRPolicy(env, inputs=("steer",), heading=heading, integral=s.baseline_integral)
        else:
            policy = ZeroPolicy(3)
    results = [run_episode(env, policy, 10_000 + i) for i in range(episodes)]
    success = [s.succeeded(r.terminated, r.settled_abs_heading_error) for r in results]
    settled = [r.settled_abs_heading_error for r in results if not r.terminated]
    row: dict[str, Any] = {
        "scenario": name,
        "kind": kind,
        "file": None if path is None else Path(path).name,
        "episodes": episodes,
        "success_rate": float(np.mean(success)),
        "upright_rate": float(np.mean([not r.terminated for r in results])),
        "mean_length": float(np.mean([r.steps for r in results])),
        "median_settled_heading_error": float(np.median(settled)) if settled and heading else None,
        "seconds": time.perf_counter() - started,
    }
    if path is not None:
        row["training"] = {
            k: policy.training.get(k) for k in ("timesteps", "wall_seconds", "cpu_seconds", "seed")
        }
        row["training"]["final_episode_length"] = final_training_length(Path(path))
    print(f"{name} / {kind} / {row['file']}: {100 * row['success_rate']:.0f} %", flush=True)
    return row


def final_training_length(path: Path, episodes: int = 50) -> float | None:
    """The mean length [steps] of the last ``episodes`` training episodes (the stochastic
    policy, from the run's ``NAME.monitor.csv``), or None without the file."""
    monitor = path.with_suffix(".monitor.csv")
    if not monitor.is_file():
        return None
    lengths = np.genfromtxt(monitor, delimiter=",", skip_header=2, ndmin=2)[:, 1]
    return float(np.mean(lengths[-episodes:]))


def summarize(rows: list[dict[str, Any]], name: str) -> dict[str, Any]:
    """Per kind: the success rates (one per seed for the trained ones), their mean and spread;
    whether the floor is met."""
    out: dict[str, Any] = {}
    for kind in ("ppo", "ppo, mechanism zeroed", "ablation", "lqr", "lqr, steer only", "zero"):
        mine = [r for r in rows if r["scenario"] == name and r["kind"] == kind]
        rates = [r["success_rate"] for r in mine]
        headings = [
            r["median_settled_heading_error"] for r in mine if r["median_settled_heading_error"] is not None
        ]
        out[kind] = {
            "rates": rates,
            "mean": float(np.mean(rates)) if rates else None,
            "std": float(np.std(rates)) if rates else None,
            "heading_error": float(np.mean(headings)) if headings else None,
            "mean_length": float(np.mean([r["mean_length"] for r in mine])) if mine else None,
        }
    trained = len(out["ppo"]["rates"]) == len(SEEDS) and len(out["ablation"]["rates"]) == len(SEEDS)
    out["floor_met"] = bool(
        trained
        and min(out["ppo"]["rates"]) >= FLOOR_POLICY
        and max(out["ppo, mechanism zeroed"]["rates"]) <= FLOOR_BASELINE
        and max(out["ablation"]["rates"]) <= FLOOR_BASELINE
        and max(out["lqr, steer only"]["rates"]) <= FLOOR_BASELINE
    )
    out["complete"] = trained
    out["ppo_short"] = bool(out["ppo"]["rates"]) and max(out["ppo"]["rates"]) < FLOOR_POLICY
    out["lean_channel"] = lean_channel(name) if out["ppo_short"] else None  # read where PPO falls short
    return out


def _verdict(summary: dict[str, Any]) -> str:
    if summary["floor_met"]:
        return "met"
    if summary["complete"]:
        return "not met"
    if summary["ppo_short"]:
        seeds = len(summary["ppo"]["rates"])
        if seeds == len(SEEDS):  # the ablations compare against a PPO that succeeds: not trained
            return f"not met (PPO below {FLOOR_POLICY:.0%} in all {seeds} seeds; ablations not trained)"
        return f"not met (PPO below {FLOOR_POLICY:.0%}; {seeds} of {len(SEEDS)} seeds trained)"
    return "not evaluated (runs missing)"


def lean_channel(name: str) -> dict[str, list[Any]]:
    """The scenario's linear model (the reference's, with the env's servo, at its speed): its
    unstable eigenvalues [1/s] and the right-half-plane zeros [1/s] of the lean's response to
    the mechanism command (steer torque zero) — where a zero sits beside an unstable mode, the
    load barely moves that mode through the lean, and balancing needs precise feedback on the
    whole state (the sensitivity of a loop closed on the lean alone peaks at no less than
    |z + p| / |z − p|)."""
    import scipy.linalg

    from bikesim.envs import make_scenario
    from bikesim.reference.unmanned_linear import linearize_unmanned

    env: Any = make_scenario(name).unwrapped
    model = linearize_unmanned(env.params, env.mechanism, env.target_speed, env.servo)
    A, b = model.A, model.B[:, [1]]
    n = len(A)
    c = np.eye(1, n)  # the lean, the state's first entry
    pencil = np.block([[A, b], [c, np.zeros((1, 1))]])
    zeros = scipy.linalg.eigvals(pencil, np.diag([1.0] * n + [0.0]))
    zeros = zeros[np.isfinite(zeros)]
    unstable = [x for x in model.eigenvalues() if x.real > 1e-9 and x.imag >= 0.0]  # one of a pair
    return {
        "unstable": sorted([float(x.real), float(x.imag)] for x in unstable),
        "rhp_zeros": sorted(float(z.real) for z in zeros if z.real > 1e-9 and abs(z.imag) < 1e-9),
    }


def _hard_because(channel: dict[str, list[Any]]) -> str:
    """One sentence on the lean channel (:func:`lean_channel`), its numbers computed."""
    poles, zeros = channel["unstable"], channel["rhp_zeros"]
    if not poles:
        return ""
    modes = ", ".join(f"{re:.2f} ± {im:.2f}i" if im > 1e-6 else f"{re:.2f}" for re, im in poles)
    if not zeros:
        return f" The linear model has unstable modes at {modes} s⁻¹."
    pairs = []
    for re, im in poles:
        pole = complex(re, im)
        pairs.append((pole, min(zeros, key=lambda z: abs(z - pole))))
    bound = max(abs(z + p) / abs(z - p) for p, z in pairs)
    near = ", ".join(f"{z:.2f}" for _, z in pairs)
    return (
        f" The linear model (reference, the env's servo) has unstable modes at {modes} s⁻¹, and the "
        f"lean's response to the load command zeros at {near} s⁻¹ beside them: the load barely "
        f"moves those modes through the lean (a loop closed on the lean alone has a sensitivity "
        f"peak ≥ {bound:.0f}); the LQR balances on the whole state, steer and load together."
    )


def _shortfall(summary: dict[str, Any], steps: int) -> str:
    """What the evaluation says of a PPO that falls short: how long its episodes last beside
    the zero action's and the LQR's (every number from the rows)."""
    ppo, zero, lqr = (summary[k]["mean_length"] for k in ("ppo", "zero", "lqr"))
    verdict = (
        "it delays the fall without learning to balance"
        if ppo > zero
        else "no longer than with no action: it has not learned to balance at all"
    )
    return (
        f"PPO falls short: its episodes last {ppo:.0f} of {steps} steps on average, against "
        f"{zero:.0f} with no action and {lqr:.0f} under the LQR — {verdict}."
        + _hard_because(summary["lean_channel"])
    )


def report(out: dict[str, Any]) -> str:
    from bikesim.envs.scenarios import SCENARIOS

    rows = out["rows"]
    lines = [
        "# Does the mechanism do what steering cannot?",
        "",
        f"`python scripts/train/mechanism_tasks.py` — `UnmannedBicycle-v1` (prototype mechanism, "
        f"load-position "
        f"action, exact mode, 5 ms × 4), {out['episodes']} seeded episodes (seeds 10000 + i) per "
        f"policy; {out['cpus']} CPUs, {out['wall_seconds'] / 60:.0f} min. PPO: stable-baselines3, one "
        f"torch thread, {len(SEEDS)} training seeds per policy (`scripts/train/train_ppo.py --preset "
        f"<scenario>[-ablation] --seed K`). Floor: every PPO seed ≥ {FLOOR_POLICY:.0%}, the same "
        f"policies with the mechanism zeroed, the ablations and the steer-only LQR ≤ {FLOOR_BASELINE:.0%}.",
        "",
    ]
    for name, s in SCENARIOS.items():
        summary = out["summary"][name]
        verdict = _verdict(summary)
        lines += [f"## {name}: floor {verdict}", "", f"{s.summary}.", ""]
        heading = s.env_kwargs.get("task") == "heading"
        column = " median settled heading error [rad] |" if heading else ""
        lines += [
            f"| policy | success per seed | mean ± spread | mean episode [steps] |{column}",
            "|---|---|---|---:|" + "---|" * heading,
        ]
        for kind, entry in summary.items():
            if not isinstance(entry, dict) or "rates" not in entry:
                continue
            rates = " / ".join(f"{100 * r:.0f} %" for r in entry["rates"]) or "—"
            mean = "—" if entry["mean"] is None else f"{100 * entry['mean']:.1f} ± {100 * entry['std']:.1f} %"
            length = "—" if entry.get("mean_length") is None else f"{entry['mean_length']:.0f}"
            error = entry.get("heading_error")
            cell = (" — |" if error is None else f" {error:.3f} |") if heading else ""
            lines.append(f"| {kind} | {rates} | {mean} | {length} |{cell}")
        if summary["ppo_short"]:
            lines += ["", _shortfall(summary, s.episode_steps)]
        trained = [
            r
            for r in rows
            if r["scenario"] == name and r.get("training") and r["kind"] != "ppo, mechanism zeroed"
        ]
        if trained:
            lines += [
                "",
                "| training run | steps | CPU-min | last 50 training episodes [steps] |",
                "|---|---:|---:|---:|",
            ]
            for r in trained:
                t, final = r["training"], r["training"].get("final_episode_length")
                cpu = "—" if not t.get("cpu_seconds") else f"{t['cpu_seconds'] / 60:.0f}"
                lines.append(f"| `{r['file']}` | {t['timesteps']} | {cpu} | "
                             f"{'—' if final is None else f'{final:.0f} / {s.episode_steps}'} |")  # fmt: skip
        lines.append("")
    return "\n".join(lines)


def summary_table(out: dict[str, Any], title: bool = True) -> str:
    """One row per scenario (README, the tilt study): success, mean over the training seeds."""
    kinds = ("ppo", "ppo, mechanism zeroed", "ablation", "lqr", "lqr, steer only", "zero")
    lines = ["# Mechanism scenarios", ""] if title else []
    lines += [
        "| scenario | PPO | PPO, mechanism zeroed | ablation (PPO trained without it) | LQR "
        "| LQR, steer only | zero action | floor |",
        "|---|" + "---|" * (len(kinds) + 1),
    ]
    for name, s in out["summary"].items():
        cells = []
        for kind in kinds:
            e = s[kind]
            if e["mean"] is None:
                cells.append("—")
            elif len(e["rates"]) > 1:
                cells.append(f"{100 * e['mean']:.0f} % (±{100 * e['std']:.0f})")
            else:
                cells.append(f"{100 * e['mean']:.0f} %")
        verdict = "**met**" if s["floor_met"] else _verdict(s)
        lines.append(f"| `{name}` | " + " | ".join(cells) + f" | {verdict} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--report-only", action="store_true")
    parser.add_argument(
        "--scenario",
        action="append",
        help="evaluate only this scenario (repeatable); the others' rows are kept from the results file",
    )
    args = parser.parse_args(argv)
    from bikesim.envs.scenarios import SCENARIOS, scenario

    if args.report_only:
        out = json.loads(RESULTS.read_text())
        out["summary"] = {name: summarize(out["rows"], name) for name in SCENARIOS}
    else:
        names = [scenario(n).name for n in args.scenario] if args.scenario else list(SCENARIOS)
        kept, seconds = [], 0.0
        if args.scenario and RESULTS.is_file():
            previous = json.loads(RESULTS.read_text())
            kept = [r for r in previous["rows"] if r["scenario"] not in names and r["scenario"] in SCENARIOS]
            seconds = sum(r["seconds"] for r in kept) / max(1, args.jobs)
        started = time.perf_counter()
        with ProcessPoolExecutor(args.jobs) as pool:
            rows = kept + list(pool.map(evaluate, _jobs(args.episodes, names)))
        rows.sort(key=lambda r: list(SCENARIOS).index(r["scenario"]))
        episodes = sorted({r["episodes"] for r in rows})
        if len(episodes) > 1:
            print(f"mechanism_tasks: rows of {episodes} episodes each; rerun the others", file=sys.stderr)
        out = {
            "rows": rows,
            "summary": {name: summarize(rows, name) for name in SCENARIOS},
            "episodes": episodes[0],
            "wall_seconds": time.perf_counter() - started + seconds,
            "cpus": os.cpu_count(),
        }
        RESULTS.write_text(json.dumps(out, indent=1) + "\n")
    REPORT.write_text(report(out))
    splice(ROOT / "README.md", "mechanism-tasks", summary_table(out), Path(__file__))
    print(REPORT.read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
