"""``bikesim equilibria``: steady turns of the nonlinear reference model."""

from __future__ import annotations

import argparse
import math

import numpy as np

from bikesim.cli.args import (
    NamedParameters,
    UsageError,
    add_command,
    check_solved_points,
    leans_arg,
    speed_arg,
    steer_arg,
)
from bikesim.cli.output import CommandResult, Progress, dumps, json_value, render_table

#: Columns of ``bikesim equilibria``: (key of SteadyTurn.as_dict(), heading, decimals).
TURN_COLUMNS = (
    ("lean_deg", "lean [deg]", 6),
    ("steer_deg", "steer [deg]", 6),
    ("speed", "v [m/s]", 6),
    ("steer_torque", "T_delta [N m]", 6),
    ("pitch_deg", "pitch [deg]", 6),
    ("yaw_rate", "yaw rate [rad/s]", 6),
    ("radius_rear", "R rear [m]", 6),
    ("radius_front", "R front [m]", 6),
    ("radius_com", "R CoM [m]", 6),
)


def _fixed(x: object, decimals: int) -> str:
    return f"{x:.{decimals}f}" if isinstance(x, float) else "-"


def _cmd_equilibria(args: argparse.Namespace) -> CommandResult:
    from bikesim.reference.steady_turn import NoSteadyTurn, SteadyTurnSolver

    named: NamedParameters = args.params
    check_solved_points(args.lean, "--lean", "a steady turn solved")
    if named.mechanism is not None:
        return _unmanned_equilibria(args, named)
    if args.platform is not None:
        raise UsageError(
            f"argument --platform: --params {named.spec} has no tilt mechanism (e.g. --params unmanned)"
        )
    solver = SteadyTurnSolver(named.params)
    leans: list[float] = args.lean
    if args.speed is not None:
        given = {"speed": float(args.speed)}
        condition = f"speed {args.speed!r} m/s"
    else:
        given = {"steer": math.radians(args.steer)}
        condition = f"steer {args.steer!r} deg"
    turns: list[dict[str, object]] = []
    missing: list[str] = []
    bar = Progress(len(leans), "bikesim equilibria", "leans")
    for lean_deg in leans:
        bar.update()
        try:
            with np.errstate(all="ignore"):  # a failed search may divide by zero on its way
                turn = solver.solve(lean=math.radians(lean_deg), **given)
        except NoSteadyTurn as exc:
            turns.append({"lean_deg": lean_deg, "equilibrium": False, "reason": exc.reason})
            missing.append(f"lean {lean_deg!r} deg: {exc.reason}")
            continue
        row = {key: json_value(value) for key, value in turn.as_dict().items()}
        turns.append({**row, "equilibrium": True})
    bar.close()
    error = None
    if missing:
        error = f"no steady turn with {condition} at " + "; ".join(missing)
    if args.json:
        return CommandResult(dumps(turns), 1 if missing else 0, error)
    rows = [[heading for _, heading, _ in TURN_COLUMNS] + ["stable"]]
    for turn_row in turns:
        if not turn_row["equilibrium"]:
            blank = ["-"] * (len(TURN_COLUMNS) - 1)
            rows.append([_fixed(float(turn_row["lean_deg"]), 6), *blank, "none"])  # type: ignore[arg-type]
            continue
        cells = [_fixed(turn_row[key], decimals) for key, _, decimals in TURN_COLUMNS]
        rows.append([*cells, "yes" if turn_row["stable"] else "no"])
    header = (
        f"Steady turns of the nonlinear reference model at {condition}; parameters {named.spec}\n"
        "angles and yaw rate positive to the right (Meijaard et al. 2007); T_delta holds the turn\n"
        "R = radius of the path of the rear contact, the front contact, the centre of mass\n"
        "stable: all roots of the linearization about the turn but the neutral one in the left half-plane"
    )
    table = header + "\n\n" + render_table(rows, right=[True] * len(rows[0])) + "\n"
    if missing:
        table += "\nno equilibrium (none): " + "\n                        ".join(missing) + "\n"
    return CommandResult(table, 1 if missing else 0, error)


#: Columns of the unmanned bicycle's equilibria: (key of UnmannedSteadyTurn.as_dict(), heading).
UNMANNED_COLUMNS = (
    ("lean_deg", "lean [deg]"),
    ("steer_deg", "steer [deg]"),
    ("speed", "v [m/s]"),
    ("steer_torque", "T_delta [N m]"),
    ("yaw_rate", "yaw rate [rad/s]"),
    ("radius_rear", "R rear [m]"),
)
WRENCH_COLUMNS = (("force_u", "F_u [N]"), ("force_w", "F_w [N]"), ("moment_B", "M_B [N m]"))


def _unmanned_equilibria(args: argparse.Namespace, named: NamedParameters) -> CommandResult:
    from bikesim.mechanism import Pose
    from bikesim.mechanism.kinematics import in_workspace
    from bikesim.reference.unmanned_turn import UnmannedTurnSolver

    assert named.mechanism is not None
    if args.speed is None:
        raise UsageError("argument --speed: the unmanned bicycle's turns are solved at a given speed")
    u, w, b_deg = args.platform if args.platform is not None else (0.0, 0.0, 0.0)
    pose = Pose(u, w, math.radians(b_deg))
    m = named.mechanism
    try:
        with np.errstate(all="ignore"):
            reachable = in_workspace(m, pose)
    except (OverflowError, ValueError, np.linalg.LinAlgError):
        reachable = False
    if not reachable:
        raise UsageError(
            f"argument --platform: the pose U={u:g} m, W={w:g} m, B={b_deg:g} deg is outside the mechanism's "
            f"workspace (each branch within ±{math.degrees(m.psi_range):g} deg of its nominal angle and "
            f"±{m.stroke:g} m of stroke, away from singular poses)"
        )
    solver = UnmannedTurnSolver(named.params, named.mechanism)
    turns: list[dict[str, object]] = []
    missing: list[str] = []
    for lean_deg in args.lean:
        try:
            with np.errstate(all="ignore"):
                turn = solver.solve(pose, float(args.speed), lean=math.radians(lean_deg))
        except RuntimeError as exc:
            turns.append({"lean_deg": lean_deg, "equilibrium": False, "reason": str(exc)})
            missing.append(f"lean {lean_deg!r} deg")
            continue
        turns.append({**{k: json_value(v) for k, v in turn.as_dict().items()}, "equilibrium": True})
    error = f"no unmanned steady turn at {', '.join(missing)}" if missing else None
    if args.json:
        return CommandResult(dumps(turns), 1 if missing else 0, error)
    rows = [[h for _, h in UNMANNED_COLUMNS + WRENCH_COLUMNS]]
    for t in turns:
        if not t["equilibrium"]:
            rows.append([_fixed(float(t["lean_deg"]), 6), *["-"] * 8])  # type: ignore[arg-type]
            continue
        rows.append([_fixed(t[k], 6) for k, _ in UNMANNED_COLUMNS + WRENCH_COLUMNS])
    header = (
        f"Steady turns of the unmanned bicycle's reference model at speed {args.speed!r} m/s, platform "
        f"held at u = {u:g} m, w = {w:g} m, B = {b_deg:g} deg; parameters {named.spec}\n"
        "angles and yaw rate positive to the right; T_delta and the platform wrench (F_u, F_w, M_B) hold it"
    )
    table = header + "\n\n" + render_table(rows, right=[True] * len(rows[0])) + "\n"
    return CommandResult(table, 1 if missing else 0, error)


def _platform_arg(text: str) -> tuple[float, float, float]:
    parts = text.split(",")
    try:
        values = tuple(float(x) for x in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be three numbers U,W,B (m, m, deg), got {text!r}") from None
    if len(values) != 3 or not all(math.isfinite(x) for x in values):
        raise argparse.ArgumentTypeError(f"must be three finite numbers U,W,B (m, m, deg), got {text!r}")
    return values[0], values[1], values[2]


def add_parsers(commands: argparse._SubParsersAction) -> None:
    """Register ``equilibria``."""
    equilibria = add_command(
        commands,
        "equilibria",
        "Steady turns of the nonlinear reference model: at each lean, the steer, speed and steer "
        "torque that hold it, with a given speed or a given steer angle.",
        _cmd_equilibria,
        unmanned=True,
    )
    equilibria.add_argument(
        "--platform",
        type=_platform_arg,
        default=None,
        metavar="U,W,B",
        help="the unmanned bicycle (--params unmanned): the platform held at shift U [m], height W [m] "
        "and rotation B [deg] (default 0,0,0); the turns are solved at --speed",
    )
    equilibria.add_argument(
        "--lean",
        required=True,
        type=leans_arg,
        metavar="SPEC",
        help="leans [deg], positive to the right, |lean| < 90: e.g. 5,10,20,30 or -30,-20,..,30",
    )
    fixed = equilibria.add_mutually_exclusive_group(required=True)
    fixed.add_argument("--speed", type=speed_arg, default=None, metavar="V", help="rear contact speed [m/s]")
    fixed.add_argument(
        "--steer",
        type=steer_arg,
        default=None,
        metavar="DEG",
        help="steer angle [deg], positive to the right",
    )
