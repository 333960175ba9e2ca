"""``bikesim family``: a family of steady turns of the reference, followed by continuation
(:mod:`bikesim.reference.turn_family`), with its folds and changes of stability::

    bikesim family --params benchmark --hands-free --start-lean 1          # T_delta = 0
    bikesim family --params benchmark --lean 10 --start-speed 3            # one lean, over speed
    bikesim family --params benchmark --speed 5 --start-lean 1 --json      # one speed, over lean
    bikesim family --params benchmark --hands-free --start-lean 1 --plot hands_free.png
"""

from __future__ import annotations

import argparse
import math

from bikesim.cli.args import (
    NamedParameters,
    UsageError,
    add_command,
    int_arg,
    number_arg,
    speed_arg,
    steer_arg,
)
from bikesim.cli.output import CommandResult, dumps, json_value, render_table

#: The most turns one family may have.
MAX_FAMILY_STEPS = 2000
_lean_arg = number_arg(lambda v: None if abs(v) < 89.0 else "must satisfy |lean| < 89 deg")


def add_parsers(commands: argparse._SubParsersAction) -> None:
    """Register ``family``."""
    family = add_command(
        commands,
        "family",
        "A family of steady turns of the nonlinear reference, followed by pseudo-arclength "
        "continuation from a first turn: hands-free (T_delta = 0), at one lean over speed, or at one "
        "speed over lean; its folds and changes of stability.",
        _cmd_family,
    )
    held = family.add_mutually_exclusive_group(required=True)
    held.add_argument("--hands-free", action="store_true", help="T_delta = 0 along the family (over speed)")
    held.add_argument("--lean", type=_lean_arg, default=None, metavar="DEG", help="the lean held [deg]")
    held.add_argument("--speed", type=speed_arg, default=None, metavar="V", help="the speed held [m/s]")
    family.add_argument("--start-lean", type=_lean_arg, default=None, metavar="DEG", help="first turn's lean")
    family.add_argument("--start-speed", type=speed_arg, default=None, metavar="V", help="first turn's speed")
    family.add_argument(
        "--start-steer", type=steer_arg, default=None, metavar="DEG", help="first turn's steer"
    )
    family.add_argument(
        "--decreasing",
        action="store_true",
        help="set out with the start quantity decreasing (default: increasing)",
    )
    family.add_argument(
        "--steps", type=int_arg(1), default=200, metavar="N", help=f"at most N turns (<= {MAX_FAMILY_STEPS})"
    )
    family.add_argument(
        "--reversed-handlebar",
        action="store_true",
        help="with --hands-free and --start-lean: Basu-Mandal's family with the handlebar turned round, "
        "from its capsize bifurcation off straight running at steer 180 deg",
    )
    family.add_argument("--plot", default=None, metavar="FILE.png", help="also draw the family (matplotlib)")


def _start(args: argparse.Namespace) -> tuple[str, float]:
    given = [
        (name, value)
        for name, value in (
            ("lean", None if args.start_lean is None else math.radians(args.start_lean)),
            ("speed", args.start_speed),
            ("steer", None if args.start_steer is None else math.radians(args.start_steer)),
        )
        if value is not None
    ]
    if len(given) != 1:
        raise UsageError(
            "argument --start-lean: give exactly one of --start-lean, --start-speed, --start-steer"
        )
    return given[0]


def _cmd_family(args: argparse.Namespace) -> CommandResult:
    from bikesim.reference.steady_turn import NoSteadyTurn, SteadyTurnSolver
    from bikesim.reference.turn_family import TurnContinuation, reversed_hands_free_family

    named: NamedParameters = args.params
    if args.steps > MAX_FAMILY_STEPS:
        raise UsageError(f"argument --steps: at most {MAX_FAMILY_STEPS}, got {args.steps}")
    start_name, start_value = _start(args)
    if args.hands_free:
        fixed, value, parameter = "steer_torque", 0.0, "speed"
    elif args.lean is not None:
        fixed, value, parameter = "lean", math.radians(args.lean), "speed"
    else:
        fixed, value, parameter = "speed", float(args.speed), "lean"
    if start_name == fixed:
        raise UsageError(
            f"argument --start-{start_name}: the family holds the {start_name}; start from another"
        )
    solver = SteadyTurnSolver(named.params)
    if args.reversed_handlebar:
        if not args.hands_free or start_name != "lean" or args.decreasing:
            raise UsageError(
                "argument --reversed-handlebar: goes with --hands-free and --start-lean (the lean growing)"
            )
        try:
            family = reversed_hands_free_family(solver, start_value, steps=args.steps)
        except ValueError as exc:
            return CommandResult("", 1, f"no first turn: {exc}")
    else:
        try:
            first = solver.solve(**{fixed: value, start_name: start_value})
        except NoSteadyTurn as exc:
            return CommandResult("", 1, f"no first turn: {exc}")
        continuation = TurnContinuation(solver, fixed, value, parameter)
        family = continuation.follow(
            first, increasing=not args.decreasing, steps=args.steps, along=start_name
        )
    if args.plot is not None:
        _plot(family, args.plot, named.spec)
    turns = [{k: json_value(v) for k, v in t.as_dict().items()} for t in family.turns]
    if args.json:
        return CommandResult(
            dumps(
                {
                    "fixed": {fixed: value},
                    "parameter": parameter,
                    "turns": turns,
                    "folds": family.folds,
                    "stability_changes": family.stability_changes,
                    "stable_ranges": family.stable_ranges(),
                    "ended": family.ended,
                }
            ),
            0,
        )
    rows = [["lean [deg]", "steer [deg]", "v [m/s]", "T_delta [N m]", "R rear [m]", "stable"]]
    for t in turns:
        cells = [
            f"{t['lean_deg']:.4f}",
            f"{t['steer_deg']:.4f}",
            f"{t['speed']:.5f}",
            f"{t['steer_torque']:.5f}",
        ]
        rows.append([*cells, f"{t['radius_rear']:.4g}", "yes" if t["stable"] else "no"])
    reversed_ = ", handlebar reversed" if args.reversed_handlebar else ""
    held = {"steer_torque": f"T_delta = 0 (hands-free){reversed_}", "lean": f"lean {args.lean!r} deg",
            "speed": f"speed {args.speed!r} m/s"}[fixed]  # fmt: skip
    header = [
        f"A family of steady turns of the nonlinear reference, {held}; parameters {named.spec}",
        f"{len(turns)} turns by pseudo-arclength continuation from the {start_name} of the first; "
        f"ended: {family.ended}",
        f"folds in {parameter}: {_between(family.folds)}",
        f"stability changes: {_between(family.stability_changes)}",
    ]
    return CommandResult("\n".join(header) + "\n\n" + render_table(rows, right=[True] * 6) + "\n", 0)


def _between(indices: list[int]) -> str:
    return ", ".join(f"between turns {i} and {i + 1}" for i in indices) or "none"


def _plot(family: object, path: str, spec: str) -> None:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise UsageError("argument --plot: needs matplotlib (pip install 'bikesim[plot]')") from None
    from bikesim.reference.turn_family import TurnFamily

    assert isinstance(family, TurnFamily)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    x = family.values(family.parameter)
    stable = [t.stable for t in family.turns]
    for ax, name in zip(axes, ("lean", "steer"), strict=True):
        y = [math.degrees(v) for v in family.values(name)]
        ax.plot(x, y, "-", color="0.6", lw=1)
        for want, colour, label in ((True, "tab:green", "stable"), (False, "tab:red", "unstable")):
            pick = [i for i, s in enumerate(stable) if s == want]
            ax.plot([x[i] for i in pick], [y[i] for i in pick], "o", color=colour, ms=2.5, label=label)
        for i in family.folds:
            ax.axvline(x[i + 1], color="tab:blue", lw=0.6, ls="--")
        ax.set_xlabel(family.parameter.replace("_", " ") + (" [m/s]" if family.parameter == "speed" else ""))
        ax.set_ylabel(f"{name} [deg]")
        ax.legend(fontsize=8)
    held, value = family.fixed
    fig.suptitle(f"steady turns of {spec}, {held} = {value:g} (dashed: folds)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
