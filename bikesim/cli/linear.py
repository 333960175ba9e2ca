"""``bikesim linear``, ``eig``, ``critical-speeds`` and ``table``: the linear model, its
eigenvalues and critical speeds, from the reference or identified from MuJoCo."""

from __future__ import annotations

import argparse
from collections.abc import Sequence

import numpy as np

from bikesim.cli.args import (
    DEFAULT_METHOD,
    METHOD_LABELS,
    METHODS,
    NamedParameters,
    UsageError,
    add_command,
    add_mujoco_options,
    check_solved_points,
    mujoco_options,
    parse_speeds,
    speed_arg,
    speeds_arg,
)
from bikesim.cli.output import (
    CommandResult,
    ComplexArray,
    Payload,
    Progress,
    align_decimal,
    complex_cells,
    crit_label,
    dumps,
    finite_or_null,
    json_complex_rows,
    json_float,
    json_matrix,
    json_optional,
    render_table,
    source_label,
    speed_label,
)
from bikesim.parameters import WhippleParameters
from bikesim.reference.linear import (
    INPUTS,
    STATES,
    canonical_matrices,
    critical_speeds,
    eigenvalues,
    state_space,
)
from bikesim.sim.modes import MODES
from bikesim.validation.errors import max_relative_error

#: Speeds of ``bikesim table`` when ``--speeds`` is not given.
DEFAULT_TABLE_SPEEDS = "0,1,..,10"
#: Significant digits of the matrices in the text output of ``bikesim linear``.
MATRIX_DIGITS = 14


def add_parsers(commands: argparse._SubParsersAction) -> None:
    """Register ``linear``, ``eig``, ``critical-speeds`` and ``table``."""
    linear = add_command(
        commands, "linear", "The matrices M, C1, K0, K2 of eq. (5.1) and, with --speed, A and B.", _cmd_linear
    )
    linear.add_argument(
        "--speed", type=speed_arg, default=None, metavar="V", help="forward speed [m/s] for A and B"
    )

    eig = add_command(commands, "eig", "The four lean-steer eigenvalues at each speed.", _cmd_eig)
    add_mujoco_options(eig)
    eig.add_argument(
        "--speeds", required=True, type=speeds_arg, metavar="SPEC", help="e.g. 0,0.5,1 or 0,0.5,..,10 [m/s]"
    )

    crit = add_command(commands, "critical-speeds", "The weave and capsize speeds.", _cmd_critical_speeds)
    add_mujoco_options(crit)
    crit.add_argument(
        "--uncertainty",
        action="store_true",
        help="with a BicycleParameters file (value+/-uncertainty): the speeds' standard uncertainty, "
        "propagated to first order from the parameters' (independent; bikesim.parameters.measured); "
        "reference only",
    )

    table = add_command(
        commands,
        "table",
        "Eigenvalues of the reference and of MuJoCo (fast and exact) side by side, with the "
        "critical speeds of all three.",
        _cmd_table,
    )
    table.add_argument(
        "--speeds",
        type=speeds_arg,
        default=parse_speeds(DEFAULT_TABLE_SPEEDS),
        metavar="SPEC",
        help=f"e.g. 0,0.5,1 or 0,0.5,..,10 [m/s]; default {DEFAULT_TABLE_SPEEDS}",
    )
    table.add_argument(
        "--method",
        choices=METHODS,
        default=DEFAULT_METHOD,
        help="MuJoCo linearization: step (the step map at the model's timestep, what a "
        "simulation does; default) or continuous (the vector field)",
    )


def _eigenvalues(
    p: WhippleParameters, speeds: Sequence[float], source: str, mode: str, method: str
) -> ComplexArray:
    if source == "reference":
        return eigenvalues(p, speeds)
    from bikesim.validation.identify import Identifier  # imports mujoco: only when needed

    ident = Identifier(p, mode=mode, method=method)  # as identified_eigenvalues, with progress
    bar = Progress(len(speeds), f"bikesim: MuJoCo {mode} mode eigenvalues", "speeds")
    try:
        rows = []
        for v in speeds:
            rows.append(ident.eigenvalues(float(v)).eigenvalues)
            bar.update()
    finally:
        bar.close()
    return np.array(rows)


def _critical_speeds(
    p: WhippleParameters, source: str, mode: str, method: str
) -> tuple[float | None, float | None]:
    if source == "reference":
        return critical_speeds(p)
    from bikesim.validation.identify import identified_critical_speeds

    return identified_critical_speeds(p, mode=mode, method=method)


def _cmd_linear(args: argparse.Namespace) -> str:
    named: NamedParameters = args.params
    mats = canonical_matrices(named.params)
    payload: Payload = {
        k: json_matrix(v) for k, v in (("M", mats.M), ("C1", mats.C1), ("K0", mats.K0), ("K2", mats.K2))
    }
    A = B = None
    if args.speed is not None:
        A, B = state_space(named.params, args.speed, mats)
        payload["A"], payload["B"] = json_matrix(A), json_matrix(B)
    if args.json:
        return dumps(payload)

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
        columns = [align_decimal([f"{x:.{MATRIX_DIGITS}g}" for x in m[:, j]]) for j in range(m.shape[1])]
        rows = [["", *col_names]]
        rows += [[name, *(columns[j][i] for j in range(m.shape[1]))] for i, name in enumerate(row_names)]
        out.append(f"{key}: {title}")
        out.append(render_table(rows, right=[False] + [True] * len(col_names), gap="   "))
        out.append("")
    return "\n".join(out[:-1]) + "\n"


def _cmd_eig(args: argparse.Namespace) -> str:
    named: NamedParameters = args.params
    mode, method = mujoco_options(args)
    speeds: list[float] = args.speeds
    if args.source == "mujoco":
        check_solved_points(speeds, "--speeds", "a MuJoCo linearization")
    values = _eigenvalues(named.params, speeds, args.source, mode, method)
    if args.json:
        payload: Payload = {"source": args.source}
        if args.source == "mujoco":
            payload["mode"], payload["method"] = mode, method
        payload["speeds"] = [json_float(v) for v in speeds]
        payload["eigenvalues"] = json_complex_rows(values)
        return dumps(payload)
    columns = [complex_cells(list(values[:, j])) for j in range(values.shape[1])]
    rows = [["v [m/s]", *(f"lambda{j + 1}" for j in range(values.shape[1]))]]
    rows += [[speed_label(v), *(c[i] for c in columns)] for i, v in enumerate(speeds)]
    header = (
        f"Lean-steer eigenvalues [1/s], sorted by real then imaginary part; parameters {named.spec}\n"
        f"{source_label(args.source, mode, method)}"
    )
    return header + "\n\n" + render_table(rows, right=[True] + [False] * values.shape[1]) + "\n"


def _cmd_critical_speeds(args: argparse.Namespace) -> str:
    named: NamedParameters = args.params
    mode, method = mujoco_options(args)
    if args.uncertainty:
        return _critical_speed_uncertainty(args, named)
    weave, capsize = _critical_speeds(named.params, args.source, mode, method)
    if args.json:
        payload: Payload = {"source": args.source}
        if args.source == "mujoco":
            payload["mode"], payload["method"] = mode, method
        payload["weave"], payload["capsize"] = json_optional(weave), json_optional(capsize)
        return dumps(payload)
    rows = [["weave", crit_label(weave)], ["capsize", crit_label(capsize)]]
    header = f"Critical speeds [m/s]: {source_label(args.source, mode, method)}; parameters {named.spec}"
    return header + "\n\n" + render_table(rows) + "\n"


def _critical_speed_uncertainty(args: argparse.Namespace, named: NamedParameters) -> str:
    from bikesim.parameters import MeasuredParameters
    from bikesim.reference.uncertainty import critical_speed_uncertainty

    if args.source != "reference":
        raise UsageError(
            "argument --uncertainty: is propagated through the reference only (--source reference)"
        )
    measured = named.measured
    if measured is None or not measured.uncertainty:
        raise UsageError(
            f"argument --uncertainty: --params {named.spec} carries no uncertainties (a BicycleParameters "
            "<Name>Benchmark.txt with value+/-uncertainty entries does)"
        )
    if measured.nominal != named.params:  # --balance-inertia replaced the nominal set
        measured = MeasuredParameters(named.params, measured.uncertainty, measured.source)
    result = critical_speed_uncertainty(measured)
    if args.json:
        return dumps(
            {
                "source": "reference",
                "method": "first-order propagation, independent parameters",
                "weave": json_optional(result.weave),
                "weave_std": json_optional(result.weave_std),
                "capsize": json_optional(result.capsize),
                "capsize_std": json_optional(result.capsize_std),
                "contributions": {
                    k: {"weave": finite_or_null(w), "capsize": finite_or_null(c)}
                    for k, (w, c) in result.contributions.items()
                },
            }
        )

    def cell(value: float | None, std: float | None) -> str:
        return crit_label(value) if value is None or std is None else f"{value:.4f} ± {std:.4f}"

    rows = [
        ["weave", cell(result.weave, result.weave_std)],
        ["capsize", cell(result.capsize, result.capsize_std)],
    ]
    header = (
        f"Critical speeds [m/s] with standard uncertainties (first order, {len(result.contributions)} "
        f"independent parameters): reference; parameters {named.spec}"
    )
    return header + "\n\n" + render_table(rows) + "\n"


def _cmd_table(args: argparse.Namespace) -> CommandResult:
    from bikesim.sim.native import NativeBuildError

    named: NamedParameters = args.params
    p = named.params
    speeds: list[float] = args.speeds
    check_solved_points(speeds, "--speeds", "two MuJoCo linearizations")
    values = {"reference": eigenvalues(p, speeds)}
    crit: dict[str, tuple[float | None, float | None]] = {"reference": critical_speeds(p)}
    method: str = args.method
    unavailable: dict[str, str] = {}
    for mode in MODES:
        try:
            values[mode] = _eigenvalues(p, speeds, "mujoco", mode, method)
            crit[mode] = _critical_speeds(p, "mujoco", mode, method)
        except NativeBuildError as exc:  # no C compiler: print what can be computed, and why not the rest
            unavailable[mode] = str(exc)
    modes = [mode for mode in MODES if mode not in unavailable]
    errors = {
        mode: [max_relative_error(values["reference"][i], values[mode][i]) for i in range(len(speeds))]
        for mode in modes
    }
    error = (
        None
        if not unavailable
        else "; ".join(f"MuJoCo {m} mode unavailable: {e}" for m, e in unavailable.items())
    )
    if args.json:
        payload: Payload = {"speeds": [json_float(v) for v in speeds]}
        payload.update({key: json_complex_rows(values[key]) for key in ("reference", *modes)})
        payload.update(dict.fromkeys(unavailable))
        payload["max_relative_error"] = {mode: [json_float(e) for e in errors[mode]] for mode in modes}
        payload["critical_speeds"] = {
            key: {"weave": json_optional(w), "capsize": json_optional(c)} for key, (w, c) in crit.items()
        }
        if unavailable:
            payload["unavailable"] = unavailable
        return CommandResult(dumps(payload), 1 if unavailable else 0, error)

    keys = ("reference", *MODES)
    n = values["reference"].shape[1]
    blank = ["-"] * (len(speeds) * n)
    cells = {key: complex_cells(list(values[key].ravel())) if key in values else blank for key in keys}
    rows = [["v [m/s]", "reference", "MuJoCo fast", "MuJoCo exact"]]
    for i, v in enumerate(speeds):
        for j in range(n):
            rows.append([speed_label(v) if j == 0 else "", *(cells[key][i * n + j] for key in keys)])
        rows.append(
            ["", "max rel. error", *(f"{errors[mode][i]:.1e}" if mode in errors else "-" for mode in MODES)]
        )
    crit_rows = [["critical speeds [m/s]", "reference", "MuJoCo fast", "MuJoCo exact"]]
    for k, name in enumerate(("weave", "capsize")):
        ref = crit["reference"][k]
        row = [name, crit_label(ref)]
        for mode in MODES:
            if mode in unavailable:
                row.append("-")
                continue
            v_mode = crit[mode][k]
            label = crit_label(v_mode)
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
    body = render_table(rows, right=[True, False, False, False])
    footer = render_table(crit_rows)
    note = "(in parentheses: relative error against the reference)"
    missing = [f"(-: MuJoCo {m} mode unavailable: {e})" for m, e in unavailable.items()]
    return CommandResult(
        "\n".join([*header, body, "", footer, note, *missing]) + "\n", 1 if unavailable else 0, error
    )


#: Columns of ``bikesim equilibria``: (key of SteadyTurn.as_dict(), heading, decimals).
