"""``bikesim vehicle``: a steered vehicle of the steering study, measured in MuJoCo beside
the closed-form kinematics.

Usage::

    bikesim vehicle --kind car --steering ackermann --steer 8 --speed 2
    bikesim vehicle --kind car-4ws --steering parallel --steer 15 --speed 2 --duration 0.5 --json

The vehicle (a preset of :data:`bikesim.vehicles.parameters.VEHICLE_PRESETS`) starts rolling
without slip at ``--speed`` (forward speed of the rear axle centre) with the steer inputs of
:meth:`~bikesim.vehicles.parameters.VehicleParameters.steer_angles` for ``--steer`` and
``--steering`` and coasts for ``--duration`` seconds; the measured values are means over
the last 0.1 s (:func:`bikesim.vehicles.sim.measure_turn`).  Output: the closed-form
instant rotation centre (IRC) and the measured one (chassis frame: x forward, y right, from
the rear axle centre) and their distance as a fraction of the wheelbase; per wheel, the slip
velocity of its contact point (lateral, longitudinal), the closed-form slip of the measured
chassis motion, the rolling speed and the speed the kinematics require.  With ``--json``
one object; angles in degrees where a key says ``deg``, otherwise SI units; NaN as null.

This module registers the subcommand on :mod:`bikesim.cli`'s parser
(:func:`add_vehicle_command`); bad input raises :class:`~bikesim.parameters.ParameterError`
or an argparse error, which the command line reports on one line with exit status 2.
"""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

from bikesim.cli.args import UsageError, tiny_rule
from bikesim.cli.output import Progress
from bikesim.parameters import ParameterError
from bikesim.vehicles.parameters import KINDS, STEERING_MODES, VEHICLE_PRESETS

__all__ = ["add_vehicle_command", "run_vehicle", "vehicle_payload"]

#: Defaults: the seed's duration of a measurement is not given; 1 s settles every transient.
DEFAULT_DURATION = 1.0
#: Longest run [s] (about 10 s of wall-clock time at the default timestep).
MAX_DURATION = 100.0
#: The averaging window of :func:`~bikesim.vehicles.sim.measure_turn` [s].
WINDOW = 0.1


def _number(rule: str, check: Any) -> Any:
    def convert(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text.strip()!r} is not a number") from None
        if not (math.isfinite(value) and check(value)):
            raise argparse.ArgumentTypeError(f"{text.strip()!r} {rule}")
        broken = tiny_rule(value)
        if broken is not None:
            raise argparse.ArgumentTypeError(f"{text.strip()!r} {broken}")
        return value + 0.0

    return convert


def add_vehicle_command(commands: Any) -> argparse.ArgumentParser:
    """Register ``vehicle`` on the subparsers object ``commands`` of the ``bikesim`` parser."""
    help_text = (
        "A vehicle of the steering study (Feve & Huret 1998) coasting on a steered turn in MuJoCo: "
        "the closed-form and the measured instant rotation centre, per-wheel slip and speeds."
    )
    sub: argparse.ArgumentParser = commands.add_parser(
        "vehicle", help=help_text, description=help_text, allow_abbrev=False
    )
    sub.add_argument("--kind", required=True, choices=KINDS, help="the vehicle preset")
    sub.add_argument(
        "--steering",
        choices=STEERING_MODES,
        default="ackermann",
        help="ackermann (all wheel axes through one point; default) or parallel (the wheels of each "
        "steered axle parallel: car and car-4ws only)",
    )
    sub.add_argument(
        "--steer",
        required=True,
        type=_number("must satisfy |steer| < 90 deg", lambda v: abs(v) < 90.0),
        metavar="DEG",
        help="steer [deg], positive to the right: the front wheel, the articulation, or (cars) the "
        "virtual centre-line front wheel",
    )
    sub.add_argument(
        "--speed",
        required=True,
        type=_number("must be > 0 and <= 100 m/s", lambda v: 0.0 < v <= 100.0),
        metavar="V",
        help="initial forward speed of the rear axle centre [m/s], <= 100",
    )
    sub.add_argument(
        "--duration",
        type=_number(
            f"must be >= {WINDOW:g} s and <= {MAX_DURATION:g} s", lambda v: WINDOW <= v <= MAX_DURATION
        ),
        default=DEFAULT_DURATION,
        metavar="S",
        help=f"coasting time before the end of the measurement [s]; default {DEFAULT_DURATION:g}",
    )
    sub.add_argument(
        "--timestep",
        type=_number("must be in [1e-06, 0.01] s", lambda v: 1e-6 <= v <= 0.01),
        default=None,
        metavar="DT",
        help="MuJoCo timestep [s], 1e-6 to 0.01; default the fast mode's 0.00025",
    )
    sub.add_argument("--json", action="store_true", help="print JSON instead of a table")
    sub.set_defaults(handler=run_vehicle)
    return sub


def _value(x: float) -> float | None:
    return float(x) + 0.0 if math.isfinite(x) else None


def _point(p: tuple[float, float] | None) -> list[float | None] | None:
    return None if p is None else [_value(p[0]), _value(p[1])]


def vehicle_payload(
    kind: str, steering: str, steer_deg: float, speed: float, duration: float, timestep: float | None = None
) -> dict[str, Any]:
    """The measurement of ``bikesim vehicle`` as a JSON-ready dictionary."""
    from bikesim.vehicles.measure import measure_turn
    from bikesim.vehicles.model import VehicleOptions  # imports mujoco: only when run

    if kind not in VEHICLE_PRESETS:
        raise ParameterError(f"kind: must be one of {', '.join(KINDS)}, got {kind!r}")
    p = VEHICLE_PRESETS[kind]
    options = VehicleOptions() if timestep is None else VehicleOptions(timestep=timestep)
    bar = Progress(duration, "bikesim vehicle")
    try:
        m = measure_turn(
            p, math.radians(steer_deg), steering, speed, duration, options, WINDOW, progress=bar.to
        )
    finally:
        bar.close()
    wheels = []
    for i, name in enumerate(m.wheel_names):
        wheels.append(
            {
                "name": name,
                "slip_lateral": _value(m.slip_measured[i, 0]),
                "slip_longitudinal": _value(m.slip_measured[i, 1]),
                "slip_speed": _value(m.slip_speeds[i]),
                "closed_form_slip_lateral": _value(m.slip_closed_form[i, 0]),
                "closed_form_slip_longitudinal": _value(m.slip_closed_form[i, 1]),
                "rolling_speed": _value(m.rolling_speeds[i]),
                "required_speed": _value(m.required_speeds[i]),
                "speed_error": _value(m.speed_errors[i]),
                "load": _value(m.loads[i]),
            }
        )
    vx, vy, yaw_rate = m.chassis_velocity
    return {
        "kind": kind,
        "steering": steering,
        "steer_deg": steer_deg,
        "speed": speed,
        "duration": m.duration,
        "window": m.window,
        "timestep": m.timestep,
        "steer_inputs": list(p.steer_names),
        "steer_commanded_deg": [math.degrees(a) for a in m.steer_commanded],
        "steer_measured_deg": [math.degrees(a) for a in m.steer_measured],
        "chassis_velocity": {"vx": _value(vx), "vy": _value(vy), "yaw_rate": _value(yaw_rate)},
        "centre_closed_form": _point(m.centre_closed_form),
        "centre_measured": _point(m.centre_measured),
        "closed_form_residual": _value(m.closed_form_residual),
        "centre_error_over_wheelbase": _value(m.centre_error),
        "max_slip_speed": _value(float(max(m.slip_speeds))),
        "max_speed_error": _value(float(max(abs(e) for e in m.speed_errors))),
        "wheels": wheels,
    }


def _cell(x: float | None, fmt: str) -> str:
    return "-" if x is None else format(x, fmt)


def _render(rows: list[list[str]]) -> str:
    widths = [max(len(row[c]) for row in rows) for c in range(len(rows[0]))]
    lines = []
    for row in rows:
        cells = [
            cell.rjust(w) if c else cell.ljust(w) for c, (cell, w) in enumerate(zip(row, widths, strict=True))
        ]
        lines.append("  ".join(cells).rstrip())
    return "\n".join(lines)


def run_vehicle(args: argparse.Namespace) -> str:
    """Handler of ``bikesim vehicle``: the output text (a table, or JSON with ``--json``)."""
    from bikesim.vehicles.model import VehicleOptions  # imports mujoco: only when run

    default = VehicleOptions().timestep
    timestep = default if args.timestep is None else args.timestep
    steps = (args.duration + WINDOW) / timestep
    most = (MAX_DURATION + WINDOW) / default
    if steps > most * (1 + 1e-9):
        raise UsageError(
            f"argument --timestep: --duration {args.duration:g} s at --timestep {timestep:g} s is "
            f"{steps:.3g} steps, more than the {most:.3g} of the longest default run (about 10 s of "
            "wall-clock time)"
        )
    payload = vehicle_payload(args.kind, args.steering, args.steer, args.speed, args.duration, args.timestep)
    if args.json:
        return json.dumps(payload, indent=2, allow_nan=False) + "\n"

    def point(p: list[float | None] | None) -> str:
        return "none (straight)" if p is None else f"({_cell(p[0], '.6f')}, {_cell(p[1], '.6f')}) m"

    steer = ", ".join(
        f"{n} {c:.4f} (measured {s:.4f})"
        for n, c, s in zip(
            payload["steer_inputs"],
            payload["steer_commanded_deg"],
            payload["steer_measured_deg"],
            strict=True,
        )
    )
    v = payload["chassis_velocity"]
    error = payload["centre_error_over_wheelbase"]
    lines = [
        f"Vehicle: {args.kind}, {args.steering} steering, steer {args.steer:g} deg, {args.speed:g} m/s; "
        f"MuJoCo fast mode, timestep {payload['timestep']:g} s; means over "
        f"{payload['duration'] - payload['window']:g}-{payload['duration']:g} s",
        f"steer inputs [deg]: {steer}",
        f"chassis velocity at the rear axle centre: vx {_cell(v['vx'], '.6f')} m/s, "
        f"vy {_cell(v['vy'], '.3e')} m/s, yaw rate {_cell(v['yaw_rate'], '.6f')} rad/s",
        "instant rotation centre (chassis frame: x forward, y right, from the rear axle centre):",
        f"  closed form: {point(payload['centre_closed_form'])}; residual "
        f"{_cell(payload['closed_form_residual'], '.3e')} m (0 when the axes meet)",
        f"  measured:    {point(payload['centre_measured'])}",
        f"  error:       {'-' if error is None else f'{error:.3e}'} of the wheelbase",
        "",
    ]
    rows = [["wheel", "slip lat [m/s]", "slip long [m/s]", "slip [m/s]", "closed-form lat [m/s]",
             "rolling [m/s]", "required [m/s]", "error [m/s]", "load [N]"]]  # fmt: skip
    for w in payload["wheels"]:
        rows.append(
            [
                w["name"],
                _cell(w["slip_lateral"], ".3e"),
                _cell(w["slip_longitudinal"], ".3e"),
                _cell(w["slip_speed"], ".3e"),
                _cell(w["closed_form_slip_lateral"], ".3e"),
                _cell(w["rolling_speed"], ".6f"),
                _cell(w["required_speed"], ".6f"),
                _cell(w["speed_error"], ".2e"),
                _cell(w["load"], ".1f"),
            ]
        )
    lines.append(_render(rows))
    lines.append("")
    lines.append(
        f"max slip speed {_cell(payload['max_slip_speed'], '.3e')} m/s; "
        f"max |rolling - required| {_cell(payload['max_speed_error'], '.3e')} m/s"
    )
    return "\n".join(lines) + "\n"
