"""Standard measurements: uncontrolled kick runs (slip, energy), unmanned-bicycle rides and
standstill balance, and speed benchmarks.  Every run is sampled by :meth:`bikesim.sim.Simulation.run`."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from bikesim.control.unmanned import StandstillShiftController, UnmannedRideController
from bikesim.mechanism import Joints, MechanismParameters, Pose, efforts_for_wrench, forward_kinematics
from bikesim.model import ModelOptions
from bikesim.model.unmanned import MECHANISM_ACTUATORS
from bikesim.parameters import BENCHMARK, CRESCENDO, WhippleParameters
from bikesim.reference.nonlinear import Torques
from bikesim.reference.simulate import ReferenceSimulator
from bikesim.reference.steady_turn import SteadyTurnSolver
from bikesim.sim.simulation import Simulation
from bikesim.sim.unmanned import PlatformPoseController, UnmannedSimulation, lock_steer
from bikesim.states import UprightState

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class RollingRun:
    """Result of :func:`kick_run`."""

    mode: str
    timestep: float
    duration: float
    max_slip_speed: float
    """Largest horizontal slip speed of either tyre at its contact [m/s]."""
    energy_drift: float
    """max_t |E(t) − E(0)| / E(0), E kinetic + gravitational (zero at the floor)."""
    final_lean: float
    final_speed: float


def kick_run(
    params: WhippleParameters = BENCHMARK,
    mode: str = "fast",
    options: ModelOptions | None = None,
    speed: float = 5.0,
    lean_rate: float = 0.5,
    duration: float = 10.0,
    sample_every: int = 1,
) -> RollingRun:
    """Upright at ``speed`` with a lean-rate kick, no actuation, for ``duration`` seconds.

    The Meijaard (2007) Fig. 4-style test: 5 m/s lies in the self-stable range,
    so the bicycle recovers; no energy source or sink exists in the Whipple model.
    """
    sim = Simulation(params, mode=mode, options=options)
    run = sim.run(
        UprightState(speed=speed, lean_rate=lean_rate),
        duration,
        sample=sample_every * sim.timestep,
        fall_lean=None,
        measure={"slip": lambda s: float(np.max(s.slip_speeds()))},
    )
    e0 = float(run.energy[0])
    slip = max(0.0, float(np.max(run.measured["slip"][1:])))
    drift = max(0.0, float(np.max(np.abs(run.energy[1:] - e0) / e0)))
    return RollingRun(mode, sim.timestep, sim.time, slip, drift, float(run.lean[-1]), float(run.speed[-1]))


def step_rate(
    params: WhippleParameters = BENCHMARK,
    mode: str = "fast",
    options: ModelOptions | None = None,
    steps: int = 20000,
    repeats: int = 5,
    mechanism: MechanismParameters | None = None,
) -> float:
    """Single-thread ``mj_step`` rate [steps/s]: the best of ``repeats`` timings of
    ``steps`` steps from the 5 m/s kicked state (a benchmark, not a test).  With a
    ``mechanism`` (the unmanned bicycle) its actuators hold the platform and load against
    gravity at the nominal pose (constant efforts)."""
    if mechanism is None:
        sim = Simulation(params, mode=mode, options=options)
    else:
        sim = UnmannedSimulation(params, mechanism, mode=mode, options=options)
        weight = (mechanism.m_platform + mechanism.m_load) * params.g
        hold = efforts_for_wrench(mechanism, Pose(0.0, 0.0, 0.0), np.array([0.0, weight, 0.0]))
        sim.data.ctrl[[sim.model.actuator(a).id for a in MECHANISM_ACTUATORS]] = hold
    best = float("inf")
    for _ in range(repeats):
        sim.set_upright(UprightState(speed=5.0, lean_rate=0.5))
        start = time.perf_counter()
        mujoco.mj_step(sim.model, sim.data, steps)
        best = min(best, time.perf_counter() - start)
    return steps / best


def reference_rhs_rate(
    params: WhippleParameters = BENCHMARK, evaluations: int = 2000, repeats: int = 5
) -> float:
    """Right-hand-side evaluations per second of the nonlinear reference [1/s] (best of ``repeats``)."""
    sim = ReferenceSimulator(params)
    x = sim.initial(UprightState(speed=5.0, lean=0.1, steer=0.05, lean_rate=0.5))
    f = sim.rhs(Torques())
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(evaluations):
            f(0.0, x)
        best = min(best, time.perf_counter() - start)
    return evaluations / best


def steady_turn_solve_times(params: WhippleParameters = BENCHMARK, speed: float = 5.0) -> list[float]:
    """Wall-clock seconds of steady-turn solves at leans 5–30° (three rounds)."""
    solver = SteadyTurnSolver(params)
    return [solver.solve(lean=math.radians(d), speed=speed).solve_time for d in (5, 10, 15, 20, 25, 30) * 3]


@dataclass(frozen=True)
class UnmannedRide:
    """Samples of an unmanned-bicycle run: time [s], lean φ [rad], heading ψ [rad], forward
    speed [m/s] and platform shift u [m]; ``fell_at`` [s] when |φ| passed the fall lean."""

    t: FloatArray
    lean: FloatArray
    heading: FloatArray
    speed: FloatArray
    shift: FloatArray
    fell_at: float | None


def _ride(
    sim: UnmannedSimulation,
    seconds: float,
    sample: float,
    act: Callable[[Simulation, float], None],
    period: float,
    fall_lean: float,
    start: int,
) -> UnmannedRide:
    """Run ``sim`` from its current state under ``act`` (every ``period`` s) and return the
    :class:`UnmannedRide` of its samples from index ``start`` on (simulation time, lean,
    heading, speed and the platform shift u of the forward kinematics)."""
    joints = sim.joints

    def shift(_: Simulation) -> float:
        return forward_kinematics(joints.mechanism, Joints(*joints.positions()))[0].u

    run = sim.run(
        None,
        seconds,
        sample=sample,
        control=act,
        period=period,
        fall_lean=fall_lean,
        measure={"time": lambda s: s.time, "shift": shift},
    )
    m = run.measured
    return UnmannedRide(
        m["time"][start:],
        run.lean[start:],
        run.yaw[start:],
        run.speed[start:],
        m["shift"][start:],
        run.stopped_at,
    )


def unmanned_ride(
    control: str,
    seconds: float,
    *,
    mode: str = "exact",
    params: WhippleParameters = CRESCENDO,
    mechanism: MechanismParameters | None = None,
    speed: float = 2.0,
    lean: float = 0.05,
    heading: float = 0.5,
    sample: float | None = None,
    fall_lean: float = math.radians(45.0),
) -> UnmannedRide:
    """Ride the unmanned bicycle from an upright ``speed`` with an initial ``lean``.

    ``control``: "steer+tilt" or "steer" (:class:`bikesim.control.unmanned.UnmannedRideController`
    towards ``heading``, with or without the tilt assist) or "none" (no pedal or steer
    torque; the mechanism only holds its platform centred).  Samples every ``sample``
    seconds (default: every step; the start is not a sample); the run stops at the first
    sample at or beyond ``fall_lean``.
    """
    if control not in ("steer+tilt", "steer", "none"):
        raise ValueError(f"control: must be 'steer+tilt', 'steer' or 'none', got {control!r}")
    mech = mechanism if mechanism is not None else MechanismParameters()
    sim = UnmannedSimulation(params, mech, mode=mode)
    sim.set_upright(UprightState(speed=speed, lean=lean))
    joints, hold = sim.joints, PlatformPoseController(mech, g=params.g)
    rider = (
        None
        if control == "none"
        else UnmannedRideController(sim, speed, heading, tilt=control == "steer+tilt")
    )

    def act(s: Simulation, _t: float) -> None:
        if rider is not None:
            rider(sim)
        else:
            joints.apply(hold.efforts(Pose(0.0, 0.0, 0.0), joints.positions(), joints.rates()))

    every = 1 if sample is None else max(1, round(sample / sim.timestep))
    return _ride(sim, seconds, every * sim.timestep, act, sim.timestep, fall_lean, start=1)


def standstill_ride(
    control: str,
    seconds: float,
    *,
    mode: str = "exact",
    params: WhippleParameters = CRESCENDO,
    mechanism: MechanismParameters | None = None,
    lean: float = 0.008,
    sample: float = 0.01,
    fall_lean: float = math.radians(45.0),
) -> UnmannedRide:
    """The unmanned bicycle at rest with the steer locked (:func:`bikesim.sim.unmanned.lock_steer`),
    released at ``lean`` [rad].

    ``control``: "shift" (:class:`bikesim.control.unmanned.StandstillShiftController`, the load
    shifted sideways by an LQR designed on the linearized standstill model) or "none" (the
    mechanism only holds its platform centred).  Samples every ``sample`` s (a multiple of the
    controller's 1 ms period), the start included; the run stops at the first sample at or
    beyond ``fall_lean``.
    """
    if control not in ("shift", "none"):
        raise ValueError(f"control: must be 'shift' or 'none', got {control!r}")
    mech = mechanism if mechanism is not None else MechanismParameters()
    sim = UnmannedSimulation(params, mech, mode=mode)
    lock_steer(sim)
    sim.set_upright(UprightState(speed=0.0, lean=lean))
    joints, hold = sim.joints, PlatformPoseController(mech, g=params.g)
    controller = StandstillShiftController(mech, params)

    def act(s: Simulation, _t: float) -> None:
        if control == "shift":
            efforts = controller.efforts(s.lean(), s.lean_rate(), joints.positions(), joints.rates())
        else:
            efforts = hold.efforts(Pose(0.0, 0.0, 0.0), joints.positions(), joints.rates())
        joints.apply(efforts)

    every = max(1, round(sample / controller.period))
    return _ride(sim, seconds, every * controller.period, act, controller.period, fall_lean, start=0)
