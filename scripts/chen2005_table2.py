"""Chen, Dao & Yang (2005) Table 2 reproduced with their reconstructed vehicle (preset
``chen2005``, ``bikesim.chen2005``), side by side with the printed values; and their Figs. 7
and 8 for their vehicle and the benchmark bicycle.

    python scripts/chen2005_table2.py
    # → docs/results/chen2005_table2.{md,json}, docs/figures/chen2005_fig{7,8}.png

Each row fixes the printed lean and steer; the nonlinear reference's steady turn gives the
rest.  Point c's radius, height and the pitch are kinematics (the geometry alone fixes them);
their tolerance is the printed half-unit plus the effect of Table 1's printed digits (each
position and the wheel radius ±0.0005 m, the steer ±0.0005°; worst case, summed), computed
here by finite differences.  The yaw rate, the speed and the steer torque are dynamics and
depend on the body's inertia, which the text does not show legibly: their sensitivity to it
(I_xx from the flat-frame bound 0.376 to 1.0 kg m², I_xz ±0.07 kg m²) is reported.
"""

from __future__ import annotations

import dataclasses
import json
import math
import sys
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from bikesim.chen2005 import TABLE1, ChenTable1
from bikesim.inertia import TriangleInequalityWarning
from bikesim.parameters import BENCHMARK
from bikesim.reference import published
from bikesim.reference.steady_turn import NoSteadyTurn, SteadyTurnSolver
from bikesim.reference.turn_points import point_path

ROOT = Path(__file__).resolve().parent.parent
KINEMATIC = ("radius_c", "height_c", "pitch_deg")
DYNAMIC = ("yaw_rate", "speed_c", "steer_torque")
HALF_UNIT = 5e-4  # Table 1's positions and r [m], and Table 2's steer [deg]: 3 decimals


def row(table: ChenTable1, lean_deg: float, steer_deg: float) -> dict[str, float]:
    """The reference's steady turn at the printed lean and steer, in Table 2's columns."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TriangleInequalityWarning)
        solver = SteadyTurnSolver(table.parameters())
    turn = solver.solve(lean=math.radians(lean_deg), steer=math.radians(steer_deg))
    c = point_path(solver, turn, table.point_c())
    return {
        "radius_c": c.radius,
        "height_c": c.height,
        "pitch_deg": math.degrees(turn.pitch),
        "yaw_rate": turn.yaw_rate,
        "speed_c": c.speed,
        "steer_torque": turn.steer_torque,
    }


def kinematic_tolerance(lean_deg: float, steer_deg: float) -> dict[str, float]:
    """Printed half-unit of each kinematic column plus Table 1's rounding, propagated."""
    base = row(TABLE1, lean_deg, steer_deg)
    spread = dict.fromkeys(KINEMATIC, 0.0)
    variants = []
    for name in ("rho_a", "rho_b", "rho_e", "rho_f"):
        for k in (0, 2):
            vector = list(getattr(TABLE1, name))
            vector[k] += HALF_UNIT
            changed: dict[str, Any] = {name: tuple(vector)}
            variants.append((dataclasses.replace(TABLE1, **changed), steer_deg))
    variants.append((dataclasses.replace(TABLE1, r=TABLE1.r + HALF_UNIT), steer_deg))
    variants.append((TABLE1, steer_deg + HALF_UNIT))
    for table, steer in variants:
        moved = row(table, lean_deg, steer)
        for key in KINEMATIC:
            spread[key] += abs(moved[key] - base[key])
    decimals = published.CHEN2005_TABLE2_DECIMALS
    return {key: spread[key] + published.tolerance(decimals[key]) for key in KINEMATIC}


def printed(lean: int) -> dict[str, float]:
    p = published.CHEN2005_TABLE2[lean]
    return {**p, "speed_c": math.sqrt(p["v_x"] ** 2 + p["v_y"] ** 2 + p["v_z"] ** 2) / 3.6}


def compare() -> dict[int, Any]:
    rows = {}
    for lean in published.CHEN2005_TABLE2:
        steer = published.CHEN2005_TABLE2[lean]["steer_deg"]
        ours = row(TABLE1, lean, steer)
        sensitivity: dict[str, float] = dict.fromkeys(DYNAMIC, 0.0)
        for variant in (
            dataclasses.replace(TABLE1, I_A=(0.376, *TABLE1.I_A[1:])),
            dataclasses.replace(TABLE1, I_A=(1.0, *TABLE1.I_A[1:])),
            dataclasses.replace(TABLE1, I_A_xz=0.07),
            dataclasses.replace(TABLE1, I_A_xz=-0.07),
        ):
            other = row(variant, lean, steer)
            for key in DYNAMIC:
                sensitivity[key] = max(sensitivity[key], abs(other[key] - ours[key]))
        rows[lean] = {
            "bikesim": ours,
            "printed": printed(lean),
            "kinematic_tolerance": kinematic_tolerance(lean, steer),
            "inertia_sensitivity": sensitivity,
        }
    return rows


def report(rows: dict[int, Any]) -> str:
    lines = [
        "Chen, Dao & Yang (2005) Table 2 against the nonlinear reference with their vehicle "
        "reconstructed (`bikesim.chen2005`); `python scripts/chen2005_table2.py`.  Each row fixes "
        "the printed lean and steer.  Kinematic columns: |difference| against the tolerance from "
        "the printed digits (Table 2's half-unit plus Table 1's rounding propagated).  Dynamic "
        "columns: the spread over the illegible body inertia is given beside them.",
        "",
        "| lean [deg] | steer [deg] | R_c [m] printed / bikesim (tol.) | height of c [m] | pitch [deg] "
        "| yaw rate [rad/s] (± inertia) | speed of c [m/s] (± inertia) | T_δ [N m] (± inertia) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for lean, r in rows.items():
        ours, pr, tol, sens = r["bikesim"], r["printed"], r["kinematic_tolerance"], r["inertia_sensitivity"]

        def kin(key: str, fmt: str, ours: dict[str, float] = ours, pr: dict[str, float] = pr,
                tol: dict[str, float] = tol) -> str:  # fmt: skip
            mark = "✓" if abs(ours[key] - pr[key]) <= tol[key] else "✗"
            return f"{pr[key]:{fmt}} / {ours[key]:{fmt}} (±{tol[key]:.1g}) {mark}"

        def dyn(key: str, fmt: str, ours: dict[str, float] = ours, pr: dict[str, float] = pr,
                sens: dict[str, float] = sens) -> str:  # fmt: skip
            change = 100 * (ours[key] / pr[key] - 1)
            return f"{pr[key]:{fmt}} / {ours[key]:{fmt}} (±{sens[key]:.1g}; {change:+.2f} %)"

        lines.append(
            f"| {lean} | {pr['steer_deg']:.3f} | {kin('radius_c', '.4f')} | {kin('height_c', '.3f')} | "
            f"{kin('pitch_deg', '.3f')} | {dyn('yaw_rate', '.3f')} | {dyn('speed_c', '.3f')} | "
            f"{pr['steer_torque']:.4f} / {ours['steer_torque']:.4f} (±{sens['steer_torque']:.1g}) |"
        )

    def held(r: dict[str, Any]) -> bool:
        return all(abs(r["bikesim"][k] - r["printed"][k]) <= r["kinematic_tolerance"][k] for k in KINEMATIC)

    within = [lean for lean, r in rows.items() if held(r)]
    pitch_gap = {lean: abs(r["bikesim"]["pitch_deg"] - r["printed"]["pitch_deg"]) for lean, r in rows.items()}
    worst = {key: max(abs(r["bikesim"][key] / r["printed"][key] - 1) for r in rows.values())
             for key in ("yaw_rate", "speed_c", "radius_c")}  # fmt: skip
    lines += [
        "",
        f"Every kinematic column within its printed tolerance at lean {', '.join(f'{x}°' for x in within)}. "
        "With the steer, Chen's pitch departs from the exact holonomic pitch of the reconstruction ("
        + ", ".join(f"{gap:.3f}° at {lean}°" for lean, gap in pitch_gap.items())
        + f"), and his radius of c with it; over all rows the yaw rate is within "
        f"{100 * worst['yaw_rate']:.2f} %, the speed of c within {100 * worst['speed_c']:.2f} % and the "
        f"radius of c within {100 * worst['radius_c']:.2f} % of the printed values.  The steer torque, a "
        "small difference of large terms, is not reproduced (it depends on what Table 1 does not show "
        "legibly, and on the reading of its signs).",
    ]
    return "\n".join(lines) + "\n"


#: Chen's Fig. 8 claim tested at these steers [deg] and speeds [m/s].
FIG8_STEERS, FIG8_SPEEDS = (10.0, 20.0, 30.0), (2.0, 3.0, 5.0)


def fig8_section() -> str:
    """Chen et al. (2005) say of their Fig. 8 that the radius of curvature depends on the steer
    only: the rear contact's radius at a few steers and speeds, for their vehicle and the
    benchmark, says where it depends on the speed as well (through the lean, which grows with
    the speed and tilts the front wheel's ground line)."""
    lines = [
        "",
        "## Fig. 8: does the radius depend on the steer only?",
        "",
        "Chen et al. (2005) read their Fig. 8 as the radius of curvature depending on the steer angle "
        "only.  The reference's steady turns (rear contact's path radius, the turn solved at the steer "
        "and speed given):",
        "",
        "| bicycle | steer [deg] | "
        + " | ".join(f"R at {v:g} m/s [m] (lean)" for v in FIG8_SPEEDS)
        + " | R(2 m/s) / R(5 m/s) |",
        "|---|---:|" + "---:|" * len(FIG8_SPEEDS) + "---:|",
    ]
    for title, p in (("Chen et al. 2005", TABLE1.parameters()), ("benchmark", BENCHMARK)):
        solver = SteadyTurnSolver(p)
        for steer in FIG8_STEERS:
            cells, radii = [], []
            for v in FIG8_SPEEDS:
                try:
                    turn = solver.solve(steer=math.radians(steer), speed=v)
                except NoSteadyTurn:
                    cells.append("—")
                    radii.append(math.nan)
                    continue
                radii.append(turn.radius_rear)
                cells.append(f"{turn.radius_rear:.3f} ({math.degrees(turn.lean):.1f}°)")
            ratio = radii[0] / radii[-1]
            lines.append(f"| {title} | {steer:g} | " + " | ".join(cells) + f" | {ratio:.3f} |")
    lines += [
        "",
        "The radius depends on the speed as well as on the steer wherever the lean is not small: at a "
        "given steer a faster turn leans further, and the front wheel's ground line — the steer seen "
        "on the ground — turns with the lean (at 20° steer on Chen's vehicle the rear radius falls by "
        "the ratio in the last column between 2 and 5 m/s).  Only for small steer and lean, where the "
        "ground steer is the steer times cos λ, is the radius the kinematic w / (δ cos λ) at every "
        "speed.  `docs/figures/chen2005_fig8.png` draws it: one curve per speed, not one for all.",
    ]
    return "\n".join(lines) + "\n"


def figures() -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    bicycles = {
        "Chen et al. 2005 (reconstructed)": TABLE1.parameters(),
        "benchmark (Meijaard 2007)": BENCHMARK,
    }
    fig7, axes7 = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    fig8, axes8 = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for (title, p), ax7, ax8 in zip(bicycles.items(), axes7, axes8, strict=True):
        solver = SteadyTurnSolver(p)
        for lean in (10, 15, 20, 25):
            speeds, steers = [], []
            for v in np.linspace(1.5, 8.0, 27):
                try:
                    turn = solver.solve(lean=math.radians(lean), speed=float(v))
                except NoSteadyTurn:
                    continue
                speeds.append(3.6 * v)
                steers.append(math.degrees(turn.steer))
            ax7.plot(speeds, steers, label=f"lean {lean}°")
        ax7.set_title(title, fontsize=9)
        ax7.set_xlabel("speed of the rear contact [km/h]")
        point = TABLE1.point_c() if p is not BENCHMARK else (0.0, 0.0, 0.0)
        for v in (2.0, 3.0, 5.0):
            steers, radii = [], []
            for steer in np.linspace(3.0, 45.0, 22):
                try:
                    turn = solver.solve(steer=math.radians(float(steer)), speed=v)
                except NoSteadyTurn:
                    continue
                steers.append(float(steer))
                radii.append(point_path(solver, turn, point).radius)
            ax8.semilogy(steers, radii, label=f"{v:g} m/s")
        ax8.set_title(title + (": point c" if p is not BENCHMARK else ": rear contact"), fontsize=9)
        ax8.set_xlabel("steer [deg]")
    axes7[0].set_ylabel("steer [deg]")
    axes8[0].set_ylabel("radius of curvature [m]")
    for ax in (*axes7, *axes8):
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    fig7.suptitle(
        "Steady turns: steer against speed at constant lean (cf. Chen et al. 2005 Fig. 7)", fontsize=10
    )
    fig8.suptitle(
        "Steady turns: radius against steer at constant speed (cf. Chen et al. 2005 Fig. 8)", fontsize=10
    )
    for fig, name in ((fig7, "chen2005_fig7.png"), (fig8, "chen2005_fig8.png")):
        fig.tight_layout()
        fig.savefig(ROOT / "docs" / "figures" / name, dpi=120)


def main() -> int:
    rows = compare()
    out = ROOT / "docs" / "results"
    (out / "chen2005_table2.json").write_text(
        json.dumps({str(k): v for k, v in rows.items()}, indent=2) + "\n"
    )
    text = report(rows) + fig8_section()
    (out / "chen2005_table2.md").write_text(text)
    print(text)
    figures()
    return 0


if __name__ == "__main__":
    sys.exit(main())
