"""Error versus timestep of both contact modes, beside simulated seconds per wall second.

    python scripts/bench/timestep_study.py [--rounds 5]

For the benchmark bicycle, at each (mode, timestep):

* the largest lean error over 5 s of five uncontrolled runs against the nonlinear reference
  (:func:`bikesim.validation.regression.compare_trajectory`; a run that falls is compared
  until the reference reaches 45°): the Meijaard (2007) Fig. 4 set-up (4.6 m/s, 0.5 rad/s
  lean-rate kick), the same kick at 5 m/s and 7 m/s, the 3 m/s fall and the 30° release;
* the largest relative eigenvalue error of the step map at 0.5–10 m/s against the linear
  reference (:class:`bikesim.validation.identify.Identifier`; the exact mode's on its
  constraint manifold, ``method="manifold-step"``);
* the largest tyre slip speed and relative energy drift of the 10 s 5 m/s kick run;
* simulated seconds per wall second of the bare physics (``mj_step``, one thread), the
  median of interleaved rounds (min–max), and its ratio to the fast mode at its default.

Writes ``docs/results/timestep_study.{json,md}`` and the table in ``docs/rolling_contact.md``
between its ``timestep-study`` markers.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from bikesim.model import ModelOptions
from bikesim.parameters import BENCHMARK
from bikesim.reference import eigenvalues
from bikesim.sim import Simulation, UprightState
from bikesim.validation.errors import max_eigenvalue_error
from bikesim.validation.experiments import kick_run
from bikesim.validation.identify import Identifier
from bikesim.validation.regression import (
    TRAJECTORY_CASES,
    TrajectoryCase,
    compare_trajectory,
    reference_trajectory,
)
from bikesim.validation.speed import idle_cores

OUT = Path(__file__).resolve().parents[2] / "docs" / "results"
DOC = OUT.parent / "rolling_contact.md"
START, END = "<!-- timestep-study:start -->", "<!-- timestep-study:end -->"
SETTINGS = (
    ("fast", 0.00025),
    ("fast", 0.0005),
    ("fast", 0.001),
    ("exact", 0.00025),
    ("exact", 0.001),
    ("exact", 0.002),
    ("exact", 0.0025),
    ("exact", 0.005),
    ("exact", 0.01),
)
DEFAULT_FAST = ("fast", 0.00025)
SPEEDS = np.arange(0.5, 10.01, 0.5)
KICK5 = TrajectoryCase(
    "kick5", "5 m/s, 0.5 rad/s kick: self-stable", UprightState(speed=5.0, lean_rate=0.5), 5.0
)
#: The issue's five runs: (label, case).
CASES = (
    ("Fig. 4", TRAJECTORY_CASES[0]),
    ("5 m/s kick", KICK5),
    ("7 m/s kick", TRAJECTORY_CASES[2]),
    ("3 m/s fall", TRAJECTORY_CASES[1]),
    ("30° release", TRAJECTORY_CASES[3]),
)
#: The floors of issue #11 at 10 ms.
FLOORS = {"fig4": 1e-8, "others": 1e-7, "eig": 1e-6, "slip": 1e-8, "drift": 1e-8}


def accuracy(mode: str, dt: float, references: dict[str, Any]) -> dict[str, Any]:
    options = ModelOptions.for_timestep(dt)
    lean = {
        label: compare_trajectory(BENCHMARK, case, mode, options, reference=references[label]).lean_error
        for label, case in CASES
    }
    # Exact mode: the step map on the constraint manifold (its drift modes, ≈ −1/τ, are as
    # slow as the lean–steer modes at big steps and could not be told apart).
    method = "manifold-step" if mode == "exact" else "step"
    identifier = Identifier(BENCHMARK, mode=mode, options=options, method=method)
    identified = [identifier.eigenvalues(float(v)).eigenvalues for v in SPEEDS]
    kick = kick_run(
        BENCHMARK, mode=mode, options=options, duration=10.0, sample_every=max(1, round(0.01 / dt))
    )
    return {
        "lean_error_rad": lean,
        "eig_error_step_map": max_eigenvalue_error(identified, eigenvalues(BENCHMARK, SPEEDS)),
        "max_slip_m_per_s": kick.max_slip_speed,
        "energy_drift": kick.energy_drift,
    }


def physics_speed(rounds: int, seconds: float) -> dict[tuple[str, float], list[float]]:
    """Simulated seconds per wall second of ``mj_step`` from the 5 m/s kick, per round."""
    sims = {}
    for mode, dt in SETTINGS:
        sim = Simulation(BENCHMARK, mode=mode, options=ModelOptions.for_timestep(dt))
        sim.set_upright(UprightState(speed=5.0, lean_rate=0.5))
        sims[(mode, dt)] = (sim, sim.get_state())
    rates: dict[tuple[str, float], list[float]] = {key: [] for key in sims}
    for _ in range(rounds):
        for key, (sim, start) in sims.items():
            sim.restore_state(start)
            steps, t0 = 0, time.perf_counter()
            while time.perf_counter() - t0 < seconds:
                mujoco.mj_step(sim.model, sim.data, 200)
                steps += 200
            rates[key].append(steps * key[1] / (time.perf_counter() - t0))
    return rates


def run(rounds: int, seconds: float) -> dict[str, Any]:
    idle = idle_cores()
    rates = physics_speed(rounds, seconds)
    fast = statistics.median(rates[DEFAULT_FAST])
    references = {label: reference_trajectory(BENCHMARK, case) for label, case in CASES}
    rows = []
    for mode, dt in SETTINGS:
        r = rates[(mode, dt)]
        row = {
            "mode": mode,
            "timestep_ms": dt * 1e3,
            "sim_s_per_wall_s": statistics.median(r),
            "sim_s_per_wall_s_min": min(r),
            "sim_s_per_wall_s_max": max(r),
            "vs_fast_default": statistics.median(r) / fast,
            **accuracy(mode, dt, references),
        }
        rows.append(row)
        print(json.dumps(row), flush=True)
    return {"rounds": rounds, "cpus": os.cpu_count(), "idle_cores": idle, "floors": FLOORS, "rows": rows}


def markdown(result: dict[str, Any]) -> str:
    labels = [label for label, _ in CASES]
    lines = [
        "<!-- generated by scripts/bench/timestep_study.py; do not edit -->",
        "",
        "Benchmark bicycle, uncontrolled.  Lean error: largest |φ_MuJoCo − φ_reference| [rad] over "
        "5 s (a fall compared until the reference reaches 45°).  Eigenvalues: step map, largest "
        "relative error at 0.5–10 m/s.  Slip and drift: the 10 s 5 m/s kick run.  Speed: bare "
        f"`mj_step`, one thread, median (min–max) of {result['rounds']} interleaved rounds, "
        f"{result['idle_cores']:.1f} of {result['cpus']} cores idle.  Normal contact time constant "
        "max(2 ms, 2 × dt) (`ModelOptions.for_timestep`); exact mode RK4, τ = max(5 ms, 4 dt), its "
        'eigenvalues from the step map on the constraint manifold (`Identifier(method="manifold-step")`).',
        "",
        "| mode | dt [ms] | " + " | ".join(labels) + " | eigenvalues | max slip [m/s] | energy drift "
        "| sim s / wall s | × fast at 0.25 ms |",
        "|---|---|" + "---|" * len(labels) + "---|---|---|---|---|",
    ]
    for r in result["rows"]:
        errs = " | ".join(f"{r['lean_error_rad'][label]:.1e}" for label in labels)
        lines.append(
            f"| {r['mode']} | {r['timestep_ms']:g} | {errs} | {r['eig_error_step_map']:.1e} | "
            f"{r['max_slip_m_per_s']:.1e} | {r['energy_drift']:.1e} | {r['sim_s_per_wall_s']:.0f} "
            f"({r['sim_s_per_wall_s_min']:.0f}–{r['sim_s_per_wall_s_max']:.0f}) | "
            f"{r['vs_fast_default']:.1f} |"
        )
    f = result["floors"]
    lines += [
        "",
        f"Issue #11's floors at 10 ms: Fig. 4 ≤ {f['fig4']:g} rad, the other runs ≤ {f['others']:g} rad, "
        f"eigenvalues ≤ {f['eig']:g}, slip ≤ {f['slip']:g} m/s, drift ≤ {f['drift']:g}, speed ≥ 4× the "
        "fast mode at its default.",
    ]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--seconds", type=float, default=0.3, help="wall time of one speed measurement [s]")
    args = parser.parse_args(argv)
    result = run(args.rounds, args.seconds)
    OUT.mkdir(parents=True, exist_ok=True)
    clean = json.loads(json.dumps(result), parse_constant=lambda _: None)
    (OUT / "timestep_study.json").write_text(json.dumps(clean, indent=2) + "\n")
    text = markdown(result)
    (OUT / "timestep_study.md").write_text(text)
    print(text)
    doc = DOC.read_text(encoding="utf-8")
    if START in doc and END in doc:
        head, rest = doc.split(START, 1)
        DOC.write_text(f"{head}{START}\n{text}{END}{rest.split(END, 1)[1]}", encoding="utf-8")
        print(f"updated {DOC.name}")
    return 0 if all(math.isfinite(r["sim_s_per_wall_s"]) for r in result["rows"]) else 1


if __name__ == "__main__":
    sys.exit(main())
