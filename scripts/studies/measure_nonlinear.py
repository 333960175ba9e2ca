"""Measure the nonlinear reference and the MuJoCo-versus-reference regression (issue #3).

    python scripts/studies/measure_nonlinear.py

Writes ``docs/results/nonlinear.json`` and ``docs/results/nonlinear.md`` and rewrites the
tables section of ``docs/nonlinear_reference.md``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from bikesim.parameters import BENCHMARK
from bikesim.reference import canonical_matrices, critical_speeds, published
from bikesim.reference.benchmarks import basu_mandal_accelerations, linearized_matrices
from bikesim.reference.simulate import ReferenceSimulator
from bikesim.reference.steady_turn import SteadyTurnSolver
from bikesim.states import UprightState
from bikesim.validation.experiments import reference_rhs_rate, steady_turn_solve_times
from bikesim.validation.regression import regression_report

ROOT = Path(__file__).resolve().parents[2]
RESULTS = ROOT / "docs" / "results"
DOC = ROOT / "docs" / "nonlinear_reference.md"
START, END = "<!-- nonlinear-tables:start -->", "<!-- nonlinear-tables:end -->"
PARAMETER_SETS = {
    "benchmark": BENCHMARK,
    "heavy front, more trail (mH 8, c 0.12)": dataclasses.replace(BENCHMARK, mH=8.0, c=0.12),
    "long, raked (λ 0.35, w 1.1, rF 0.33, …)": dataclasses.replace(
        BENCHMARK, lam=0.35, w=1.1, rF=0.33, xB=0.4, zB=-1.0, IBxz=1.5
    ),
}


def reference_validation() -> dict[str, Any]:
    lin = {}
    for name, p in PARAMETER_SETS.items():
        got, want = linearized_matrices(p), canonical_matrices(p)
        lin[name] = {
            k: float(np.max(np.abs(getattr(got, k) - getattr(want, k))) / np.max(np.abs(getattr(want, k))))
            for k in ("M", "C1", "K0", "K2")
        }
    bm = {
        k: {"bikesim": a, "published": b, "error": abs(a - b)}
        for k, (a, b) in basu_mandal_accelerations(BENCHMARK).items()
    }
    runs = {}
    for label, initial in (
        ("5 m/s, 0.5 rad/s kick", UprightState(speed=5.0, lean_rate=0.5)),
        ("3 m/s, 0.5 rad/s kick (falls)", UprightState(speed=3.0, lean_rate=0.5)),
    ):
        sim = ReferenceSimulator(BENCHMARK)
        start = time.perf_counter()
        traj = sim.run(initial, 10.0)
        runs[label] = {
            "duration": float(traj.t[-1]),
            "stopped": traj.stopped,
            "energy_drift": traj.energy_drift,
            "holonomic": float(np.max(traj.holonomic_residual)),
            "nonholonomic": float(np.max(traj.nonholonomic_residual)),
            "evaluations": traj.evaluations,
            "wall_s": time.perf_counter() - start,
        }
    return {"linearization": lin, "basu_mandal": bm, "runs": runs}


def performance() -> dict[str, float]:
    times = steady_turn_solve_times(BENCHMARK)
    return {
        "rhs_per_s": reference_rhs_rate(BENCHMARK),
        "steady_turn_solve_ms_median": 1e3 * float(np.median(times)),
        "steady_turn_solve_ms_max": 1e3 * float(np.max(times)),
    }


def steady_turns() -> dict[str, Any]:
    solver = SteadyTurnSolver(BENCHMARK)
    table = [solver.solve(lean=math.radians(d), speed=5.0) for d in (5, 10, 20, 30)]
    rows = []
    for t in table:
        row = t.as_dict()
        row.update(
            {
                "radii_geometric": list(t.radii_geometric),
                "centre_spread": t.centre_spread,
                "ground_steer_deg": math.degrees(t.ground_steer),
                "residual": t.residual,
            }
        )
        rows.append(row)
    lean = math.radians(10.0)
    steer_by_speed = {
        v: math.degrees(solver.solve(lean=lean, speed=v).steer) for v in (3.0, 4.0, 5.0, 6.0, 7.0)
    }
    radius_same_steer = {
        v: solver.solve(steer=math.radians(4.0), speed=v).radius_rear for v in (3.0, 5.0, 7.0)
    }
    radius_same_speed = {
        d: solver.solve(steer=math.radians(d), speed=5.0).radius_rear for d in (2.0, 4.0, 8.0)
    }
    torques = [
        abs(solver.solve(lean=math.radians(d), speed=v).steer_torque)
        for d in (5, 10, 20, 30)
        for v in (4.0, 5.0, 6.0, 7.0)
    ]
    small = solver.solve(lean=1e-4, steer_torque=0.0)
    findings = {
        "steer falls as speed rises at fixed lean (10°)": {
            "holds": all(
                a > b
                for a, b in zip(
                    list(steer_by_speed.values()), list(steer_by_speed.values())[1:], strict=False
                )
            ),
            "data": steer_by_speed,
        },
        "radius depends mainly on steer": {
            "holds": bool(
                np.ptp(list(radius_same_steer.values())) / np.mean(list(radius_same_steer.values())) < 0.1
            ),
            "data": {
                "steer 4°, v = 3/5/7 m/s": radius_same_steer,
                "v = 5 m/s, steer 2/4/8°": radius_same_speed,
            },
        },
        "a small steer torque is needed at equilibrium": {
            "holds": bool(max(torques) < 1.0),
            "data": {"max abs T_δ over leans 5–30°, 4–7 m/s [N m]": max(torques)},
        },
    }
    return {
        "turns_5mps": rows,
        "findings": findings,
        "hands_free_limit": {
            "speed": small.speed,
            "capsize_speed": critical_speeds(BENCHMARK)[1],
            "steer_over_lean": small.steer / small.lean,
            "published_ratio": published.HANDS_FREE_TURN_RATIO,
        },
    }


def markdown(r: dict[str, Any]) -> str:
    out = ["<!-- generated by scripts/studies/measure_nonlinear.py; do not edit -->", ""]
    out += [
        "### Linearization about straight running vs the linear model (max relative error)",
        "",
        "| parameter set | M | C1 | K0 | K2 |",
        "|---|---|---|---|---|",
    ]
    for name, e in r["reference"]["linearization"].items():
        out.append(f"| {name} | {e['M']:.1e} | {e['C1']:.1e} | {e['K0']:.1e} | {e['K2']:.1e} |")
    out += [
        "",
        "### Basu-Mandal et al. (2007) Table 1 accelerations",
        "",
        "| coordinate | bikesim | published | abs. error |",
        "|---|---|---|---|",
    ]
    for k, v in r["reference"]["basu_mandal"].items():
        out.append(f"| {k} | {v['bikesim']:.13f} | {v['published']:.13f} | {v['error']:.1e} |")
    out += [
        "",
        "### 10 s uncontrolled runs (DOP853, rtol = atol = 1e-12)",
        "",
        "| run | simulated [s] | energy drift | holonomic residual [m] | nonholonomic residual [m/s] | "
        "RHS evaluations | wall [s] |",
        "|---|---|---|---|---|---|---|",
    ]
    for k, v in r["reference"]["runs"].items():
        out.append(
            f"| {k} | {v['duration']:.3f} | {v['energy_drift']:.1e} | {v['holonomic']:.1e} | "
            f"{v['nonholonomic']:.1e} | {v['evaluations']} | {v['wall_s']:.2f} |"
        )
    perf = r["performance"]
    out += [
        "",
        "### Performance (one core)",
        "",
        f"* right-hand side evaluations: **{perf['rhs_per_s']:.0f} /s**",
        f"* one steady-turn solve: median **{perf['steady_turn_solve_ms_median']:.1f} ms**, "
        f"max {perf['steady_turn_solve_ms_max']:.1f} ms",
        "",
    ]
    out += [
        "### Steady turns at 5 m/s (benchmark)",
        "",
        "| lean [°] | steer [°] | T_δ [N m] | pitch [°] | ψ̇ [rad/s] | R rear [m] | R front [m] | R CoM [m] | "
        "centres' spread [m] | stable |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for t in r["steady_turns"]["turns_5mps"]:
        out.append(
            f"| {t['lean_deg']:g} | {t['steer_deg']:.4f} | {t['steer_torque']:.4f} | {t['pitch_deg']:.4f} | "
            f"{t['yaw_rate']:.5f} | {t['radius_rear']:.5f} | {t['radius_front']:.5f} | {t['radius_com']:.5f} "
            f"| {t['centre_spread']:.0e} | {'yes' if t['stable'] else 'no'} |"
        )
    out += [
        "",
        "### The seed's findings (Chen et al. 2005 §4), for the benchmark bicycle",
        "",
        "| finding | holds | data |",
        "|---|---|---|",
    ]
    for k, v in r["steady_turns"]["findings"].items():
        out.append(f"| {k} | {'yes' if v['holds'] else 'no'} | {_short(v['data'])} |")
    h = r["steady_turns"]["hands_free_limit"]
    out += [
        "",
        f"Small-lean limit of the hands-free turns (lean 1e-4 rad): speed {h['speed']:.10f} m/s "
        f"(capsize speed {h['capsize_speed']:.10f}), δ/φ = {h['steer_over_lean']:.12f} "
        f"(benchmark_numbers.md §6.2: {h['published_ratio']}).",
    ]
    for mode in ("exact", "fast"):
        out += [
            "",
            f"### MuJoCo {mode} mode versus the reference",
            "",
            "| quantity | MuJoCo | reference | error | tolerance | pass |",
            "|---|---|---|---|---|---|",
        ]
        for row in r["regression"][mode]:
            m, ref = row["mujoco"], row["reference"]
            mtxt = "—" if m is None or (isinstance(m, float) and math.isnan(m)) else f"{m:.9g}"
            rtxt = "—" if ref is None or (isinstance(ref, float) and math.isnan(ref)) else f"{ref:.9g}"
            out.append(
                f"| {row['quantity']} | {mtxt} | {rtxt} | {row['error']:.2e} | {row['tolerance']:.0e} | "
                f"{'yes' if row['pass'] else '**no**'} |"
            )
    return "\n".join(out) + "\n"


def _short(data: Any) -> str:
    if isinstance(data, dict):
        return "; ".join(f"{k}: {_short(v)}" for k, v in data.items())
    if isinstance(data, float):
        return f"{data:.4g}"
    return str(data)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.parse_args(argv)
    result: dict[str, Any] = {
        "reference": reference_validation(),
        "performance": performance(),
        "steady_turns": steady_turns(),
        "regression": {
            mode: [row.as_dict() for row in regression_report(BENCHMARK, mode)] for mode in ("exact", "fast")
        },
    }
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "nonlinear.json").write_text(json.dumps(result, indent=2, default=float) + "\n")
    text = markdown(result)
    (RESULTS / "nonlinear.md").write_text(text)
    print(text)
    if DOC.exists() and START in DOC.read_text():
        head, rest = DOC.read_text().split(START, 1)
        DOC.write_text(f"{head}{START}\n{text}{END}{rest.split(END, 1)[1]}")
        print(f"updated {DOC}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
