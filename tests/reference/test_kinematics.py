"""The linear model's yaw rate and path curvature against the nonlinear reference: equal to
first order; ψ̇ is odd in the motion (the mirror image turns the other way), so the second-order
terms vanish and the error falls as the cube of the motion's size (the order is shown)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from bikesim.parameters import BENCHMARK
from bikesim.reference.kinematics import path_curvature, yaw_rate
from bikesim.reference.nonlinear import DELTA, PSI
from bikesim.reference.simulate import ReferenceSimulator
from bikesim.reference.steady_turn import SteadyTurnSolver
from bikesim.states import UprightState


def _yaw_rate_error(kick: float) -> tuple[float, float]:
    """(max |ψ̇_nonlinear − ψ̇_linear|, max |ψ̇_nonlinear|) over 2 s after a lean-rate kick."""
    run = ReferenceSimulator(BENCHMARK, rtol=1e-11, atol=1e-13).run(
        UprightState(speed=5.0, lean_rate=kick), duration=2.0, sample=0.01
    )
    states = zip(run.speed, run.q, run.qd, strict=True)
    linear = np.array([yaw_rate(BENCHMARK, v, q[DELTA], qd[DELTA]) for v, q, qd in states])
    return float(np.max(np.abs(run.qd[:, PSI] - linear))), float(np.max(np.abs(run.qd[:, PSI])))


def test_yaw_rate_error_is_third_order_in_the_kick() -> None:
    errors = [_yaw_rate_error(kick) for kick in (0.4, 0.2, 0.1)]
    for (big, size_big), (small, size_small) in itertools.pairwise(errors):
        assert size_big / size_small == pytest.approx(2.0, rel=0.05)  # the motion halves with the kick
        assert big / small == pytest.approx(8.0, rel=0.1)  # the error falls eightfold: third order
    assert errors[-1][0] < 1e-3 * errors[-1][1]


def test_steady_turn_curvature_converges_to_the_linear_one() -> None:
    solver = SteadyTurnSolver(BENCHMARK)
    errors = []
    for lean in (0.08, 0.04, 0.02):
        turn = solver.solve(lean=lean, speed=5.0)
        nonlinear = 1.0 / turn.radius_rear
        linear = path_curvature(BENCHMARK, turn.speed, turn.steer)
        errors.append(abs(nonlinear - linear) / nonlinear)
        linear_yaw = yaw_rate(BENCHMARK, turn.speed, turn.steer)
        assert turn.yaw_rate == pytest.approx(linear_yaw, rel=2 * errors[-1] + 1e-9)
    assert errors[0] / errors[1] == pytest.approx(4.0, rel=0.1)
    assert errors[1] / errors[2] == pytest.approx(4.0, rel=0.1)


def test_straight_running_and_standstill() -> None:
    assert yaw_rate(BENCHMARK, 5.0, 0.0) == 0.0
    assert path_curvature(BENCHMARK, 0.0, 0.1) == pytest.approx(0.1 * math.cos(BENCHMARK.lam) / BENCHMARK.w)
    # A steer rate alone turns the frame through the trail: c δ̇ cos λ / w.
    trail_term = BENCHMARK.c * math.cos(BENCHMARK.lam) / BENCHMARK.w
    assert yaw_rate(BENCHMARK, 0.0, 0.0, 1.0) == pytest.approx(trail_term)
