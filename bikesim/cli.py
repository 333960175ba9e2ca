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

    # the regression report: every quantity of bikesim.compare.regression_report with its
    # tolerance, for both contact modes (or one, with --mode); progress on stderr (not with --json)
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
    # and the measured instant rotation centre, per-wheel slip and speeds (bikesim.vehicles.cli)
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

Exit status: 0 on success; 2 for bad input (an unknown preset, an unreadable or
invalid parameter file, a bad option value, an unknown or missing option), with
one line ``bikesim: error: <message>`` on stderr; 1, also with one line on
stderr, when the computation itself fails (e.g. the exact mode's C callback
cannot be built, an identification finds no equilibrium, ``equilibria`` finds no
steady turn at a lean (the line names the lean), or ``rollout --video`` lacks imageio or
a GL context).  ``compare`` exits with 1 when a quantity
exceeds its tolerance, after printing the whole report (with a one-line complaint on stderr
unless ``--json``: the JSON's ``"passed"`` is false).
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NoReturn

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bikesim import __version__
from bikesim.analysis import max_eigenvalue_error
from bikesim.mechanism import MechanismParameters
from bikesim.parameters import ParameterError, WhippleParameters
from bikesim.reference.linear import (
    INPUTS,
    STATES,
    canonical_matrices,
    critical_speeds,
    eigenvalues,
    state_space,
)

__all__ = [
    "DEFAULT_TABLE_SPEEDS",
    "LEANS",
    "SPEEDS",
    "CommandResult",
    "NumberList",
    "UsageError",
    "build_parser",
    "main",
    "max_relative_error",
    "parse_leans",
    "parse_numbers",
    "parse_speeds",
]

PROG = "bikesim"
#: Speeds of ``bikesim table`` when ``--speeds`` is not given.
DEFAULT_TABLE_SPEEDS = "0,1,..,10"
#: The most speeds one ``--speeds`` may expand to.
MAX_SPEEDS = 100_000
#: A progression's last value may miss ``first + n * step`` by this many steps.
PROGRESSION_TOL = 1e-9
SOURCES = ("reference", "mujoco")
MODES = ("fast", "exact")
#: The tasks of ``bikesim rollout --task`` (:data:`bikesim.tasks.TASKS`).
TASK_NAMES = ("balance", "heading", "path")
METHODS = ("continuous", "step")
METHOD_LABELS = {"continuous": "linearized vector field", "step": "linearized step map"}
#: Decimals of eigenvalues and critical speeds in the text tables.
EIG_DECIMALS = 9
SPEED_DECIMALS = 10
#: Significant digits of the matrices in the text output of ``bikesim linear``.
MATRIX_DIGITS = 14
#: Leans and steer angles given in degrees must satisfy |angle| < this.
MAX_ANGLE_DEG = 90.0
#: ``bikesim simulate`` stops when |lean| reaches this (the bicycle has fallen).
FALL_LEAN_DEG = 45.0
#: Sampling interval of ``bikesim simulate`` when ``--sample`` is not given [s].
DEFAULT_SAMPLE = 0.01
#: The most samples one ``bikesim simulate`` run may have.
MAX_SAMPLES = 1_000_000
#: A duration may exceed a whole number of samples by this fraction of a sample (round-off).
SAMPLE_TOL = 1e-9
#: The most control steps (episodes x steps) one ``bikesim rollout`` may record.
MAX_ROLLOUT_STEPS = 10_000_000

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]
Payload = dict[str, Any]


@dataclass(frozen=True)
class CommandResult:
    """What a command prints on stdout, its exit status, and a one-line complaint for stderr."""

    output: str
    status: int = 0
    error: str | None = None


Handler = Callable[[argparse.Namespace], "str | CommandResult"]


class UsageError(Exception):
    """Bad input on the command line: reported on one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line (no usage text) and exit status 2."""

    def error(self, message: str) -> NoReturn:
        raise UsageError(message)


# -- option values ----------------------------------------------------------------------------


@dataclass(frozen=True)
class NamedParameters:
    """A parameter set and the ``--params`` text it came from."""

    spec: str
    params: WhippleParameters
    mechanism: MechanismParameters | None = None
    """The tilt mechanism of an unmanned bicycle (``params`` is then its bicycle)."""


def _params_arg(spec: str) -> NamedParameters:
    from bikesim.unmanned_parameters import UnmannedParameters, resolve_any_parameters

    try:
        params = resolve_any_parameters(spec)
    except ParameterError as exc:
        message = str(exc)
        # resolve_parameters names the option "params"; argparse already says "argument --params".
        message = message.removeprefix("params: ")
        raise argparse.ArgumentTypeError(message) from None
    if isinstance(params, UnmannedParameters):
        return NamedParameters(spec, params.bicycle, params.mechanism)
    return NamedParameters(spec, params)


@dataclass(frozen=True)
class NumberList:
    """How one kind of number list (``--speeds``, ``--lean``) is named and checked."""

    noun: str
    """One value, as messages name it: ``speed``."""
    plural: str
    example: str
    """Shown in the message for an empty list or value."""
    rule: Callable[[float], str | None]
    """None for an allowed (finite) value, else the rule it breaks (``must be >= 0``)."""


def _nonnegative(value: float) -> str | None:
    return None if value >= 0.0 else "must be >= 0"


def _lean_rule(value: float) -> str | None:
    return None if abs(value) < MAX_ANGLE_DEG else f"must satisfy |lean| < {MAX_ANGLE_DEG:g} deg"


#: ``--speeds`` [m/s]: finite and >= 0.
SPEEDS = NumberList("speed", "speeds", "0,0.5,1 or 0,0.5,..,10", _nonnegative)
#: ``--lean`` of ``bikesim equilibria`` [deg]: finite, either sign, |lean| < 90.
LEANS = NumberList("lean", "leans", "5,10,20 or -30,-20,..,30", _lean_rule)


def _number_value(text: str, what: str, kind: NumberList) -> float:
    text = text.strip()
    if not text:
        raise ValueError(f"empty {what}; write numbers separated by commas, e.g. {kind.example}")
    try:
        value = float(text)
    except ValueError:
        raise ValueError(f"{what} {text!r} is not a number") from None
    if not math.isfinite(value):
        raise ValueError(f"{what} {text!r} must be finite")
    broken = kind.rule(value)
    if broken is not None:
        raise ValueError(f"{what} {text!r} {broken}")
    return value + 0.0  # -0.0 -> 0.0


def parse_numbers(spec: str, kind: NumberList = SPEEDS) -> list[float]:
    """Numbers from ``a,b,c`` (a list) or ``first,second,..,last`` (a progression).

    The progression runs from ``first`` in steps of ``second - first`` (> 0) up to
    and including ``last``, which must be ``first + n * step`` for a whole n (up to a
    relative tolerance); its values are ``first + (last - first) * k / n`` so that
    both ends are exact.  Every value must be finite and obey ``kind.rule``.  Raises
    :class:`ValueError` with a one-line message.

    >>> parse_numbers("-10,-5,..,10", LEANS)
    [-10.0, -5.0, 0.0, 5.0, 10.0]
    """
    noun, plural = kind.noun, kind.plural
    items = [item.strip() for item in spec.split(",")]
    if not spec.strip():
        raise ValueError(f"no {plural} given; write numbers separated by commas, e.g. {kind.example}")
    if ".." not in items:
        if len(items) > MAX_SPEEDS:
            raise ValueError(f"at most {MAX_SPEEDS} {plural}, got {len(items)}")
        return [_number_value(item, noun, kind) for item in items]
    if len(items) != 4 or items[2] != "..":
        raise ValueError(
            f"a progression is written first,second,..,last (e.g. {kind.example.split(' or ')[-1]}), "
            f"got {spec!r}"
        )
    first = _number_value(items[0], f"first {noun}", kind)
    second = _number_value(items[1], f"second {noun}", kind)
    last = _number_value(items[3], f"last {noun}", kind)
    step = second - first
    if not step > 0.0:
        raise ValueError(f"progression step (second - first) must be > 0, got {items[1]} - {items[0]}")
    if last < second:
        raise ValueError(f"last {noun} {items[3]} must be >= the second {noun} {items[1]}")
    steps = (last - first) / step
    n = round(steps)
    if abs(steps - n) > PROGRESSION_TOL * max(1.0, steps):
        raise ValueError(
            f"last {noun} {items[3]} is not on the progression {items[0]}, {items[1]}, ... "
            f"(step {step!r}): it is {steps:.6g} steps from the first"
        )
    if n + 1 > MAX_SPEEDS:
        raise ValueError(f"at most {MAX_SPEEDS} {plural}, the progression {spec!r} has {n + 1}")
    return [first + (last - first) * k / n for k in range(n)] + [last]


def parse_speeds(spec: str) -> list[float]:
    """Speeds [m/s] from ``0,0.5,1`` (a list) or ``first,second,..,last`` (a progression).

    :func:`parse_numbers` with the rule of :data:`SPEEDS` (finite, >= 0).

    >>> parse_speeds("0,0.5,..,2")
    [0.0, 0.5, 1.0, 1.5, 2.0]
    >>> parse_speeds("3, 5")
    [3.0, 5.0]
    """
    return parse_numbers(spec, SPEEDS)


def parse_leans(spec: str) -> list[float]:
    """Leans [deg] for ``bikesim equilibria``: like :func:`parse_speeds`, but either sign
    and |lean| < 90.

    >>> parse_leans("-5, 5,10")
    [-5.0, 5.0, 10.0]
    """
    return parse_numbers(spec, LEANS)


def _list_arg(parse: Callable[[str], list[float]]) -> Callable[[str], list[float]]:
    def convert(spec: str) -> list[float]:
        try:
            return parse(spec)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    return convert


_speeds_arg = _list_arg(parse_speeds)
_leans_arg = _list_arg(parse_leans)


def _number_arg(rule: Callable[[float], str | None]) -> Callable[[str], float]:
    """An option value: a finite number obeying ``rule`` (None, or the rule it breaks)."""

    def convert(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text.strip()!r} is not a number") from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"{text.strip()!r} must be finite")
        broken = rule(value)
        if broken is not None:
            raise argparse.ArgumentTypeError(f"{text.strip()!r} {broken}")
        return value + 0.0

    return convert


def _speed_arg(text: str) -> float:
    try:
        return _number_value(text, "speed", SPEEDS)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _angle_rule(name: str, limit_deg: float, why: str = "") -> Callable[[float], str | None]:
    return lambda value: None if abs(value) < limit_deg else f"must satisfy |{name}| < {limit_deg:g} deg{why}"


_finite_arg = _number_arg(lambda value: None)
_positive_arg = _number_arg(lambda value: None if value > 0.0 else "must be > 0")
_steer_arg = _number_arg(_angle_rule("steer", MAX_ANGLE_DEG))
_initial_lean_arg = _number_arg(_angle_rule("lean", FALL_LEAN_DEG, " (the fall limit)"))


def _int_arg(minimum: int) -> Callable[[str], int]:
    """An option value: an integer >= ``minimum``."""

    def convert(text: str) -> int:
        try:
            value = int(text.strip())
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text.strip()!r} is not an integer") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"{text.strip()!r} must be an integer >= {minimum}")
        return value

    return convert


# -- the parser -------------------------------------------------------------------------------


def build_parser() -> argparse.ArgumentParser:
    """The ``bikesim`` argument parser (errors raise :class:`UsageError`)."""
    parser = _Parser(
        prog=PROG,
        description="The Whipple-Carvallo benchmark bicycle (Meijaard et al. 2007): the linear "
        "reference model and the MuJoCo model, compared.",
        epilog="Run 'bikesim COMMAND --help' for the options of a command.",
        allow_abbrev=False,
    )
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    def add_command(
        name: str,
        help_text: str,
        handler: Handler,
        default_params: str | None = None,
        unmanned: bool = False,
    ) -> argparse.ArgumentParser:
        sub = commands.add_parser(name, help=help_text, description=help_text, allow_abbrev=False)
        sub.add_argument(
            "--params",
            required=default_params is None,
            default=default_params,
            type=_params_arg,
            metavar="P",
            help="a preset (benchmark, crescendo) or a .toml/.json file with the 26 Meijaard (2007) symbols"
            + (
                "; or the unmanned bicycle: the preset unmanned, or a file with the tables bicycle "
                "and mechanism (bikesim.unmanned_parameters)"
                if unmanned
                else ""
            )
            + ("" if default_params is None else f"; default {default_params}"),
        )
        sub.add_argument("--json", action="store_true", help="print JSON instead of a table")
        sub.set_defaults(handler=handler, accepts_unmanned=unmanned)
        return sub

    def add_mujoco_options(sub: argparse.ArgumentParser) -> None:
        sub.add_argument(
            "--source", required=True, choices=SOURCES, help="the analytic reference or the MuJoCo model"
        )
        sub.add_argument(
            "--mode",
            choices=MODES,
            default=None,
            help="MuJoCo contact mode: fast (soft contacts) or exact (knife-edge constraints); "
            "default fast; --source mujoco only",
        )
        sub.add_argument(
            "--method",
            choices=METHODS,
            default=None,
            help="MuJoCo linearization: continuous (the vector field) or step (the discrete step "
            "map); default continuous; --source mujoco only",
        )

    linear = add_command(
        "linear", "The matrices M, C1, K0, K2 of eq. (5.1) and, with --speed, A and B.", _cmd_linear
    )
    linear.add_argument(
        "--speed", type=_speed_arg, default=None, metavar="V", help="forward speed [m/s] for A and B"
    )

    eig = add_command("eig", "The four lean-steer eigenvalues at each speed.", _cmd_eig)
    add_mujoco_options(eig)
    eig.add_argument(
        "--speeds", required=True, type=_speeds_arg, metavar="SPEC", help="e.g. 0,0.5,1 or 0,0.5,..,10 [m/s]"
    )

    crit = add_command("critical-speeds", "The weave and capsize speeds.", _cmd_critical_speeds)
    add_mujoco_options(crit)

    table = add_command(
        "table",
        "Eigenvalues of the reference and of MuJoCo (fast and exact) side by side, with the "
        "critical speeds of all three.",
        _cmd_table,
    )
    table.add_argument(
        "--speeds",
        type=_speeds_arg,
        default=parse_speeds(DEFAULT_TABLE_SPEEDS),
        metavar="SPEC",
        help=f"e.g. 0,0.5,1 or 0,0.5,..,10 [m/s]; default {DEFAULT_TABLE_SPEEDS}",
    )
    table.add_argument(
        "--method",
        choices=METHODS,
        default="step",
        help="MuJoCo linearization: step (the step map at the model's timestep, what a "
        "simulation does; default) or continuous (the vector field)",
    )

    equilibria = add_command(
        "equilibria",
        "Steady turns of the nonlinear reference model: at each lean, the steer, speed and steer "
        "torque that hold it, with a given speed or a given steer angle.",
        _cmd_equilibria,
    )
    equilibria.add_argument(
        "--lean",
        required=True,
        type=_leans_arg,
        metavar="SPEC",
        help="leans [deg], positive to the right, |lean| < 90: e.g. 5,10,20,30 or -30,-20,..,30",
    )
    fixed = equilibria.add_mutually_exclusive_group(required=True)
    fixed.add_argument("--speed", type=_speed_arg, default=None, metavar="V", help="rear contact speed [m/s]")
    fixed.add_argument(
        "--steer",
        type=_steer_arg,
        default=None,
        metavar="DEG",
        help="steer angle [deg], positive to the right",
    )

    simulate = add_command(
        "simulate",
        "The motion from an upright-frame initial state, uncontrolled or under a constant steer "
        f"torque, until --duration or a fall (|lean| >= {FALL_LEAN_DEG:g} deg).",
        _cmd_simulate,
    )
    simulate.add_argument(
        "--source", required=True, choices=SOURCES, help="the nonlinear reference or the MuJoCo model"
    )
    simulate.add_argument(
        "--mode",
        choices=MODES,
        default=None,
        help="MuJoCo contact mode: fast (soft contacts) or exact (knife-edge constraints); "
        "default fast; --source mujoco only",
    )
    simulate.add_argument(
        "--speed",
        required=True,
        type=_speed_arg,
        metavar="V",
        help="forward speed v = -r_R dtheta_R/dt [m/s]",
    )
    simulate.add_argument(
        "--lean",
        type=_initial_lean_arg,
        default=0.0,
        metavar="DEG",
        help=f"initial lean [deg], positive to the right, |lean| < {FALL_LEAN_DEG:g}; default 0",
    )
    simulate.add_argument(
        "--steer", type=_steer_arg, default=0.0, metavar="DEG", help="initial steer [deg]; default 0"
    )
    simulate.add_argument(
        "--lean-rate", type=_finite_arg, default=0.0, metavar="RAD_S", help="initial lean rate [rad/s]"
    )
    simulate.add_argument(
        "--steer-rate", type=_finite_arg, default=0.0, metavar="RAD_S", help="initial steer rate [rad/s]"
    )
    simulate.add_argument(
        "--steer-torque",
        type=_finite_arg,
        default=0.0,
        metavar="NM",
        help="constant steer torque T_delta [N m], positive steering right; default 0 (hands free)",
    )
    simulate.add_argument(
        "--duration", required=True, type=_positive_arg, metavar="T", help="length of the run [s]"
    )
    simulate.add_argument(
        "--sample",
        type=_positive_arg,
        default=DEFAULT_SAMPLE,
        metavar="DT",
        help=f"sampling interval [s]; default {DEFAULT_SAMPLE:g}; for MuJoCo a multiple of the timestep",
    )

    compare = add_command(
        "compare",
        "The regression report: the MuJoCo model against the nonlinear reference (eigenvalues, "
        "critical speeds, trajectories, steady turns; for the unmanned bicycle the mechanism on a "
        "welded frame, the whole bicycle with the platform held and driven, static balance), each "
        "quantity with its tolerance; exit status 1 when a tolerance is exceeded.",
        _cmd_compare,
        unmanned=True,
    )
    compare.add_argument(
        "--mode",
        choices=MODES,
        default=None,
        help="MuJoCo contact mode: fast (soft contacts) or exact (knife-edge constraints); "
        "default both, one after the other",
    )

    rollout = add_command(
        "rollout",
        "Episodes of the gymnasium environment under a policy, recorded to an .npz file with a JSON "
        "sidecar (the format: python -m pydoc bikesim.rollout); open-loop policies run batched on "
        "mujoco.rollout.",
        _cmd_rollout,
        default_params="benchmark",
        unmanned=True,
    )
    rollout.add_argument(
        "--env",
        default=None,
        metavar="ID",
        help="gymnasium id; default bikesim/Bicycle-v0, or bikesim/UnmannedBicycle-v0 for an "
        "unmanned --params",
    )
    rollout.add_argument(
        "--policy",
        default="zero",
        metavar="POLICY",
        help="zero, random (the action space sampled, seeded per episode), lqr (bikesim.control."
        "BicyclePolicy) or an .npz file whose 'actions' array, shape (T, 2) in N m, is applied "
        "open-loop to every episode; default zero",
    )
    rollout.add_argument(
        "--episodes", type=_int_arg(1), default=1, metavar="N", help="number of episodes; default 1"
    )
    rollout.add_argument(
        "--steps",
        type=_int_arg(1),
        default=1000,
        metavar="T",
        help="most control steps per episode; default 1000",
    )
    rollout.add_argument(
        "--seed",
        type=_int_arg(0),
        default=0,
        metavar="S",
        help="episode i is reset with seed S + i; default 0",
    )
    rollout.add_argument(
        "--out", required=True, metavar="PATH", help="the .npz file (and PATH.json beside it)"
    )
    rollout.add_argument(
        "--video",
        default=None,
        metavar="PATH",
        help="also render episode 0 to this .mp4 (needs bikesim[video] and a GL context: MUJOCO_GL=egl "
        "or osmesa when headless)",
    )
    rollout.add_argument("--task", choices=TASK_NAMES, default=None, help="the env's task; default balance")
    rollout.add_argument(
        "--mode",
        choices=MODES,
        default=None,
        help="contact mode: fast (default) or exact (knife-edge constraints)",
    )
    rollout.add_argument(
        "--target-speed", type=_speed_arg, default=None, metavar="V", help="target speed [m/s]; default 5"
    )
    rollout.add_argument(
        "--no-batch",
        action="store_true",
        help="step every episode with env.step (by default zero, random and file policies run on "
        "mujoco.rollout, with identical results)",
    )

    from bikesim.vehicles.cli import add_vehicle_command  # the vehicles of issue #6; no mujoco import

    add_vehicle_command(commands)
    return parser


# -- computations -----------------------------------------------------------------------------


def _mujoco_options(args: argparse.Namespace) -> tuple[str, str]:
    """(mode, method) for --source mujoco; rejects --mode/--method with --source reference."""
    if args.source == "reference":
        for option in ("mode", "method"):
            if getattr(args, option, None) is not None:
                raise UsageError(f"argument --{option}: applies only to --source mujoco")
    return args.mode or "fast", getattr(args, "method", None) or "continuous"


def _eigenvalues(
    p: WhippleParameters, speeds: Sequence[float], source: str, mode: str, method: str
) -> ComplexArray:
    if source == "reference":
        return eigenvalues(p, speeds)
    from bikesim.identify import identified_eigenvalues  # imports mujoco: only when needed

    return identified_eigenvalues(p, list(speeds), mode=mode, method=method)


def _critical_speeds(
    p: WhippleParameters, source: str, mode: str, method: str
) -> tuple[float | None, float | None]:
    if source == "reference":
        return critical_speeds(p)
    from bikesim.identify import identified_critical_speeds

    return identified_critical_speeds(p, mode=mode, method=method)


def max_relative_error(reference: ArrayLike, other: ArrayLike) -> float:
    """max_i |other_i - reference_i| / |reference_i|, under the pairing that makes it least.

    The pairing is searched over all permutations, so that two sets sorted
    differently (e.g. a double root split into a close real pair in one and a
    complex pair in the other) are still compared root by root.  The measure is
    :func:`bikesim.analysis.max_eigenvalue_error` (roots smaller than 0.01 1/s are
    compared in absolute terms).
    """
    ref = np.asarray(reference, dtype=complex)
    oth = np.asarray(other, dtype=complex)
    best = math.inf
    for perm in itertools.permutations(range(len(oth))):
        best = min(best, max_eigenvalue_error(oth[list(perm)], ref))
    return best


# -- JSON helpers -----------------------------------------------------------------------------


def _float(x: float) -> float:
    return float(x) + 0.0  # a plain Python float, -0.0 -> 0.0


def _matrix(a: FloatArray) -> list[list[float]]:
    return [[_float(x) for x in row] for row in np.asarray(a, dtype=float)]


def _complex_rows(values: ComplexArray) -> list[list[list[float]]]:
    return [[[_float(z.real), _float(z.imag)] for z in row] for row in np.asarray(values, dtype=complex)]


def _optional(x: float | None) -> float | None:
    return None if x is None else _float(x)


def _finite_or_null(x: float) -> float | None:
    """A plain float, or None (JSON null) for NaN and infinities."""
    value = float(x)
    return _float(value) if math.isfinite(value) else None


def _json_value(value: object) -> object:
    """A JSON-ready copy: bools, strings and None kept, other numbers plain floats or null."""
    if value is None or isinstance(value, bool | str):
        return value
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, int | float | np.integer | np.floating):
        return _finite_or_null(float(value))
    raise TypeError(f"not a JSON value: {value!r}")


def _dumps(payload: object) -> str:
    return json.dumps(payload, allow_nan=False) + "\n"


# -- text helpers -----------------------------------------------------------------------------


def _align_decimal(cells: list[str]) -> list[str]:
    """Pad numbers so that their decimal points (or ends) line up, all to one width."""

    def point(s: str) -> int:
        for mark in (".", "e", "E"):
            if mark in s:
                return s.index(mark)
        return len(s)

    left = max(point(s) for s in cells)
    shifted = [" " * (left - point(s)) + s for s in cells]
    width = max(len(s) for s in shifted)
    return [s.ljust(width) for s in shifted]


def _render(rows: list[list[str]], right: Sequence[bool] | None = None, gap: str = "  ") -> str:
    """Columns padded to their widest cell; left-aligned unless ``right[i]``."""
    ncol = max(len(r) for r in rows)
    rows = [r + [""] * (ncol - len(r)) for r in rows]
    widths = [max(len(r[i]) for r in rows) for i in range(ncol)]
    align = list(right) if right is not None else [False] * ncol
    lines = []
    for r in rows:
        cells = [c.rjust(w) if a else c.ljust(w) for c, w, a in zip(r, widths, align, strict=True)]
        lines.append(gap.join(cells).rstrip())
    return "\n".join(lines)


def _complex_cells(values: Sequence[complex]) -> list[str]:
    """``-0.775341882 - 4.464867714i`` / ``-5.530943718``, real and imaginary parts aligned."""
    re_parts = [f"{z.real:.{EIG_DECIMALS}f}" for z in values]
    im_abs = [f"{abs(z.imag):.{EIG_DECIMALS}f}i" for z in values]
    im_width = max(len(s) for s in im_abs)
    im_parts = [
        f" {'-' if z.imag < 0 else '+'} {a.rjust(im_width)}" if z.imag != 0.0 else ""
        for z, a in zip(values, im_abs, strict=True)
    ]
    re_width = max(len(s) for s in re_parts)
    im_width = max(len(s) for s in im_parts)
    return [r.rjust(re_width) + i.ljust(im_width) for r, i in zip(re_parts, im_parts, strict=True)]


def _speed_label(v: float) -> str:
    return repr(float(v))


def _crit_label(v: float | None) -> str:
    return "none" if v is None else f"{v:.{SPEED_DECIMALS}f}"


def _source_label(source: str, mode: str, method: str) -> str:
    if source == "reference":
        return "reference (Meijaard et al. 2007, eq. 5.1)"
    return f"MuJoCo, {mode} mode, {method} linearization"


# -- commands ---------------------------------------------------------------------------------


def _cmd_linear(args: argparse.Namespace) -> str:
    named: NamedParameters = args.params
    mats = canonical_matrices(named.params)
    payload: Payload = {
        k: _matrix(v) for k, v in (("M", mats.M), ("C1", mats.C1), ("K0", mats.K0), ("K2", mats.K2))
    }
    A = B = None
    if args.speed is not None:
        A, B = state_space(named.params, args.speed, mats)
        payload["A"], payload["B"] = _matrix(A), _matrix(B)
    if args.json:
        return _dumps(payload)

    q = [name for name, _ in STATES[:2]]
    blocks = [
        ("M", "mass matrix [kg m^2]", q, q),
        ("C1", "damping-like matrix, times v [kg m]", q, q),
        ("K0", "gravity stiffness, times g [kg m]", q, q),
        ("K2", "speed stiffness, times v^2 [kg]", q, q),
    ]
    if A is not None:
        states = [name for name, _ in STATES]
        blocks.append(
            ("A", f"state matrix at v = {args.speed!r} m/s, x = ({', '.join(states)})", states, states)
        )
        blocks.append(
            ("B", f"input matrix, f = ({', '.join(n for n, _ in INPUTS)})", states, [n for n, _ in INPUTS])
        )
    out = [
        f"Linearized lean-steer equations M q'' + v C1 q' + (g K0 + v^2 K2) q = f, q = (phi, delta); "
        f"parameters {named.spec}",
        "",
    ]
    for key, title, row_names, col_names in blocks:
        m = np.asarray(payload[key], dtype=float)
        columns = [_align_decimal([f"{x:.{MATRIX_DIGITS}g}" for x in m[:, j]]) for j in range(m.shape[1])]
        rows = [["", *col_names]]
        rows += [[name, *(columns[j][i] for j in range(m.shape[1]))] for i, name in enumerate(row_names)]
        out.append(f"{key}: {title}")
        out.append(_render(rows, right=[False] + [True] * len(col_names), gap="   "))
        out.append("")
    return "\n".join(out[:-1]) + "\n"


def _cmd_eig(args: argparse.Namespace) -> str:
    named: NamedParameters = args.params
    mode, method = _mujoco_options(args)
    speeds: list[float] = args.speeds
    values = _eigenvalues(named.params, speeds, args.source, mode, method)
    if args.json:
        payload: Payload = {"source": args.source}
        if args.source == "mujoco":
            payload["mode"], payload["method"] = mode, method
        payload["speeds"] = [_float(v) for v in speeds]
        payload["eigenvalues"] = _complex_rows(values)
        return _dumps(payload)
    columns = [_complex_cells(list(values[:, j])) for j in range(values.shape[1])]
    rows = [["v [m/s]", *(f"lambda{j + 1}" for j in range(values.shape[1]))]]
    rows += [[_speed_label(v), *(c[i] for c in columns)] for i, v in enumerate(speeds)]
    header = (
        f"Lean-steer eigenvalues [1/s], sorted by real then imaginary part; parameters {named.spec}\n"
        f"{_source_label(args.source, mode, method)}"
    )
    return header + "\n\n" + _render(rows, right=[True] + [False] * values.shape[1]) + "\n"


def _cmd_critical_speeds(args: argparse.Namespace) -> str:
    named: NamedParameters = args.params
    mode, method = _mujoco_options(args)
    weave, capsize = _critical_speeds(named.params, args.source, mode, method)
    if args.json:
        payload: Payload = {"source": args.source}
        if args.source == "mujoco":
            payload["mode"], payload["method"] = mode, method
        payload["weave"], payload["capsize"] = _optional(weave), _optional(capsize)
        return _dumps(payload)
    rows = [["weave", _crit_label(weave)], ["capsize", _crit_label(capsize)]]
    header = f"Critical speeds [m/s]: {_source_label(args.source, mode, method)}; parameters {named.spec}"
    return header + "\n\n" + _render(rows) + "\n"


def _cmd_table(args: argparse.Namespace) -> str:
    named: NamedParameters = args.params
    p = named.params
    speeds: list[float] = args.speeds
    values = {"reference": eigenvalues(p, speeds)}
    crit = {"reference": critical_speeds(p)}
    method: str = args.method
    for mode in MODES:
        values[mode] = _eigenvalues(p, speeds, "mujoco", mode, method)
        crit[mode] = _critical_speeds(p, "mujoco", mode, method)
    errors = {
        mode: [max_relative_error(values["reference"][i], values[mode][i]) for i in range(len(speeds))]
        for mode in MODES
    }
    if args.json:
        payload: Payload = {"speeds": [_float(v) for v in speeds]}
        payload.update({key: _complex_rows(values[key]) for key in ("reference", *MODES)})
        payload["max_relative_error"] = {mode: [_float(e) for e in errors[mode]] for mode in MODES}
        payload["critical_speeds"] = {
            key: {"weave": _optional(w), "capsize": _optional(c)} for key, (w, c) in crit.items()
        }
        return _dumps(payload)

    keys = ("reference", *MODES)
    cells = {key: _complex_cells(list(values[key].ravel())) for key in keys}
    n = values["reference"].shape[1]
    rows = [["v [m/s]", "reference", "MuJoCo fast", "MuJoCo exact"]]
    for i, v in enumerate(speeds):
        for j in range(n):
            rows.append([_speed_label(v) if j == 0 else "", *(cells[key][i * n + j] for key in keys)])
        rows.append(["", "max rel. error", *(f"{errors[mode][i]:.1e}" for mode in MODES)])
    crit_rows = [["critical speeds [m/s]", "reference", "MuJoCo fast", "MuJoCo exact"]]
    for k, name in enumerate(("weave", "capsize")):
        ref = crit["reference"][k]
        row = [name, _crit_label(ref)]
        for mode in MODES:
            v_mode = crit[mode][k]
            label = _crit_label(v_mode)
            if ref is not None and v_mode is not None:
                label += f" ({abs(v_mode - ref) / ref:.1e})"
            row.append(label)
        crit_rows.append(row)
    header = [
        f"Lean-steer eigenvalues [1/s]; parameters {named.spec}",
        f"reference: Meijaard et al. (2007) eq. (5.1); MuJoCo ({METHOD_LABELS[method]}): "
        "fast = soft contacts, exact = knife-edge constraints",
        "",
    ]
    body = _render(rows, right=[True, False, False, False])
    footer = _render(crit_rows)
    note = "(in parentheses: relative error against the reference)"
    return "\n".join([*header, body, "", footer, note]) + "\n"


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


def _cmd_equilibria(args: argparse.Namespace) -> str:
    from bikesim.reference.steady_turn import SteadyTurnSolver

    named: NamedParameters = args.params
    solver = SteadyTurnSolver(named.params)
    leans: list[float] = args.lean
    if args.speed is not None:
        given = {"speed": float(args.speed)}
        condition = f"speed {args.speed!r} m/s"
    else:
        given = {"steer": math.radians(args.steer)}
        condition = f"steer {args.steer!r} deg"
    turns: list[dict[str, object]] = []
    for lean_deg in leans:
        try:
            with np.errstate(all="ignore"):  # a failed search may divide by zero on its way
                turn = solver.solve(lean=math.radians(lean_deg), **given)
        except Exception as exc:
            reason = " ".join(str(exc).split()) or type(exc).__name__
            raise RuntimeError(
                f"no steady turn found at lean {lean_deg!r} deg with {condition}: {reason}"
            ) from None
        turns.append({key: _json_value(value) for key, value in turn.as_dict().items()})
    if args.json:
        return _dumps(turns)
    rows = [[heading for _, heading, _ in TURN_COLUMNS] + ["stable"]]
    for turn_row in turns:
        cells = [_fixed(turn_row[key], decimals) for key, _, decimals in TURN_COLUMNS]
        rows.append([*cells, "yes" if turn_row["stable"] else "no"])
    header = (
        f"Steady turns of the nonlinear reference model at {condition}; parameters {named.spec}\n"
        "angles and yaw rate positive to the right (Meijaard et al. 2007); T_delta holds the turn\n"
        "R = radius of the path of the rear contact, the front contact, the centre of mass\n"
        "stable: all roots of the linearization about the turn but the neutral one in the left half-plane"
    )
    return header + "\n\n" + _render(rows, right=[True] * len(rows[0])) + "\n"


def _sample_count(duration: float, sample: float) -> int:
    """Whole samples in ``duration`` (a duration a hair short of one more counts it)."""
    n = math.floor(duration / sample + SAMPLE_TOL)
    if n < 1:
        raise UsageError(f"argument --sample: {sample!r} s is longer than --duration {duration!r} s")
    if n > MAX_SAMPLES:
        raise UsageError(
            f"argument --sample: --duration {duration!r} s in steps of {sample!r} s is {n} samples, "
            f"at most {MAX_SAMPLES}"
        )
    return n


def _simulate_reference(args: argparse.Namespace, p: WhippleParameters, n: int) -> Payload:
    from bikesim.reference.nonlinear import Torques
    from bikesim.reference.simulate import ReferenceSimulator
    from bikesim.states import UprightState

    initial = UprightState(
        speed=args.speed,
        lean=math.radians(args.lean),
        steer=math.radians(args.steer),
        lean_rate=args.lean_rate,
        steer_rate=args.steer_rate,
    )
    run = ReferenceSimulator(p).run(
        initial,
        n * args.sample,
        sample=args.sample,
        torques=Torques(steer=args.steer_torque),
        fall_lean=math.radians(FALL_LEAN_DEG),
    )
    series = {"t": run.t, "lean": run.lean, "steer": run.steer, "yaw": run.yaw, "speed": run.speed,
              "energy": run.energy}  # fmt: skip
    payload: Payload = {key: [_float(x) for x in values] for key, values in series.items()}
    payload["stopped"] = run.stopped
    return payload


def _simulate_mujoco(args: argparse.Namespace, p: WhippleParameters, mode: str, n: int) -> Payload:
    from bikesim import names
    from bikesim.sim import Simulation, UprightState  # imports mujoco: only when needed

    sim = Simulation(p, mode=mode)
    dt, sample = sim.timestep, float(args.sample)
    steps = round(sample / dt)
    if steps < 1 or abs(steps * dt - sample) > SAMPLE_TOL * sample:
        raise UsageError(f"argument --sample: {sample!r} s is not a multiple of the MuJoCo timestep {dt!r} s")
    motor = sim.model.actuator(names.STEER_MOTOR)
    low, high = (float(x) for x in motor.ctrlrange)
    if bool(motor.ctrllimited[0]) and not low <= args.steer_torque <= high:
        raise UsageError(
            f"argument --steer-torque: {args.steer_torque!r} N m is outside the MuJoCo steer motor's "
            f"range [{low:g}, {high:g}] N m"
        )
    sim.set_upright(
        UprightState(
            speed=args.speed,
            lean=math.radians(args.lean),
            steer=math.radians(args.steer),
            lean_rate=args.lean_rate,
            steer_rate=args.steer_rate,
        )
    )
    sim.data.ctrl[motor.id] = args.steer_torque
    fall = math.radians(FALL_LEAN_DEG)
    grid = np.linspace(0.0, n * sample, n + 1)
    series: dict[str, list[float]] = {key: [] for key in ("t", "lean", "steer", "yaw", "speed", "energy")}
    stopped = None
    for k in range(n + 1):
        if k > 0:
            sim.step(steps)
        lean = sim.lean()
        for key, value in (("t", grid[k]), ("lean", lean), ("steer", sim.steer()),
                           ("yaw", sim.yaw_roll_pitch()[0]), ("speed", sim.forward_speed()),
                           ("energy", sim.energy())):  # fmt: skip
            series[key].append(_float(value))
        if abs(lean) >= fall:
            stopped = f"lean reached {FALL_LEAN_DEG:g} deg at t = {grid[k]:.6g} s"
            break
    # The heading is continuous (the reference's psi is not wrapped to (-pi, pi]).
    series["yaw"] = [_float(x) for x in np.unwrap(series["yaw"])]
    payload: Payload = dict(series)
    payload["stopped"] = stopped
    return payload


def _cmd_simulate(args: argparse.Namespace) -> str:
    named: NamedParameters = args.params
    mode, _ = _mujoco_options(args)
    n = _sample_count(args.duration, args.sample)
    if args.source == "reference":
        payload = _simulate_reference(args, named.params, n)
    else:
        payload = _simulate_mujoco(args, named.params, mode, n)
    if args.json:
        return _dumps(payload)
    source = (
        "the nonlinear reference model"
        if args.source == "reference"
        else f"MuJoCo, {mode} mode ({'soft contacts' if mode == 'fast' else 'knife-edge constraints'})"
    )
    header = [
        f"Simulation: {source}; parameters {named.spec}",
        f"initial state: v = {args.speed!r} m/s, lean {args.lean!r} deg, steer {args.steer!r} deg, "
        f"lean rate {args.lean_rate!r} rad/s, steer rate {args.steer_rate!r} rad/s; "
        f"steer torque {args.steer_torque!r} N m",
        "angles positive to the right (Meijaard et al. 2007); yaw = heading psi; "
        "energy = kinetic + potential",
        "",
    ]
    keys = ("t", "lean", "steer", "yaw", "speed", "energy")
    columns = [[f"{x:.6f}" for x in payload["t"]]]
    columns += [[f"{x:.9f}" for x in payload[key]] for key in keys[1:]]
    rows = [["t [s]", "lean [rad]", "steer [rad]", "yaw [rad]", "v [m/s]", "energy [J]"]]
    rows += [list(cells) for cells in zip(*columns, strict=True)]
    count = len(payload["t"])
    footer = (
        f"stopped early: {payload['stopped']} ({count} samples)"
        if payload["stopped"]
        else f"ran the full {payload['t'][-1]:g} s ({count} samples)"
    )
    return "\n".join([*header, _render(rows, right=[True] * len(keys)), "", footer]) + "\n"


def _value_label(x: object) -> str:
    return "-" if x is None else f"{x:.10g}"


def _cmd_compare(args: argparse.Namespace) -> CommandResult:
    from bikesim.compare import regression_report  # imports mujoco: only when needed
    from bikesim.compare_unmanned import unmanned_regression_report

    named: NamedParameters = args.params
    modes: tuple[str, ...] = (args.mode,) if args.mode else MODES
    report: list[tuple[str, list[dict[str, object]]]] = []
    for mode in modes:

        def progress(message: str, mode: str = mode) -> None:
            if not args.json:
                print(f"{PROG} compare: {mode} mode: {message}", file=sys.stderr, flush=True)

        if named.mechanism is None:
            computed = regression_report(named.params, mode, progress=progress)
        else:
            computed = unmanned_regression_report(named.params, named.mechanism, mode, progress=progress)
        report.append(
            (
                mode,
                [{"mode": mode, **{k: _json_value(v) for k, v in row.as_dict().items()}} for row in computed],
            )
        )
    all_rows = [row for _, rows in report for row in rows]
    passed = sum(1 for row in all_rows if row["pass"])
    ok = passed == len(all_rows)
    failed = f"{len(all_rows) - passed} of {len(all_rows)} regression quantities exceed their tolerance"
    if args.json:
        return CommandResult(_dumps({"rows": all_rows, "passed": ok}), 0 if ok else 1)
    model = "the unmanned bicycle's MuJoCo model" if named.mechanism else "the MuJoCo model"
    out = [
        f"Regression: {model} against the nonlinear reference; parameters {named.spec}",
        "error: absolute for lean and steer angles [rad], relative otherwise; trajectory rows: the "
        "largest error over the run, MuJoCo and reference at its end",
    ]
    for mode, rows in report:
        table = [["quantity", "MuJoCo", "reference", "error", "tolerance", "pass"]]
        for row in rows:
            table.append(
                [
                    str(row["quantity"]),
                    _value_label(row["mujoco"]),
                    _value_label(row["reference"]),
                    "-" if row["error"] is None else f"{row['error']:.2e}",
                    f"{row['tolerance']:.1e}",
                    "yes" if row["pass"] else "FAIL",
                ]
            )
        contacts = "soft contacts" if mode == "fast" else "knife-edge constraints"
        out += [
            "",
            f"MuJoCo {mode} mode ({contacts})",
            _render(table, right=[False, True, True, True, True, False]),
        ]
    out += ["", f"{passed} of {len(all_rows)} passed"]
    return CommandResult("\n".join(out) + "\n", 0 if ok else 1, None if ok else failed)


def _cmd_rollout(args: argparse.Namespace) -> str:
    from bikesim.rollout import RolloutInputError, write_rollouts  # imports mujoco when run

    named: NamedParameters = args.params
    if args.episodes * args.steps > MAX_ROLLOUT_STEPS:
        raise UsageError(
            f"argument --steps: --episodes {args.episodes} x --steps {args.steps} is more than "
            f"{MAX_ROLLOUT_STEPS} control steps"
        )
    env_id = args.env or ("bikesim/Bicycle-v0" if named.mechanism is None else "bikesim/UnmannedBicycle-v0")
    env_kwargs: dict[str, Any] = {"params": named.spec}
    if named.mechanism is not None:
        if env_id == "bikesim/Bicycle-v0":
            raise UsageError(
                f"argument --env: {env_id} has no tilt mechanism; --params {named.spec} is an unmanned "
                "bicycle (use bikesim/UnmannedBicycle-v0)"
            )
        env_kwargs = {"params": named.params, "mechanism": named.mechanism}
    for key in ("mode", "task", "target_speed"):
        if getattr(args, key) is not None:
            env_kwargs[key] = getattr(args, key)
    try:
        result = write_rollouts(
            args.out,
            env_id,
            env_kwargs,
            args.policy,
            args.episodes,
            args.steps,
            args.seed,
            batch=not args.no_batch,
            video=args.video,
            progress=not args.json,
        )
    except RolloutInputError as exc:
        option = None if exc.option is None else "--" + exc.option.replace("_", "-")
        raise UsageError(exc.detail if option is None else f"argument {option}: {exc.detail}") from None
    summary = result.summary()
    out = Path(args.out)
    files = [str(out), str(out.with_suffix(".json"))] + ([] if args.video is None else [str(args.video)])
    if args.json:
        return _dumps({**summary, "files": files})
    env = result.metadata["env"]
    lines = [
        f"Rollouts of {result.metadata['env_id']} ({env['mode']} mode, {env['task']} task, target speed "
        f"{env['target_speed']:g} m/s); policy {args.policy}; seed {args.seed} + episode; "
        f"parameters {named.spec}",
        f"{summary['episodes']} episodes of at most {summary['steps']} steps of {env['dt']:g} s: mean "
        f"length {summary['mean_length']:g} steps, mean return {summary['mean_return']:.6g}, "
        f"{summary['terminated']} terminated, {summary['truncated']} truncated",
        f"batched on mujoco.rollout: {summary['batched_episodes']} episodes; stepped with env.step: "
        f"{summary['stepped_episodes']}; {summary['wall_time_s']:.3g} s",
        "wrote " + ", ".join(files),
    ]
    return "\n".join(lines) + "\n"


# -- entry point ------------------------------------------------------------------------------


def _one_line(message: str) -> str:
    """A message on one line: its non-blank lines joined by ' | '."""
    lines = [line.strip() for line in str(message).splitlines() if line.strip()]
    return " | ".join(lines) if lines else "unknown error"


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


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``bikesim`` command line with ``argv`` (default ``sys.argv[1:]``); the exit status."""
    parser = build_parser()
    try:
        args = parser.parse_args(_attach_negative_values(sys.argv[1:] if argv is None else argv))
    except UsageError as exc:
        return _fail(str(exc), 2)
    except SystemExit as exc:  # --help and --version
        return exc.code if isinstance(exc.code, int) else 0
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
