"""Families of steady turns by continuation (issue #24 item 1), checked against what the
linearized benchmark says of their small-lean ends (``shared/reference/benchmark_numbers.md``
§6.2: the hands-free family leaves straight running at the capsize speed
6.02426201538836 m/s with δ/φ = 0.288314754613974; at 3 m/s a held turn has δ/φ =
1.19618855379767 and T_δ/φ = −6.35205872566776 N m/rad) and against the one-turn solver."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bikesim.cli import main
from bikesim.parameters import BENCHMARK
from bikesim.reference.steady_turn import SteadyTurnSolver
from bikesim.reference.turn_family import (
    TurnContinuation,
    capsize_speed,
    crossing_hands_free_family,
    hands_free_family,
    reversed_hands_free_family,
)

CAPSIZE_SPEED, INCIPIENT_STEER_PER_LEAN = 6.02426201538836, 0.288314754613974


@pytest.fixture(scope="module")
def solver() -> SteadyTurnSolver:
    return SteadyTurnSolver(BENCHMARK)


def test_the_hands_free_family_leaves_straight_running_at_the_capsize_speed(solver) -> None:
    lean = 1e-3  # rad: the corrections to the linear limit are O(lean²) ≈ 1e-6
    family = hands_free_family(solver, lean, increasing_lean=True, steps=3)
    first = family.turns[0]
    assert first.speed == pytest.approx(CAPSIZE_SPEED, rel=1e-5)
    assert first.steer / first.lean == pytest.approx(INCIPIENT_STEER_PER_LEAN, rel=1e-5)
    assert len(family.turns) == 4 and all(t.steer_torque == 0.0 for t in family.turns)


def test_every_turn_of_a_family_is_a_root_and_equals_the_one_turn_solver(solver) -> None:
    family = hands_free_family(solver, math.radians(5.0), steps=12)
    assert np.all(np.diff(family.values("lean"))[:5] > 0)  # set out with the lean growing (it peaks at 24°)
    for turn in family.turns[::4]:
        assert turn.residual < 1e-9
        again = solver.solve(lean=turn.lean, steer_torque=0.0, speed_guess=turn.speed, steer_guess=turn.steer)
        assert again.speed == pytest.approx(turn.speed, rel=1e-9)
        assert again.steer == pytest.approx(turn.steer, rel=1e-9)


def test_a_fold_in_speed_where_the_family_passes_straight_running(solver) -> None:
    """From a lean of 1° with the lean shrinking, the family runs through upright straight running
    at the capsize speed (its largest speed: a fold) onto its mirror image."""
    family = hands_free_family(solver, math.radians(1.0), increasing_lean=False, steps=6)
    leans, speeds = family.values("lean"), family.values("speed")
    assert leans[0] > 0 > leans[-1]
    assert len(family.folds) == 1
    i = family.folds[0]
    assert max(speeds[i], speeds[i + 1]) == pytest.approx(speeds.max())
    assert speeds.max() == pytest.approx(CAPSIZE_SPEED, abs=2e-3)


def test_held_turns_at_one_lean_over_speed_meet_the_linear_model(solver) -> None:
    lean = 1e-3
    start = solver.solve(lean=lean, speed=2.9)
    family = TurnContinuation(solver, "lean", lean, "speed").follow(
        start, increasing=True, steps=10, step=0.005
    )
    speeds = family.values("speed")
    assert speeds[0] < 3.0 < speeds[-1]
    at3 = solver.solve(lean=lean, speed=3.0)
    assert at3.steer / lean == pytest.approx(1.19618855379767, rel=1e-4)
    assert at3.steer_torque / lean == pytest.approx(-6.35205872566776, rel=1e-4)
    steer = np.interp(3.0, speeds, family.values("steer"))
    assert steer == pytest.approx(at3.steer, rel=1e-3)  # the family passes through it


def test_bad_family_arguments_are_named(solver) -> None:
    with pytest.raises(ValueError, match="fixed and parameter must be two different"):
        TurnContinuation(solver, "lean", 0.1, "lean")
    first = solver.solve(lean=0.1, speed=5.0)
    with pytest.raises(ValueError, match="the start's steer_torque is not 0.0"):
        TurnContinuation(solver, "steer_torque", 0.0, "speed").follow(first)


def test_the_cli_follows_a_family(capsys, tmp_path) -> None:
    import json

    argv = ["family", "--params", "benchmark", "--hands-free", "--start-lean", "2", "--steps", "4", "--json"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["fixed"] == {"steer_torque": 0.0} and out["parameter"] == "speed" and len(out["turns"]) == 5
    assert (
        main(["family", "--params", "benchmark", "--hands-free", "--start-lean", "2", "--start-speed", "5"])
        == 2
    )
    assert "give exactly one of --start-lean" in capsys.readouterr().err
    assert main(["family", "--params", "benchmark", "--lean", "5", "--start-lean", "5"]) == 2
    assert "the family holds the lean" in capsys.readouterr().err
    reversed_ = ["family", "--params", "benchmark", "--hands-free", "--reversed-handlebar"]
    assert main([*reversed_, "--start-lean", "1", "--steps", "3", "--json"]) == 0
    turns = json.loads(capsys.readouterr().out)["turns"]
    assert len(turns) == 4 and all(t["steer_deg"] > 180.0 for t in turns)
    assert main([*reversed_, "--start-speed", "5"]) == 2
    assert "--reversed-handlebar: goes with --hands-free and --start-lean" in capsys.readouterr().err


def test_the_capsize_bifurcation_is_where_the_static_jacobian_is_singular(solver) -> None:
    """The search for the branch point of straight running gives, with the handlebar forward,
    the linear model's capsize speed and incipient direction to their printed digits."""
    speed, ratio = capsize_speed(solver, "forward")
    assert speed == pytest.approx(CAPSIZE_SPEED, abs=1e-9)
    assert ratio == pytest.approx(INCIPIENT_STEER_PER_LEAN, rel=1e-9)


def test_the_handlebar_reversed_family_ends_lying_flat_spinning_fast(solver) -> None:
    """Basu-Mandal et al. (2007): a handlebar-reversed family leaves its capsize bifurcation and
    ends with the front wheel steered straight, the bicycle lying flat and ever faster."""
    speed, _ = capsize_speed(solver, "reversed")
    family = reversed_hands_free_family(solver, start_lean=math.radians(1.0), steps=300)
    first, last = family.turns[0], family.turns[-1]
    assert first.speed == pytest.approx(speed, rel=1e-4) and speed > CAPSIZE_SPEED
    assert all(abs(math.remainder(t.steer, math.tau)) > math.pi / 2 for t in family.turns)
    assert all(t.residual < 1e-9 for t in family.turns[::10])
    assert "lean left its bounds" in family.ended and math.degrees(last.lean) > 88.9
    assert abs(math.degrees(last.steer) - 180.0) < 0.5 and last.speed > 40.0
    assert len(family.folds) == 2 and family.stable_ranges()  # a stable stretch near 5 m/s
    with pytest.raises(ValueError, match="handlebar must be one of forward, reversed"):
        TurnContinuation(solver, "steer_torque", 0.0, "speed", handlebar="sideways")


def test_the_third_family_crosses_through_a_pivot_about_a_still_rear_wheel(solver) -> None:
    """Basu-Mandal et al. (2007): from flat spinning with the handlebar forward to a
    handlebar-reversed limit, through pivoting with the rear wheel not rotating; its last
    stretch needs a ground that pulls the rear wheel down."""
    family = crossing_hands_free_family(solver, math.radians(50.0), steps=300)
    speeds = family.values("speed")
    i = int(np.flatnonzero(np.diff(np.sign(speeds)) != 0)[0])  # the rear wheel stands still
    pivot = family.turns[i]
    assert 85.0 < math.degrees(pivot.steer) < 95.0 and abs(pivot.yaw_rate) > 1.0
    assert max(math.degrees(t.steer) for t in family.turns) > 120.0  # the handlebar reversed
    assert "normal force" in family.ended
    beyond = crossing_hands_free_family(solver, math.radians(50.0), steps=300, bilateral=True)
    last = beyond.turns[-1]
    assert abs(math.degrees(last.lean)) < 10.0 and 90.0 < math.degrees(last.steer) < 100.0
    assert abs(last.yaw_rate) > 100.0
