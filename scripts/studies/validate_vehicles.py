"""Validate the MuJoCo vehicles against the closed-form kinematics (issue #6, item 3).

For each vehicle, at 2 m/s and steer 2, 5, 8° (the seed's conditions, §VI.B) and beyond
(15, 25, 35°): coast 1 s from a no-slip start and measure, as means over the last 0.1 s,

* the instant rotation centre (the chassis's zero-velocity point, from the chassis
  velocity) against :func:`bikesim.vehicles.kinematics.instant_centre` of the wheels at the
  measured steer angles — error as a fraction of the wheelbase (goal ≤ 0.5 %);
* Ackermann steering: every wheel's slip speed (goal ≤ 1e-4 m/s), beside the predicted
  friction-lag creep (v_w²/R_w) × timestep, at the default timestep and at 0.05 ms;
* the wheel rolling speeds against the differential requirement (§IV.C–E);
* parallel steering (car, car-4ws): which wheels slip and how much, against §IV.E.2.a /
  §IV.F.2.a — each parallel pair's lateral slips add up to |ψ̇| t |sin δ| when the centre
  lies between its axes (:func:`bikesim.vehicles.kinematics.parallel_steering_slip`).

Writes docs/results/vehicles.json and docs/results/vehicles.md.

    python scripts/studies/validate_vehicles.py
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # scripts/: common.py
from common import provenance, splice

from bikesim.vehicles.kinematics import parallel_steering_slip
from bikesim.vehicles.measure import TurnMeasurement, measure_turn
from bikesim.vehicles.model import VehicleOptions
from bikesim.vehicles.parameters import KINDS, VEHICLE_PRESETS

ROOT = Path(__file__).resolve().parents[2]
RESULTS = ROOT / "docs" / "results"
SPEED = 2.0
STEERS_DEG = (2.0, 5.0, 8.0, 15.0, 25.0, 35.0)
DURATION = 1.0
WINDOW = 0.1
#: The issue's goals.
CENTRE_GOAL = 0.005
SLIP_GOAL = 1e-4
#: A finer timestep at which the creep (∝ timestep) is below the slip goal at 35°.
FINE_TIMESTEP = 0.00002
#: A wheel "slips" when its lateral slip exceeds this fraction of the largest one (parallel steering).
SLIP_SHARE = 0.1


DOC = ROOT / "docs" / "vehicles.md"


def _floats(values: Any) -> Any:
    return np.asarray(values, dtype=float).tolist()


def _creep(m: TurnMeasurement) -> float:
    """The largest predicted friction-lag creep (v_w² / R_w) dt = ψ̇² R_w dt over the wheels."""
    assert m.centre_closed_form is not None
    p = VEHICLE_PRESETS[m.kind]
    radii = [math.dist((w.x, w.y), m.centre_closed_form) for w in p.wheels(m.steer_measured)]
    return m.chassis_velocity[2] ** 2 * max(radii) * m.timestep


def _common(m: TurnMeasurement) -> dict[str, Any]:
    return {
        "kind": m.kind,
        "steering": m.steering,
        "steer_deg": math.degrees(m.steer),
        "timestep_s": m.timestep,
        "steer_commanded_rad": _floats(m.steer_commanded),
        "steer_measured_rad": _floats(m.steer_measured),
        "chassis_velocity": _floats(m.chassis_velocity),
        "centre_measured_m": None if m.centre_measured is None else _floats(m.centre_measured),
        "centre_closed_form_m": None if m.centre_closed_form is None else _floats(m.centre_closed_form),
        "closed_form_residual_m": m.closed_form_residual,
        "centre_error_over_wheelbase": m.centre_error,
        "wheels": list(m.wheel_names),
        "slip_measured_m_s": _floats(m.slip_measured),
        "slip_closed_form_m_s": _floats(m.slip_closed_form),
        "slip_speed_m_s": _floats(m.slip_speeds),
        "rolling_speed_m_s": _floats(m.rolling_speeds),
        "required_speed_m_s": _floats(m.required_speeds),
        "wheel_load_n": _floats(m.loads),
    }


def ackermann_row(kind: str, steer_deg: float, timestep: float) -> dict[str, Any]:
    m = measure_turn(
        VEHICLE_PRESETS[kind],
        math.radians(steer_deg),
        "ackermann",
        SPEED,
        DURATION,
        VehicleOptions(timestep=timestep),
        WINDOW,
    )
    row = _common(m)
    row.update(
        max_slip_m_s=float(np.max(m.slip_speeds)),
        predicted_creep_m_s=_creep(m),
        max_speed_error_m_s=float(np.max(np.abs(m.speed_errors))),
        centre_pass=bool(m.centre_error <= CENTRE_GOAL),
        slip_pass=bool(np.max(m.slip_speeds) <= SLIP_GOAL),
    )
    return row


def parallel_row(kind: str, steer_deg: float) -> dict[str, Any]:
    p = VEHICLE_PRESETS[kind]
    steer = math.radians(steer_deg)
    m = measure_turn(p, steer, "parallel", SPEED, DURATION, None, WINDOW)
    row = _common(m)
    lateral = np.abs(m.slip_measured[:, 0])
    names = list(m.wheel_names)
    yaw_rate = m.chassis_velocity[2]
    separation = p.track * abs(math.sin(steer))  # between the two parallel axes of a steered pair
    pairs = [("front_left", "front_right")] + ([("rear_left", "rear_right")] if kind == "car-4ws" else [])
    pair_ratio = {
        f"{a}+{b}": float((lateral[names.index(a)] + lateral[names.index(b)]) / (abs(yaw_rate) * separation))
        for a, b in pairs
    }
    row.update(
        slipping=[n for n, s in zip(names, lateral, strict=True) if s > SLIP_SHARE * lateral.max()],
        lateral_slip_m_s=_floats(lateral),
        pair_slip_over_closed_form=pair_ratio,
        consistency_m_s=float(np.max(np.abs(m.slip_measured - m.slip_closed_form))),
        speed_m_s=m.chassis_velocity[0],
    )
    if kind == "car":
        closed = parallel_steering_slip(p.wheelbase, p.track, steer)
        assert m.centre_measured is not None
        row.update(
            inner_rolling_centre_m=_floats(closed.inner_rolling_centre),
            outer_rolling_centre_m=_floats(closed.outer_rolling_centre),
            centre_between=bool(
                min(closed.inner_rolling_centre[1], closed.outer_rolling_centre[1])
                < m.centre_measured[1]
                < max(closed.inner_rolling_centre[1], closed.outer_rolling_centre[1])
            ),
        )
    return row


def markdown(result: dict[str, Any]) -> str:
    out = [
        "# Vehicles against the closed-form kinematics (generated by scripts/studies/validate_vehicles.py)",
        "",
        f"MuJoCo {result['mujoco']}, fast contact mode; {SPEED:g} m/s, coasting {DURATION:g} s "
        f"from a no-slip start, means over the last {WINDOW:g} s. Centre error: "
        "|measured − closed form| / wheelbase "
        f"(goal ≤ {CENTRE_GOAL:.1%}); slip: horizontal speed of each wheel's material contact point "
        f"(goal ≤ {SLIP_GOAL:g} m/s); creep: the friction-lag prediction max (v_w²/R_w) × timestep; speed "
        "error: max |rolling speed − differential requirement|.",
        "",
        "## Ackermann steering (axes through one point)",
        "",
        "| vehicle | steer [deg] | timestep [ms] | closed-form IRC (x, y) [m] | measured IRC (x, y) [m] "
        "| error / L | max slip [m/s] | creep [m/s] | speed error [m/s] | IRC goal | slip goal |",
        "|---|---:|---:|---|---|---:|---:|---:|---:|---|---|",
    ]
    for r in result["ackermann"]:
        cf, ms = r["centre_closed_form_m"], r["centre_measured_m"]
        out.append(
            f"| {r['kind']} | {r['steer_deg']:g} | {1e3 * r['timestep_s']:g} | ({cf[0]:.4f}, {cf[1]:.4f}) | "
            f"({ms[0]:.4f}, {ms[1]:.4f}) | {r['centre_error_over_wheelbase']:.2e} | "
            f"{r['max_slip_m_s']:.2e} | "
            f"{r['predicted_creep_m_s']:.2e} | {r['max_speed_error_m_s']:.1e} | "
            f"{'yes' if r['centre_pass'] else 'NO'} | {'yes' if r['slip_pass'] else 'NO'} |"
        )
    out += [
        "",
        "## Parallel steering (no common point: slip is forced)",
        "",
        "Lateral slip of each wheel (rear left, rear right, front left, front right); *slipping*: above "
        f"{SLIP_SHARE:.0%} of the largest. Pair ratio: the lateral slips of a parallel pair over "
        "|ψ̇| t |sin δ| (1 when the centre lies between the pair's axes, the least the kinematics allow). "
        "Consistency: max |measured slip − the closed-form slip of the measured chassis motion|. "
        "Car: the centre lies between the seed's I₁ and I₂ (rear and inner / outer front axes).",
        "",
        "| vehicle | steer [deg] | LS point (x, y) [m], residual [m] | measured IRC (x, y) [m] "
        "| lateral slip [m/s] | slipping | pair ratio | between I₁, I₂ | consistency [m/s] | speed [m/s] |",
        "|---|---:|---|---|---|---|---|---|---:|---:|",
    ]
    for r in result["parallel"]:
        cf, ms = r["centre_closed_form_m"], r["centre_measured_m"]
        slips = ", ".join(f"{s:.2e}" for s in r["lateral_slip_m_s"])
        ratios = ", ".join(f"{v:.4f}" for v in r["pair_slip_over_closed_form"].values())
        between = "-" if "centre_between" not in r else ("yes" if r["centre_between"] else "NO")
        out.append(
            f"| {r['kind']} | {r['steer_deg']:g} | ({cf[0]:.4f}, {cf[1]:.4f}), "
            f"{r['closed_form_residual_m']:.4f} "
            f"| ({ms[0]:.4f}, {ms[1]:.4f}) | {slips} | {', '.join(r['slipping'])} | {ratios} | {between} | "
            f"{r['consistency_m_s']:.1e} | {r['speed_m_s']:.3f} |"
        )
    s = result["summary"]
    out += [
        "",
        "## Summary",
        "",
        f"* IRC error, Ackermann, every run: max {s['max_centre_error']:.2e} of the wheelbase "
        f"(goal {CENTRE_GOAL:.1%}: {'met' if s['centre_goal_met'] else 'NOT met'} at every steer).",
        f"* Ackermann slip, default timestep ({1e3 * VehicleOptions().timestep:g} ms): goal met at "
        f"{s['slip_goal_met_default']} of {s['ackermann_runs_default']} runs; "
        f"worst {s['max_slip_default']:.2e} m/s. "
        f"At {1e3 * FINE_TIMESTEP:g} ms: met at {s['slip_goal_met_fine']} of {s['ackermann_runs_fine']}; "
        f"worst {s['max_slip_fine']:.2e} m/s.",
        f"* Parallel steering: slip present at the wheels listed; pair ratios {s['pair_ratio_min']:.4f} to "
        f"{s['pair_ratio_max']:.4f}.",
        f"* Wall-clock time of the whole validation: {s['wall_s']:.1f} s.",
        "",
    ]
    return "\n".join(out)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--out", type=Path, default=RESULTS, help="folder for vehicles.{json,md}")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    default_dt = VehicleOptions().timestep
    ackermann = [
        ackermann_row(kind, steer, dt)
        for dt in (default_dt, FINE_TIMESTEP)
        for kind in KINDS
        for steer in STEERS_DEG
    ]
    parallel = [parallel_row(kind, steer) for kind in ("car", "car-4ws") for steer in STEERS_DEG]
    default = [r for r in ackermann if r["timestep_s"] == default_dt]
    fine = [r for r in ackermann if r["timestep_s"] == FINE_TIMESTEP]
    ratios = [v for r in parallel for v in r["pair_slip_over_closed_form"].values()]
    result: dict[str, Any] = {
        **provenance(),
        "speed_m_s": SPEED,
        "duration_s": DURATION,
        "window_s": WINDOW,
        "presets": {
            k: {f: getattr(p, f) for f in p.__dataclass_fields__} for k, p in VEHICLE_PRESETS.items()
        },
        "ackermann": ackermann,
        "parallel": parallel,
    }
    result["summary"] = {
        "max_centre_error": max(r["centre_error_over_wheelbase"] for r in ackermann),
        "centre_goal_met": all(r["centre_pass"] for r in ackermann),
        "ackermann_runs_default": len(default),
        "slip_goal_met_default": sum(r["slip_pass"] for r in default),
        "max_slip_default": max(r["max_slip_m_s"] for r in default),
        "ackermann_runs_fine": len(fine),
        "slip_goal_met_fine": sum(r["slip_pass"] for r in fine),
        "max_slip_fine": max(r["max_slip_m_s"] for r in fine),
        "pair_ratio_min": min(ratios),
        "pair_ratio_max": max(ratios),
        "wall_s": time.perf_counter() - start,
    }
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "vehicles.json").write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
    (args.out / "vehicles.md").write_text(markdown(result), encoding="utf-8")
    if args.out == RESULTS:
        splice(DOC, "vehicle-validation", markdown(result), Path(__file__))
    print(f"wrote {args.out / 'vehicles.json'} and vehicles.md ({result['summary']['wall_s']:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
