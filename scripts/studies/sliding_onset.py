"""Onset of sliding on a slowly accelerated circle: §V closed form vs model vs MuJoCo.

    python scripts/studies/sliding_onset.py [--quick]

Issue #6 item 5.  The vehicle turns on a circle of constant steer δ while a constant rear
drive force ramps its speed; at some lateral acceleration a_y = u r an axle starts to
slide.  Three answers are put side by side:

* the closed form of :func:`bikesim.vehicles.sliding.circle_onset` (exact onset);
* the §V model simulated by :func:`bikesim.vehicles.sliding_sim.simulate` through the onset;
* MuJoCo (:class:`bikesim.vehicles.VehicleSimulation`, fast contact mode).

Two cases: a slow ramp (the seed's free-rolling wheels in the limit; the front slides
first: understeer) and a fast ramp above :func:`~bikesim.vehicles.sliding.balanced_ramp`
(rear traction uses up the rear friction circle; the rear slides first: oversteer).

The main MuJoCo vehicle is the **three-wheeler** preset: three contacts on a rigid
chassis are statically determinate, and its single steered front wheel on the centre line
*is* the single-track front axle of §V.  Four contacts on a rigid chassis are not, and
the car's two Ackermann front wheels are only approximately one axle; the car runs as a
third case (slow ramp) for comparison.  To meet §V's other hypotheses the presets are
changed with :func:`dataclasses.replace` (no model code here):
chassis centre of mass 1 mm above the ground (a planar model: no load transfer), wheel
spin inertia a tenth of the preset's (§V.A.1 neglects wheel inertia), friction f = 0.5.
The single-track parameters (m, I, a, b) are computed from the compiled MuJoCo model.

The onset in the simulations is the first time an axle's lateral slip speed exceeds
``--threshold`` (MuJoCo's soft contacts creep by ~1 mm/s before sliding); the same rule
is applied to the §V model's run.  Writes ``docs/results/sliding_onset.{json,md}``,
``docs/figures/sliding_yaw.png`` and the tables section of ``docs/vehicles_kinematics.md``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import platform
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from bikesim.vehicles import VEHICLE_PRESETS, VehicleParameters, VehicleSimulation, sliding_sim
from bikesim.vehicles import sliding as sl
from bikesim.vehicles.sliding_mujoco import com_height, run_mujoco, single_track_of, steer_inputs

FloatArray = NDArray[np.float64]
ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "docs" / "results"
FIGURES = ROOT / "docs" / "figures"
DOC = ROOT / "docs" / "vehicles_kinematics.md"
START, END = "<!-- sliding-onset:start -->", "<!-- sliding-onset:end -->"


def vehicle(friction: float, kind: str = "three-wheeler") -> VehicleParameters:
    """A preset brought to the §V hypotheses (see the module docstring)."""
    p = VEHICLE_PRESETS[kind]
    return dataclasses.replace(
        p, friction=friction, com_height=0.001, wheel_inertia_axle=0.1 * p.wheel_inertia_axle
    )


def run_model(
    p: sl.SingleTrackParameters, steer: float, speed0: float, drive: float, t_end: float, sample_dt: float
) -> dict[str, FloatArray]:
    run = sliding_sim.simulate(p, sl.rolling_velocity(p, speed0, steer), t_end, steer, drive, dt=sample_dt)
    full = p.friction * np.array([p.front_load, p.rear_load])
    return {
        "t": run.t,
        "u": run.state[:, 3],
        "r": run.state[:, 5],
        "slip_front": run.slips[:, 0],
        "slip_rear": run.slips[:, 1],
        "use_front": np.abs(run.forces[:, 0]) / full[0],
        "use_rear": np.hypot(run.forces[:, 1], drive) / full[1],
        "onset_front": np.array(run.onset_time("front") or math.nan),
        "onset_rear": np.array(run.onset_time("rear") or math.nan),
    }


def first_crossing(run: dict[str, FloatArray], key: str, level: float) -> dict[str, float] | None:
    """Time and |a_y| = |u r| when ``|run[key]|`` first reaches ``level`` (linear
    interpolation between samples); None if it never does."""
    x = np.abs(run[key])
    above = np.nonzero(x >= level)[0]
    if not above.size:
        return None
    i = int(above[0])
    ay = np.abs(run["u"] * run["r"])
    if i == 0:
        return {"t": float(run["t"][0]), "ay": float(ay[0])}
    w = (level - x[i - 1]) / (x[i] - x[i - 1])
    return {
        "t": float(run["t"][i - 1] + w * (run["t"][i] - run["t"][i - 1])),
        "ay": float(ay[i - 1] + w * (ay[i] - ay[i - 1])),
    }


def onsets(run: dict[str, FloatArray], utilization: float, slip: float) -> dict[str, Any]:
    """Per axle, the onset by force (friction utilization reaching ``utilization``) and by
    slip (lateral slip speed reaching ``slip``); the first axle by force."""
    out: dict[str, Any] = {}
    for axle in sl.AXLES:
        out[axle] = {
            "force": first_crossing(run, f"use_{axle}", utilization),
            "slip": first_crossing(run, f"slip_{axle}", slip),
        }
    times = {a: (out[a]["force"] or {}).get("t", math.inf) for a in sl.AXLES}
    out["first"] = min(times, key=lambda a: times[a])
    return out


def measured_ramp(run: dict[str, FloatArray], t_before: float) -> float:
    """Slope of u(t) [m/s²] over the no-slip phase (from 0.1 s to ``t_before``)."""
    sel = (run["t"] > 0.1) & (run["t"] < t_before)
    return float(np.polyfit(run["t"][sel], run["u"][sel], 1)[0])


def case(
    name: str,
    params: VehicleParameters,
    p: sl.SingleTrackParameters,
    steer: float,
    ramp: float,
    speed0: float,
    after: float,
    threshold: float,
    utilization: float,
    sample_dt: float,
) -> tuple[dict[str, Any], dict[str, dict[str, FloatArray]]]:
    onset = sl.circle_onset(p, steer, ramp)
    u_first = onset.speed(p, onset.first)
    t_onset = (u_first - speed0) / ramp
    t_end = t_onset + after
    model = run_model(p, steer, speed0, onset.drive, t_end, sample_dt)
    mj = run_mujoco(params, steer, speed0, onset.drive, t_end, sample_dt)
    result: dict[str, Any] = {
        "case": name,
        "vehicle": params.kind,
        "steer_inputs_deg": [math.degrees(a) for a in steer_inputs(params, steer)],
        "com_height_total": com_height(VehicleSimulation(params)),
        "single_track": dataclasses.asdict(p),
        "steer_deg": math.degrees(steer),
        "ramp": ramp,
        "drive_force": onset.drive,
        "speed0": speed0,
        "closed_form": {
            "front_ay": onset.front_lateral_acceleration,
            "rear_ay": onset.rear_lateral_acceleration,
            "first": onset.first,
            "behaviour": onset.behaviour,
            "onset_time": t_onset,
        },
        "model": {"exact_onset_time": float(model.pop("onset_" + onset.first))},
        "mujoco": {
            "ramp_measured": measured_ramp(mj, 0.9 * t_onset),
            "wall_s": float(mj.pop("wall_s")),
        },
    }
    model.pop("onset_front" if onset.first == "rear" else "onset_rear")
    for label, run in (("model", model), ("mujoco", mj)):
        result[label].update(onsets(run, utilization, threshold))
    first = onset.first
    ay_closed = onset.front_lateral_acceleration if first == "front" else onset.rear_lateral_acceleration
    for label in ("model", "mujoco"):
        for criterion in ("force", "slip"):
            measured = result[label][first][criterion]
            result[label][f"first_ay_rel_error_{criterion}"] = (
                None if measured is None else (measured["ay"] - ay_closed) / ay_closed
            )
    t_mj = (result["mujoco"][first]["force"] or {"t": math.inf})["t"]
    after_onset = mj["t"] > t_mj
    before = (mj["t"] > 0.1) & ~after_onset
    result["mujoco"]["before_onset_fraction_samples_wheel_without_load"] = float(
        np.mean(mj["min_load"][before] < 1.0)
    )
    result["mujoco"]["after_onset"] = {
        "fraction_samples_wheel_without_load": float(np.mean(mj["min_load"][after_onset] < 1.0))
        if after_onset.any()
        else 0.0,
        "max_chassis_rise_m": max(0.0, float(np.max(mj["height"][after_onset]) - params.wheel_radius))
        if after_onset.any()
        else 0.0,
    }
    return result, {"model": model, "mujoco": mj}


def plot(
    runs: dict[str, dict[str, dict[str, FloatArray]]],
    results: list[dict[str, Any]],
    steer: float,
    L: float,
    path: Path,
) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, len(results), figsize=(6.0 * len(results), 7.0), sharex="col")
    axes = np.atleast_2d(axes).reshape(2, len(results))
    kappa = math.tan(steer) / L
    for col, res in enumerate(results):
        t0 = res["closed_form"]["onset_time"]
        for label, style in (("model", "-"), ("mujoco", "--")):
            run = runs[res["case"]][label]
            t = run["t"] - t0
            axes[0, col].plot(
                t, run["r"], style, label=f"yaw rate, {'§V model' if label == 'model' else 'MuJoCo'}"
            )
            axes[1, col].plot(
                t, run["r"] / (kappa * run["u"]), style, label="§V model" if label == "model" else "MuJoCo"
            )
        run = runs[res["case"]]["model"]
        axes[0, col].plot(
            run["t"] - t0, kappa * run["u"], ":", color="k", label="kinematic u tan δ / L (model)"
        )
        axes[1, col].axhline(1.0, color="k", lw=0.8, ls=":")
        axes[0, col].set_title(
            f"ramp {res['ramp']:.3g} m/s²: the {res['closed_form']['first']} slides first "
            f"({res['closed_form']['behaviour']})",
            fontsize=10,
        )
        axes[1, col].set_xlim(-min(t0, 3.0), None)
        axes[1, col].set_xlabel("time since the closed-form onset [s]")
        axes[0, col].set_ylabel("yaw rate r [rad/s]")
        axes[1, col].set_ylabel("r / (u tan δ / L)")
        for ax in axes[:, col]:
            ax.axvline(0.0, color="grey", lw=0.8)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
    fig.suptitle(f"Yaw behaviour after the onset of sliding, δ = {math.degrees(steer):.0f}° (seed §V)")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def markdown(data: dict[str, Any]) -> str:
    st = data["single_track"]

    def cell(onset: dict[str, float] | None) -> str:
        return "never" if onset is None else f"{onset['ay']:.4f}"

    lines = [
        "# Onset of sliding on a slowly accelerated circle (issue #6, item 5)",
        "",
        "Generated by `scripts/studies/sliding_onset.py`; see `docs/vehicles_kinematics.md`.",
        "",
        f"Vehicle (first two cases): MuJoCo three-wheeler, as a single track m = {st['mass']:.4g} kg, "
        f"I = {st['yaw_inertia']:.4g} kg m², a = {st['a']:.4g} m (CoM to front axle), b = {st['b']:.4g} m "
        f"(CoM to rear axle), f = {st['friction']:.3g}; steer δ = {data['steer_deg']:.3g}°.  "
        f"Slow-ramp limit of the closed form: front {data['slow_limit']['front_ay']:.4f} m/s² "
        f"(f g cos δ), rear {data['slow_limit']['rear_ay']:.4f} m/s² (f g); balanced ramp "
        f"{data['balanced_ramp']:.4g} m/s².",
        "",
        f"Onset by force: the axle's friction force reaches {data['utilization']:g} f N (the closed form's "
        f"definition, |F| = f N); by slip: its lateral slip speed reaches {data['threshold']:g} m/s.  "
        "a_y = |u r| [m/s²] at the onset.",
        "",
        "| case | ramp [m/s²] | D [N] | axle | closed form | §V model, force | MuJoCo, force "
        "| MuJoCo − closed form | §V model, slip | MuJoCo, slip | first: closed form / model / MuJoCo |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for res in data["cases"]:
        cf = res["closed_form"]
        for axle in sl.AXLES:
            closed = cf[f"{axle}_ay"]
            mj = res["mujoco"][axle]["force"]
            err = "—" if mj is None else f"{100 * (mj['ay'] - closed) / closed:+.2f} %"
            firsts = (
                f"{cf['first']} / {res['model']['first']} / {res['mujoco']['first']}"
                if axle == "front"
                else ""
            )
            mark = " (first)" if axle == cf["first"] else ""
            model, mujoco_slip = res["model"][axle], res["mujoco"][axle]["slip"]
            lines.append(
                f"| {res['case']} | {res['ramp']:.4g} | {res['drive_force']:.4g} | {axle}{mark} "
                f"| {closed:.4f} | {cell(model['force'])} | {cell(mj)} | {err} | {cell(model['slip'])} "
                f"| {cell(mujoco_slip)} | {firsts} |"
            )
    lines += [
        "",
        "Only the first onset of each case is the comparison: after it the closed form (which assumes",
        "that nothing slides yet) no longer describes the vehicle; its column gives the value it would",
        "have.  The slip criterion fires later than the force criterion in both the model and MuJoCo",
        "(the slip needs time to grow), by about the same amount in both.  A force onset without a",
        "slip onset (MuJoCo's rear in the understeer case) is the friction utilization touching 1",
        "while the loads bounce (see the lift-off note in `docs/vehicles_kinematics.md`).",
        "",
        "| case | MuJoCo vehicle (single track m, I, a, b) | ramp measured in MuJoCo [m/s²] | samples with a "
        "wheel unloaded, before / after the onset | max chassis rise after it [mm] | MuJoCo wall [s] |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for res in data["cases"]:
        mj, st = res["mujoco"], res["single_track"]
        lines.append(
            f"| {res['case']} | {res['vehicle']} ({st['mass']:.4g} kg, {st['yaw_inertia']:.4g} kg m², "
            f"{st['a']:.4g} m, {st['b']:.4g} m) | {mj['ramp_measured']:.4g} | "
            f"{100 * mj['before_onset_fraction_samples_wheel_without_load']:.0f} % / "
            f"{100 * mj['after_onset']['fraction_samples_wheel_without_load']:.0f} % | "
            f"{1000 * mj['after_onset']['max_chassis_rise_m']:.1f} | {mj['wall_s']:.1f} |"
        )
    return "\n".join(lines) + "\n"


def git_revision() -> str | None:
    try:
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True, check=True
        )
    except (OSError, subprocess.CalledProcessError):
        return None
    return out.stdout.strip()


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steer-deg", type=float, default=20.0)
    ap.add_argument("--friction", type=float, default=0.5)
    ap.add_argument("--slow-ramp", type=float, default=0.05, help="understeer case ramp [m/s²]")
    ap.add_argument("--fast-factor", type=float, default=1.3, help="oversteer ramp / balanced ramp")
    ap.add_argument(
        "--utilization", type=float, default=0.999, help="|F| / (f N) of an onset (force criterion)"
    )
    ap.add_argument("--threshold", type=float, default=0.005, help="lateral slip speed of an onset [m/s]")
    ap.add_argument("--sample-dt", type=float, default=0.005, help="sampling interval [s]")
    ap.add_argument("--quick", action="store_true", help="a faster slow ramp (0.2 m/s²), for a smoke run")
    ap.add_argument("--out", type=Path, default=OUT)
    ap.add_argument("--figures", type=Path, default=FIGURES)
    ap.add_argument(
        "--doc", type=Path, default=DOC, help="markdown file whose marked section gets the tables"
    )
    args = ap.parse_args(argv)

    params = vehicle(args.friction)
    steer = math.radians(args.steer_deg)
    p = single_track_of(VehicleSimulation(params))
    slow = 0.2 if args.quick else args.slow_ramp
    balanced = sl.balanced_ramp(p, steer)
    fast = args.fast_factor * balanced
    # Start at 70 % of the first onset's a_y (slow ramp) and at 2 m/s below it (fast ramp).
    onset_slow = sl.circle_onset(p, steer, slow)
    u_slow = onset_slow.speed(p, onset_slow.first)
    onset_fast = sl.circle_onset(p, steer, fast)
    u_fast = onset_fast.speed(p, onset_fast.first)
    specs = [
        ("understeer", slow, math.sqrt(0.7) * u_slow, 4.0),
        ("oversteer", fast, max(0.5, u_fast - 1.5), 1.5),
    ]
    car = vehicle(args.friction, "car")
    p_car = single_track_of(VehicleSimulation(car))
    onset_car = sl.circle_onset(p_car, steer, slow)
    u_car = onset_car.speed(p_car, onset_car.first)
    cases = [(name, params, p, *rest) for name, *rest in specs]
    cases.append(("car (Ackermann), slow ramp", car, p_car, slow, math.sqrt(0.7) * u_car, 4.0))
    results, runs = [], {}
    for name, vehicle_params, st, ramp, speed0, after in cases:
        res, r = case(
            name,
            vehicle_params,
            st,
            steer,
            ramp,
            speed0,
            after,
            args.threshold,
            args.utilization,
            args.sample_dt,
        )
        results.append(res)
        runs[name] = r
        err = res["mujoco"]["first_ay_rel_error_force"]
        first = res["closed_form"]["first"]
        print(f"{name}: closed form {first} first; MuJoCo {res['mujoco']['first']} first, a_y error {err}")

    data = {
        "script": "scripts/studies/sliding_onset.py",
        "argv": list(sys.argv[1:] if argv is None else argv),
        "mujoco": mujoco.__version__,
        "python": platform.python_version(),
        "git": git_revision(),
        "vehicle": dataclasses.asdict(params),
        "single_track": dataclasses.asdict(p),
        "steer_deg": args.steer_deg,
        "threshold": args.threshold,
        "utilization": args.utilization,
        "balanced_ramp": balanced,
        "slow_limit": {
            "front_ay": sl.circle_onset(p, steer).front_lateral_acceleration,
            "rear_ay": sl.circle_onset(p, steer).rear_lateral_acceleration,
        },
        "cases": results,
    }
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "sliding_onset.json").write_text(json.dumps(data, indent=2) + "\n")
    table = markdown(data)
    (args.out / "sliding_onset.md").write_text(table)
    if args.doc.exists():
        text = args.doc.read_text()
        if START in text and END in text:
            head, rest = text.split(START, 1)
            _, tail = rest.split(END, 1)
            body = table.split("\n", 4)[4]  # without the title and the "Generated by" line
            args.doc.write_text(f"{head}{START}\n{body}{END}{tail}")
    plotted = [r for r in results if r["vehicle"] == params.kind]
    plot(runs, plotted, steer, p.wheelbase, args.figures / "sliding_yaw.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
