"""MuJoCo holds the unmanned bicycle's reference steady turns (platform shifted and turned)."""

from __future__ import annotations

import pytest

from bikesim.mechanism import MechanismParameters
from bikesim.parameters import CRESCENDO
from bikesim.reference.unmanned_turn import UnmannedTurnSolver
from bikesim.validation.unmanned_turns import (
    REGRESSION_POSE,
    REGRESSION_SPEED,
    TURN_TOLERANCES,
    compare_unmanned_turn,
    unmanned_turn_rows,
)

MECH = MechanismParameters()


def test_exact_mode_holds_the_turn_with_the_platform_shifted_and_turned() -> None:
    turn = UnmannedTurnSolver(CRESCENDO, MECH).solve(REGRESSION_POSE, REGRESSION_SPEED, lean=0.1)
    got = compare_unmanned_turn(CRESCENDO, MECH, turn, "exact", settle=1.0, average=0.5)
    assert abs(got.lean - turn.lean) <= TURN_TOLERANCES["angle"]["exact"]
    assert abs(got.steer - turn.steer) <= TURN_TOLERANCES["angle"]["exact"]
    assert got.radius == pytest.approx(turn.radius_rear, rel=TURN_TOLERANCES["relative"]["exact"])


@pytest.mark.parametrize("mode", ["exact", "fast"])
def test_regression_rows_pass(mode: str) -> None:
    rows = unmanned_turn_rows(CRESCENDO, MECH, mode)
    assert len(rows) == 8 and all(row.passed for row in rows), [r.as_dict() for r in rows if not r.passed]
