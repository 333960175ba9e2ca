"""Lean and steer angle versus time for the Meijaard et al. (2007) Fig. 4 set-up (4.6 m/s,
0.5 rad/s lean-rate kick): the nonlinear reference as lines, MuJoCo (both contact modes)
as markers, and |MuJoCo − reference| on a log scale.

    python scripts/regen/plot_fig4.py [--params benchmark] [--out docs/figures/fig4_lean_steer.png]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from bikesim.parameters import resolve_parameters
from bikesim.validation.regression import TRAJECTORY_CASES, compare_trajectory, reference_trajectory

OUT = Path(__file__).resolve().parents[2] / "docs" / "figures" / "fig4_lean_steer.png"
SAMPLE = 0.01  # s, the comparison grid
MARK_EVERY = 10  # samples between markers (0.1 s)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--params", default="benchmark", help="preset name or .toml/.json file")
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args(argv)
    p = resolve_parameters(args.params)

    case = next(c for c in TRAJECTORY_CASES if c.name == "fig4")
    ref = reference_trajectory(p, case, sample=SAMPLE)
    runs = {
        mode: compare_trajectory(p, case, mode, sample=SAMPLE, reference=ref) for mode in ("exact", "fast")
    }
    styles: dict[str, dict[str, Any]] = {"exact": dict(marker="o", mfc="none", color="tab:blue", ms=6),
              "fast": dict(marker="x", color="tab:red", ms=5)}  # fmt: skip

    fig, (ax_lean, ax_steer, ax_err) = plt.subplots(3, 1, figsize=(7.0, 8.5), sharex=True)
    for ax, name in ((ax_lean, "lean"), (ax_steer, "steer")):
        ax.plot(ref.t, np.degrees(getattr(ref, name)), color="k", lw=1.2, label="reference (nonlinear)")
        for mode, run in runs.items():
            t, angle = run.t[::MARK_EVERY], getattr(run, f"{name}_mujoco")[::MARK_EVERY]
            ax.plot(t, np.degrees(angle), ls="none", label=f"MuJoCo, {mode} mode", **styles[mode])
        ax.axhline(0.0, color="0.6", lw=0.6, zorder=0)
        sym = "φ" if name == "lean" else "δ"
        ax.set_ylabel(f"{name} angle {sym} [deg]")
        ax.legend(fontsize=8, loc="upper right")

    lines = {"lean": "-", "steer": "--"}
    for mode, run in runs.items():
        for name, ls in lines.items():
            diff = np.abs(getattr(run, f"{name}_mujoco") - getattr(run, f"{name}_reference"))
            shown = np.where(diff > 0.0, diff, np.nan)  # t = 0 is identical by construction
            ax_err.semilogy(run.t, shown, ls=ls, color=styles[mode]["color"], lw=1.0,
                            label=f"{name}, {mode} mode (max {np.nanmax(shown):.1e} rad)")  # fmt: skip
    ax_err.set_ylabel("|MuJoCo − reference| [rad]")
    ax_err.set_xlabel("time t [s]")
    ax_err.set_ylim(1e-16, 1e-2)
    ax_err.grid(True, which="major", color="0.9", lw=0.6)
    ax_err.legend(fontsize=8, loc="center right", ncol=2)
    ax_err.set_xlim(0.0, case.duration)

    fig.suptitle(
        f"Uncontrolled bicycle, {case.initial.speed:g} m/s, {case.initial.lean_rate:g} rad/s lean-rate kick "
        f"({args.params})\ncf. Meijaard et al. (2007), Fig. 4",
        fontsize=11,
    )
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=130)
    for mode, run in runs.items():
        print(f"{mode}: max lean error {run.lean_error:.2e} rad, max steer error {run.steer_error:.2e} rad")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
