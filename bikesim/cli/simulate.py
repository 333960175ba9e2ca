"""``bikesim simulate``: the motion from an upright-frame initial state, from the nonlinear
reference (:meth:`~bikesim.reference.simulate.ReferenceSimulator.run`) or MuJoCo
(:meth:`~bikesim.sim.Simulation.run`), sampled alike."""

from __future__ import annotations

import argparse
import math
from typing import Any

from bikesim.cli.args import (
    FALL_LEAN_DEG,
    SOURCES,
    NamedParameters,
    UsageError,
    add_command,
    add_mode_option,
    duration_arg,
    finite_arg,
    initial_lean_arg,
    mujoco_options,
    positive_arg,
    rate_arg,
    speed_arg,
    steer_arg,
)
from bikesim.cli.output import Payload, Progress, dumps, json_float, render_table
from bikesim.envs.defaults import BICYCLE
from bikesim.parameters import ParameterError, WhippleParameters
from bikesim.states import UprightState

#: Sampling interval of ``bikesim simulate`` when ``--sample`` is not given [s].
DEFAULT_SAMPLE = 0.01
#: The most samples one ``bikesim simulate`` run may have.
MAX_SAMPLES = 1_000_000
#: A duration may exceed a whole number of samples by this fraction of a sample (round-off).
SAMPLE_TOL = 1e-9


def add_parsers(commands: argparse._SubParsersAction) -> None:
    """Register ``simulate``."""
    simulate = add_command(
        commands,
        "simulate",
        "The motion from an upright-frame initial state, uncontrolled or under a constant steer "
        f"torque, until --duration or a fall (|lean| >= {FALL_LEAN_DEG:g} deg).",
        _cmd_simulate,
    )
    simulate.add_argument(
        "--source", required=True, choices=SOURCES, help="the nonlinear reference or the MuJoCo model"
    )
    add_mode_option(
        simulate,
        "MuJoCo contact mode: fast (soft contacts) or exact (knife-edge constraints); "
        "default exact, the envs' (bikesim.envs.defaults.BICYCLE); --source mujoco only",
    )
    simulate.add_argument(
        "--speed",
        required=True,
        type=speed_arg,
        metavar="V",
        help="forward speed v = -r_R dtheta_R/dt [m/s]",
    )
    simulate.add_argument(
        "--lean",
        type=initial_lean_arg,
        default=0.0,
        metavar="DEG",
        help=f"initial lean [deg], positive to the right, |lean| < {FALL_LEAN_DEG:g}; default 0",
    )
    simulate.add_argument(
        "--steer", type=steer_arg, default=0.0, metavar="DEG", help="initial steer [deg]; default 0"
    )
    simulate.add_argument(
        "--lean-rate",
        type=rate_arg,
        default=0.0,
        metavar="RAD_S",
        help="initial lean rate [rad/s], |rate| <= 100",
    )
    simulate.add_argument(
        "--steer-rate",
        type=rate_arg,
        default=0.0,
        metavar="RAD_S",
        help="initial steer rate [rad/s], |rate| <= 100",
    )
    simulate.add_argument(
        "--steer-torque",
        type=finite_arg,
        default=0.0,
        metavar="NM",
        help="constant steer torque T_delta [N m], positive steering right, within the steer motor's "
        "range (bikesim.model.ModelOptions.steer_torque_limit) for both sources; default 0 (hands free)",
    )
    simulate.add_argument(
        "--duration", required=True, type=duration_arg, metavar="T", help="length of the run [s], <= 3600"
    )
    simulate.add_argument(
        "--timestep",
        type=positive_arg,
        default=None,
        metavar="DT",
        help="MuJoCo's timestep [s], 1e-6 to 0.1; default the envs' for the mode (exact 0.005: "
        "7.8e-10 rad from the reference over the Fig. 4 run; fast 0.00025); --source mujoco only",
    )
    simulate.add_argument(
        "--sample",
        type=positive_arg,
        default=DEFAULT_SAMPLE,
        metavar="DT",
        help=f"sampling interval [s]; default {DEFAULT_SAMPLE:g}; for MuJoCo a multiple of the timestep",
    )


def _initial_state(args: argparse.Namespace) -> UprightState:
    return UprightState(
        speed=args.speed,
        lean=math.radians(args.lean),
        steer=math.radians(args.steer),
        lean_rate=args.lean_rate,
        steer_rate=args.steer_rate,
    )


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


def _check_steer_torque(torque: float) -> None:
    """The steer torque within the steer motor's range (the MuJoCo model's ``ctrlrange``,
    ``ModelOptions.steer_torque_limit``), for both sources alike."""
    from bikesim.model import ModelOptions

    limit = ModelOptions().steer_torque_limit
    if abs(torque) > limit:
        raise UsageError(
            f"argument --steer-torque: {torque!r} N m is outside the steer motor's range "
            f"[-{limit:g}, {limit:g}] N m (the same for both sources)"
        )


def _payload(run: Any) -> Payload:
    """The JSON of a sampled run (either source's: both have these series and ``stopped``)."""
    series = {"t": run.t, "lean": run.lean, "steer": run.steer, "yaw": run.yaw, "speed": run.speed,
              "energy": run.energy}  # fmt: skip
    payload: Payload = {key: [json_float(x) for x in values] for key, values in series.items()}
    payload["stopped"] = run.stopped
    return payload


def _simulate_reference(args: argparse.Namespace, p: WhippleParameters, n: int) -> Payload:
    from bikesim.reference.nonlinear import Torques
    from bikesim.reference.simulate import ReferenceSimulator

    bar = Progress(n * args.sample, "bikesim simulate (reference)")
    try:
        run = ReferenceSimulator(p).run(
            _initial_state(args),
            n * args.sample,
            sample=args.sample,
            torques=Torques(steer=args.steer_torque),
            fall_lean=math.radians(FALL_LEAN_DEG),
            progress=bar.to,
        )
    finally:
        bar.close()
    return _payload(run)


def _simulate_mujoco(args: argparse.Namespace, p: WhippleParameters, mode: str, n: int) -> Payload:
    from bikesim.model import ModelOptions, names
    from bikesim.sim.sampling import steps_per
    from bikesim.sim.simulation import Simulation  # imports mujoco: only when needed

    timestep = BICYCLE.timestep(mode) if args.timestep is None else args.timestep
    sim = Simulation(p, mode=mode, options=ModelOptions.for_timestep(timestep))
    sample = float(args.sample)
    try:
        steps_per(sample, sim.timestep, "sample")
    except ParameterError:
        raise UsageError(
            f"argument --sample: {sample!r} s is not a multiple of the MuJoCo timestep {sim.timestep!r} s"
        ) from None
    motor = sim.model.actuator(names.STEER_MOTOR)
    sim.set_upright(_initial_state(args))  # resets the controls: set the steer torque after it
    sim.data.ctrl[motor.id] = args.steer_torque
    bar = Progress(n * sample, f"bikesim simulate (MuJoCo {mode})")
    try:
        run = sim.run(
            None, n * sample, sample, fall_lean=math.radians(FALL_LEAN_DEG), control=lambda s, t: bar.to(t)
        )
    finally:
        bar.close()
    return _payload(run)


def _cmd_simulate(args: argparse.Namespace) -> str:
    named: NamedParameters = args.params
    mode, _ = mujoco_options(args)
    n = _sample_count(args.duration, args.sample)
    _check_steer_torque(args.steer_torque)
    if args.timestep is not None and args.source == "reference":
        raise UsageError("argument --timestep: applies only to --source mujoco (the reference is adaptive)")
    if args.source == "reference":
        payload = _simulate_reference(args, named.params, n)
    else:
        payload = _simulate_mujoco(args, named.params, mode, n)
    if args.json:
        return dumps(payload)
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
    return "\n".join([*header, render_table(rows, right=[True] * len(keys)), "", footer]) + "\n"
