"""Steady turns of the nonlinear reference (seed §4) and their radii of curvature."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from bikesim.parameters import BENCHMARK
from bikesim.reference import critical_speeds, published
from bikesim.reference.steady_turn import NoSteadyTurn, SteadyTurnSolver


@pytest.fixture(scope="module")
def solver() -> SteadyTurnSolver:
    return SteadyTurnSolver(BENCHMARK)


@pytest.mark.parametrize("lean_deg", [5.0, 10.0, 20.0, 30.0])
def test_turn_is_an_equilibrium_with_one_centre(solver: SteadyTurnSolver, lean_deg: float) -> None:
    turn = solver.solve(lean=math.radians(lean_deg), speed=5.0)
    assert turn.residual < 1e-12
    # The rear contact, the front contact and the centre of mass circle one centre, the
    # instant rotation centre where the wheels' axle lines meet on the ground.
    assert turn.centre_spread < 1e-9
    np.testing.assert_allclose(
        turn.radii_geometric, (turn.radius_rear, turn.radius_front, turn.radius_com), rtol=1e-12
    )
    # Turning right when leaning right (positive yaw rate, positive steer).
    assert turn.yaw_rate > 0 and turn.steer > 0
    assert turn.speed == pytest.approx(5.0, rel=1e-14)
    assert turn.radius_rear == pytest.approx(turn.speed / turn.yaw_rate, rel=1e-12)


def test_solving_by_lean_and_steer_gives_the_same_turn(solver: SteadyTurnSolver) -> None:
    by_speed = solver.solve(lean=math.radians(15.0), speed=4.0)
    by_steer = solver.solve(lean=math.radians(15.0), steer=by_speed.steer)
    assert by_steer.speed == pytest.approx(4.0, rel=1e-9)
    assert by_steer.steer_torque == pytest.approx(by_speed.steer_torque, abs=1e-9)


def test_hands_free_turns_bifurcate_at_the_capsize_speed(solver: SteadyTurnSolver) -> None:
    """benchmark_numbers.md §6.2: δ/φ = 0.288314754613974 at v = v_c in the small-lean limit."""
    turn = solver.solve(lean=1e-4, steer_torque=0.0)
    assert turn.speed == pytest.approx(critical_speeds(BENCHMARK)[1], rel=1e-7)
    assert turn.steer / turn.lean == pytest.approx(published.HANDS_FREE_TURN_RATIO, rel=1e-7)


@pytest.mark.parametrize("speed", [3, 5])
def test_small_lean_turns_match_the_linear_model(solver: SteadyTurnSolver, speed: int) -> None:
    """§6.2: δ/φ and T_δ/φ of the linear steady turn (corrections are O(φ²) ≈ 1e-8)."""
    lean = 1e-4
    turn = solver.solve(lean=lean, speed=float(speed))
    ratios = published.LINEAR_STEADY_TURN[speed]
    assert turn.steer / lean == pytest.approx(ratios[0], rel=1e-6)
    assert turn.steer_torque / lean == pytest.approx(ratios[1], rel=1e-6)


def test_the_seed_s_findings_hold_for_the_benchmark(solver: SteadyTurnSolver) -> None:
    """Chen et al. (2005) §4: at fixed lean the steer falls as speed rises; the radius
    depends mainly on steer; a small steer torque is needed at equilibrium."""
    lean = math.radians(10.0)
    turns = [solver.solve(lean=lean, speed=v) for v in (3.0, 4.0, 5.0, 6.0, 7.0)]
    steers = [t.steer for t in turns]
    assert all(a > b for a, b in itertools.pairwise(steers))
    # Radius at one steer angle over speeds 3–7 m/s changes far less than over steers.
    steer = math.radians(4.0)
    same_steer = [solver.solve(steer=steer, speed=v).radius_rear for v in (3.0, 5.0, 7.0)]
    same_speed = [solver.solve(steer=s, speed=5.0).radius_rear for s in (math.radians(2), math.radians(8))]
    # Measured: 5 % over 3–7 m/s at 4° steer, against a factor 4 from 2° to 8° steer.
    assert (max(same_steer) - min(same_steer)) / np.mean(same_steer) < 0.1
    assert (max(same_speed) - min(same_speed)) / np.mean(same_speed) > 1.0
    # Small torque: well under the 10 N m class of a rider's steering effort.
    assert all(abs(t.steer_torque) < 1.0 for t in turns)


def test_no_turn_is_a_clear_error(solver: SteadyTurnSolver) -> None:
    """At 3 m/s the turns end in a fold near 28.5° lean (the steer runs past 40°)."""
    with pytest.raises(NoSteadyTurn, match="no steady turn with lean = 0.523599, speed = 3: the root search"):
        solver.solve(lean=math.radians(30.0), speed=3.0)


def test_bad_requests_are_clear(solver: SteadyTurnSolver) -> None:
    with pytest.raises(ValueError, match="exactly two of lean, steer, speed, steer_torque"):
        solver.solve(lean=0.1)
