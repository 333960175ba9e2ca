"""``Simulation.run``: sampled like the reference's run, its stop rule, control periods, measures."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from bikesim.model import ModelOptions, build_scene_spec, names
from bikesim.parameters import BENCHMARK, ParameterError
from bikesim.reference.simulate import ReferenceSimulator
from bikesim.sim import Simulation, SimulationDiverged, SimulationRun, UprightState

FIG4 = UprightState(speed=4.6, lean_rate=0.5)
FALL = UprightState(speed=3.0, lean_rate=0.5)


@pytest.fixture(scope="module")
def exact() -> Simulation:
    return Simulation(BENCHMARK, mode="exact")


def test_exact_run_equals_the_reference_run(exact: Simulation) -> None:
    """Same initial state, same sample grid, same quantities: the Fig. 4 set-up, 2 s."""
    run = exact.run(FIG4, 2.0, 0.01)
    ref = ReferenceSimulator(BENCHMARK).run(FIG4, 2.0, sample=0.01)
    assert np.array_equal(run.t, ref.t)
    assert np.max(np.abs(run.lean - ref.lean)) < 1e-9
    assert np.max(np.abs(run.steer - ref.steer)) < 1e-9
    assert np.max(np.abs(run.yaw - ref.yaw)) < 1e-9
    assert np.max(np.abs(run.speed - ref.speed)) < 1e-9
    # Energy: the reference's zero of potential is the ground, as MuJoCo's floor.
    assert np.max(np.abs(run.energy - ref.energy)) < 1e-6 * abs(ref.energy[0])
    assert run.stopped is None and run.stopped_at is None and run.measured == {}


def test_a_fall_stops_both_runs_alike(exact: Simulation) -> None:
    run = exact.run(FALL, 5.0, 0.01)
    ref = ReferenceSimulator(BENCHMARK).run(FALL, 5.0, sample=0.01)
    assert run.stopped is not None and ref.stopped is not None
    assert run.stopped.startswith("lean reached 45 deg at t = ")
    assert abs(run.lean[-1]) >= math.radians(45.0) > np.max(np.abs(run.lean[:-1]))
    # The reference stops at the crossing itself, MuJoCo at the first sample past it.
    assert 0.0 <= run.t[-1] - ref.t[-1] < 0.01
    assert run.stopped_at == pytest.approx(run.t[-1], abs=1e-12)
    never = exact.run(FALL, 5.0, 0.01, fall_lean=None)
    assert never.stopped is None and len(never.t) == 501


def test_samples_and_a_duration_a_hair_short(exact: Simulation) -> None:
    run = exact.run(FIG4, 0.1 - 1e-12, 0.025)
    assert np.array_equal(run.t, np.linspace(0.0, 0.1, 5))
    assert exact.time == pytest.approx(0.1, abs=1e-12)


def test_control_periods_and_measures() -> None:
    sim = Simulation(BENCHMARK, mode="fast")
    calls: list[float] = []
    steer = sim.model.actuator(names.STEER_MOTOR).id

    def push(s: Simulation, t: float) -> None:
        calls.append(t)
        s.data.ctrl[steer] = 0.1

    run = sim.run(
        FIG4,
        0.05,
        0.01,
        control=push,
        period=0.002,
        measure={"time": lambda s: s.time, "q": lambda s: s.data.qpos},
    )
    assert calls == [k * 0.002 for k in range(25)]
    assert run.measured["time"] == pytest.approx(run.t, abs=1e-12)
    assert run.measured["q"].shape == (6, sim.model.nq)
    # A constant control through the callback is the same run as the control set beforehand.
    other = Simulation(BENCHMARK, mode="fast")
    other.set_upright(FIG4)
    other.data.ctrl[steer] = 0.1
    before = other.run(None, 0.05, 0.01)
    assert np.array_equal(run.lean, before.lean) and np.array_equal(run.steer, before.steer)


def test_runs_are_bit_identical(exact: Simulation) -> None:
    a, b = exact.run(FIG4, 0.5, 0.01), exact.run(FIG4, 0.5, 0.01)
    for field in ("t", "lean", "steer", "yaw", "speed", "energy"):
        assert np.array_equal(getattr(a, field), getattr(b, field))
    assert isinstance(a, SimulationRun)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"sample": 0.0001}, "^sample: 0.0001 s is not a multiple of the timestep 0.00025 s$"),
        ({"sample": 0.01, "period": 0.0003}, "^period: 0.0003 s is not a multiple of the timestep"),
        (
            {"sample": 0.01, "period": 0.003},
            "^sample: 0.01 s is not a multiple of the control period 0.003 s$",
        ),
    ],
)
def test_bad_intervals_name_the_field(exact: Simulation, kwargs: dict[str, float], message: str) -> None:
    with pytest.raises(ParameterError, match=message):
        exact.run(FIG4, 0.1, **kwargs)  # type: ignore[arg-type]


def test_a_centre_of_mass_a_nanometre_above_the_ground_still_equals_the_reference() -> None:
    """zB = −1 nm: the rider's ellipsoid (fixed at 0.4 m half-height, it used to reach into the
    floor and push the bicycle up: 1238 J to 3048 J in 0.25 s) is shrunk out of the floor's way."""
    low = dataclasses.replace(BENCHMARK, zB=-1e-9)
    run = Simulation(low, mode="exact").run(FIG4, 1.0, 0.01)
    ref = ReferenceSimulator(low).run(FIG4, 1.0, sample=0.01)
    assert run.stopped is None and len(run.t) == len(ref.t) == 101
    assert np.max(np.abs(run.lean - ref.lean)) < 1e-8
    assert np.max(np.abs(run.energy - run.energy[0])) < 1e-9 * run.energy[0]


def _with_rider(mode: str, size: list[float]) -> Simulation:
    """The benchmark bicycle with the rider's ellipsoid (it collides with the floor) resized."""
    spec = build_scene_spec(BENCHMARK, ModelOptions.for_timestep(0.00025))
    spec.geom("rider").size = size
    return Simulation(BENCHMARK, mode=mode, options=ModelOptions.for_timestep(0.00025), spec=spec)


def test_energy_from_nowhere_is_reported_as_a_divergence() -> None:
    """A frame geom sunk into the floor pushes the bicycle up with nothing acting on it."""
    sim = _with_rider("exact", [0.2, 0.2, 1.2])  # reaches 0.3 m below the ground
    assert sim.run(FIG4, 1.0, 0.01).stopped == "the frame, fork or rider touched the ground at t = 0 s"
    with pytest.raises(
        SimulationDiverged, match=r"energy rose from 1837.03 J to .* J by t = 0.01 s with nothing"
    ):
        sim.run(FIG4, 1.0, 0.01, fall_lean=None)
    with pytest.raises(SimulationDiverged, match="with nothing acting"):  # a control that only watches
        sim.run(FIG4, 1.0, 0.01, fall_lean=None, control=lambda s, t: None)
    steer = sim.model.actuator(names.STEER_MOTOR).id

    def torque(s: Simulation, t: float) -> None:
        s.data.ctrl[steer] = 1.0

    assert sim.run(FIG4, 1.0, 0.01, fall_lean=None, control=torque).stopped is None  # forced: not judged


def test_the_frame_on_the_ground_stops_a_run() -> None:
    sim = _with_rider("fast", [0.2, 1.0, 0.5])  # wide: meets the floor at ~37 deg
    run = sim.run(FALL, 5.0, 0.01)  # falls to the right: the rider's ellipsoid meets the floor first
    assert run.stopped is not None and run.stopped.startswith("the frame, fork or rider touched the ground")
    assert np.max(np.abs(run.lean)) < math.radians(45.0)
