"""The ``bikesim`` command line: the benchmark bicycle's linear model, eigenvalues and critical speeds.

Every subcommand takes ``--params P``, where ``P`` is a preset name (``benchmark``,
Meijaard et al. 2007, Table 1) or the path of a ``.toml`` or ``.json`` file holding
exactly the 26 parameter symbols (see :func:`bikesim.parameters.save_parameters`).
``--json`` prints one JSON object on stdout instead of a table; complex numbers
are written as ``[re, im]`` pairs.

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

``python -m bikesim`` is the same program.

Speeds (``--speeds SPEC``) are a comma-separated list of numbers (``0,0.5,1``) or
an arithmetic progression ``first,second,..,last`` (``0,0.5,..,10`` is 0 to 10 in
steps of 0.5, both ends included); every speed must be finite and >= 0, and
``last`` must lie on the progression.

Exit status: 0 on success; 2 for bad input (an unknown preset, an unreadable or
invalid parameter file, a bad option value, an unknown or missing option), with
one line ``bikesim: error: <message>`` on stderr; 1, also with one line on
stderr, when the computation itself fails (e.g. the exact mode's C callback
cannot be built, or an identification finds no equilibrium).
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
from typing import Any, NoReturn

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bikesim import __version__
from bikesim.analysis import max_eigenvalue_error
from bikesim.parameters import ParameterError, WhippleParameters, resolve_parameters
from bikesim.reference.linear import (
    INPUTS,
    STATES,
    canonical_matrices,
    critical_speeds,
    eigenvalues,
    state_space,
)

__all__ = ["DEFAULT_TABLE_SPEEDS", "UsageError", "build_parser", "main", "max_relative_error", "parse_speeds"]

PROG = "bikesim"
#: Speeds of ``bikesim table`` when ``--speeds`` is not given.
DEFAULT_TABLE_SPEEDS = "0,1,..,10"
#: The most speeds one ``--speeds`` may expand to.
MAX_SPEEDS = 100_000
#: A progression's last value may miss ``first + n * step`` by this many steps.
PROGRESSION_TOL = 1e-9
SOURCES = ("reference", "mujoco")
MODES = ("fast", "exact")
METHODS = ("continuous", "step")
METHOD_LABELS = {"continuous": "linearized vector field", "step": "linearized step map"}
#: Decimals of eigenvalues and critical speeds in the text tables.
EIG_DECIMALS = 9
SPEED_DECIMALS = 10
#: Significant digits of the matrices in the text output of ``bikesim linear``.
MATRIX_DIGITS = 14

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]
Payload = dict[str, Any]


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


def _params_arg(spec: str) -> NamedParameters:
    try:
        params = resolve_parameters(spec)
    except ParameterError as exc:
        message = str(exc)
        # resolve_parameters names the option "params"; argparse already says "argument --params".
        message = message.removeprefix("params: ")
        raise argparse.ArgumentTypeError(message) from None
    return NamedParameters(spec, params)


def _speed_value(text: str, what: str = "speed") -> float:
    text = text.strip()
    if not text:
        raise ValueError(f"empty {what}; write numbers separated by commas, e.g. 0,0.5,1 or 0,0.5,..,10")
    try:
        value = float(text)
    except ValueError:
        raise ValueError(f"{what} {text!r} is not a number") from None
    if not math.isfinite(value):
        raise ValueError(f"{what} {text!r} must be finite")
    if value < 0.0:
        raise ValueError(f"{what} {text!r} must be >= 0")
    return value + 0.0  # -0.0 -> 0.0


def parse_speeds(spec: str) -> list[float]:
    """Speeds [m/s] from ``0,0.5,1`` (a list) or ``first,second,..,last`` (a progression).

    The progression runs from ``first`` in steps of ``second - first`` (> 0) up to
    and including ``last``, which must be ``first + n * step`` for a whole n (up to a
    relative tolerance); its values are ``first + (last - first) * k / n`` so that
    both ends are exact.  Raises :class:`ValueError` with a one-line message.

    >>> parse_speeds("0,0.5,..,2")
    [0.0, 0.5, 1.0, 1.5, 2.0]
    >>> parse_speeds("3, 5")
    [3.0, 5.0]
    """
    items = [item.strip() for item in spec.split(",")]
    if not spec.strip():
        raise ValueError("no speeds given; write numbers separated by commas, e.g. 0,0.5,1 or 0,0.5,..,10")
    if ".." not in items:
        if len(items) > MAX_SPEEDS:
            raise ValueError(f"at most {MAX_SPEEDS} speeds, got {len(items)}")
        return [_speed_value(item) for item in items]
    if len(items) != 4 or items[2] != "..":
        raise ValueError(f"a progression is written first,second,..,last (e.g. 0,0.5,..,10), got {spec!r}")
    first = _speed_value(items[0], "first speed")
    second = _speed_value(items[1], "second speed")
    last = _speed_value(items[3], "last speed")
    step = second - first
    if not step > 0.0:
        raise ValueError(f"progression step (second - first) must be > 0, got {items[1]} - {items[0]}")
    if last < second:
        raise ValueError(f"last speed {items[3]} must be >= the second speed {items[1]}")
    steps = (last - first) / step
    n = round(steps)
    if abs(steps - n) > PROGRESSION_TOL * max(1.0, steps):
        raise ValueError(
            f"last speed {items[3]} is not on the progression {items[0]}, {items[1]}, ... "
            f"(step {step!r}): it is {steps:.6g} steps from the first"
        )
    if n + 1 > MAX_SPEEDS:
        raise ValueError(f"at most {MAX_SPEEDS} speeds, the progression {spec!r} has {n + 1}")
    return [first + (last - first) * k / n for k in range(n)] + [last]


def _speeds_arg(spec: str) -> list[float]:
    try:
        return parse_speeds(spec)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _speed_arg(text: str) -> float:
    try:
        return _speed_value(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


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
        name: str, help_text: str, handler: Callable[[argparse.Namespace], str]
    ) -> argparse.ArgumentParser:
        sub = commands.add_parser(name, help=help_text, description=help_text, allow_abbrev=False)
        sub.add_argument(
            "--params",
            required=True,
            type=_params_arg,
            metavar="P",
            help="a preset (benchmark) or a .toml/.json file with the 26 Meijaard et al. (2007) symbols",
        )
        sub.add_argument("--json", action="store_true", help="print one JSON object instead of a table")
        sub.set_defaults(handler=handler)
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
    return parser


# -- computations -----------------------------------------------------------------------------


def _mujoco_options(args: argparse.Namespace) -> tuple[str, str]:
    """(mode, method) for --source mujoco; rejects --mode/--method with --source reference."""
    if args.source == "reference":
        for option in ("mode", "method"):
            if getattr(args, option) is not None:
                raise UsageError(f"argument --{option}: applies only to --source mujoco")
    return args.mode or "fast", args.method or "continuous"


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


def _dumps(payload: Payload) -> str:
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


# -- entry point ------------------------------------------------------------------------------


def _one_line(message: str) -> str:
    """A message on one line: its non-blank lines joined by ' | '."""
    lines = [line.strip() for line in str(message).splitlines() if line.strip()]
    return " | ".join(lines) if lines else "unknown error"


def _fail(message: str, status: int) -> int:
    print(f"{PROG}: error: {_one_line(message)}", file=sys.stderr)
    return status


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``bikesim`` command line with ``argv`` (default ``sys.argv[1:]``); the exit status."""
    parser = build_parser()
    try:
        args = parser.parse_args(None if argv is None else list(argv))
    except UsageError as exc:
        return _fail(str(exc), 2)
    except SystemExit as exc:  # --help and --version
        return exc.code if isinstance(exc.code, int) else 0
    try:
        output = args.handler(args)
    except (UsageError, ParameterError) as exc:
        return _fail(str(exc), 2)
    except KeyboardInterrupt:
        return _fail("interrupted", 130)
    except RuntimeError as exc:  # NativeBuildError, identification failures, SimulationDiverged
        return _fail(str(exc) or type(exc).__name__, 1)
    except Exception as exc:  # never a traceback
        return _fail(f"{type(exc).__name__}: {exc}", 1)
    try:
        sys.stdout.write(output)
        sys.stdout.flush()
    except BrokenPipeError:  # e.g. `bikesim table ... | head`
        try:  # keep the interpreter's final flush from reporting it again
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        except (OSError, ValueError):
            pass
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
