"""Standard measurements: uncontrolled kick runs (slip, energy) and speed benchmarks."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from bikesim.mechanism import Joints, MechanismParameters, Pose, efforts_for_wrench, forward_kinematics
from bikesim.model import ModelOptions
from bikesim.model_unmanned import MECHANISM_ACTUATORS
from bikesim.parameters import BENCHMARK, CRESCENDO, WhippleParameters
from bikesim.reference.nonlinear import Torques
from bikesim.reference.simulate import ReferenceSimulator
from bikesim.reference.steady_turn import SteadyTurnSolver
from bikesim.sim import Simulation
from bikesim.states import UprightState
from bikesim.unmanned import (
    MechanismJoints,
    PlatformPoseController,
    StandstillShiftController,
    UnmannedRideController,
    lock_steer,
)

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
    sim.set_upright(UprightState(speed=speed, lean_rate=lean_rate))
    e0 = sim.energy()
    slip, drift = 0.0, 0.0
    for _ in range(round(duration / sim.timestep) // sample_every):
        sim.step(sample_every)
        slip = max(slip, float(np.max(sim.slip_speeds())))
        drift = max(drift, abs(sim.energy() - e0) / e0)
    return RollingRun(mode, sim.timestep, sim.time, slip, drift, sim.lean(), sim.forward_speed())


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
    sim = Simulation(params, mode=mode, options=options, mechanism=mechanism)
    if mechanism is not None:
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


def _ride_sample(sim: Simulation, joints: MechanismJoints) -> tuple[float, float, float, float, float]:
    """One :class:`UnmannedRide` sample: time, lean, heading, speed and platform shift."""
    pose, _ = forward_kinematics(joints.mechanism, Joints(*joints.positions()))
    return sim.time, sim.lean(), sim.yaw_roll_pitch()[0], sim.forward_speed(), pose.u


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

    ``control``: "steer+tilt" or "steer" (:class:`bikesim.unmanned.UnmannedRideController`
    towards ``heading``, with or without the tilt assist) or "none" (no pedal or steer
    torque; the mechanism only holds its platform centred).  Samples every ``sample``
    seconds (default: every step); the run stops at the first sample beyond ``fall_lean``.
    """
    if control not in ("steer+tilt", "steer", "none"):
        raise ValueError(f"control: must be 'steer+tilt', 'steer' or 'none', got {control!r}")
    mech = mechanism if mechanism is not None else MechanismParameters()
    sim = Simulation(params, mode=mode, mechanism=mech)
    sim.set_upright(UprightState(speed=speed, lean=lean))
    joints, hold = MechanismJoints(sim), PlatformPoseController(mech, g=params.g)
    controller = None
    if control != "none":
        controller = UnmannedRideController(sim, speed, heading, tilt=control == "steer+tilt")
    every = 1 if sample is None else max(1, round(sample / sim.timestep))
    rows: list[tuple[float, float, float, float, float]] = []
    fell_at = None
    for n in range(round(seconds / sim.timestep)):
        if controller is not None:
            controller(sim)
        else:
            joints.apply(hold.efforts(Pose(0.0, 0.0, 0.0), joints.positions(), joints.rates()))
        sim.step()
        if n % every == every - 1:
            rows.append(_ride_sample(sim, joints))
            if abs(rows[-1][1]) > fall_lean:
                fell_at = sim.time
                break
    t, leans, headings, speeds, shifts = (np.array(column) for column in zip(*rows, strict=True))
    return UnmannedRide(t, leans, headings, speeds, shifts, fell_at)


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
    """The unmanned bicycle at rest with the steer locked (:func:`bikesim.unmanned.lock_steer`),
    released at ``lean`` [rad].

    ``control``: "shift" (:class:`bikesim.unmanned.StandstillShiftController`, the load shifted
    sideways by an LQR designed on the linearized standstill model) or "none" (the mechanism
    only holds its platform centred).  Samples every ``sample`` s (a multiple of the
    controller's 1 ms period); the run stops at the first sample beyond ``fall_lean``.
    """
    if control not in ("shift", "none"):
        raise ValueError(f"control: must be 'shift' or 'none', got {control!r}")
    mech = mechanism if mechanism is not None else MechanismParameters()
    sim = Simulation(params, mode=mode, mechanism=mech)
    lock_steer(sim)
    sim.set_upright(UprightState(speed=0.0, lean=lean))
    joints, hold = MechanismJoints(sim), PlatformPoseController(mech, g=params.g)
    controller = StandstillShiftController(mech, params)
    per = round(controller.period / sim.timestep)
    every = max(1, round(sample / controller.period))
    rows = [_ride_sample(sim, joints)]
    fell_at = None
    for n in range(round(seconds / controller.period)):
        if control == "shift":
            efforts = controller.efforts(sim.lean(), sim.lean_rate(), joints.positions(), joints.rates())
        else:
            efforts = hold.efforts(Pose(0.0, 0.0, 0.0), joints.positions(), joints.rates())
        joints.apply(efforts)
        sim.step(per)
        if n % every == every - 1:
            rows.append(_ride_sample(sim, joints))
            if abs(rows[-1][1]) > fall_lean:
                fell_at = sim.time
                break
    t, leans, headings, speeds, shifts = (np.array(column) for column in zip(*rows, strict=True))
    return UnmannedRide(t, leans, headings, speeds, shifts, fell_at)
