"""The steady-turn solver returns only physical turns (issue #12 item 4): property tests over
random bicycles and targets, the upright straight-running equilibrium at lean 0, and the
normal forces it checks against statics."""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
import pytest

from bikesim.parameters import BENCHMARK, ParameterError, TriangleInequalityWarning, WhippleParameters
from bikesim.reference.nonlinear import Torques
from bikesim.reference.steady_turn import NoSteadyTurn, SteadyTurnSolver
from bikesim.reference.turn_domain import domain_violation, normal_forces

WEIGHT = (BENCHMARK.mR + BENCHMARK.mB + BENCHMARK.mH + BENCHMARK.mF) * BENCHMARK.g


def test_static_normal_forces_are_the_moment_balance() -> None:
    solver = SteadyTurnSolver(BENCHMARK)
    q, qd = solver.state(0.0, 0.0, 0.0)
    rear, front = normal_forces(solver.model, q, qd)
    p = BENCHMARK
    x_com = (p.mB * p.xB + p.mH * p.xH + p.mF * p.w) / (p.mR + p.mB + p.mH + p.mF)
    assert front == pytest.approx(WEIGHT * x_com / p.w, rel=1e-12)
    assert rear + front == pytest.approx(WEIGHT, rel=1e-12)


def test_normal_forces_carry_the_weight_in_a_steady_turn() -> None:
    solver = SteadyTurnSolver(BENCHMARK)
    turn = solver.solve(lean=0.4, speed=6.0)
    q, qd = solver.state(turn.lean, turn.steer, turn.speed)
    forces = normal_forces(solver.model, q, qd, Torques(steer=turn.steer_torque))
    assert sum(forces) == pytest.approx(WEIGHT, rel=1e-10)  # no vertical acceleration
    assert min(forces) > 0


def test_lean_zero_is_upright_straight_running() -> None:
    turn = SteadyTurnSolver(BENCHMARK).solve(lean=0.0, speed=5.0)
    assert (turn.steer, turn.steer_torque, turn.yaw_rate) == (0.0, 0.0, 0.0)
    assert turn.radius_rear == math.inf and turn.residual < 1e-12
    assert turn.stable  # 5 m/s is inside the benchmark's self-stable range
    assert not SteadyTurnSolver(BENCHMARK).solve(lean=0.0, speed=2.0).stable
    with pytest.raises(NoSteadyTurn, match="every speed"):
        SteadyTurnSolver(BENCHMARK).solve(lean=0.0, steer=0.0)


def test_a_steer_past_ninety_degrees_is_not_physical() -> None:
    solver = SteadyTurnSolver(BENCHMARK)
    q, qd = solver.state(0.1, math.radians(100.0), 1.0)
    assert "beyond ±90 deg" in (domain_violation(solver.model, q, qd, 0.0) or "")
    q, qd = solver.state(0.1, math.radians(236.7), 1.0)
    assert "beyond ±90 deg" in (domain_violation(solver.model, q, qd, 0.0) or "")


def _random_bicycle(rng: np.random.Generator) -> WhippleParameters:
    while True:
        scale = {k: v * float(rng.uniform(0.8, 1.25)) for k, v in BENCHMARK.to_dict().items() if k != "g"}
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", TriangleInequalityWarning)
                return dataclasses.replace(BENCHMARK, **scale)
        except ParameterError:
            continue


def test_every_returned_turn_is_physical_over_random_bicycles_and_targets() -> None:
    rng = np.random.default_rng(12)
    found = 0
    for _ in range(24):
        p = _random_bicycle(rng)
        solver = SteadyTurnSolver(p)
        lean = math.radians(float(rng.uniform(-50.0, 50.0)))
        target = {"speed": float(rng.uniform(0.5, 9.0))} if rng.random() < 0.7 else {
            "steer": math.radians(float(rng.uniform(-40.0, 40.0)))
        }  # fmt: skip
        try:
            turn = solver.solve(lean=lean, **target)
        except NoSteadyTurn as exc:
            assert exc.reason and exc.fixed["lean"] == lean
            continue
        found += 1
        assert abs(turn.steer) < math.pi / 2 and turn.residual <= 1e-9
        q, qd = solver.state(turn.lean, turn.steer, turn.speed)
        assert domain_violation(solver.model, q, qd, turn.steer_torque) is None
        assert min(normal_forces(solver.model, q, qd, Torques(steer=turn.steer_torque))) > 0
    assert found >= 8  # the property is exercised, not vacuous
