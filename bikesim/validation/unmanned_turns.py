"""The unmanned bicycle's steady turns, platform shifted and/or tilted, held in MuJoCo: the
reference turn (:mod:`bikesim.reference.unmanned_turn`) set as the initial state, its steer
torque applied and the platform held at its pose by the reference's efforts plus a joint PD
(:class:`~bikesim.sim.unmanned.PlatformPoseController`'s gains) around the pose's joints;
lean, steer, yaw rate and rear-contact radius averaged after the transient."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bikesim.mechanism import MechanismParameters, Pose, inverse_kinematics
from bikesim.model import ModelOptions, names
from bikesim.parameters import WhippleParameters
from bikesim.reference.unmanned_turn import UnmannedSteadyTurn, UnmannedTurnSolver
from bikesim.sim.simulation import Simulation
from bikesim.sim.unmanned import PlatformPoseController, UnmannedSimulation
from bikesim.validation.regression import Row

#: Tolerances, as the plain bicycle's steady-turn rows (``regression.TOLERANCES``): lean and
#: steer [rad], yaw rate and radius (relative).
TURN_TOLERANCES = {
    "angle": {"exact": 1e-5, "fast": 2e-3},
    "relative": {"exact": 1e-4, "fast": 1e-2},
}
#: The turns of the regression: 5.5 m/s (inside the self-stable range), ±0.1 rad of lean,
#: the load shifted 4 cm to the right and the platform turned 0.2 rad; and straight running
#: with the load shifted (steer 0).
REGRESSION_POSE = Pose(0.04, 0.0, 0.2)
REGRESSION_SPEED = 5.5


@dataclass(frozen=True)
class UnmannedTurnComparison:
    mode: str
    turn: UnmannedSteadyTurn
    lean: float
    steer: float
    yaw_rate: float
    radius: float


def compare_unmanned_turn(
    params: WhippleParameters,
    m: MechanismParameters,
    turn: UnmannedSteadyTurn,
    mode: str,
    settle: float = 3.0,
    average: float = 1.0,
    options: ModelOptions | None = None,
) -> UnmannedTurnComparison:
    """MuJoCo in ``mode`` started on ``turn`` and held as the module docstring says."""
    sim = UnmannedSimulation(params, m, mode=mode, options=options)
    sim.set_meijaard_state(turn.q[:9], turn.qd[:9])
    joints = sim.joints
    target = inverse_kinematics(m, turn.pose).as_array()
    joints.set_positions(target)
    servo = PlatformPoseController(m, g=params.g)
    kp = np.array([servo.kp_psi, servo.kp_psi, servo.kp_delta, servo.kp_delta])
    kd = np.array([servo.kd_psi, servo.kd_psi, servo.kd_delta, servo.kd_delta])
    efforts = np.array(turn.efforts)
    steer_motor = sim.model.actuator(names.STEER_MOTOR).id

    def hold(s: Simulation, _t: float) -> None:
        s.data.ctrl[steer_motor] = turn.steer_torque
        joints.apply(efforts + kp * (target - joints.positions()) - kd * joints.rates())

    def contact_speed(s: Simulation) -> float:
        s.constraints.evaluate(s.data)
        v = s.constraints.point_velocities[0]
        return math.hypot(v[0], v[1])

    period = max(1, round(0.001 / sim.timestep)) * sim.timestep
    run = sim.run(
        None,
        settle + average,
        period,
        fall_lean=None,
        control=hold,
        period=period,
        measure={"yaw_rate": lambda s: s.yaw_roll_pitch_rates()[0], "contact_speed": contact_speed},
    )
    late = run.t > settle
    yaw = run.measured["yaw_rate"][late]
    radius = (
        float(np.mean(run.measured["contact_speed"][late] / np.abs(yaw))) if np.all(yaw != 0) else math.inf
    )
    return UnmannedTurnComparison(
        mode,
        turn,
        float(np.mean(run.lean[late])),
        float(np.mean(run.steer[late])),
        float(np.mean(yaw)),
        radius,
    )


def unmanned_turn_rows(params: WhippleParameters, m: MechanismParameters, mode: str) -> list[Row]:
    """Regression rows: the turns of :data:`REGRESSION_POSE` at ±0.1 rad and straight running."""
    solver = UnmannedTurnSolver(params, m)
    pose, rows = REGRESSION_POSE, []
    angle, relative = TURN_TOLERANCES["angle"][mode], TURN_TOLERANCES["relative"][mode]
    where = f"u = {pose.u:g} m, B = {pose.B:g} rad, {REGRESSION_SPEED:g} m/s"
    for label, turn in (
        ("lean +0.1 rad", solver.solve(pose, REGRESSION_SPEED, lean=0.1)),
        ("lean -0.1 rad", solver.solve(pose, REGRESSION_SPEED, lean=-0.1)),
        ("straight, steer 0", solver.solve(pose, REGRESSION_SPEED, steer=0.0)),
    ):
        got = compare_unmanned_turn(params, m, turn, mode)
        rows.append(Row(f"unmanned turn ({where}, {label}): lean [rad]", got.lean, turn.lean,
                        abs(got.lean - turn.lean), angle))  # fmt: skip
        rows.append(Row(f"unmanned turn ({where}, {label}): steer [rad]", got.steer, turn.steer,
                        abs(got.steer - turn.steer), angle))  # fmt: skip
        if math.isfinite(turn.radius_rear):
            rows.append(Row(f"unmanned turn ({where}, {label}): rear contact radius (relative)", got.radius,
                            turn.radius_rear, abs(got.radius / turn.radius_rear - 1), relative))  # fmt: skip
    return rows
