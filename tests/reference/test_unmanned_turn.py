"""Steady turns of the unmanned bicycle with the platform held shifted or turned, against
independent results: the frozen-mechanism Whipple turn at the nominal pose, the static balance
lean in straight running, and the mirror image."""

from __future__ import annotations

import math

import pytest

from bikesim.mechanism import MechanismParameters, Pose
from bikesim.parameters import CRESCENDO
from bikesim.reference.steady_turn import SteadyTurnSolver
from bikesim.reference.unmanned import frozen_parameters, static_balance_lean
from bikesim.reference.unmanned_turn import UnmannedTurnSolver

MECH = MechanismParameters()


@pytest.fixture(scope="module")
def solver() -> UnmannedTurnSolver:
    return UnmannedTurnSolver(CRESCENDO, MECH)


def test_nominal_pose_is_the_frozen_whipple_turn(solver: UnmannedTurnSolver) -> None:
    turn = solver.solve(Pose(0.0, 0.0, 0.0), 5.5, lean=0.1)
    frozen = SteadyTurnSolver(frozen_parameters(CRESCENDO, MECH)).solve(lean=0.1, speed=5.5)
    assert turn.steer == pytest.approx(frozen.steer, rel=1e-12)
    assert turn.steer_torque == pytest.approx(frozen.steer_torque, rel=1e-9)
    assert turn.radius_rear == pytest.approx(frozen.radius_rear, rel=1e-12)
    assert turn.residual < 1e-12


@pytest.mark.parametrize("pose", [Pose(0.06, 0.0, 0.0), Pose(-0.04, 0.01, 0.2)])
def test_straight_running_leans_as_the_static_balance(solver: UnmannedTurnSolver, pose: Pose) -> None:
    turn = solver.solve(pose, 5.5, steer=0.0)
    assert turn.lean == pytest.approx(static_balance_lean(CRESCENDO, MECH, pose), abs=1e-14)
    assert turn.yaw_rate == 0.0 and turn.radius_rear == math.inf
    assert turn.steer_torque != 0.0  # the leaning front frame must be held


def test_the_mirror_image_turns_the_other_way(solver: UnmannedTurnSolver) -> None:
    right = solver.solve(Pose(0.04, 0.0, 0.2), 5.5, lean=0.1)
    left = solver.solve(Pose(-0.04, 0.0, -0.2), 5.5, lean=-0.1)
    for a, b in ((right.steer, -left.steer), (right.steer_torque, -left.steer_torque),
                 (right.wrench[0], -left.wrench[0]), (right.wrench[1], left.wrench[1]),
                 (right.wrench[2], -left.wrench[2]), (right.radius_rear, left.radius_rear)):  # fmt: skip
        assert a == pytest.approx(b, rel=1e-9, abs=1e-12)
    # A shifted load makes the two sides differ: tighter towards the load.
    other_side = solver.solve(Pose(0.04, 0.0, 0.2), 5.5, lean=-0.1)
    assert right.radius_rear < other_side.radius_rear


def test_one_of_lean_and_steer(solver: UnmannedTurnSolver) -> None:
    with pytest.raises(ValueError, match="exactly one of lean and steer"):
        solver.solve(Pose(0.0, 0.0, 0.0), 5.0)
