"""The upright start (``bikesim.sim.upright``): the native and the Python placement agree, and both
put the bicycle on the constraint manifold."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from bikesim.parameters import ParameterError
from bikesim.sim import Simulation
from bikesim.sim.unmanned import UnmannedSimulation
from bikesim.states import UprightState


def _random_states(count: int, seed: int) -> list[UprightState]:
    rng = np.random.default_rng(seed)
    return [
        UprightState(
            speed=rng.uniform(0.0, 8.0),
            lean=rng.uniform(-1.2, 1.2),
            steer=rng.uniform(-1.2, 1.2),
            lean_rate=rng.uniform(-2.0, 2.0),
            steer_rate=rng.uniform(-2.0, 2.0),
            yaw=rng.uniform(-3.0, 3.0),
        )
        for _ in range(count)
    ]


def _placed(sim: Simulation, state: UprightState, native: bool) -> np.ndarray:
    sim._upright.place(state, native=native)
    return np.concatenate([sim.data.qpos, sim.data.qvel])


@pytest.mark.parametrize(
    "make", [lambda: Simulation(mode="exact"), lambda: Simulation(mode="fast"), UnmannedSimulation]
)
def test_native_placement_equals_the_python(make: object) -> None:
    sim = make()  # type: ignore[operator]
    assert sim._upright._native is not None
    for state in _random_states(100, seed=1):
        np.testing.assert_allclose(_placed(sim, state, True), _placed(sim, state, False), rtol=0, atol=1e-12)


@pytest.mark.parametrize("native", [True, False])
def test_placement_is_on_the_rolling_constraints(native: bool) -> None:
    sim = Simulation(mode="exact")
    for state in _random_states(20, seed=2):
        sim._upright.place(state, native=native)
        mujoco.mj_forward(sim.model, sim.data)
        sim.constraints.evaluate(sim.data)
        np.testing.assert_allclose(sim.constraints.heights, 0.0, atol=1e-12)
        np.testing.assert_allclose(sim.constraints.velocity[:6], 0.0, atol=1e-10)
        assert sim.lean() == pytest.approx(state.lean, abs=1e-12)
        assert sim.steer() == pytest.approx(state.steer, abs=1e-12)
        assert sim.forward_speed() == pytest.approx(state.speed, abs=1e-12)


@pytest.mark.parametrize("native", [True, False])
def test_no_configuration_is_a_named_error(native: bool) -> None:
    sim = Simulation(mode="exact")
    with pytest.raises(ParameterError, match="^state: no configuration with both wheels on the ground"):
        sim._upright.place(UprightState(speed=1.0, lean=1.5, steer=1.5), native=native)
