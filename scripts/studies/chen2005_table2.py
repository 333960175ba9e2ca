"""Chen, Dao & Yang (2005) Table 2 reproduced with their reconstructed vehicle (preset
``chen2005``, ``bikesim.parameters.chen2005``), side by side with the printed values; and their Figs. 7
and 8 for their vehicle and the benchmark bicycle.

    python scripts/studies/chen2005_table2.py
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

from bikesim.parameters import BENCHMARK, TABLE1, ChenTable1, TriangleInequalityWarning
from bikesim.reference import published
from bikesim.reference.steady_turn import NoSteadyTurn, SteadyTurnSolver
from bikesim.reference.turn_points import point_path

ROOT = Path(__file__).resolve().parents[2]
KINEMATIC = ("radius_c", "height_c", "pitch_deg")
DYNAMIC = ("yaw_rate", "speed_c", "steer_torque")
#: Table 2's other columns: point c's velocity in the body frame and the wheel rates (dynamics:
#: they scale with the speed).
MORE_DYNAMIC = ("v_x", "v_y", "v_z", "rear_wheel_rate", "front_wheel_rate")
HALF_UNIT = 5e-4  # Table 1's positions and r [m], and Table 2's steer [deg]: 3 decimals


def row(table: ChenTable1, lean_deg: float, steer_deg: float) -> dict[str, float]:
    """The reference's steady turn at the printed lean and steer, in Table 2's columns."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TriangleInequalityWarning)
        solver = SteadyTurnSolver(table.parameters())
    turn = solver.solve(lean=math.radians(lean_deg), steer=math.radians(steer_deg))
    c = point_path(solver, turn, table.point_c())
    vx, vy, vz = (3.6 * v for v in c.velocity_frame)  # km/h, as printed
    return {
        "radius_c": c.radius,
        "height_c": c.height,
        "pitch_deg": math.degrees(turn.pitch),
        "yaw_rate": turn.yaw_rate,
        "speed_c": c.speed,
        "steer_torque": turn.steer_torque,
        "v_x": vx,
        "v_y": vy,
        "v_z": vz,
        "rear_wheel_rate": abs(turn.rear_wheel_rate),
        "front_wheel_rate": abs(turn.front_wheel_rate),
        "alpha_r_deg": math.degrees(turn.contact_angle_rear),
        "alpha_f_deg": math.degrees(turn.contact_angle_front),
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
    p = {**published.CHEN2005_TABLE2[lean], **published.CHEN2005_TABLE2_WHEELS[lean]}
    return {**p, "speed_c": math.sqrt(p["v_x"] ** 2 + p["v_y"] ** 2 + p["v_z"] ** 2) / 3.6}


def compare() -> dict[int, Any]:
    rows = {}
    for lean in published.CHEN2005_TABLE2:
        steer = published.CHEN2005_TABLE2[lean]["steer_deg"]
        ours = row(TABLE1, lean, steer)
        sensitivity: dict[str, float] = dict.fromkeys(DYNAMIC + MORE_DYNAMIC, 0.0)
        for variant in (
            dataclasses.replace(TABLE1, I_A=(0.376, *TABLE1.I_A[1:])),
            dataclasses.replace(TABLE1, I_A=(1.0, *TABLE1.I_A[1:])),
            dataclasses.replace(TABLE1, I_A_xz=0.07),
            dataclasses.replace(TABLE1, I_A_xz=-0.07),
        ):
            other = row(variant, lean, steer)
            for key in DYNAMIC + MORE_DYNAMIC:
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
        "reconstructed (`bikesim.parameters.chen2005`); `python "
        "scripts/studies/chen2005_table2.py`.  Each row fixes "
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
        "small difference of large terms, is not reproduced, and no physical inertia of the body — "
        "what Table 1 does not show legibly — reproduces it (the fit below).",
    ]
    return "\n".join(lines) + "\n"


def more_columns_section(rows: dict[int, Any]) -> str:
    """Table 2's columns beyond lean, steer, yaw rate, speed, height, pitch, torque and radius:
    point c's velocity in the body frame, the wheel rates and the contact angles."""
    lines = [
        "",
        "## The other columns",
        "",
        "Point c's velocity in the body frame (x forward, y right, z down, leaned and pitched with it; "
        "km/h), each wheel's rate relative to its carrier (rad/s; the seed's alternating signs are "
        "the extraction's) and the contact angles (deg: in each wheel plane, from the carrier's z "
        "axis to the contact point).  Printed / bikesim (difference); the velocities and rates "
        "scale with the speed, so they follow its −0.8 to +0.1 %.",
        "",
        "| lean [deg] | v_x | v_y | v_z | rear wheel rate | front wheel rate | α_r: printed / bikesim "
        "(Chen's own −θ) | α_s: bikesim (seed text) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    words = published.CHEN2005_TABLE2_ALPHA_S_TEXT
    for lean, r in rows.items():
        ours, pr = r["bikesim"], r["printed"]

        def rel(key: str, ours: dict[str, float] = ours, pr: dict[str, float] = pr) -> str:
            return f"{pr[key]:.3f} / {ours[key]:.3f} ({100 * (abs(ours[key]) / abs(pr[key]) - 1):+.1f} %)"

        lines.append(
            f"| {lean} | {rel('v_x')} | {rel('v_y')} | {rel('v_z')} | {rel('rear_wheel_rate')} | "
            f"{rel('front_wheel_rate')} | {pr['alpha_r_deg']:.3f} / {ours['alpha_r_deg']:.3f} "
            f"({-pr['pitch_deg']:.3f}) | {ours['alpha_f_deg']:.3f} |"
        )
    gaps = {
        lean: abs(abs(r["printed"]["alpha_r_deg"]) - abs(r["bikesim"]["alpha_r_deg"]))
        for lean, r in rows.items()
    }
    own = {
        lean: abs(abs(r["printed"]["alpha_r_deg"]) - abs(r["printed"]["pitch_deg"]))
        for lean, r in rows.items()
    }
    lines += [
        "",
        "For a knife-edge wheel the rear contact angle is the pitch with its sign turned (the "
        "contact point lies straight below the rear axle in the wheel plane), as the reference has it "
        "to round-off.  Chen's α_r column agrees with the reference's exact pitch to "
        + ", ".join(f"{gaps[lean]:.3f}°" for lean in rows)
        + " (in magnitude; his sign is the opposite, at 25° the seed shows no minus), while his own "
        "pitch column departs from his α_r by "
        + ", ".join(f"{own[lean]:.3f}°" for lean in rows)
        + ": the table is inconsistent with itself there, and its pitch column is the one that is "
        "off.  The front contact angle's row has lost digits in the seed "
        f"(`{words}`); the reference's values are given beside it unread.",
    ]
    return "\n".join(lines) + "\n"


#: Body A's x-x moment and xz product the fits may take [kg m²]: every tensor with the read
#: I_yy = 1.934 and I_zz = 1.558 that a rigid body can have (positive, the triangle
#: inequality of its principal moments), through Ixz = s √(I_yy² − (I_xx − I_zz)²) / 2.
def _inertia(x: np.ndarray) -> tuple[float, float]:
    Iyy, Izz = TABLE1.I_A[1], TABLE1.I_A[2]
    ixx = float(x[0])
    return ixx, float(x[1]) * math.sqrt(max(0.0, Iyy**2 - (ixx - Izz) ** 2)) / 2.0


def _with_inertia(ixx: float, ixz: float) -> ChenTable1:
    return dataclasses.replace(TABLE1, I_A=(ixx, *TABLE1.I_A[1:]), I_A_xz=ixz)


def _fit(residuals: Any) -> tuple[np.ndarray, Any]:
    from scipy.optimize import least_squares

    Iyy, Izz = TABLE1.I_A[1], TABLE1.I_A[2]
    best = None
    for start in ((0.5, 0.0), (1.5, 0.5), (3.0, -0.5)):
        fit = least_squares(residuals, start, bounds=([Iyy - Izz, -1.0], [Iyy + Izz, 1.0]), diff_step=1e-4)
        if best is None or fit.cost < best.cost:
            best = fit
    assert best is not None
    return best.x, best


def inertia_fit_section() -> str:
    """Body A's illegible I_xx and I_xz fitted to the printed steer torques (least squares over
    every physical tensor), then checked on the yaw rates and speeds; and the other way round."""
    leans = list(published.CHEN2005_TABLE2)
    pr = {lean: printed(lean) for lean in leans}

    def rows_at(x: np.ndarray) -> dict[int, dict[str, float]]:
        table = _with_inertia(*_inertia(x))
        return {lean: row(table, lean, pr[lean]["steer_deg"]) for lean in leans}

    def torques(got: dict[int, dict[str, float]]) -> list[float]:
        return [got[lean]["steer_torque"] - pr[lean]["steer_torque"] for lean in leans]

    def speeds(got: dict[int, dict[str, float]]) -> list[float]:
        return [got[lean][key] / pr[lean][key] - 1 for lean in leans for key in ("yaw_rate", "speed_c")]

    def jacobian(measure: Any, ixx: float, ixz: float, h: float = 1e-4) -> np.ndarray:
        """∂ residuals / ∂ (I_xx, I_xz) by central differences."""

        def at(a: float, b: float) -> np.ndarray:
            table = _with_inertia(a, b)
            return np.array(measure({lean: row(table, lean, pr[lean]["steer_deg"]) for lean in leans}))

        return np.column_stack([(at(ixx + h, ixz) - at(ixx - h, ixz)) / (2 * h),
                                (at(ixx, ixz + h) - at(ixx, ixz - h)) / (2 * h)])  # fmt: skip

    lines = [
        "",
        "## Body A's illegible inertia, fitted",
        "",
        "I_xx and I_xz of body A (Table 1 shows neither legibly) fitted by least squares over every "
        "tensor a rigid body can have with the read I_yy = 1.934 and I_zz = 1.558 kg m² "
        "(I_xx from 0.376 to 3.492 kg m², I_xz within the triangle inequality of the principal "
        "moments), from several starts.  Conditioning: the singular values of the residuals' Jacobian "
        "in (I_xx, I_xz) at the fit.",
        "",
        "| fitted to | I_xx, I_xz [kg m²] | residuals | σ_max / σ_min of the Jacobian | "
        "the columns not fitted, at the fit |",
        "|---|---|---|---|---|",
    ]
    fits: list[dict[str, list[float]]] = []
    for name, measure, check in (
        ("the 4 steer torques [N m]", torques, speeds),
        ("the 4 yaw rates and 4 speeds of c (relative)", speeds, torques),
    ):
        x, fit = _fit(lambda x, measure=measure: measure(rows_at(x)))
        ixx, ixz = _inertia(x)
        sv = np.linalg.svd(jacobian(measure, ixx, ixz), compute_uv=False)
        cond = f"{sv[0]:.2g} / {sv[-1]:.2g}"
        other = check(rows_at(x))
        fits.append({"residuals": list(fit.fun), "sigma": list(sv)})
        fitted = ", ".join(f"{v:+.3g}" for v in fit.fun)
        unused = ", ".join(f"{v:+.3g}" for v in other)
        lines.append(f"| {name} | {ixx:.3f}, {ixz:+.3f} | {fitted} | {cond} | {unused} |")
    span = TABLE1.I_A[1] + TABLE1.I_A[2] - (TABLE1.I_A[1] - TABLE1.I_A[2])  # I_xx's physical range
    torque_fit, speed_fit = fits
    worst = max(torque_fit["residuals"], key=abs)
    lines += [
        "",
        f"No physical inertia of body A brings the steer torques near the printed ones: the best fit "
        f"leaves {worst:+.3f} N m in its worst row (the printed torques are at most "
        f"{max(abs(pr[lean]['steer_torque']) for lean in leans):.3f} N m), and the torques move by at "
        f"most {torque_fit['sigma'][0]:.2g} N m per kg m² of inertia (the Jacobian's largest "
        f"singular value; ≈ {torque_fit['sigma'][0] * span:.2g} N m across the {span:.2f} kg m² that "
        f"I_xx may span) — the other direction is all but blind ({torque_fit['sigma'][1]:.1g}).  The "
        f"yaw rates and speeds are blinder still ({speed_fit['sigma'][0]:.1g} per kg m²): their "
        "offsets of up to 0.9 % are not the inertia's either.  So Table 2's torque column, and the "
        "rates' sub-percent offsets, are inconsistent with Table 1 as read whatever its illegible "
        "entries are; the kinematic columns, which no inertia touches, agree (above).  The torques "
        "would need other masses or positions, or another definition of the torque.",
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
    text = report(rows) + more_columns_section(rows) + inertia_fit_section() + fig8_section()
    (out / "chen2005_table2.md").write_text(text)
    print(text)
    figures()
    return 0


if __name__ == "__main__":
    sys.exit(main())
