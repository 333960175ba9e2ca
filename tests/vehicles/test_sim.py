"""The simulated vehicles (:mod:`bikesim.vehicles.sim`) against the closed-form kinematics
(:mod:`bikesim.vehicles.kinematics`): short coasting runs at the seed's 2 m/s.

Tolerances come from the fast mode's one known error: MuJoCo's friction rows lag by one
timestep, so a contact point whose material acceleration is a (sideways, a = v²/R in a
turn) creeps at ≈ a × dt, and the chassis's zero-velocity point shifts back by ≈ v × dt.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from bikesim.parameters import ParameterError
from bikesim.sim import SimulationDiverged
from bikesim.vehicles.kinematics import instant_centre, parallel_steering_slip, wheel_speeds
from bikesim.vehicles.measure import measure_turn
from bikesim.vehicles.parameters import KINDS, VEHICLE_PRESETS
from bikesim.vehicles.sim import VehicleSimulation, WheelRig

SPEED = 2.0
CAR = VEHICLE_PRESETS["car"]


@pytest.mark.parametrize("kind", KINDS)
def test_set_state_starts_a_no_slip_turn(kind: str) -> None:
    p = VEHICLE_PRESETS[kind]
    angles = p.steer_angles(math.radians(10.0))
    sim = VehicleSimulation(p)
    sim.set_state(SPEED, angles, yaw=0.4)
    closed = instant_centre(p.wheels(angles))
    assert closed.point is not None
    vx, _, yaw_rate = sim.chassis_velocity()
    assert vx == pytest.approx(SPEED, abs=1e-14)
    np.testing.assert_allclose(sim.instant_centre(), closed.point, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(sim.wheel_slip_speeds(), 0.0, atol=1e-12)
    np.testing.assert_allclose(
        sim.wheel_rolling_speeds(), wheel_speeds(p.wheels(angles), closed.point, yaw_rate), rtol=1e-13
    )
    assert sim.chassis_pose()[2] == pytest.approx(0.4, abs=1e-15)
    np.testing.assert_array_equal(sim.steer_angles(), angles)


@pytest.mark.parametrize("kind", KINDS)
def test_measured_centre_matches_the_closed_form(kind: str) -> None:
    """Ackermann (consistent) steering at 8°: the zero-velocity point within 0.5 % of the
    wheelbase (the issue's goal); its offset is the friction lag, ≈ v dt behind, along x."""
    p = VEHICLE_PRESETS[kind]
    m = measure_turn(p, math.radians(8.0), "ackermann", SPEED, duration=0.4)
    assert m.closed_form_residual < 1e-6  # the servos hold the angles to ~1e-7 rad
    assert m.centre_error <= 0.005
    assert m.centre_measured is not None and m.centre_closed_form is not None
    lag = SPEED * m.timestep
    # Measured: 0.951 of v dt for every vehicle (scripts/studies/validate_vehicles.py).
    assert m.centre_measured[0] - m.centre_closed_form[0] == pytest.approx(lag, rel=0.06)


@pytest.mark.parametrize("kind", KINDS)
def test_ackermann_slip_is_the_friction_lag(kind: str) -> None:
    """At 2° every wheel's slip ≤ 1e-4 m/s (the issue's goal); at 5° it is still the
    predicted creep (v²/R) dt, which grows past 1e-4 m/s in tighter turns."""
    p = VEHICLE_PRESETS[kind]
    assert np.max(measure_turn(p, math.radians(2.0), "ackermann", SPEED, duration=0.2).slip_speeds) <= 1e-4
    m = measure_turn(p, math.radians(5.0), "ackermann", SPEED, duration=0.4)
    assert m.centre_closed_form is not None
    yaw_rate = m.chassis_velocity[2]
    for w, slip in zip(p.wheels(m.steer_measured), m.slip_speeds, strict=True):
        radius = math.dist((w.x, w.y), m.centre_closed_form)
        creep = yaw_rate**2 * radius * m.timestep  # (v_w² / R_w) dt, v_w = ψ̇ R_w
        assert slip == pytest.approx(creep, rel=0.12), w.name  # measured: 0.89–1.02 of it


def test_wheel_speeds_meet_the_differential_requirement() -> None:
    """The free wheels roll at the speeds the kinematics require (within the creep)."""
    m = measure_turn(CAR, math.radians(25.0), "ackermann", SPEED, duration=0.4)
    assert np.ptp(m.required_speeds) > 0.5  # the outer wheels are much faster than the inner
    np.testing.assert_allclose(m.rolling_speeds, m.required_speeds, rtol=0, atol=1e-5)


def test_parallel_steering_makes_the_front_wheels_slip() -> None:
    """§IV.E.2.a: with parallel front wheels the rear axle still rolls (the IRC stays on its
    line), and the front wheels slide sideways by |ψ̇| t sin δ between them, the closed form."""
    steer = math.radians(8.0)
    m = measure_turn(CAR, steer, "parallel", SPEED, duration=0.4)
    closed = parallel_steering_slip(CAR.wheelbase, CAR.track, steer)
    yaw_rate = m.chassis_velocity[2]
    lateral = np.abs(m.slip_measured[:, 0])
    rear, front = lateral[:2], lateral[2:]
    assert front.sum() == pytest.approx(closed.slip_speed(yaw_rate), rel=0.01)
    assert np.all(front > 50 * rear)
    assert np.all(rear <= 1e-4)
    assert m.centre_measured is not None
    assert abs(m.centre_measured[0]) < 5 * SPEED * m.timestep
    low, high = sorted((closed.outer_rolling_centre[1], closed.inner_rolling_centre[1]))
    assert low < m.centre_measured[1] < high
    # The measured slip is the rigid-chassis slip of the measured motion (kinematics).
    np.testing.assert_allclose(m.slip_measured, m.slip_closed_form, rtol=0, atol=2e-5)


def test_turning_right_is_positive_yaw_and_y() -> None:
    sim = VehicleSimulation(CAR)
    sim.set_state(SPEED, CAR.steer_angles(math.radians(20.0)))
    sim.step(4000)
    x, y, psi = sim.chassis_pose()
    assert x > 0.0 and y > 0.0 and psi > 0.0


def test_straight_coasting_keeps_its_energy() -> None:
    sim = VehicleSimulation(CAR)
    sim.set_state(SPEED, None)
    before = sim.kinetic_energy()
    sim.step(8000)
    assert abs(sim.kinetic_energy() - before) <= 1e-9 * before


def test_wheel_rig_keeps_its_energy() -> None:
    rig = WheelRig(CAR)
    rig.set_state(SPEED)
    before = rig.kinetic_energy()
    rig.step(8000)
    assert abs(rig.kinetic_energy() - before) <= 1e-9 * before
    assert rig.forward_speed() == pytest.approx(SPEED, rel=1e-4)


def test_drive_torque_accelerates() -> None:
    sim = VehicleSimulation(CAR)
    sim.set_state(SPEED, None)
    sim.set_drive_torque(20.0)
    sim.step(2000)
    assert sim.chassis_velocity()[0] > SPEED + 0.1
    with pytest.raises(ParameterError, match="^torque: must be finite with"):
        sim.set_drive_torque(1e6)


def test_runs_are_bit_identical() -> None:
    runs = []
    for _ in range(2):
        sim = VehicleSimulation(VEHICLE_PRESETS["car-4ws"])
        sim.set_state(SPEED, VEHICLE_PRESETS["car-4ws"].steer_angles(0.2, "parallel"))
        sim.step(1500)
        runs.append(np.concatenate([sim.data.qpos, sim.data.qvel]))
    np.testing.assert_array_equal(runs[0], runs[1])


def test_state_round_trip_continues_bit_for_bit() -> None:
    sim = VehicleSimulation(CAR)
    sim.set_state(SPEED, CAR.steer_angles(0.3))
    sim.step(100)
    saved = sim.get_state()
    sim.step(200)
    expected = sim.data.qpos.copy()
    sim.restore_state(saved)
    sim.step(200)
    np.testing.assert_array_equal(sim.data.qpos, expected)


def test_divergence_is_reported() -> None:
    sim = VehicleSimulation(CAR)
    sim.set_state(SPEED, None)
    sim.data.qvel[0] = math.nan
    with pytest.raises(SimulationDiverged, match="diverged at t ="):
        sim.step()


def test_exact_mode_is_refused_with_the_rank() -> None:
    with pytest.raises(ParameterError, match=r"^mode: 'exact' needs a full-rank .* 12 rows of rank 9"):
        VehicleSimulation(CAR, mode="exact")
    with pytest.raises(ParameterError, match=r"^mode: .* 9 rows of rank 8"):
        VehicleSimulation(VEHICLE_PRESETS["three-wheeler"], mode="exact")
    with pytest.raises(ParameterError, match="^mode: must be one of fast, exact"):
        VehicleSimulation(CAR, mode="knife")


def test_bad_inputs_are_clear_errors() -> None:
    sim = VehicleSimulation(CAR)
    with pytest.raises(ParameterError, match="^speed: must be finite"):
        sim.set_state(math.inf, None)
    with pytest.raises(ParameterError, match="^steer_angles: 'car' takes 2"):
        sim.set_steer([0.1, 0.1, 0.1])
    with pytest.raises(ParameterError, match="^window: must be <= duration"):
        measure_turn(CAR, 0.1, duration=0.1, window=0.2)


def test_sliding_loses_exactly_the_friction_work() -> None:
    """Parallel steering: the front wheels slide, their chattering soft contacts still take
    from the kinetic energy what the friction forces dissipate (−Σ F_t · v_t, step by step)."""
    sim = VehicleSimulation(CAR)
    sim.set_state(SPEED, CAR.steer_angles(math.radians(15.0), "parallel"))
    sim.step(400)
    before, work = sim.kinetic_energy(), 0.0
    for _ in range(2000):
        power = sim.friction_power()  # the forces applied by the next step, at its start
        sim.step()
        work += power * sim.timestep
    loss = before - sim.kinetic_energy()
    assert loss > 1.0  # joules: real sliding
    assert work == pytest.approx(loss, rel=0.02)
