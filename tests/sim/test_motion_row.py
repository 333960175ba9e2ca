"""The motion row a step reads (``motion.c``) against its Python definition, bit for bit; the
native roll against the step-by-step advance; the roll's stops at a fall and a divergence."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from bikesim.mechanism import MechanismParameters, rotation_servo
from bikesim.parameters import BENCHMARK
from bikesim.sim import Simulation, SimulationDiverged, UnmannedSimulation, UprightState
from bikesim.sim.layout import MOTION

pytestmark = pytest.mark.skipif(
    shutil.which("cc") is None and shutil.which("gcc") is None, reason="no C compiler"
)
LEAN = MOTION.offsets["lean"]
#: At rest it falls over like an inverted pendulum, within a second or two.
AT_REST = UprightState(speed=0.0, lean=0.05)


def _simulations() -> dict[str, Simulation]:
    mechanism = MechanismParameters()
    servo = rotation_servo(mechanism, BENCHMARK.g)
    return {
        "bicycle": Simulation(mode="exact"),
        "unmanned servo": UnmannedSimulation(BENCHMARK, mechanism, "exact", servo=servo),
        "unmanned efforts": UnmannedSimulation(BENCHMARK, mechanism, "exact"),
    }


def _bits(row: list[float]) -> bytes:
    return np.array(row).tobytes()


@pytest.mark.parametrize("name", ["bicycle", "unmanned servo", "unmanned efforts"])
def test_the_native_row_is_the_python_row_bit_for_bit(name: str) -> None:
    sim = _simulations()[name]
    rng = np.random.default_rng(3)
    checked = 0
    for _ in range(40):
        state = UprightState(
            speed=rng.uniform(-3.0, 8.0), lean=rng.uniform(-0.6, 0.6), steer=rng.uniform(-1.0, 1.0),
            lean_rate=rng.uniform(-2.0, 2.0), steer_rate=rng.uniform(-3.0, 3.0), yaw=rng.uniform(-3.0, 3.0),
        )  # fmt: skip
        sim.set_upright(state)
        sim.data.ctrl[:] = rng.uniform(-1.0, 1.0, sim.model.nu)
        for _ in range(int(rng.integers(1, 60))):  # some way on: rolling, falling or lying down
            try:
                sim.step(4)
            except SimulationDiverged:
                break
        else:
            sim._stale = True
            native = sim.motion_row()
            sim._stale = True
            assert _bits(native) == _bits(sim.motion_row_python())
            checked += 1
    assert checked >= 30
    assert sim.native_rows == (name != "unmanned efforts")


def test_the_fast_mode_row_is_the_python_row() -> None:
    sim = Simulation(mode="fast")
    sim.set_upright(UprightState(speed=4.0, lean=0.1))
    sim.step(40)
    assert not sim.native_rows
    assert _bits(sim.motion_row()) == _bits(sim.motion_row_python())
    with pytest.raises(RuntimeError, match="native_rows"):
        sim.roll(np.zeros((3, sim.model.nu)), 4, (1.0, 4.0, np.inf))


@pytest.mark.parametrize("name", ["bicycle", "unmanned servo"])
def test_the_roll_is_the_advance_step_by_step(name: str) -> None:
    rolled, stepped = _simulations()[name], _simulations()[name]
    rng = np.random.default_rng(5)
    control = rng.uniform(-2.0, 2.0, (30, rolled.model.nu))
    start = UprightState(speed=4.5, lean=0.05, steer_rate=0.3)
    rolled.set_upright(start)
    stepped.set_upright(start)
    rows, status = rolled.roll(control, 4, (np.pi / 2, 4.5, np.inf))
    assert status == 0 and rows.shape == (30, MOTION.size)
    for k, ctrl in enumerate(control):
        stepped.data.ctrl[:] = ctrl
        assert _bits(stepped.advance(4)) == rows[k].tobytes()
    assert rolled.get_state().tobytes() == stepped.get_state().tobytes()


def test_the_roll_stops_after_the_step_that_falls() -> None:
    sim = Simulation(mode="exact")
    sim.set_upright(AT_REST)
    rows, status = sim.roll(np.zeros((200, sim.model.nu)), 80, (0.5, 0.0, np.inf))  # 20 ms steps
    assert status == 3 and 0 < len(rows) < 200
    assert abs(rows[-1, LEAN]) > 0.5 and np.all(np.abs(rows[:-1, LEAN]) <= 0.5)
    sim.set_upright(UprightState(speed=4.5))
    rows, status = sim.roll(np.zeros((20, sim.model.nu)), 4, (0.5, 1.0, 0.25))  # 4.5 m/s is 3.5 from 1
    assert status == 3 and len(rows) == 1


def test_the_roll_stops_at_a_divergence_before_its_row() -> None:
    sim = Simulation(mode="exact")
    sim.set_upright(UprightState(speed=4.5))
    rows, status = sim.roll(np.zeros((5, sim.model.nu)), 4, (1.5, 4.5, np.inf))
    assert status == 0 and len(rows) == 5
    sim.data.qvel[0] = np.nan
    rows, status = sim.roll(np.zeros((5, sim.model.nu)), 4, (1.5, 4.5, np.inf))
    assert status == 1 and len(rows) == 0
    with pytest.raises(SimulationDiverged):
        sim.advance(4)


def test_the_roll_refuses_a_control_of_the_wrong_shape() -> None:
    sim = Simulation(mode="exact")
    with pytest.raises(ValueError, match=r"control: expected shape \(steps, 2\)"):
        sim.roll(np.zeros((3, 5)), 4, (1.0, 4.0, np.inf))
