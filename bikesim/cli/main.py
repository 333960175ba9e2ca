"""The ``bikesim`` command line: the benchmark bicycle's linear model, eigenvalues, critical
speeds, steady turns, simulations, and the MuJoCo-against-reference regression report.

Every subcommand takes ``--params P``, where ``P`` is a preset name (``benchmark``,
Meijaard et al. 2007, Table 1) or the path of a ``.toml`` or ``.json`` file holding
exactly the 26 parameter symbols (see :func:`bikesim.parameters.save_parameters`).
``--json`` prints one JSON value on stdout instead of a table (an object; for
``equilibria`` a list of objects); complex numbers are written as ``[re, im]`` pairs.

Usage examples::

    # M, C1, K0, K2 of eq. (5.1), and A, B of the state-space form at 5 m/s
    bikesim linear --params benchmark
    bikesim linear --params benchmark --speed 5 --json

    # the four lean-steer eigenvalues, sorted by real then imaginary part
    bikesim eig --params benchmark --source reference --speeds 0,0.5,..,10
    bikesim eig --params my_bike.toml --source mujoco --mode exact --speeds 3,5 --json
    bikesim eig --params benchmark --source mujoco --method step --speeds 4.5

    # weave and capsize speeds (null in JSON when there is none)
    bikesim critical-speeds --params benchmark --source reference --json
    bikesim critical-speeds --params benchmark --source mujoco --mode exact

    # the validation table: reference and MuJoCo (fast and exact) side by side
    bikesim table --params benchmark
    bikesim table --params benchmark --speeds 0,0.25,..,10 --json

    # steady turns of the nonlinear reference at each lean [deg], given the speed or the
    # steer angle [deg]; JSON: a list of SteadyTurn.as_dict() objects
    bikesim equilibria --params benchmark --lean 5,10,20,30 --speed 5
    bikesim equilibria --params benchmark --lean 0,5,..,30 --steer 3 --json
    bikesim equilibria --params benchmark --lean -30,-20,..,-10 --steer -3

    # the motion from an upright-frame initial state (lean, steer in deg; rates in rad/s),
    # hands free or under a constant steer torque, sampled every --sample s (default 0.01;
    # for MuJoCo a multiple of its timestep), until --duration or a fall (|lean| >= 45 deg);
    # JSON: {"t", "lean", "steer", "yaw", "speed", "energy": [...], "stopped": null or why}
    bikesim simulate --params benchmark --source reference --speed 4.6 --lean-rate 0.5 --duration 5
    bikesim simulate --params benchmark --source mujoco --mode exact --speed 4.6 --lean-rate 0.5 \
        --duration 5 --json

    # the regression report: every quantity of bikesim.validation.regression.regression_report with its
    # tolerance, for both contact modes (or one, with --mode); progress on stderr (also with --json)
    bikesim compare --params benchmark
    bikesim compare --params benchmark --mode exact --json

    # episodes of the gymnasium environment under a policy (zero, random, lqr or an .npz
    # file of open-loop actions), recorded to an .npz with a JSON sidecar (bikesim.rollout
    # documents the format); episode i is seeded with --seed + i; progress bar on stderr
    # (not with --json); --params is optional here (default benchmark)
    bikesim rollout --policy zero --episodes 8 --steps 500 --seed 0 --out runs/zero.npz
    bikesim rollout --policy random --episodes 4 --steps 1000 --mode exact --out random.npz
    bikesim rollout --policy lqr --task heading --target-speed 4 --steps 1000 --out lqr.npz \
        --video lqr.mp4

    # a vehicle of the steering study (Feve & Huret 1998) coasting on a turn: the closed-form
    # and the measured instant rotation centre, per-wheel slip and speeds (bikesim.cli.vehicle)
    bikesim vehicle --kind car --steering parallel --steer 8 --speed 2 --json

``python -m bikesim`` is the same program.

Speeds (``--speeds SPEC``) are a comma-separated list of numbers (``0,0.5,1``) or
an arithmetic progression ``first,second,..,last`` (``0,0.5,..,10`` is 0 to 10 in
steps of 0.5, both ends included); every speed must be finite and >= 0, and
``last`` must lie on the progression.  ``--lean`` of ``equilibria`` is written the same
way, in degrees, of either sign and with |lean| < 90 (a value that starts with a minus
sign may follow the option as ``--lean -30,-20,..,30`` or ``--lean=-30,-20,..,30``).
Angles in the output are in radians, except where a key or column says deg; lean, steer
and yaw are positive to the right (Meijaard et al. 2007).  In JSON, NaN and infinities
are written as null.

Exit status: 0 on success; 2 for bad input (an unknown preset, an unreadable or invalid
parameter file, a magnitude outside its physical range — ``bikesim.parameters`` and
``bikesim.cli.args`` give them —, a bad option value, an unknown or missing option), with one
line ``bikesim: error: <message>`` naming the field or argument on stderr; 1, also with one
line on stderr, when the computation itself fails or finds nothing (e.g. the exact mode's C
callback cannot be built — ``table`` then prints the rest —, an identification finds no
equilibrium, ``equilibria`` finds no steady turn at a lean (after the whole table, the
``none`` rows say why), a ``rollout`` episode diverged (the files are written), or ``rollout
--video`` lacks imageio or a GL context); ``compare`` exits with 1 when a quantity exceeds its
tolerance, after printing the whole report; 130 when interrupted (Ctrl-C) and 143 when
terminated (SIGTERM), quietly, leaving no temporary file.  Every figure of these rules is
counted by ``scripts/checks/reliability.py`` (``docs/reliability.md``).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import signal
import sys
import warnings
from collections.abc import Sequence

from bikesim import __version__
from bikesim.cli import compare, family, linear, rollout, simulate, turns, vehicle
from bikesim.cli.args import NamedParameters, Parser, UsageError
from bikesim.cli.output import CommandResult, dumps
from bikesim.cli.signals import TERMINATED, terminate
from bikesim.parameters import ParameterError, TriangleInequalityWarning, balance_inertia

__all__ = ["PROG", "build_parser", "main"]

PROG = "bikesim"


def build_parser() -> argparse.ArgumentParser:
    """The ``bikesim`` argument parser (errors raise :class:`~bikesim.cli.args.UsageError`)."""
    parser = Parser(
        prog=PROG,
        description="Two-wheeled vehicles in MuJoCo against analytic reference models: the "
        "Whipple-Carvallo bicycle (Meijaard et al. 2007: presets benchmark, crescendo, chen2005, or "
        "any parameter file; linear, eig, critical-speeds, table, equilibria, simulate, compare, "
        "rollout), the unmanned bicycle with its 2-RHR tilt mechanism (--params unmanned: compare, "
        "equilibria --platform, rollout of UnmannedBicycle-v1), and the wheeled vehicles of the "
        "steering study (vehicle: three-wheeler, articulated, car, car-4ws).",
        epilog="Run 'bikesim COMMAND --help' for the options of a command.",
        allow_abbrev=False,
    )
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for group in (linear, turns, family, simulate, compare, rollout):
        group.add_parsers(commands)
    vehicle.add_vehicle_command(commands)  # the vehicles of issue #6
    return parser


#: The longest message printed [characters]: a value quoted whole (a number of ten million
#: digits) would make a line of megabytes; the middle is cut.
MAX_MESSAGE = 2000


def _one_line(message: str) -> str:
    """A message on one line: its non-blank lines joined by ' | ', at most :data:`MAX_MESSAGE`
    characters (the middle cut)."""
    lines = [line.strip() for line in str(message).splitlines() if line.strip()]
    text = " | ".join(lines) if lines else "unknown error"
    if len(text) > MAX_MESSAGE:
        half = MAX_MESSAGE // 2
        text = f"{text[:half]} …[{len(text) - 2 * half} characters cut]… {text[-half:]}"
    return text


def _fail(message: str, status: int) -> int:
    print(f"{PROG}: error: {_one_line(message)}", file=sys.stderr)
    return status


#: Options whose value may start with a minus sign (``--lean -10,-5,..,10``, ``--lean-rate -1e-3``).
NUMERIC_OPTIONS = frozenset(
    ("--lean", "--steer", "--lean-rate", "--steer-rate", "--steer-torque", "--speed", "--speeds",
     "--duration", "--sample", "--episodes", "--steps", "--seed", "--target-speed")
)  # fmt: skip


def _attach_negative_values(argv: Sequence[str]) -> list[str]:
    """``--lean -10,5`` -> ``--lean=-10,5``: argparse takes only plain negative numbers such
    as ``-10`` for values, and would read ``-10,5`` or ``-1e-3`` as an unknown option."""
    out: list[str] = []
    args = list(argv)
    i = 0
    while i < len(args):
        token = args[i]
        following = args[i + 1] if i + 1 < len(args) else ""
        if token in NUMERIC_OPTIONS and following[:1] == "-" and following[1:2] in set("0123456789."):
            out.append(f"{token}={following}")
            i += 2
        else:
            if token == "--":
                out += args[i:]
                break
            out.append(token)
            i += 1
    return out


def _warn(message: str) -> None:
    print(f"{PROG}: warning: {_one_line(message)}", file=sys.stderr)


def _balance(args: argparse.Namespace) -> dict[str, list[float]]:
    """``--balance-inertia``: replace ``args.params`` by the balanced set; the changes made."""
    named = getattr(args, "params", None)
    if not getattr(args, "balance_inertia", False) or not isinstance(named, NamedParameters):
        return {}
    balanced, changes = balance_inertia(named.params)
    if changes:
        args.params = dataclasses.replace(named, params=balanced)
        _warn(
            "--balance-inertia: "
            + ", ".join(f"{k} {old:.6g} -> {new:.6g} kg m²" for k, (old, new) in changes.items())
        )
    return {k: [old, new] for k, (old, new) in changes.items()}


def _with_adjustments(output: str, adjusted: dict[str, list[float]]) -> str:
    """A JSON output with ``"adjusted_parameters": {field: [old, new]}`` added (to each object of a list)."""
    value = json.loads(output)
    for item in value if isinstance(value, list) else [value]:
        if isinstance(item, dict):
            item["adjusted_parameters"] = adjusted
    return dumps(value)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``bikesim`` command line with ``argv`` (default ``sys.argv[1:]``); the exit status."""
    shown: set[str] = set()

    def show(message: Warning | str, category: type[Warning], *_: object, **__: object) -> None:
        if str(message) not in shown:
            shown.add(str(message))
            _warn(str(message))

    previous = signal.getsignal(signal.SIGTERM)
    # SIGTERM ends the run as Ctrl-C does (bikesim.cli.signals).
    signal.signal(signal.SIGTERM, terminate)
    TERMINATED.clear()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("always", TriangleInequalityWarning)
            warnings.showwarning = show
            status = _main(argv)
    except KeyboardInterrupt:
        status = _fail("interrupted", 130)
    finally:
        signal.signal(signal.SIGTERM, previous)
    # A SIGTERM that landed inside an extension module's import surfaces as an ImportError: the
    # exit status is still the signal's.
    return 128 + TERMINATED[0] if TERMINATED else status


def _main(argv: Sequence[str] | None) -> int:
    parser = build_parser()
    tokens = list(sys.argv[1:] if argv is None else argv)
    for token in tokens:  # argparse turns OPTION=-- into an empty list that skips the option's type
        if token.startswith("--") and token.partition("=")[2] == "--":
            return _fail(f"argument {token.partition('=')[0]}: expected a value, got '--'", 2)
    try:
        args = parser.parse_args(_attach_negative_values(tokens))
    except UsageError as exc:
        return _fail(str(exc), 2)
    except SystemExit as exc:  # --help and --version
        return exc.code if isinstance(exc.code, int) else 0
    adjusted = _balance(args)
    named = getattr(args, "params", None)
    if isinstance(named, NamedParameters) and named.mechanism is not None and not args.accepts_unmanned:
        return _fail(
            f"argument --params: {named.spec!r} is an unmanned bicycle; {args.command} takes a plain "
            "bicycle (the unmanned one is accepted by compare and rollout)",
            2,
        )
    try:
        result = args.handler(args)
    except (UsageError, ParameterError) as exc:
        return _fail(str(exc), 2)
    except KeyboardInterrupt:
        return _fail("interrupted", 130)
    except RuntimeError as exc:  # NativeBuildError, identification failures, SimulationDiverged
        return _fail(str(exc) or type(exc).__name__, 1)
    except Exception as exc:  # never a traceback
        return _fail(f"{type(exc).__name__}: {exc}", 1)
    if isinstance(result, str):
        result = CommandResult(result)
    if adjusted and getattr(args, "json", False):
        result = dataclasses.replace(result, output=_with_adjustments(result.output, adjusted))
    try:
        sys.stdout.write(result.output)
        sys.stdout.flush()
    except BrokenPipeError:  # e.g. `bikesim table ... | head`
        try:  # keep the interpreter's final flush from reporting it again
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        except (OSError, ValueError):
            pass
        return 1
    if result.error is not None:
        return _fail(result.error, result.status)
    return result.status


if __name__ == "__main__":
    raise SystemExit(main())
