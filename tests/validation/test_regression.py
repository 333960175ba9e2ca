"""MuJoCo against the nonlinear reference: trajectories and steady turns (issue #3).

Both sides start from the same state on the knife-edge constraint manifold; the
tolerances are bikesim.validation.regression.TOLERANCES (the issue's floors)."""

from __future__ import annotations

import math

import pytest

from bikesim.parameters import BENCHMARK
from bikesim.reference.steady_turn import SteadyTurnSolver
from bikesim.validation.regression import (
    HELD_FAMILIES,
    TOLERANCES,
    TRAJECTORY_CASES,
    compare_trajectory,
    compare_turn,
    family_member_rows,
    regression_report,
)

FIG4 = TRAJECTORY_CASES[0]


def test_fig4_exact_mode_follows_the_reference() -> None:
    cmp = compare_trajectory(BENCHMARK, FIG4, "exact")
    assert cmp.t[-1] == pytest.approx(5.0)
    assert cmp.lean_error < 1e-6  # goal; measured 3e-12 rad
    assert cmp.steer_error < 1e-6


def test_fig4_fast_mode_follows_the_reference() -> None:
    cmp = compare_trajectory(BENCHMARK, FIG4, "fast")
    assert cmp.lean_error < TOLERANCES["trajectory_angle"]["fast"]  # floor; measured 4.8e-4 rad
    assert cmp.steer_error < TOLERANCES["trajectory_angle"]["fast"]


@pytest.mark.parametrize(("mode", "rtol"), [("exact", 1e-6), ("fast", 1e-3)])
def test_steady_turn_in_mujoco(mode: str, rtol: float) -> None:
    """A 10° turn at 5 m/s started on the reference's turn with its steer torque (the
    turn is stable: no feedback)."""
    solver = SteadyTurnSolver(BENCHMARK)
    turn = solver.solve(lean=math.radians(10.0), speed=5.0)
    got = compare_turn(BENCHMARK, turn, mode, settle=2.0, average=0.5, solver=solver)
    assert not got.stabilized
    assert got.radius_rear == pytest.approx(turn.radius_rear, rel=rtol)
    assert got.yaw_rate == pytest.approx(turn.yaw_rate, rel=rtol)


@pytest.mark.slow
@pytest.mark.parametrize("mode", ["exact", "fast"])
def test_full_regression_passes(mode: str) -> None:
    rows = regression_report(BENCHMARK, mode)
    failed = [r.quantity for r in rows if not r.passed]
    assert not failed, failed


def test_mujoco_holds_a_stable_member_of_a_turn_family() -> None:
    """#24: the turns held at 10° of lean over speed, followed by continuation; the middle one of
    their stable members (4.4 m/s for the benchmark), held by the exact mode with its steer
    torque and no feedback, stays on the reference's turn."""
    rows = family_member_rows(BENCHMARK, "exact")
    assert [r.quantity.split(": ")[-1] for r in rows] == ["lean [rad]", "yaw rate [rad/s]"]
    assert "stable member at 4.438 m/s" in rows[0].quantity
    assert all(r.passed for r in rows) and rows[0].error < 1e-10
    at5 = family_member_rows(BENCHMARK, "exact", family=HELD_FAMILIES[1])  # 5 m/s, over the lean
    assert "family speed 5 m/s: stable member at lean" in at5[0].quantity
    assert all(r.passed for r in at5) and at5[0].error < 1e-10
