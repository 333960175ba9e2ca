"""The steady-turn manifold over the lean–steer plane, like Peterson & Hubbard (2009):
steer torque T_δ (filled contours, the hands-free turns T_δ = 0 as a thick line) and
speed (labelled contours) of the nonlinear reference model's steady turns; stable turns
hatched.

    python scripts/regen/plot_steady_turns.py [--params benchmark]
        [--out docs/figures/steady_turns.png] [--n 25]
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import TwoSlopeNorm
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from bikesim.parameters import resolve_parameters
from bikesim.reference.steady_turn import SteadyTurnSolver

OUT = Path(__file__).resolve().parents[2] / "docs" / "figures" / "steady_turns.png"
LEAN_MAX, STEER_MAX = 30.0, 15.0  # deg


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--params", default="benchmark", help="preset name or .toml/.json file")
    parser.add_argument("--out", type=Path, default=OUT)
    parser.add_argument("--n", type=int, default=25, help="grid points per axis")
    args = parser.parse_args(argv)
    p = resolve_parameters(args.params)
    solver = SteadyTurnSolver(p)

    leans = np.linspace(0.0, LEAN_MAX, args.n)
    steers = np.linspace(0.0, STEER_MAX, args.n)
    shape = (args.n, args.n)  # [steer index, lean index]
    speed, torque, stable = np.full(shape, np.nan), np.full(shape, np.nan), np.full(shape, np.nan)
    # Largest real part of the turn's roots but the neutral one (< 0 exactly where
    # SteadyTurn.stable): a smooth field, so its zero contour places the stability
    # boundary between grid points instead of on a staircase.
    margin = np.full(shape, np.nan)
    start = time.perf_counter()
    failed = 0
    for i, steer in enumerate(steers):
        for j, lean in enumerate(leans):
            try:
                # Straight running (steer 0) has no yaw rate: the radii divide by zero.
                with np.errstate(divide="ignore", invalid="ignore"):
                    turn = solver.solve(lean=math.radians(lean), steer=math.radians(steer))
            except (RuntimeError, np.linalg.LinAlgError):  # the latter at lean = steer = 0
                failed += 1
                continue
            if not turn.speed > 0.0:  # the mirror solution, running backwards
                failed += 1
                continue
            speed[i, j], torque[i, j], stable[i, j] = turn.speed, turn.steer_torque, float(turn.stable)
            roots = np.delete(turn.eigenvalues, np.argmin(np.abs(turn.eigenvalues)))
            margin[i, j] = float(np.max(roots.real))
    elapsed = time.perf_counter() - start
    mask = np.isnan(speed)
    speed_m, torque_m, margin_m = (np.ma.masked_where(mask, a) for a in (speed, torque, margin))
    mismatch = int(np.count_nonzero((margin < 0.0) != (stable == 1.0)))

    fig, ax = plt.subplots(figsize=(8.0, 5.8))
    ax.set_facecolor("0.85")  # where no turn was found
    lo, hi = float(np.nanmin(torque)), float(np.nanmax(torque))
    step = 0.1  # N m between filled levels
    levels = np.arange(math.floor(lo / step) * step, (math.ceil(hi / step) + 0.5) * step, step)
    norm = TwoSlopeNorm(vcenter=0.0, vmin=min(levels[0], -step), vmax=max(levels[-1], step))
    filled = ax.contourf(leans, steers, torque_m, levels=levels, cmap="RdBu_r", norm=norm)
    cbar = fig.colorbar(filled, ax=ax, pad=0.02, ticks=np.arange(-10.0, 10.0, 0.25))
    cbar.set_label("steer torque T_δ [N m]")
    cbar.ax.axhline(0.0, color="k", lw=3.0)
    if np.nanmin(margin) < 0.0:
        ax.contourf(leans, steers, margin_m, levels=[float(np.nanmin(margin)) - 1.0, 0.0], colors="none",
                    hatches=["..."])  # fmt: skip
        ax.contour(leans, steers, margin_m, levels=[0.0], colors="0.2", linewidths=0.8)
    if lo < 0.0 < hi:
        ax.contour(leans, steers, torque_m, levels=[0.0], colors="k", linewidths=3.0)
    # Speeds crowd towards steer 0 (v → ∞ in straight running): label up to 10 m/s.
    speed_levels = np.arange(1.0, min(10.0, float(np.nanmax(speed))) + 0.5, 1.0)
    iso = ax.contour(leans, steers, speed_m, levels=speed_levels, colors="0.15", linewidths=0.8,
                     linestyles="--")  # fmt: skip
    ax.clabel(iso, fmt="%g m/s", fontsize=7, inline=True)

    ax.set_xlim(0.0, LEAN_MAX)
    ax.set_ylim(0.0, STEER_MAX)
    ax.set_xlabel("lean angle φ [deg]")
    ax.set_ylabel("steer angle δ [deg]")
    title = f"Steady turns of the nonlinear Whipple model ({args.params}), cf. Peterson & Hubbard (2009)"
    ax.set_title(title, fontsize=10)
    handles = [
        Line2D([], [], color="k", lw=3.0, label="T_δ = 0: hands-free turns"),
        Line2D([], [], color="0.15", lw=0.8, ls="--", label="speed v (rear contact) [m/s]"),
        Patch(facecolor="none", edgecolor="0.2", hatch="...", label="stable turns"),
        Patch(facecolor="0.85", edgecolor="0.6", label="no turn (steer 0: straight running)"),
    ]
    ax.legend(handles=handles, fontsize=8, loc="upper left", framealpha=0.9)
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=130)
    print(f"{args.n}x{args.n} grid: {args.n**2 - failed} turns solved, {failed} without a solution, "
          f"{int(np.nansum(stable))} stable; solves took {elapsed:.1f} s")  # fmt: skip
    if mismatch:
        print(f"warning: the stability margin disagrees with SteadyTurn.stable at {mismatch} points")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
