"""The load-position servo's step response → ``docs/results/load_servo_response.md`` and a figure.

    python scripts/studies/load_servo_response.py

``UnmannedBicycle-v1``'s mechanism action, measured where it acts: the unmanned bicycle at
rest and upright in the exact mode at the envs' 5 ms (steer free, no other torque), the load
commanded from the centre to half and to all of its travel at t = 0, held for 0.5 s.  For the
prototype and the light 4 kg set: the 10–90 % rise time, the overshoot, the time to stay
within 2 % of the step, the largest actuator effort over its limit, and the frame's lean.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from bikesim.mechanism import MECHANISM_PRESETS, effort_limits
from bikesim.model import ModelOptions
from bikesim.parameters import CRESCENDO
from bikesim.reference.standstill import load_shift_servo
from bikesim.sim.unmanned import UnmannedSimulation
from bikesim.states import UprightState

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "docs" / "results" / "load_servo_response"
FIGURE = ROOT / "docs" / "figures" / "load_servo_response.png"
DURATION, TIMESTEP = 0.5, 0.005


def step_response(name: str, fraction: float) -> dict[str, Any]:
    """One step of ``fraction`` × the command range for the mechanism preset ``name``."""
    m = MECHANISM_PRESETS[name]
    servo = load_shift_servo(CRESCENDO, m)
    sim = UnmannedSimulation(
        CRESCENDO, m, mode="exact", options=ModelOptions.for_timestep(TIMESTEP), servo=servo
    )
    sim.set_upright(UprightState(speed=0.0))
    target = fraction * servo.command_range
    sim.command(target)
    limits = effort_limits(m)
    t, u, lean, effort = [0.0], [0.0], [0.0], []
    for _ in range(round(DURATION / TIMESTEP)):
        sim.step()
        t.append(sim.time)
        u.append(float(sim.platform()[0]))
        lean.append(sim.lean())
        effort.append(float(np.max(np.abs(sim.joints.efforts()) / limits)))
    ts, us = np.array(t), np.array(u)

    def first(level: float) -> float:
        return float(ts[np.argmax(us >= level * target)])

    outside = np.abs(us - target) > 0.02 * abs(target)
    settle = float(ts[np.nonzero(outside)[0][-1] + 1]) if outside.any() else 0.0
    return {
        "mechanism": name,
        "step": target,
        "rise_time": first(0.9) - first(0.1),
        "overshoot": float(max(0.0, (us.max() - target) / target)),
        "settling_time_2pct": settle,
        "final_error": float(us[-1] - target),
        "peak_effort_fraction": max(effort),
        "lean_away": float(lean[int(np.argmax(np.abs(lean)))]),
        "lean_end": float(lean[-1]),
        "t": ts.tolist(),
        "u": us.tolist(),
        "lean": lean,
    }


def main() -> int:
    rows = [step_response(name, f) for name in MECHANISM_PRESETS for f in (0.5, 1.0)]
    OUT.with_suffix(".json").write_text(json.dumps(rows, indent=1) + "\n")
    lines = [
        "# The load-position servo's step response",
        "",
        "`python scripts/studies/load_servo_response.py`: `UnmannedBicycle-v1`'s mechanism action on the "
        "bicycle at rest, upright, steer free, exact mode at 5 ms; the load commanded from the centre "
        "to the step at t = 0. Rise: 10–90 %; settling: within 2 % of the step from then on; "
        "effort: the largest actuator effort over its limit; lean: the frame's, its extreme over the "
        "0.5 s and its value then. At rest the frame falls *away* from the shift: the servo's reaction "
        "at the mount outweighs the displaced weight (β < 0 in `docs/unmanned_design.md`'s standstill "
        "model, the load sitting above the equivalent pendulum length).",
        "",
        "| mechanism | step [m] | rise [s] | overshoot | settling [s] | error at 0.5 s [m] | peak effort "
        "| largest lean [rad] | lean at 0.5 s [rad] |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        lines.append(
            f"| {r['mechanism']} | {r['step']:.3f} | {r['rise_time']:.3f} | {100 * r['overshoot']:.1f} % | "
            f"{r['settling_time_2pct']:.3f} | {r['final_error']:+.1e} | {r['peak_effort_fraction']:.2f} | "
            f"{r['lean_away']:+.4f} | {r['lean_end']:+.4f} |"
        )
    OUT.with_suffix(".md").write_text("\n".join(lines) + "\n")
    plot(rows)
    print("\n".join(lines))
    return 0


def plot(rows: list[dict[str, Any]]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_u, ax_lean) = plt.subplots(1, 2, figsize=(10, 3.6))
    for r in rows:
        label = f"{r['mechanism']}, step {r['step']:.3f} m"
        ax_u.plot(r["t"], np.array(r["u"]) / r["step"], label=label)
        ax_lean.plot(r["t"], r["lean"], label=label)
    ax_u.set_ylabel("platform shift u / step")
    ax_lean.set_ylabel("lean φ [rad]")
    for ax in (ax_u, ax_lean):
        ax.set_xlabel("time [s]")
        ax.grid(alpha=0.3)
    ax_u.legend(fontsize=7)
    fig.suptitle("The load-position servo from rest (exact mode, 5 ms)", fontsize=10)
    fig.tight_layout()
    fig.savefig(FIGURE, dpi=130)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
