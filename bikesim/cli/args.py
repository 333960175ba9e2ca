"""The command line's arguments: the parameter sets, the number-list mini-language, option
values with their rules, and the options that several commands share.

Bad input raises :class:`UsageError` (or ``argparse.ArgumentTypeError`` inside an option's
converter), which :func:`bikesim.cli.main.main` reports on one line with exit status 2.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, NoReturn

from bikesim.envs.defaults import BICYCLE
from bikesim.mechanism import MechanismParameters
from bikesim.parameters import PRESETS, SPEED_MAX, ParameterError, WhippleParameters
from bikesim.sim.modes import MODES

if TYPE_CHECKING:
    from bikesim.cli.output import CommandResult
    from bikesim.parameters import MeasuredParameters

#: The most speeds one ``--speeds`` may expand to (the reference's eigenvalues: ~1 s per 10 000).
MAX_SPEEDS = 100_000
#: The most points a command that solves each one with MuJoCo or a root search may take
#: (``table``'s MuJoCo columns ≈ 0.1 s a speed, ``equilibria`` ≈ 0.2 s a lean: a few minutes).
MAX_SOLVED_POINTS = 500


def check_solved_points(values: list[float], option: str, what: str) -> None:
    """A :class:`UsageError` naming ``option`` when ``values`` has more than
    :data:`MAX_SOLVED_POINTS` entries (each solved by ``what``)."""
    if len(values) > MAX_SOLVED_POINTS:
        raise UsageError(
            f"argument {option}: at most {MAX_SOLVED_POINTS} values when each is {what}, got {len(values)}"
        )


#: A progression's last value may miss ``first + n * step`` by this many steps.
PROGRESSION_TOL = 1e-9
#: The smallest magnitude a nonzero number on the command line may have: below it (down to the
#: subnormal 1e-320) it is zero to every computation here, and dividing by it overflows.
TINY = 1e-9


def tiny_rule(value: float) -> str | None:
    """None, or the rule a nonzero ``value`` of magnitude below :data:`TINY` breaks."""
    return None if value == 0.0 or abs(value) >= TINY else f"must be 0 or of magnitude >= {TINY:g}"


SOURCES = ("reference", "mujoco")
METHODS = ("continuous", "step")
#: The one default linearization of every command that identifies eigenvalues from MuJoCo:
#: the step map at the model's timestep (what a simulation does; the more accurate one for the
#: fast mode, 2.4e-3 against the vector field's 6.3e-3 on the benchmark).
DEFAULT_METHOD = "step"
METHOD_LABELS = {"continuous": "linearized vector field", "step": "linearized step map"}
#: Leans and steer angles given in degrees must satisfy |angle| < this.
MAX_ANGLE_DEG = 90.0
#: ``bikesim simulate`` stops when |lean| reaches this (the bicycle has fallen).
FALL_LEAN_DEG = 45.0

#: A command's handler: the parsed arguments -> what it prints.
Handler = Callable[[argparse.Namespace], "str | CommandResult"]


class UsageError(Exception):
    """Bad input on the command line: reported on one line, exit status 2."""


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line (no usage text) and exit status 2."""

    def error(self, message: str) -> NoReturn:
        raise UsageError(message)


@dataclass(frozen=True)
class NamedParameters:
    """A parameter set and the ``--params`` text it came from."""

    spec: str
    params: WhippleParameters
    mechanism: MechanismParameters | None = None
    """The tilt mechanism of an unmanned bicycle (``params`` is then its bicycle)."""
    measured: MeasuredParameters | None = None
    """A BicycleParameters file's uncertainties (``params`` its nominal values)."""


def params_arg(spec: str) -> NamedParameters:
    from bikesim.mechanism.parameters import UNMANNED_PRESETS, UnmannedParameters, resolve_any_parameters
    from bikesim.parameters import is_benchmark_spec, read_benchmark_file

    try:
        if spec not in PRESETS and spec not in UNMANNED_PRESETS and is_benchmark_spec(spec):
            measured = read_benchmark_file(spec)
            return NamedParameters(spec, measured.nominal, measured=measured)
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


#: The physical ranges of the command line's magnitudes (beyond them no bicycle is ridden, and
#: the integrations overflow or run for days): speeds [m/s], initial rates [rad/s], durations [s].
MAX_SPEED = SPEED_MAX
MAX_RATE = 100.0
MAX_DURATION = 3600.0


def _nonnegative(value: float) -> str | None:
    if value < 0.0:
        return "must be >= 0"
    return None if value <= MAX_SPEED else f"must be <= {MAX_SPEED:g} m/s"


def _lean_rule(value: float) -> str | None:
    return None if abs(value) < MAX_ANGLE_DEG else f"must satisfy |lean| < {MAX_ANGLE_DEG:g} deg"


#: ``--speeds`` [m/s]: finite and >= 0.
SPEEDS = NumberList("speed", "speeds", "0,0.5,1 or 0,0.5,..,10", _nonnegative)
#: ``--lean`` of ``bikesim equilibria`` [deg]: finite, either sign, |lean| < 90.
LEANS = NumberList("lean", "leans", "5,10,20 or -30,-20,..,30", _lean_rule)


def number_value(text: str, what: str, kind: NumberList) -> float:
    text = text.strip()
    if not text:
        raise ValueError(f"empty {what}; write numbers separated by commas, e.g. {kind.example}")
    try:
        value = float(text)
    except ValueError:
        raise ValueError(f"{what} {text!r} is not a number; write e.g. {kind.example}") from None
    if not math.isfinite(value):
        raise ValueError(f"{what} {text!r} must be finite")
    broken = tiny_rule(value) or kind.rule(value)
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
        return [number_value(item, noun, kind) for item in items]
    if len(items) != 4 or items[2] != "..":
        raise ValueError(
            f"a progression is written first,second,..,last (e.g. {kind.example.split(' or ')[-1]}), "
            f"got {spec!r}"
        )
    first = number_value(items[0], f"first {noun}", kind)
    second = number_value(items[1], f"second {noun}", kind)
    last = number_value(items[3], f"last {noun}", kind)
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


speeds_arg = _list_arg(parse_speeds)
leans_arg = _list_arg(parse_leans)


def number_arg(rule: Callable[[float], str | None]) -> Callable[[str], float]:
    """An option value: a finite number obeying ``rule`` (None, or the rule it breaks)."""

    def convert(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text.strip()!r} is not a number") from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"{text.strip()!r} must be finite")
        broken = tiny_rule(value) or rule(value)
        if broken is not None:
            raise argparse.ArgumentTypeError(f"{text.strip()!r} {broken}")
        return value + 0.0

    return convert


def speed_arg(text: str) -> float:
    try:
        return number_value(text, "speed", SPEEDS)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def angle_rule(name: str, limit_deg: float, why: str = "") -> Callable[[float], str | None]:
    return lambda value: None if abs(value) < limit_deg else f"must satisfy |{name}| < {limit_deg:g} deg{why}"


finite_arg = number_arg(lambda value: None)
positive_arg = number_arg(lambda value: None if value > 0.0 else "must be > 0")
rate_arg = number_arg(
    lambda value: None if abs(value) <= MAX_RATE else f"must satisfy |rate| <= {MAX_RATE:g} rad/s"
)
duration_arg = number_arg(
    lambda value: None if 0.0 < value <= MAX_DURATION else f"must be > 0 and <= {MAX_DURATION:g} s"
)
steer_arg = number_arg(angle_rule("steer", MAX_ANGLE_DEG))
initial_lean_arg = number_arg(angle_rule("lean", FALL_LEAN_DEG, " (the fall limit)"))


def int_arg(minimum: int) -> Callable[[str], int]:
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


def add_command(
    commands: argparse._SubParsersAction,
    name: str,
    help_text: str,
    handler: Handler,
    default_params: str | None = None,
    unmanned: bool = False,
) -> argparse.ArgumentParser:
    """A subcommand with the options every command has: ``--params`` and ``--json``."""
    sub: argparse.ArgumentParser = commands.add_parser(
        name, help=help_text, description=help_text, allow_abbrev=False
    )
    sub.add_argument(
        "--params",
        required=default_params is None,
        default=default_params,
        type=params_arg,
        metavar="P",
        help="a preset ("
        + ", ".join(PRESETS)
        + ") or a .toml/.json file with the 26 Meijaard (2007) symbols, "
        "or a BicycleParameters <Name>Benchmark.txt (value+/-uncertainty) or its bicycle folder"
        + (
            "; or the unmanned bicycle: the preset unmanned, or a file with the tables bicycle "
            "and mechanism (bikesim.mechanism.parameters)"
            if unmanned
            else ""
        )
        + ("" if default_params is None else f"; default {default_params}"),
    )
    sub.add_argument(
        "--balance-inertia",
        action="store_true",
        help="a measured set whose principal moments break the triangle inequality: use the nearest "
        "set that obeys it (each principal moment moved by a third of the excess; "
        "bikesim.parameters.balance_inertia), "
        "for the reference and the MuJoCo model alike; the changes go to stderr and into --json",
    )
    sub.add_argument("--json", action="store_true", help="print JSON instead of a table")
    sub.set_defaults(handler=handler, accepts_unmanned=unmanned)
    return sub


def add_mode_option(sub: argparse.ArgumentParser, help_text: str) -> None:
    """``--mode``: a contact mode of :mod:`bikesim.sim.modes` (default None: the command's own)."""
    sub.add_argument("--mode", choices=MODES, default=None, help=help_text)


def add_mujoco_options(sub: argparse.ArgumentParser) -> None:
    """``--source``, ``--mode`` and ``--method``: which model, and how MuJoCo is linearized."""
    sub.add_argument(
        "--source",
        choices=SOURCES,
        default="reference",
        help="the analytic reference (default) or the MuJoCo model",
    )
    add_mode_option(
        sub,
        "MuJoCo contact mode: fast (soft contacts) or exact (knife-edge constraints); "
        "default exact, the envs' (within 1e-9 of the reference's eigenvalues); --source mujoco only",
    )
    sub.add_argument(
        "--method",
        choices=METHODS,
        default=None,
        help="MuJoCo linearization: step (the step map at the model's timestep, what a simulation "
        "does; default) or continuous (the vector field); --source mujoco only",
    )


def mujoco_options(args: argparse.Namespace) -> tuple[str, str]:
    """(mode, method) for --source mujoco; rejects --mode/--method with --source reference."""
    if args.source == "reference":
        for option in ("mode", "method"):
            if getattr(args, option, None) is not None:
                raise UsageError(f"argument --{option}: applies only to --source mujoco")
    return args.mode or BICYCLE.mode, getattr(args, "method", None) or DEFAULT_METHOD
