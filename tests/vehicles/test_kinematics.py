"""Closed-form planar kinematics of the steering study (Feve & Huret 1998, §IV).

Tolerances: the constructions are exact, so "zero" means round-off, a few ulps of the
largest length involved (1e-12 m on metre-sized vehicles); analytic values are compared to
1e-12 relative.  The bicycle check compares two independent computations of the same
point (axes intersection vs contact-path circle centres) to 1e-9 relative, the accuracy
of the steady-turn solve (its residual is < 1e-9).
"""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest

from bikesim.parameters import BENCHMARK
from bikesim.reference.nonlinear import ALPHA_F, ALPHA_R, PSI
from bikesim.reference.steady_turn import SteadyTurnSolver
from bikesim.vehicles import kinematics as kin
from bikesim.vehicles.kinematics import Wheel

L, T = 1.6, 1.2  # a small car's wheelbase and track [m]
ROUND_OFF = 1e-12  # [m]
FloatPair = tuple[np.ndarray, np.ndarray]
STEERS = [math.radians(d) for d in (-35.0, -10.0, 2.0, 10.0, 35.0)]


@pytest.mark.parametrize("steer", STEERS)
def test_ackermann_car_axes_meet_on_rear_axle(steer: float) -> None:
    centre = kin.instant_centre(kin.front_steered_car(L, T, steer, "ackermann"))
    assert centre.point is not None
    assert centre.residual < ROUND_OFF
    np.testing.assert_allclose(centre.point, [0.0, L / math.tan(steer)], rtol=1e-12, atol=ROUND_OFF)


@pytest.mark.parametrize("steer", STEERS)
def test_ackermann_condition_cot_difference(steer: float) -> None:
    left, right = kin.ackermann_for_steer(L, T, steer)
    # cot δ_l − cot δ_r = t / L: the outer wheel (left in a right turn) steers less.
    assert 1.0 / math.tan(left) - 1.0 / math.tan(right) == pytest.approx(T / L, rel=1e-12)
    assert abs(left) < abs(steer) < abs(right) if steer > 0 else abs(right) < abs(steer) < abs(left)


@pytest.mark.parametrize("steer", STEERS)
def test_parallel_steering_residual_is_analytic(steer: float) -> None:
    centre = kin.instant_centre(kin.front_steered_car(L, T, steer, "parallel"))
    assert centre.point is not None
    # Two fixed rear axes on x = 0, two parallel front axes t|sin δ| apart: the best point
    # is on the rear axle midway between the front axes, the fronts each t|sin δ|/2 off.
    expected = T * abs(math.sin(steer)) / (2.0 * math.sqrt(2.0))
    assert centre.residual > 0.0
    assert centre.residual == pytest.approx(expected, rel=1e-12)
    np.testing.assert_allclose(centre.point, [0.0, L / math.tan(steer)], rtol=1e-12, atol=ROUND_OFF)


@pytest.mark.parametrize("steer", STEERS)
def test_parallel_steering_one_front_wheel_slips(steer: float) -> None:
    slip = kin.parallel_steering_slip(L, T, steer)
    wheels = kin.front_steered_car(L, T, steer, "parallel")
    yaw_rate = math.copysign(0.7, steer)
    names = [w.name for w in wheels]
    inner = "front_right" if steer > 0 else "front_left"
    outer = "front_left" if steer > 0 else "front_right"
    for centre, slipping in ((slip.inner_rolling_centre, outer), (slip.outer_rolling_centre, inner)):
        v0 = (yaw_rate * centre[1], -yaw_rate * centre[0])  # chassis turning about the centre
        lateral = kin.slip_velocities(wheels, v0, yaw_rate)[:, 0]
        for name, s in zip(names, lateral, strict=True):
            if name == slipping:
                assert abs(s) == pytest.approx(slip.slip_speed(yaw_rate), rel=1e-12)
            else:
                assert abs(s) < ROUND_OFF
    assert slip.axis_separation == pytest.approx(T * abs(math.sin(steer)), rel=1e-15)
    # The slipping wheel's contact velocity turns away from its heading by the slip angle:
    # the outer one moves outside its heading (less to the turn side), the inner one inside it.
    assert math.copysign(1.0, slip.slip_angle_outer) == -math.copysign(1.0, steer)
    assert math.copysign(1.0, slip.slip_angle_inner) == math.copysign(1.0, steer)


def test_parallel_steering_slip_angle_matches_geometry() -> None:
    steer = math.radians(20.0)
    slip = kin.parallel_steering_slip(L, T, steer)
    # Inner (right) wheel rolls: IRC at y = L cot δ + t/2; the outer wheel at (L, −t/2)
    # moves along (L cot δ + t, L), i.e. at atan(L / (L cot δ + t)) from the x axis.
    expected = math.atan(L / (L / math.tan(steer) + T)) - steer
    assert slip.slip_angle_outer == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("steer", STEERS)
def test_three_wheeler_centre(steer: float) -> None:
    centre = kin.instant_centre(kin.three_wheeler(L, T, steer))
    assert centre.point is not None
    assert centre.residual < ROUND_OFF
    np.testing.assert_allclose(centre.point, [0.0, L / math.tan(steer)], rtol=1e-12, atol=ROUND_OFF)


@pytest.mark.parametrize("gamma", STEERS)
def test_articulated_centre_half_angle(gamma: float) -> None:
    # Hinge midway: the triangle rear axle – hinge – front axle is isosceles and the
    # axles meet at (L/2) cot(γ/2) on the rear axle line.
    centre = kin.instant_centre(kin.articulated(L, T, gamma))
    assert centre.point is not None
    assert centre.residual < ROUND_OFF
    np.testing.assert_allclose(centre.point, [0.0, (L / 2) / math.tan(gamma / 2)], rtol=1e-12, atol=ROUND_OFF)


def test_articulated_off_centre_hinge_has_no_residual() -> None:
    centre = kin.instant_centre(kin.articulated(2.0, T, math.radians(25.0), joint_x=0.5))
    assert centre.residual < ROUND_OFF


def test_articulated_matches_vehicle_parameters() -> None:
    from bikesim.vehicles.parameters import VEHICLE_PRESETS

    p = VEHICLE_PRESETS["articulated"]
    gamma = math.radians(17.0)
    ours = kin.articulated(p.wheelbase, p.track, gamma, joint_x=p.hitch_x)
    theirs = p.wheels([gamma])
    assert [w.name for w in ours] == [w.name for w in theirs]
    for a, b in zip(ours, theirs, strict=True):
        np.testing.assert_allclose([a.x, a.y, a.steer], [b.x, b.y, b.steer], atol=ROUND_OFF)


@pytest.mark.parametrize("steer", STEERS)
def test_four_wheel_counter_phase_centre_midway(steer: float) -> None:
    wheels = kin.four_wheel_steered_car(L, T, steer, "counter-phase")
    centre = kin.instant_centre(wheels)
    assert centre.point is not None
    assert centre.residual < ROUND_OFF
    np.testing.assert_allclose(centre.point, [L / 2, (L / 2) / math.tan(steer)], rtol=1e-12, atol=ROUND_OFF)
    by_name = {w.name: w.steer for w in wheels}
    # Mirror symmetry about x = L/2: each rear wheel steers opposite to the front one.
    assert by_name["rear_left"] == pytest.approx(-by_name["front_left"], rel=1e-12)
    assert by_name["rear_right"] == pytest.approx(-by_name["front_right"], rel=1e-12)


@pytest.mark.parametrize("steer", STEERS)
def test_four_wheel_parallel_two_intersections(steer: float) -> None:
    centre = kin.instant_centre(kin.four_wheel_steered_car(L, T, steer, "parallel"))
    assert centre.point is not None
    # Every wheel is (t/2)|sin δ| from the best point: at least two wheels slip (§IV.F.2.a).
    assert centre.residual == pytest.approx(0.5 * T * abs(math.sin(steer)), rel=1e-12)
    np.testing.assert_allclose(np.abs(centre.distances), centre.residual, rtol=1e-12)
    np.testing.assert_allclose(centre.point, [L / 2, (L / 2) / math.tan(steer)], rtol=1e-12, atol=ROUND_OFF)


def test_four_wheel_in_phase_is_a_translation() -> None:
    steer = math.radians(12.0)
    wheels = kin.four_wheel_steered_car(L, T, steer, "in-phase")
    centre = kin.instant_centre(wheels)
    assert centre.point is None and centre.residual == 0.0
    v = 2.0 * np.array([math.cos(steer), math.sin(steer)])
    slip = kin.slip_velocities(wheels, v, 0.0)
    np.testing.assert_allclose(slip, 0.0, atol=1e-15)


def test_straight_car_has_no_centre() -> None:
    centre = kin.instant_centre(kin.front_steered_car(L, T, 0.0))
    assert centre.point is None and centre.residual == 0.0


@pytest.mark.parametrize("steer", STEERS)
def test_wheel_speeds_differential(steer: float) -> None:
    wheels = kin.front_steered_car(L, T, steer, "ackermann")
    centre = kin.instant_centre(wheels).point
    assert centre is not None
    yaw_rate = 2.0 * math.tan(steer) / L  # rear axle centre at 2 m/s
    speeds = kin.wheel_speeds(wheels, centre, yaw_rate)
    radii = np.array([np.linalg.norm(w.position - centre) for w in wheels])
    # No slip: each wheel rolls at |ψ̇| times its distance to the IRC, forward.
    np.testing.assert_allclose(speeds, abs(yaw_rate) * radii, rtol=1e-12)
    R = L / math.tan(steer)
    rear_left, rear_right = speeds[0], speeds[1]
    assert rear_left / rear_right == pytest.approx((R + T / 2) / (R - T / 2), rel=1e-12)
    assert (rear_left + rear_right) / 2 == pytest.approx(2.0, rel=1e-12)
    v0 = (yaw_rate * centre[1], -yaw_rate * centre[0])
    np.testing.assert_allclose(kin.slip_velocities(wheels, v0, yaw_rate)[:, 0], 0.0, atol=1e-12)


def test_longitudinal_slip_from_rolling_speeds() -> None:
    wheels = kin.three_wheeler(L, T, 0.0)
    slip = kin.slip_velocities(wheels, (2.0, 0.0), 0.0, rolling_speeds=[2.0, 1.5, 2.5])
    np.testing.assert_allclose(slip, [[0.0, 0.0], [0.0, 0.5], [0.0, -0.5]], atol=1e-15)


def test_ackermann_angles_any_centre() -> None:
    xy = [(0.0, -T / 2), (0.0, T / 2), (L, -T / 2), (L, T / 2)]
    angles = kin.ackermann_angles(xy, [True] * 4, (0.9, -3.0))
    wheels = [Wheel(str(i), x, y, a) for i, ((x, y), a) in enumerate(zip(xy, angles, strict=True))]
    centre = kin.instant_centre(wheels)
    assert centre.point is not None and centre.residual < ROUND_OFF
    np.testing.assert_allclose(centre.point, [0.9, -3.0], atol=ROUND_OFF)
    assert np.all(np.abs(angles) <= math.pi / 2)


def test_bad_inputs_are_named() -> None:
    with pytest.raises(ValueError, match="^wheelbase"):
        kin.front_steered_car(-1.0, T, 0.1)
    with pytest.raises(ValueError, match="^steer"):
        kin.front_steered_car(L, T, math.pi / 2)
    with pytest.raises(ValueError, match="^steering"):
        kin.front_steered_car(L, T, 0.1, "toe-in")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="^mode"):
        kin.four_wheel_steering(L, T, 0.1, "crab")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="^joint_x"):
        kin.articulated(L, T, 0.1, joint_x=L)
    with pytest.raises(ValueError, match="^wheels"):
        kin.instant_centre([Wheel("only", 0.0, 0.0)])
    with pytest.raises(ValueError, match="x must be finite"):
        Wheel("w", math.nan, 0.0)
    with pytest.raises(ValueError, match="^centre_point: not on the axis of fixed wheel 0"):
        kin.ackermann_angles([(0.0, 0.0), (L, 0.0)], [False, True], (0.5, 3.0))
    with pytest.raises(ValueError, match="^centre_point: coincides"):
        kin.ackermann_angles([(0.0, 0.0), (L, 0.0)], [True, True], (L, 0.0))
    with pytest.raises(ValueError, match="^steer: parallel steering slips only"):
        kin.parallel_steering_slip(L, T, 0.0)
    with pytest.raises(ValueError, match="^rolling_speeds"):
        kin.slip_velocities(kin.three_wheeler(L, T, 0.0), (1.0, 0.0), 0.0, rolling_speeds=[1.0])


# -- the bicycle: the two-wheel case ------------------------------------------------------


@pytest.fixture(scope="module")
def solver() -> SteadyTurnSolver:
    return SteadyTurnSolver(BENCHMARK)


def _contact_path_centres(
    solver: SteadyTurnSolver, lean: float, speed: float
) -> tuple[list[Wheel], FloatPair]:
    """Wheels of the turn and the centres of the two contact-path circles, rear-contact frame.

    The centres come from the velocities of the geometric contact points
    (P − (v_P × ω)/|ω|²), independently of the wheel headings that define the axes.
    """
    turn = solver.solve(lean=lean, speed=speed)
    wheels = kin.bicycle_wheels(solver, turn)
    q, qd = solver.state(turn.lean, turn.steer, turn.speed)
    model = solver.model
    pose = model.pose(q)
    motion = model.motion(pose, qd)
    omega = np.array([0.0, 0.0, qd[PSI]])
    centres = []
    for k, (carrier, wheel, radius, col) in enumerate(
        ((0, 1, BENCHMARK.rR, ALPHA_R), (2, 3, BENCHMARK.rF, ALPHA_F))
    ):
        e, e_t = pose.contact_dirs[k]
        point = pose.com[wheel] + radius * e
        velocity = pose.Jv[wheel] @ qd[:9] + radius * (np.cross(motion.omega[carrier], e) + qd[col] * e_t)
        centres.append((point - np.cross(velocity, omega) / (omega @ omega))[:2])
    # Into the rear-contact frame of bicycle_wheels: x along the rear heading.
    e, e_t = pose.contact_dirs[0]
    origin = (pose.com[1] + BENCHMARK.rR * e)[:2]
    ex = e_t[:2] / np.linalg.norm(e_t[:2])
    ey = np.array([-ex[1], ex[0]])
    local = [np.array([(c - origin) @ ex, (c - origin) @ ey]) for c in centres]
    return wheels, (local[0], local[1])


@pytest.mark.parametrize(("lean", "speed"), [(0.2, 5.0), (-0.35, 4.0), (0.05, 6.0)])
def test_bicycle_centre_is_contact_path_centre(solver: SteadyTurnSolver, lean: float, speed: float) -> None:
    wheels, (rear_centre, front_centre) = _contact_path_centres(solver, lean, speed)
    centre = kin.instant_centre(wheels)
    assert centre.point is not None
    radius = float(np.linalg.norm(centre.point))
    # The rear contact is the local origin: the IRC's distance from it is the rear contact's radius.
    assert radius == pytest.approx(solver.solve(lean=lean, speed=speed).radius_rear, rel=1e-9)
    np.testing.assert_allclose(centre.point, rear_centre, rtol=0, atol=1e-9 * radius)
    np.testing.assert_allclose(centre.point, front_centre, rtol=0, atol=1e-9 * radius)
    # A lean to the right turns right: the centre is on the right (y > 0).
    assert math.copysign(1.0, centre.point[1]) == math.copysign(1.0, lean)


def test_modules_do_not_import_mujoco() -> None:
    root = Path(kin.__file__).parent
    for name in ("kinematics.py", "sliding.py"):
        tree = ast.parse((root / name).read_text())
        imported = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
        imported |= {n.module or "" for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
        assert not any(m.split(".")[0] == "mujoco" for m in imported), (name, imported)
        assert not any(m.startswith(("bikesim.vehicles.model", "bikesim.vehicles.sim")) for m in imported)
