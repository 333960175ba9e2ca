"""Success rates of the model-based controllers of :mod:`bikesim.control` on seeded episodes
of ``bikesim/Bicycle-v0``: gain-scheduled LQR versus zero action on the ``balance`` task
over a range of speeds, and LQR + heading loop on the ``heading`` task.

    python scripts/train/evaluate_controllers.py [--params benchmark] [--mode fast] [--jobs 2]
    python scripts/train/evaluate_controllers.py --env bikesim/UnmannedBicycle-v0 --params crescendo \
        --speeds 2 3 5 8 --episodes 100 --zero-episodes 100 --heading-episodes 20
    python scripts/train/evaluate_controllers.py --env bikesim/UnmannedBicycle-v0 --params crescendo \
        --standstill --episodes 100 --zero-episodes 100 [--standstill-lean 0.003]

Writes ``docs/results/controllers.json`` and ``docs/results/controllers.md``
(``controllers_unmanned.*`` for the unmanned bicycle, whose LQR is designed on the
frozen-mechanism parameters and whose tilt torque stays zero).  An episode
succeeds when it is not terminated (no fall) within its episode (10 s; at the env's defaults
unless ``--mode`` is given: the exact mode, 20 ms per control step).

``--standstill`` (unmanned bicycle only) evaluates instead the standstill task: target speed
0, ``lock_steer=True``, a uniform initial lean in ±``--standstill-lean`` from rest, the tilt
torque alone from :class:`bikesim.control.unmanned.StandstillTiltController` versus zero action, plus
one episode of each from rest at each fixed lean of ``--standstill-probes`` (around the
recovery bound), and writes ``controllers_unmanned_standstill.*``.
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing
import sys
import time
from collections import defaultdict
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np

import bikesim  # noqa: F401  (registers bikesim/Bicycle-v0)
from bikesim.control import DEFAULT_Q, DEFAULT_R, BicyclePolicy, HeadingController, ZeroPolicy, run_episode
from bikesim.control.unmanned import StandstillTiltController
from bikesim.mechanism import MechanismParameters, workspace_travel
from bikesim.parameters import resolve_parameters
from bikesim.reference import critical_speeds, eigenvalues
from bikesim.reference.standstill import standstill_lean_model, standstill_tilt_model
from bikesim.reference.unmanned import frozen_parameters
from bikesim.sim.modes import MODES
from bikesim.states import UprightState

RESULTS = Path(__file__).resolve().parents[2] / "docs" / "results"
#: Issue floor: LQR balance success at every evaluated speed.
LQR_BALANCE_FLOOR = 0.95
CHUNK = 25  # episodes per worker job

#: controller, task, speed, seeds, params, mode, env, further env kwargs
Job = tuple[str, str, float, list[int], str, str | None, str, dict[str, Any]]
UNMANNED_ENV = "bikesim/UnmannedBicycle-v0"
#: Default half-width of the standstill initial lean [rad]: 75 % of the tilt torque's
#: recoverable lean (4.0 mrad for the default mechanism; see ``StandstillTiltModel``).
STANDSTILL_LEAN = 0.003


def _standstill_episode(
    env: Any, policy: Any, seed: int, options: dict[str, Any] | None = None
) -> dict[str, Any]:
    """One seeded standstill episode: success bookkeeping plus the tilt torque, platform
    rotation, branch stroke and steer (lock) extremes and the final lean."""
    obs, _ = env.reset(seed=seed, options=options)
    joints = env.unwrapped.joints
    lean0 = float(obs[0])
    steps, terminated, diverged = 0, False, False
    max_torque = max_rotation = max_steer = max_stroke = 0.0
    limit_torque, saturated = float(env.action_space.high[2]), 0
    limit = env.spec.max_episode_steps
    while steps < limit:
        action = np.asarray(policy(obs), dtype=float)
        max_torque = max(max_torque, abs(float(action[2])))
        saturated += abs(float(action[2])) >= (1 - 1e-6) * limit_torque
        obs, _, terminated, truncated, info = env.step(action)
        steps += 1
        diverged = diverged or bool(info["diverged"])
        max_rotation, max_steer = max(max_rotation, abs(float(obs[10]))), max(max_steer, abs(float(obs[1])))
        max_stroke = max(max_stroke, float(np.max(np.abs(joints.positions()[2:]))))
        if terminated or truncated:
            break
    return {
        "seed": seed,
        "initial_lean": lean0,
        "steps": steps,
        "terminated": bool(terminated),
        "diverged": diverged,
        "final_abs_lean": abs(float(obs[0])),
        "max_abs_tilt_torque": max_torque,
        "max_abs_rotation": max_rotation,
        "max_abs_steer": max_steer,
        "max_abs_stroke": max_stroke,
        "saturated_steps": saturated,
    }


def _episode(env: Any) -> dict[str, Any]:
    """The contact mode, timestep and episode of ``env`` (a ``gymnasium.make`` env), for the report."""
    u = env.unwrapped
    steps = env.spec.max_episode_steps
    return {
        "mode": u.sim.mode,
        "timestep_s": u.sim.timestep,
        "control_period_s": u.dt,
        "episode_steps": steps,
        "episode": f"{steps}-step episode ({steps * u.dt:g} s of {u.dt * 1e3:g} ms steps, "
        f"{u.sim.timestep * 1e3:g} ms physics)",
        "success": f"not terminated within the episode ({steps} control steps of {u.dt * 1e3:g} ms)",
    }


def _run_job(job: Job) -> tuple[str, str, float, list[dict[str, Any]]]:
    controller, task, speed, seeds, params, mode, env_id, extra = job
    # "probe": a standstill episode from rest at the fixed lean ``speed`` [rad].
    standstill = task in ("standstill", "probe")
    env_task = "balance" if standstill else task
    target = 0.0 if task == "probe" else speed
    if mode is not None:
        extra = {**extra, "mode": mode}
    env = gymnasium.make(env_id, params=params, task=env_task, target_speed=target, **extra)
    try:
        if standstill:
            policy: Any = ZeroPolicy(3) if controller == "zero" else StandstillTiltController(env)
            start = {"initial_state": UprightState(speed=0.0, lean=speed)} if task == "probe" else None
            rows = [_standstill_episode(env, policy, seed, start) for seed in seeds]
        else:
            zero = ZeroPolicy(int(np.prod(env.action_space.shape or (2,))))
            policy = zero if controller == "zero" else BicyclePolicy(env, task)
            rows = [run_episode(env, policy, seed).as_dict() for seed in seeds]
    finally:
        env.close()
    return controller, task, speed, rows


def _progress(results: Iterable[Any], total: int) -> Iterator[Any]:
    try:
        from tqdm import tqdm
    except ImportError:
        for i, r in enumerate(results, 1):
            print(f"  job {i}/{total} done", file=sys.stderr, flush=True)
            yield r
    else:
        yield from tqdm(results, total=total, unit="job")


def _nanmean(values: list[float]) -> float | None:
    finite = [v for v in values if math.isfinite(v)]
    return float(np.mean(finite)) if finite else None


def _nanmax(values: list[float]) -> float | None:
    finite = [v for v in values if math.isfinite(v)]
    return float(np.max(finite)) if finite else None


def _summary(rows: list[dict[str, Any]]) -> dict[str, Any]:
    rows = sorted(rows, key=lambda r: r["seed"])
    successes = sum(not r["terminated"] for r in rows)
    return {
        "episodes": len(rows),
        "successes": successes,
        "success_rate": successes / len(rows),
        "mean_steps": float(np.mean([r["steps"] for r in rows])),
        "diverged": sum(r["diverged"] for r in rows),
        "failed_seeds": [r["seed"] for r in rows if r["terminated"]],
        "mean_abs_heading_error": _nanmean([r["mean_abs_heading_error"] for r in rows]),
        "settled_abs_heading_error": _nanmean([r["settled_abs_heading_error"] for r in rows]),
        "max_abs_speed_error": _nanmax([r["max_abs_speed_error"] for r in rows]),
        "max_abs_steer_torque": float(np.max([r["max_abs_steer_torque"] for r in rows])),
    }


def _markdown(report: dict[str, Any]) -> str:
    bal = report["balance"]
    lines = [
        "<!-- generated by scripts/train/evaluate_controllers.py -->",
        "",
        f"# Controllers on `{report['env']}` ({report['params']}, {report['mode']} mode)",
        "",
        f"Success: not terminated (no fall) within the {report['episode']}; seeds 0…N−1.",
        f"LQR weights Q = diag{tuple(round(q, 3) for q in report['lqr']['q'])}, "
        f"r = {report['lqr']['r']} (see `bikesim.control`).",
        "",
        "## `balance` task",
        "",
        "| target speed [m/s] | LQR success | LQR episodes | LQR max \\|T_δ\\| [N m] "
        "| zero-action success | zero episodes | zero mean steps | open-loop max Re λ [1/s] |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for key, lqr in bal["lqr"].items():
        zero = bal["zero"].get(key)
        zero_cells = (
            f"{100 * zero['success_rate']:.0f} % | {zero['episodes']} | {zero['mean_steps']:.0f}"
            if zero
            else "— | — | —"
        )
        lines.append(
            f"| {float(key):g} | {100 * lqr['success_rate']:.0f} % | {lqr['episodes']} "
            f"| {lqr['max_abs_steer_torque']:.2f} | {zero_cells} | {report['open_loop_max_real'][key]:+.3f} |"
        )
    floor = report["floors"]
    weave, capsize = report["reference_critical_speeds"]
    lines += [
        "",
        f"The uncontrolled reference bicycle is self-stable between the weave speed {weave:.2f} m/s "
        f"and the capsize speed {capsize:.2f} m/s; near and above them its largest growth rate "
        "(column max Re λ) is small enough to survive 10 s from the small reset noise.",
        "",
        f"Floor: LQR balance success ≥ {100 * floor['lqr_balance_success_min']:.0f} % at every speed — "
        f"**{'pass' if floor['pass'] else 'FAIL'}** (lowest {100 * floor['lowest']:.0f} %).",
        "",
        "## `heading` task (commanded heading steps by U(±45°) every 4 s)",
        "",
        "| target speed [m/s] | controller | success | episodes | mean \\|e_ψ\\| [rad] "
        "| mean \\|e_ψ\\|, last 2 s of each 4 s segment [rad] "
        "| max \\|v − v_target\\| after the first 1 s [m/s] | max \\|T_δ\\| [N m] |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for key, h in report["heading"]["lqr+heading"].items():
        lines.append(
            f"| {float(key):g} | LQR + heading loop | {100 * h['success_rate']:.0f} % | {h['episodes']} "
            f"| {h['mean_abs_heading_error']:.4f} | {h['settled_abs_heading_error']:.4f} "
            f"| {h['max_abs_speed_error']:.3f} | {h['max_abs_steer_torque']:.2f} |"
        )
    lines += [
        "",
        f"Runtime {report['runtime_s']:.0f} s on {report['processes']} process(es).",
        "",
    ]
    return "\n".join(lines)


def _run_jobs(
    jobs: list[Job], processes: int
) -> tuple[dict[tuple[str, str, float], list[dict[str, Any]]], float]:
    """Rows of every (controller, task, speed), and the wall-clock seconds it took."""
    start = time.perf_counter()
    rows: dict[tuple[str, str, float], list[dict[str, Any]]] = defaultdict(list)
    if processes > 1:
        with multiprocessing.get_context("spawn").Pool(processes) as pool:
            for controller, task, speed, part in _progress(pool.imap_unordered(_run_job, jobs), len(jobs)):
                rows[controller, task, speed] += part
    else:
        for controller, task, speed, part in _progress(map(_run_job, jobs), len(jobs)):
            rows[controller, task, speed] += part
    return rows, time.perf_counter() - start


def _standstill_summary(rows: list[dict[str, Any]], torque_limit: float, travel: float) -> dict[str, Any]:
    rows = sorted(rows, key=lambda r: r["seed"])
    successes = [r for r in rows if not r["terminated"]]
    return {
        "episodes": len(rows),
        "successes": len(successes),
        "success_rate": len(successes) / len(rows),
        "mean_steps": float(np.mean([r["steps"] for r in rows])),
        "diverged": sum(r["diverged"] for r in rows),
        "failed_seeds": [r["seed"] for r in rows if r["terminated"]],
        "max_abs_initial_lean": float(max(abs(r["initial_lean"]) for r in rows)),
        "max_final_abs_lean_of_successes": max((r["final_abs_lean"] for r in successes), default=None),
        "max_abs_tilt_torque": float(max(r["max_abs_tilt_torque"] for r in rows)),
        "max_abs_rotation": float(max(r["max_abs_rotation"] for r in rows)),
        "max_abs_steer": float(max(r["max_abs_steer"] for r in rows)),
        "max_abs_stroke": float(max(r["max_abs_stroke"] for r in rows)),
        "episodes_saturated": sum(r["max_abs_tilt_torque"] >= (1 - 1e-6) * torque_limit for r in rows),
        "episodes_beyond_workspace_rotation": sum(r["max_abs_rotation"] > travel for r in rows),
        "episodes_detail": rows,
    }


def _standstill_markdown(report: dict[str, Any]) -> str:
    b, c = report["bound"], report["controller"]
    lines = [
        "<!-- generated by scripts/train/evaluate_controllers.py --standstill -->",
        "",
        f"# Standstill balance on `{report['env']}` ({report['params']}, {report['mode']} mode)",
        "",
        "Target speed 0, `lock_steer=True` (steer held at zero, steer action ignored), start at rest "
        f"with a lean uniform in ±{report['initial_lean_range']:g} rad (`initial_lean_range`); pedal and "
        "steer torque zero, the tilt torque alone. Success: not terminated (no fall) within the "
        f"{report['episode']}; seeds 0…N−1.",
        "",
        "| controller | success | episodes | mean steps | max \\|φ₀\\| [rad] | max final \\|φ\\| of "
        "successes [rad] | max \\|T_tilt\\| [N m] | episodes at the torque limit | max \\|B\\| [rad] "
        "| episodes with \\|B\\| > B_max | max branch stroke [m] | max \\|δ\\| [rad] |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, label in (("tilt-lqr", "tilt LQR (`StandstillTiltController`)"), ("zero", "zero action")):
        r = report["results"][name]
        final = r["max_final_abs_lean_of_successes"]
        lines.append(
            f"| {label} | {100 * r['success_rate']:.0f} % | {r['episodes']} | {r['mean_steps']:.0f} "
            f"| {r['max_abs_initial_lean']:.4f} | {'—' if final is None else f'{final:.1e}'} "
            f"| {r['max_abs_tilt_torque']:.1f} | {r['episodes_saturated']} | {r['max_abs_rotation']:.3f} "
            f"| {r['episodes_beyond_workspace_rotation']} | {r['max_abs_stroke']:.4f} "
            f"| {r['max_abs_steer']:.1e} |"
        )
    failed = [r for r in report["results"]["tilt-lqr"]["episodes_detail"] if r["terminated"]]
    lines += [
        "",
        "Tilt LQR failures: "
        + (
            "; ".join(
                f"seed {r['seed']} (φ₀ = {r['initial_lean']:+.5f} rad, falls at {r['steps'] * c['dt']:.2f} s "
                f"after {r['saturated_steps']} control steps at the torque limit)"
                for r in failed
            )
            if failed
            else "none"
        )
        + ".",
        "",
        "## Fixed initial leans from rest, around the bound",
        "",
        "| initial lean [rad] | / recoverable lean | tilt LQR | zero action |",
        "|---|---|---|---|",
    ]
    for probe in report["probes"]:

        def outcome(row: dict[str, Any]) -> str:
            return f"falls at {row['steps'] * c['dt']:.2f} s" if row["terminated"] else "upright to the end"

        lines.append(
            f"| {probe['initial_lean']:g} | {probe['initial_lean'] / b['rotation_bound']:.2f} "
            f"| {outcome(probe['tilt-lqr'])} | {outcome(probe['zero'])} |"
        )
    lines += [
        "",
        "## Why the initial lean is this small",
        "",
        "The environment's tilt torque turns the platform (rotation B) while its position u is held by "
        "a task-space PD, so the recovery bound of `standstill_lean_model` for a platform *shift* "
        f"(|β_u| U / Σmh = {b['shift_bound']:.4f} rad with U = {b['shift_travel']:.3f} m, "
        "`docs/results/standstill_bound.md`) does not apply. The same argument along B "
        "(`bikesim.reference.standstill.StandstillTiltModel`: e = Σ M₀ⱼ qⱼ, ë = λ² e + g Σ βⱼ qⱼ) bounds the "
        f"recoverable lean by |β_B| B_max / Σmh = {abs(b['beta_rotation']):.4f} × "
        f"{b['rotation_travel']:.3f} / {b['mass_height']:.2f} = **{b['rotation_bound']:.4f} rad** "
        f"(β_B = {b['beta_rotation']:+.4f} kg m/rad; "
        f"B_max = {b['rotation_travel']:.3f} rad, the largest rotation inside the workspace at u = w = 0; "
        f"λ = {b['growth_rate']:.3f} /s). The load rides only {b['load_height']:.2f} m above the platform, "
        "so turning the platform moves little mass sideways. The evaluated range is "
        f"{100 * report['initial_lean_range'] / b['rotation_bound']:.0f} % of that bound.",
        "",
        "## Controller",
        "",
        "Discrete-time LQR (zero-order hold at the control period "
        f"{c['dt']:g} s) on the linear (φ, u, B) model closed with the environment's own tilt realization "
        f"(u held by {c['hold_stiffness']:g} N/m, {c['hold_damping']:g} N s/m; B centred by "
        f"{c['rotation_stiffness']:g} N m/rad, {c['rotation_damping']:g} N m s/rad); "
        f"Q = diag({', '.join(f'{q:.4g}' for q in c['q'])}), r = {c['r']:g}. Gain on (φ, u, B, φ̇, u̇, Ḃ): "
        f"{', '.join(f'{g:.4g}' for g in c['gain'])} (N m per rad, m, rad, rad/s, m/s, rad/s); "
        f"closed-loop spectral radius {c['spectral_radius']:.3f} per step. Near the bound the torque "
        "saturates and the platform turns past B_max, pressing the branches against their stroke limit "
        f"(±{report['stroke_limit']:g} m: in the exact mode a one-sided row of the constraint solve, in the "
        "fast mode a MuJoCo soft limit; the stroke column shows how far it gives).",
        "",
        f"Runtime {report['runtime_s']:.0f} s on {report['processes']} process(es).",
        "",
    ]
    return "\n".join(lines)


def _standstill_main(args: argparse.Namespace) -> int:
    extra = {"lock_steer": True, "initial_lean_range": args.standstill_lean}
    jobs: list[Job] = []
    for controller, n in (("tilt-lqr", args.episodes), ("zero", args.zero_episodes[0])):
        jobs += [
            (
                controller,
                "standstill",
                0.0,
                list(range(s, min(s + CHUNK, n))),
                args.params,
                args.mode,
                args.env,
                extra,
            )
            for s in range(0, n, CHUNK)
        ]
    for lean in args.standstill_probes:
        for controller in ("tilt-lqr", "zero"):
            jobs.append(
                (controller, "probe", lean, [0], args.params, args.mode, args.env, {"lock_steer": True})
            )
    rows, runtime = _run_jobs(jobs, args.jobs)
    mode = {} if args.mode is None else {"mode": args.mode}
    env = gymnasium.make(args.env, params=args.params, target_speed=0.0, **mode, **extra)
    base: Any = env.unwrapped
    travel = workspace_travel(base.mechanism, "B")
    limit = float(base.action_space.high[2])
    results = {
        name: _standstill_summary(rows[name, "standstill", 0.0], limit, travel)
        for name in ("tilt-lqr", "zero")
    }
    lqr = StandstillTiltController(env)
    model = standstill_tilt_model(base.params, base.mechanism)
    shift = standstill_lean_model(base.params, base.mechanism)
    shift_travel = workspace_travel(base.mechanism, "u")
    servo = base.servo
    env.close()
    report = {
        "generated_by": "scripts/train/evaluate_controllers.py --standstill",
        "env": args.env,
        "params": args.params,
        **_episode(env),
        "env_kwargs": {"target_speed": 0.0, **extra},
        "initial_lean_range": args.standstill_lean,
        "tilt_torque_limit": limit,
        "stroke_limit": base.mechanism.stroke,
        "results": results,
        "probes": [
            {"initial_lean": lean, **{name: rows[name, "probe", lean][0] for name in ("tilt-lqr", "zero")}}
            for lean in args.standstill_probes
        ],
        "bound": {
            "mass_height": model.mass_height,
            "growth_rate": model.growth_rate,
            "beta_shift": float(model.beta[0]),
            "beta_rotation": float(model.beta[1]),
            "rotation_travel": travel,
            "rotation_bound": model.recoverable_lean(travel),
            "shift_travel": shift_travel,
            "shift_bound": shift.recoverable_lean(shift_travel),
            "load_height": base.mechanism.load_height,
        },
        "controller": {
            "q": [float(q) for q in lqr.Q.diagonal()],
            "r": lqr.r,
            "dt": base.dt,
            "gain": lqr.gain.tolist(),
            "spectral_radius": float(np.max(np.abs(np.linalg.eigvals(lqr.closed_loop)))),
            "hold_stiffness": servo.stiffness[0],
            "hold_damping": servo.damping[0],
            "rotation_stiffness": servo.stiffness[2],
            "rotation_damping": servo.damping[2],
        },
        "runtime_s": runtime,
        "processes": args.jobs,
    }
    args.out_dir.mkdir(parents=True, exist_ok=True)
    stem = "controllers_unmanned_standstill"
    (args.out_dir / f"{stem}.json").write_text(json.dumps(report, indent=2) + "\n")
    (args.out_dir / f"{stem}.md").write_text(_standstill_markdown(report))
    print(_standstill_markdown(report))
    print(f"wrote {args.out_dir / f'{stem}.json'} and {args.out_dir / f'{stem}.md'}")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--env", default="bikesim/Bicycle-v0", help="gymnasium id of a bikesim environment")
    parser.add_argument("--params", default="benchmark", help="preset name or .toml/.json file")
    parser.add_argument("--mode", default=None, choices=MODES, help="contact mode (default: the env's)")
    parser.add_argument("--speeds", type=float, nargs="+", default=[float(v) for v in range(2, 11)])
    parser.add_argument("--episodes", type=int, default=100, help="LQR balance episodes per speed")
    parser.add_argument(
        "--zero-episodes",
        type=int,
        nargs="+",
        default=[20],
        help="zero-action episodes per speed: one number for every speed, or one per --speeds entry",
    )
    parser.add_argument("--heading-speed", type=float, default=5.0)
    parser.add_argument("--heading-episodes", type=int, default=100)
    parser.add_argument("--jobs", type=int, default=2, help="worker processes")
    parser.add_argument(
        "--standstill",
        action="store_true",
        help="unmanned bicycle: evaluate the standstill task instead (--episodes, --zero-episodes)",
    )
    parser.add_argument(
        "--standstill-lean", type=float, default=STANDSTILL_LEAN, help="initial lean half-width [rad]"
    )
    parser.add_argument(
        "--standstill-probes",
        type=float,
        nargs="*",
        default=[0.001, 0.002, 0.003, 0.0035, 0.004, 0.0045, 0.005],
        help="fixed initial leans [rad] from rest, one episode each, around the recovery bound",
    )
    parser.add_argument("--out-dir", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    if args.standstill:
        if args.env != UNMANNED_ENV:
            parser.error(f"--standstill: only for --env {UNMANNED_ENV}")
        if len(args.zero_episodes) != 1:
            parser.error("--standstill: give one --zero-episodes number")
        return _standstill_main(args)
    if len(args.zero_episodes) not in (1, len(args.speeds)):
        parser.error("--zero-episodes: give one number or one per --speeds entry")
    zero_episodes = (
        args.zero_episodes * len(args.speeds) if len(args.zero_episodes) == 1 else args.zero_episodes
    )

    def chunks(controller: str, task: str, speed: float, n: int) -> list[Job]:
        return [
            (controller, task, speed, list(range(s, min(s + CHUNK, n))), args.params, args.mode, args.env, {})
            for s in range(0, n, CHUNK)
        ]

    jobs: list[Job] = []
    for v, n_zero in zip(args.speeds, zero_episodes, strict=True):
        jobs += chunks("lqr", "balance", v, args.episodes)
        jobs += chunks("zero", "balance", v, n_zero)
    jobs += chunks("lqr+heading", "heading", args.heading_speed, args.heading_episodes)
    jobs.sort(key=lambda j: j[0] == "zero")  # long jobs first

    rows, runtime = _run_jobs(jobs, args.jobs)

    def table(controller: str, task: str) -> dict[str, Any]:
        keys = sorted(k for k in rows if k[:2] == (controller, task))
        return {f"{k[2]:g}": _summary(rows[k]) for k in keys}

    params = resolve_parameters(args.params)
    if args.env == UNMANNED_ENV:
        params = frozen_parameters(params, MechanismParameters())
    open_loop = eigenvalues(params, args.speeds)
    balance = {"lqr": table("lqr", "balance"), "zero": table("zero", "balance")}
    lowest = min(s["success_rate"] for s in balance["lqr"].values())
    heading = HeadingController()
    probe = gymnasium.make(args.env, params=args.params, **({} if args.mode is None else {"mode": args.mode}))
    episode = _episode(probe)
    probe.close()
    report = {
        "generated_by": "scripts/train/evaluate_controllers.py",
        "env": args.env,
        "params": args.params,
        **episode,
        "lqr": {"q": list(DEFAULT_Q), "r": DEFAULT_R, "states": ["phi", "delta", "phidot", "deltadot"]},
        "heading_loop": {
            "k_psi": heading.k_psi,
            "yaw_rate_max": heading.yaw_rate_max,
            "lean_max": heading.lean_max,
        },
        "balance": balance,
        "heading": {"lqr+heading": table("lqr+heading", "heading")},
        "floors": {
            "lqr_balance_success_min": LQR_BALANCE_FLOOR,
            "lowest": lowest,
            "pass": lowest >= LQR_BALANCE_FLOOR,
        },
        "reference_critical_speeds": list(critical_speeds(params)),
        "open_loop_max_real": {
            f"{v:g}": float(np.max(ev.real)) for v, ev in zip(args.speeds, open_loop, strict=True)
        },
        "runtime_s": runtime,
        "processes": args.jobs,
    }
    args.out_dir.mkdir(parents=True, exist_ok=True)
    stem = "controllers_unmanned" if args.env == UNMANNED_ENV else "controllers"
    (args.out_dir / f"{stem}.json").write_text(json.dumps(report, indent=2) + "\n")
    (args.out_dir / f"{stem}.md").write_text(_markdown(report))
    print(_markdown(report))
    print(f"wrote {args.out_dir / f'{stem}.json'} and {args.out_dir / f'{stem}.md'}")
    return 0 if report["floors"]["pass"] else 1


if __name__ == "__main__":
    sys.exit(main())
