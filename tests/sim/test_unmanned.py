"""The unmanned bicycle simulated: loop closure in motion, platform-pose control (issue #4 groundwork)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bikesim.mechanism import Joints as MechanismJointValues
from bikesim.mechanism import (
    MechanismParameters,
    Pose,
    effort_limits,
    forward_kinematics,
    inverse_kinematics,
    wrench_from_efforts,
)
from bikesim.mechanism.servo import PlatformServo, rotation_servo
from bikesim.parameters import CRESCENDO
from bikesim.sim import Simulation, UprightState
from bikesim.sim.unmanned import MechanismJoints, PlatformPoseController, UnmannedSimulation

MECH = MechanismParameters()


def _ride(mode: str, seconds: float = 1.5) -> tuple[float, float, Simulation, MechanismJoints]:
    """5 m/s with a 0.3 rad/s lean kick while the platform swings sideways and rolls."""
    sim = UnmannedSimulation(CRESCENDO, MECH, mode=mode)
    sim.set_upright(UprightState(speed=5.0, lean_rate=0.3))
    joints, control = MechanismJoints(sim), PlatformPoseController(MECH)
    worst_loop = worst_slip = 0.0
    for k in range(round(seconds / sim.timestep)):
        t = sim.time
        pose = Pose(0.03 * math.sin(2 * t), 0.0, 0.1 * math.sin(3 * t))
        joints.apply(control.efforts(pose, joints.positions(), joints.rates()))
        sim.step()
        if k % 10 == 0:
            _, closure = forward_kinematics(MECH, MechanismJointValues(*joints.positions()))
            worst_loop = max(worst_loop, abs(closure))
            worst_slip = max(worst_slip, float(np.max(sim.slip_speeds())))
    return worst_loop, worst_slip, sim, joints


@pytest.mark.parametrize(("mode", "loop_tol", "slip_tol"), [("exact", 1e-10, 1e-10), ("fast", 1e-6, 2e-3)])
def test_loop_stays_closed_while_riding(mode: str, loop_tol: float, slip_tol: float) -> None:
    """Issue #4: loop-closure residual ≤ 1e-6 m in motion (exact: to round-off)."""
    loop, slip, sim, _ = _ride(mode)
    assert loop < loop_tol
    assert slip < slip_tol
    assert abs(sim.lean()) < 0.2


def test_both_modes_ride_alike() -> None:
    """Same motion in both contact modes (the fast mode's O(dt) contact lag aside)."""
    _, _, exact, jx = _ride("exact", 1.0)
    _, _, fast, jf = _ride("fast", 1.0)
    assert fast.lean() == pytest.approx(exact.lean(), abs=5e-3)
    np.testing.assert_allclose(jf.positions(), jx.positions(), atol=1e-3)


def test_pose_controller_tracks_the_inverse_kinematics() -> None:
    sim = UnmannedSimulation(CRESCENDO, MECH, mode="exact")
    sim.set_upright(UprightState(speed=4.0))
    joints, control = MechanismJoints(sim), PlatformPoseController(MECH)
    target = Pose(0.02, 0.005, 0.08)
    for _ in range(round(1.0 / sim.timestep)):
        joints.apply(control.efforts(target, joints.positions(), joints.rates()))
        sim.step()
    pose, _ = forward_kinematics(MECH, MechanismJointValues(*joints.positions()))
    # The gravity feed-forward ignores the frame's small accelerations: a PD residual remains.
    assert (pose.u, pose.w, pose.B) == pytest.approx((target.u, target.w, target.B), abs=2e-3)


def test_plain_bicycle_has_no_mechanism() -> None:
    with pytest.raises(ValueError, match="not an unmanned bicycle"):
        MechanismJoints(Simulation())


def test_tilt_torque_turns_the_platform_and_reacts_on_the_frame() -> None:
    """A positive tilt torque (sense of B and of the lean) turns the platform right-end-down;
    its reaction, the only push on the frame, leans the bicycle the other way."""
    sim = UnmannedSimulation(CRESCENDO, MECH, mode="exact")
    sim.set_upright(UprightState(speed=0.0))
    joints, tilt = MechanismJoints(sim), rotation_servo(MECH, 9.81, kp_rotation=0.0, kd_rotation=0.0)
    for _ in range(round(0.1 / sim.timestep)):
        joints.apply(tilt.efforts(MECH, 0.5, joints.positions(), joints.rates()))
        sim.step()
    pose, _ = forward_kinematics(MECH, MechanismJointValues(*joints.positions()))
    assert pose.B > 0.01
    assert sim.lean() < -1e-4
    assert abs(pose.u) < 5e-3 and abs(pose.w) < 5e-3


def test_tilt_efforts_realize_the_commanded_wrench() -> None:
    weight = (MECH.m_platform + MECH.m_load) * 9.81
    tilt = PlatformServo(
        "rotation", (0.0,) * 3, (0.0,) * 3, (0.0,) * 3, (0.0,) * 3, (0.0, 0.0, 1.0), weight, 1e5
    )
    pose = Pose(0.02, 0.0, 0.1)
    positions = inverse_kinematics(MECH, pose).as_array()
    efforts = tilt.efforts(MECH, 1.5, positions, np.zeros(4))
    np.testing.assert_allclose(wrench_from_efforts(MECH, pose, efforts), [0.0, weight, 1.5], atol=1e-9)
    # Beyond the limits the efforts are scaled down together, never past a limit.
    big = tilt.efforts(MECH, 1e4, positions, np.zeros(4))
    assert np.max(np.abs(big) / effort_limits(MECH)) == pytest.approx(1.0)
    # The command is clipped to the servo's range first.
    clipped = PlatformServo(
        "rotation", (0.0,) * 3, (0.0,) * 3, (0.0,) * 3, (0.0,) * 3, (0.0, 0.0, 1.0), weight, 1.0
    )
    np.testing.assert_array_equal(
        clipped.efforts(MECH, 50.0, positions, np.zeros(4)),
        clipped.efforts(MECH, 1.0, positions, np.zeros(4)),
    )
