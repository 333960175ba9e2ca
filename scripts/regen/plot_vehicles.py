"""The seed's vehicle figures (§IV.C–F) redone from simulation (issue #6, item 7).

For each vehicle, a top view (paper axes: x forward, y right — drawn with y downwards so
that a right turn curves down the page as seen from above) of a coasting run at 2 m/s:
the paths of the chassis origin and of every wheel's contact point, the vehicle at a few
instants with each wheel's axis drawn to the measured instant rotation centre (IRC), the
measured IRC over the run (it stays put in a steady turn) and the closed-form IRC of
:func:`bikesim.vehicles.kinematics.instant_centre`.  Left panel: Ackermann steering (all
axes meet); right panel, for the cars: parallel steering (the axes cannot meet: slip).
Also writes the numbers behind the figures to docs/results/vehicles_paths.json.

    python scripts/regen/plot_vehicles.py    # docs/figures/vehicles_<kind>.png
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # scripts/: common.py
from common import provenance

from bikesim.vehicles.kinematics import instant_centre
from bikesim.vehicles.measure import Trajectory, simulate_path
from bikesim.vehicles.parameters import KINDS, VEHICLE_PRESETS

ROOT = Path(__file__).resolve().parents[2]
SPEED = 2.0
STEER_DEG = 20.0
#: Run length: a full turn of the rear axle centre, at most this long [s].
MAX_DURATION = 20.0
SNAPSHOTS = 5
#: Parallel steering slides the car to a stop; the plot ends when the speed falls below this
#: fraction of the initial speed (then round-off dominates the zero-velocity point).
MIN_SPEED_SHARE = 0.25


def _run(kind: str, steering: str) -> tuple[Trajectory, Any]:
    p = VEHICLE_PRESETS[kind]
    angles = p.steer_angles(math.radians(STEER_DEG), steering)
    closed = instant_centre(p.wheels(angles))
    assert closed.point is not None
    radius = math.hypot(*closed.point)
    duration = min(MAX_DURATION, 2.0 * math.pi * radius / SPEED)
    return simulate_path(p, angles, SPEED, duration, sample=0.05), closed


def _truncate(path: Trajectory) -> Trajectory:
    slow = np.flatnonzero(path.speed < MIN_SPEED_SHARE * SPEED)
    end = len(path.t) if len(slow) == 0 else max(2, int(slow[0]))
    return Trajectory(
        path.t[:end],
        path.pose[:end],
        path.centre[:end],
        path.contacts[:end],
        path.headings[:end],
        path.speed[:end],
    )


def _draw(ax: Any, kind: str, steering: str, path: Trajectory, closed: Any) -> dict[str, Any]:
    p = VEHICLE_PRESETS[kind]
    path = _truncate(path)
    ax.plot(path.pose[:, 0], path.pose[:, 1], color="k", linewidth=1.2, label="rear axle centre")
    for k, name in enumerate(p.wheel_names):
        ax.plot(path.contacts[:, k, 0], path.contacts[:, k, 1], linewidth=0.6, label=f"{name} contact")
    picks = np.linspace(0, len(path.t) - 1, SNAPSHOTS).round().astype(int)
    for i in picks:
        contacts, headings, irc = path.contacts[i], path.headings[i], path.centre[i]
        if kind == "articulated":  # two axles joined through the hinge
            x, y, psi = path.pose[i]
            hinge = (x + p.hitch_x * math.cos(psi), y + p.hitch_x * math.sin(psi))
            rear_mid, front_mid = contacts[0:2].mean(axis=0), contacts[2:4].mean(axis=0)
            outline = np.array(
                [contacts[0], contacts[1], rear_mid, hinge, front_mid, contacts[2], contacts[3]]
            )
        else:
            order = [0, 1, 3, 2] if len(contacts) == 4 else [0, 1, 2]
            outline = contacts[[*order, order[0]]]
        ax.plot(outline[:, 0], outline[:, 1], color="0.4", linewidth=0.8)
        for c, h in zip(contacts, headings, strict=True):
            r, (ch, sh) = p.wheel_radius, (math.cos(h), math.sin(h))
            ax.plot([c[0] - r * ch, c[0] + r * ch], [c[1] - r * sh, c[1] + r * sh], color="k", linewidth=2.5)
            if np.all(np.isfinite(irc)):
                ax.plot([c[0], irc[0]], [c[1], irc[1]], color="tab:blue", linewidth=0.4, alpha=0.6)
    ax.plot(path.centre[:, 0], path.centre[:, 1], ".", color="tab:red", markersize=2, label="measured IRC")
    x0, y0, psi0 = path.pose[0]
    cx, cy = closed.point
    world = (x0 + math.cos(psi0) * cx - math.sin(psi0) * cy, y0 + math.sin(psi0) * cx + math.cos(psi0) * cy)
    ax.plot(*world, "x", color="k", markersize=9, label="closed-form IRC (t = 0)")
    ax.set_aspect("equal")
    ax.invert_yaxis()  # y right: seen from above with x to the right, y points down the page
    ax.set_xlabel("x [m] (forward at t = 0)")
    ax.set_ylabel("y [m] (right)")
    ax.set_title(
        f"{kind}, {steering} steering, {STEER_DEG:g}°, {SPEED:g} m/s, {path.t[-1]:.1f} s", fontsize=9
    )
    drift = np.nanmax(np.hypot(path.centre[:, 0] - world[0], path.centre[:, 1] - world[1]))
    return {
        "kind": kind,
        "steering": steering,
        "steer_deg": STEER_DEG,
        "duration_s": float(path.t[-1]),
        "closed_form_centre_world_m": list(world),
        "closed_form_residual_m": closed.residual,
        "max_centre_distance_m": float(drift),
        "final_speed_m_s": float(path.speed[-1]),
    }


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--out", type=Path, default=ROOT / "docs", help="docs folder (figures/, results/)")
    args = parser.parse_args(argv)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figures = args.out / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    summary = []
    for kind in KINDS:
        modes = ("ackermann", "parallel") if kind in ("car", "car-4ws") else ("ackermann",)
        fig, axes = plt.subplots(1, len(modes), figsize=(6.5 * len(modes), 6.5), squeeze=False)
        for ax, steering in zip(axes[0], modes, strict=True):
            path, closed = _run(kind, steering)
            summary.append(_draw(ax, kind, steering, path, closed))
        axes[0][0].legend(fontsize=7, loc="best")
        fig.tight_layout()
        out = figures / f"vehicles_{kind}.png"
        fig.savefig(out, dpi=110)
        plt.close(fig)
        print(f"wrote {out}")
    results = args.out / "results"
    results.mkdir(parents=True, exist_ok=True)
    (results / "vehicles_paths.json").write_text(
        json.dumps({**provenance(), "runs": summary}, indent=2) + "\n", encoding="utf-8"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
