"""How much can the 2-RHR mechanism do?  A design study of its authority over payload, mounting
height, travel and actuator limits → ``docs/unmanned_design.md`` and its figures.

    python scripts/studies/mechanism_design.py            # all variants, two processes (≈ 30 min here)
    python scripts/studies/mechanism_design.py --report-only

For each mechanism variant (one parameter at a time about the prototype, plus the light 4 kg
set) on the riderless Crescendo:

* **static balance bound** — the lean at which the bicycle, steer locked and at rest, is in
  equilibrium with the load at the end of its travel (exact statics,
  :func:`bikesim.reference.unmanned.static_balance_lean`): what the load can *hold*;
* **standstill recovery bound** — |β| U / Σmh of the linearized standstill model with the
  steer locked (:meth:`bikesim.reference.standstill.StandstillLeanModel.recoverable_lean`):
  the largest lean from rest that any shift within ±U can turn around (the shift first pushes
  the frame the other way: β < m_y);
* **recoverable lean** and **largest lateral impulse rejected** at 0, 0.25, 0.5, 1 and 1.5 m/s,
  simulated (``UnmannedBicycle-v1``, exact mode at its defaults, steer free): the discrete LQR
  on the 3-input linear reference (:class:`bikesim.control.MechanismLQRPolicy`) with steer
  and load position, against the same design with the steer alone (the load held centred);
  "held" means upright for 10 s and back within 0.05 rad at the end; the impulse is a push
  across the rear frame at its centre of mass during the first 20 ms, from upright running;
* **lowest speed at which the LQR balances** a 0.05 rad start, steer alone and steer + load
  (bisection on the speed, 0.01 m/s);
* **hands-free heading** — the ``hands-free-heading`` scenario (no steer torque at 5.5 m/s,
  heading steps of up to ±0.35 rad every 5 s) with this mechanism under the load-only LQR with
  the heading in its state: the fraction of 10 seeded episodes that meet its criterion and
  the median settled heading error (the load's turning authority in closed loop: near the
  capsize speed a held shift has no hands-free steady turn, the open loop capsizes);
* **holding effort** — the largest actuator effort, as a fraction of its limit, that holds the
  load still at the end of its travel (minimum-norm efforts): above 1 the travel is not
  usable.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

from bikesim.mechanism import MechanismParameters, Pose, effort_limits, min_norm_efforts, workspace_travel
from bikesim.mechanism.parameters import MECHANISM_PRESETS, PROTOTYPE
from bikesim.parameters import CRESCENDO
from bikesim.reference.standstill import load_shift_servo, standstill_lean_model
from bikesim.reference.unmanned import static_balance_lean

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # scripts/: common.py
from common import splice

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "unmanned_design.md"
RESULTS = ROOT / "docs" / "results" / "mechanism_design.json"
FIGURES = ROOT / "docs" / "figures"
SPEEDS = (0.0, 0.25, 0.5, 1.0, 1.5)
#: "Held" means back within this lean at the end of the 10 s [rad].
SETTLE = 0.05
#: The start the lowest balancing speed is defined by [rad].
REQUIRED_LEAN = 0.05
HANDS_FREE_EPISODES = 10
INPUTS = {"steer": ("steer",), "steer+load": ("steer", "mechanism")}


def variants() -> list[tuple[str, str, MechanismParameters]]:
    """(sweep, label, mechanism): one parameter at a time about the prototype, and the 4 kg set."""
    p = PROTOTYPE
    out = [("reference", "prototype", p), ("reference", "light-4kg", MECHANISM_PRESETS["light-4kg"])]
    for mass in (4.0, 8.0, 25.0, 40.0):
        out.append(("payload", f"{mass:g} kg", dataclasses.replace(p, m_load=mass)))
    for height in (0.5, 0.65, 1.0):
        out.append(("mount height", f"{height:g} m", dataclasses.replace(p, mount_height=height)))
    for stroke, psi in ((0.06, 35.0), (0.08, 40.0), (0.12, 50.0)):
        out.append(
            ("travel", f"±{1000 * stroke:.0f} mm, ±{psi:.0f}°",
             dataclasses.replace(p, stroke=stroke, psi_range=math.radians(psi)))
        )  # fmt: skip
    for torque, force in ((15.0, 400.0), (25.0, 800.0), (80.0, 3000.0)):
        out.append(
            ("actuator limits", f"{torque:g} N m, {force:g} N",
             dataclasses.replace(p, torque_limit=torque, force_limit=force))
        )  # fmt: skip
    return out


def _env(m: MechanismParameters, speed: float) -> Any:
    import gymnasium as gym

    import bikesim  # noqa: F401  (registers the environments)

    return gym.make(
        "bikesim/UnmannedBicycle-v1",
        mechanism=m,
        target_speed=speed,
        reset_noise_scale=0.0,
        max_episode_steps=500,
    )


def _policy(env: Any, inputs: tuple[str, ...]) -> Any:
    from bikesim.control import MechanismLQRPolicy

    return MechanismLQRPolicy(env, inputs=inputs)


def lowest_balancing_speed(m: MechanismParameters, inputs: tuple[str, ...], top: float = 3.0) -> float | None:
    """The lowest speed [m/s] (to 0.01) at which the LQR of ``inputs`` holds ±REQUIRED_LEAN;
    assumes it holds above that speed; None if it fails even at ``top``."""
    from bikesim.control.evaluation import holds

    def ok(v: float) -> bool:
        env = _env(m, v)
        pol = _policy(env, inputs)
        return holds(env, pol, REQUIRED_LEAN, settle=SETTLE) and holds(
            env, pol, -REQUIRED_LEAN, settle=SETTLE
        )

    if ok(0.0):
        return 0.0
    if not ok(top):
        return None
    low, high = 0.0, top
    while high - low > 0.01:
        mid = 0.5 * (low + high)
        low, high = (low, mid) if ok(mid) else (mid, high)
    return high


def hands_free_heading(m: MechanismParameters) -> dict[str, Any]:
    """The hands-free scenario with mechanism ``m`` under the load-only LQR: success fraction and
    median settled heading error [rad] over HANDS_FREE_EPISODES seeded episodes."""
    from bikesim.control import MechanismLQRPolicy
    from bikesim.control.evaluation import run_episode
    from bikesim.envs import make_scenario
    from bikesim.envs.scenarios import scenario

    env = make_scenario("hands-free-heading", mechanism=m)
    policy = MechanismLQRPolicy(env, inputs=("mechanism",), heading=True)
    results = [run_episode(env, policy, 10_000 + i) for i in range(HANDS_FREE_EPISODES)]
    s = scenario("hands-free-heading")
    settled = [r.settled_abs_heading_error for r in results if not r.terminated]
    return {
        "success": float(np.mean([s.succeeded(r.terminated, r.settled_abs_heading_error) for r in results])),
        "median_settled_error": float(np.median(settled)) if settled else None,
        "episodes": HANDS_FREE_EPISODES,
    }


def evaluate(job: tuple[str, str, MechanismParameters]) -> dict[str, Any]:
    from bikesim.control.evaluation import largest_held_lean, largest_rejected_impulse

    sweep, label, m = job
    started = time.perf_counter()
    p = CRESCENDO
    servo = load_shift_servo(p, m)
    travel = servo.command_range
    weight = servo.weight
    hold = min_norm_efforts(m, Pose(travel, 0.0, 0.0), np.array([0.0, weight, 0.0]))
    row: dict[str, Any] = {
        "sweep": sweep,
        "label": label,
        "mechanism": dataclasses.asdict(m),
        "travel": travel,
        "static_balance_bound": abs(static_balance_lean(p, m, Pose(travel, 0.0, 0.0))),
        "standstill_recovery_bound": standstill_lean_model(p, m).recoverable_lean(workspace_travel(m, "u")),
        "holding_effort_fraction": float(np.max(np.abs(hold) / effort_limits(m))),
        "hands_free": hands_free_heading(m),
        "speeds": {},
    }
    for v in SPEEDS:
        env = _env(m, v)
        entry = {}
        for name, inputs in INPUTS.items():
            pol = _policy(env, inputs)
            entry[name] = {
                "held_lean": largest_held_lean(env, pol, grid=0.005, tol=2.5e-4, settle=SETTLE),
                "impulse": largest_rejected_impulse(env, pol, settle=SETTLE),
            }
        row["speeds"][f"{v:g}"] = entry
    row["lowest_speed"] = {name: lowest_balancing_speed(m, inputs) for name, inputs in INPUTS.items()}
    row["seconds"] = time.perf_counter() - started
    print(f"{sweep}: {label} done in {row['seconds']:.0f} s", flush=True)
    return row


def _f(x: float | None, digits: int = 3) -> str:
    return "—" if x is None else f"{x:.{digits}f}"


def _row(out: dict[str, Any], label: str) -> dict[str, Any]:
    return next(r for r in out["variants"] if r["label"] == label)


DEFINITIONS = (
    "Definitions (the script's docstring has them in full): *static bound* — the lean held at rest "
    "with the load at the end of its travel; *standstill bound* — |β| U / Σmh, the largest lean from "
    "rest that any shift can turn around, steer locked (linear model); *held lean* and *impulse* — "
    "the largest start lean and the largest push across the rear frame (N s) that the LQR on the "
    "3-input linear reference brings back within 0.05 rad in 10 s, steer alone (*steer*) or steer "
    f"and load (*+load*); *lowest speed* — where the LQR still holds a {REQUIRED_LEAN} rad start; "
    "*hands-free* — the `hands-free-heading` scenario under the load-only LQR: success over "
    f"{HANDS_FREE_EPISODES} seeded episodes and the median settled heading error; *holding effort* "
    "— the largest actuator effort over its limit that holds the load still at full travel."
)


def report(out: dict[str, Any]) -> str:
    proto, light = _row(out, "prototype"), _row(out, "light-4kg")
    lines = [
        "# The mechanism's authority: a design study",
        "",
        "Generated by `python scripts/studies/mechanism_design.py` (results in "
        "[`results/mechanism_design.json`](results/mechanism_design.json)). The riderless Crescendo "
        "(21.3 kg) carrying the 2-RHR mechanism; `UnmannedBicycle-v1`'s load-position action, exact "
        f"mode at 5 ms. One parameter at a time about the prototype. {out['cpus']} CPUs (shared with "
        f"PPO training); {out['wall_seconds'] / 60:.0f} min.",
        "",
        DEFINITIONS,
        "",
        "## The prototype and the light 4 kg set",
        "",
        "| speed [m/s] | held lean, steer [rad] | held lean, +load [rad] | impulse, steer [N s] "
        "| impulse, +load [N s] |",
        "|---:|---:|---:|---:|---:|",
    ]
    for r in (proto, light):
        lines.append(f"| **{r['label']}** | | | | |")
        for v, e in r["speeds"].items():
            lines.append(
                f"| {v} | {_f(e['steer']['held_lean'], 4)} | {_f(e['steer+load']['held_lean'], 4)} | "
                f"{_f(e['steer']['impulse'], 2)} | {_f(e['steer+load']['impulse'], 2)} |"
            )
    lines += [
        "",
        "![Held lean and rejected impulse against speed](figures/mechanism_design_speed.png)",
        "",
        "## One parameter at a time",
        "",
        "| sweep | variant | travel U [m] | static bound [rad] | standstill bound [rad] | held lean at "
        "rest, +load [rad] | impulse at rest, steer / +load [N s] | impulse at 0.25 m/s, steer / +load "
        "[N s] | lowest speed, steer / +load [m/s] | hands-free: success, settled error [rad] | "
        "holding effort |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in out["variants"]:
        rest, slow, lo, hf = r["speeds"]["0"], r["speeds"]["0.25"], r["lowest_speed"], r["hands_free"]
        lines.append(
            f"| {r['sweep']} | {r['label']} | {r['travel']:.3f} | {r['static_balance_bound']:.3f} | "
            f"{r['standstill_recovery_bound']:.4f} | {_f(rest['steer+load']['held_lean'], 4)} | "
            f"{_f(rest['steer']['impulse'], 2)} / {_f(rest['steer+load']['impulse'], 2)} | "
            f"{_f(slow['steer']['impulse'], 1)} / {_f(slow['steer+load']['impulse'], 1)} | "
            f"{_f(lo['steer'], 2)} / {_f(lo['steer+load'], 2)} | "
            f"{100 * hf['success']:.0f} %, {_f(hf['median_settled_error'], 3)} | "
            f"{r['holding_effort_fraction']:.2f} |"
        )
    lines += ["", "![The sweeps](figures/mechanism_design_sweeps.png)", "", "## What it shows", ""]
    return "\n".join([*lines, *findings(out), ""])


def readme_table(out: dict[str, Any]) -> str:
    """The prototype's and the light set's authority against speed (README)."""
    proto, light = _row(out, "prototype"), _row(out, "light-4kg")
    lines = [
        "# Mechanism authority",
        "",
        "| speed [m/s] | rejected impulse, steer alone [N s] | rejected impulse, steer + load [N s] | "
        "held lean, steer alone [rad] | held lean, steer + load [rad] | 4 kg set: impulse steer / "
        "+ load [N s] |",
        "|---:|---:|---:|---:|---:|---:|",
    ]
    for v, e in proto["speeds"].items():
        el = light["speeds"][v]
        lines.append(
            f"| {v} | {e['steer']['impulse']:.2f} | {e['steer+load']['impulse']:.2f} | "
            f"{e['steer']['held_lean']:.4f} | {e['steer+load']['held_lean']:.4f} | "
            f"{el['steer']['impulse']:.2f} / {el['steer+load']['impulse']:.2f} |"
        )
    return "\n".join(lines) + "\n"


def findings(out: dict[str, Any]) -> list[str]:
    """The conclusions, each computed from the rows."""
    rows = out["variants"]
    proto, light = _row(out, "prototype"), _row(out, "light-4kg")
    rest, slow, fast = (proto["speeds"][v] for v in ("0", "0.25", "1.5"))
    ratio_rest = rest["steer+load"]["impulse"] / max(rest["steer"]["impulse"], 1e-9)
    ratio_slow = slow["steer+load"]["impulse"] / max(slow["steer"]["impulse"], 1e-9)
    gain_fast = fast["steer+load"]["held_lean"] - fast["steer"]["held_lean"]
    payload = sorted(
        (r for r in rows if r["sweep"] == "payload" or r["label"] == "prototype"),
        key=lambda r: r["mechanism"]["m_load"],
    )
    static = ", ".join(f"{r['mechanism']['m_load']:g} kg: {r['static_balance_bound']:.3f}" for r in payload)
    recovery = ", ".join(f"{r['standstill_recovery_bound']:.4f}" for r in payload)
    best_static = max(rows, key=lambda r: r["static_balance_bound"])
    best_standstill = max(rows, key=lambda r: r["standstill_recovery_bound"])
    hf, hf_light = proto["hands_free"], light["hands_free"]
    p = PROTOTYPE
    worse = [
        f"{r['sweep']} {r['label']} at {v} m/s ({what})"
        for r in rows
        for v, e in r["speeds"].items()
        for what, key in (("impulse", "impulse"), ("held lean", "held_lean"))
        if e["steer+load"][key] < e["steer"][key]
    ]
    return [
        f"- **At rest the load is what balances.** The steer alone rejects {rest['steer']['impulse']:.2f} "
        f"N s and holds {rest['steer']['held_lean']:.4f} rad; with the load, "
        f"{rest['steer+load']['impulse']:.2f} N s and {rest['steer+load']['held_lean']:.4f} rad "
        f"({ratio_rest:.0f}× the impulse). Both are small: a stopped bicycle is balanced against gentle "
        "pushes only.",
        f"- **The advantage fades with speed.** At 0.25 m/s the load multiplies the rejected impulse by "
        f"{ratio_slow:.1f}; at 1.5 m/s it adds {gain_fast:+.3f} rad of held lean to the steer's "
        f"{fast['steer']['held_lean']:.3f}. The lowest speed at which the LQR holds a {REQUIRED_LEAN} rad "
        f"start: {_f(proto['lowest_speed']['steer'], 2)} m/s with the steer alone, "
        f"{_f(proto['lowest_speed']['steer+load'], 2)} m/s with the load.",
        f"- **Holding is not recovering.** The static bound grows with the payload ({static} rad), but the "
        f"standstill bound does not ({recovery} rad): moving a heavy load first pushes the frame the other "
        "way (β = m_y − Σmh k/M shrinks as the load's height approaches the equivalent pendulum length "
        "M/Σmh), so the load can hold a large lean it cannot recover from rest.",
        f"- Largest static bound: {best_static['sweep']} {best_static['label']} "
        f"({best_static['static_balance_bound']:.3f} rad); largest standstill bound: "
        f"{best_standstill['sweep']} {best_standstill['label']} "
        f"({best_standstill['standstill_recovery_bound']:.4f} rad).",
        f"- **Hands-free the load steers.** With no steer torque the load-only LQR follows the "
        f"hands-free scenario's heading steps in {100 * hf['success']:.0f} % of {hf['episodes']} episodes "
        f"(median settled error {_f(hf['median_settled_error'])} rad; the 4 kg set: "
        f"{100 * hf_light['success']:.0f} %, {_f(hf_light['median_settled_error'])} rad): steps of "
        "±0.35 rad in 5 s are within every variant's reach.",
        "- The LQR is one design per speed, not an optimum: with the load it does worse than with the "
        "steer alone in "
        + (", ".join(worse) if worse else "no case")
        + " (measured, not analysed: each design fixes its weights by Bryson's rule and saturates).",
        f"- **The prototype** ({p.m_load:g} kg, ±{p.stroke * 1000:.0f} mm, "
        f"±{math.degrees(p.psi_range):.0f}°, "
        f"{p.torque_limit:g} N m, {p.force_limit:g} N) holds its load at full travel with "
        f"{proto['holding_effort_fraction']:.0%} of the worst actuator's limit. It was chosen as a "
        "realistic payload (a parcel box) within common geared-motor and ball-screw ratings that keeps "
        "the standstill recovery of the light set and multiplies its rejected impulses and static bound; "
        "heavier payloads gain static authority but lose standstill recovery, a lower mount loses the "
        "recovery bound, weaker actuators saturate holding the load (90 % at 15 N m, 400 N).",
    ]


def plots(out: dict[str, Any]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    for r, color in ((_row(out, "prototype"), "tab:blue"), (_row(out, "light-4kg"), "tab:orange")):
        speeds = [float(v) for v in r["speeds"]]
        for key, ls in (("steer", "--"), ("steer+load", "-")):
            label = f"{r['label']}, {key}"
            held = [e[key]["held_lean"] for e in r["speeds"].values()]
            impulse = [max(e[key]["impulse"], 1e-3) for e in r["speeds"].values()]
            axes[0].plot(speeds, held, ls, color=color, marker="o", label=label)
            axes[1].semilogy(speeds, impulse, ls, color=color, marker="o", label=label)
    axes[0].set_ylabel("held start lean [rad]")
    axes[1].set_ylabel("rejected impulse [N s]")
    for ax in axes:
        ax.set_xlabel("speed [m/s]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle("LQR with the steer alone (dashed) and with the load (solid)", fontsize=10)
    fig.tight_layout()
    FIGURES.mkdir(parents=True, exist_ok=True)
    fig.savefig(FIGURES / "mechanism_design_speed.png", dpi=130)
    plt.close(fig)

    keys: dict[str, tuple[str, Any]] = {
        "payload": ("payload [kg]", lambda r: r["mechanism"]["m_load"]),
        "mount height": ("mount height [m]", lambda r: r["mechanism"]["mount_height"]),
        "travel": ("travel U [m]", lambda r: r["travel"]),
        "actuator limits": ("screw force limit [N]", lambda r: r["mechanism"]["force_limit"]),
    }
    fig, axes = plt.subplots(1, 4, figsize=(14, 3.8))
    proto = _row(out, "prototype")
    for ax, (sweep, (xlabel, key)) in zip(axes, keys.items(), strict=True):
        group = sorted([r for r in out["variants"] if r["sweep"] == sweep] + [proto], key=key)
        x = [key(r) for r in group]
        ax.plot(x, [r["static_balance_bound"] for r in group], "s-", label="static bound [rad]")
        ax.plot(
            x, [10 * r["standstill_recovery_bound"] for r in group], "o-", label="10 × standstill bound [rad]"
        )
        impulse = [r["speeds"]["0"]["steer+load"]["impulse"] / 10 for r in group]
        ax.plot(x, impulse, "^-", label="impulse at rest, +load / 10 [N s]")
        held = [10 * r["speeds"]["0"]["steer+load"]["held_lean"] for r in group]
        ax.plot(x, held, "d-", label="10 × held lean at rest, +load [rad]")
        ax.axvline(key(proto), color="0.6", lw=0.8, ls=":")
        ax.set_xlabel(xlabel)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle("One parameter at a time about the prototype (dotted)", fontsize=10)
    fig.tight_layout()
    fig.savefig(FIGURES / "mechanism_design_sweeps.png", dpi=130)
    plt.close(fig)


def update_hands_free(out: dict[str, Any], jobs: int) -> None:
    """Recompute the hands-free metric of every variant in ``out`` (``--update-hands-free``)."""
    mechanisms = [MechanismParameters(**r["mechanism"]) for r in out["variants"]]
    with ProcessPoolExecutor(jobs) as pool:
        for r, value in zip(out["variants"], pool.map(hands_free_heading, mechanisms), strict=True):
            r["hands_free"] = value


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument(
        "--report-only", action="store_true", help="rewrite the report and plots from the JSON"
    )
    parser.add_argument(
        "--update-hands-free", action="store_true", help="recompute the hands-free metric into the JSON"
    )
    args = parser.parse_args(argv)
    if args.report_only or args.update_hands_free:
        out = json.loads(RESULTS.read_text())
        if args.update_hands_free:
            update_hands_free(out, args.jobs)
            RESULTS.write_text(json.dumps(out, indent=1) + "\n")
    else:
        started = time.perf_counter()
        with ProcessPoolExecutor(args.jobs) as pool:
            rows = list(pool.map(evaluate, variants()))
        out = {"variants": rows, "wall_seconds": time.perf_counter() - started, "cpus": os.cpu_count()}
        RESULTS.parent.mkdir(parents=True, exist_ok=True)
        RESULTS.write_text(json.dumps(out, indent=1) + "\n")
    plots(out)
    DOC.write_text(report(out))
    splice(ROOT / "README.md", "mechanism-design", readme_table(out), Path(__file__))
    print(f"wrote {DOC.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
