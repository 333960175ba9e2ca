"""Measurements on the simulated vehicles: a steady turn against the closed form
(:func:`measure_turn`) and a sampled path with its instant rotation centres
(:func:`simulate_path`), in the conventions of :mod:`bikesim.vehicles.kinematics`."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from bikesim.parameters import ParameterError
from bikesim.vehicles.kinematics import (
    contact_velocities,
    instant_centre,
    slip_velocities,
    wheel_speeds,
)
from bikesim.vehicles.model import VehicleOptions
from bikesim.vehicles.parameters import VehicleParameters
from bikesim.vehicles.sim import VehicleSimulation, zero_velocity_point

FloatArray = NDArray[np.float64]

__all__ = ["Trajectory", "TurnMeasurement", "measure_turn", "simulate_path"]


@dataclass(frozen=True)
class TurnMeasurement:
    """A coasting turn measured in MuJoCo beside the closed-form kinematics (chassis frame,
    paper axes; per-wheel arrays in :attr:`VehicleParameters.wheel_names` order)."""

    kind: str
    steering: str
    steer: float
    """Commanded steer [rad] (:meth:`VehicleParameters.steer_angles`)."""
    speed: float
    """Initial forward speed of the chassis origin [m/s]."""
    duration: float
    """Simulated time at the end of the measurement [s]."""
    window: float
    """Length of the averaging window that ends at ``duration`` [s]."""
    timestep: float
    wheel_names: tuple[str, ...]
    steer_commanded: FloatArray
    steer_measured: FloatArray
    """Steer joint angles [rad] (window mean, as every measured quantity below)."""
    chassis_velocity: tuple[float, float, float]
    """Measured (vx, vy, ψ̇) at the chassis origin."""
    centre_measured: tuple[float, float] | None
    """The chassis's zero-velocity point from the measured chassis velocity [m]."""
    centre_closed_form: tuple[float, float] | None
    """:func:`~bikesim.vehicles.kinematics.instant_centre` of the wheels at the measured steer
    angles (least squares when the axes do not meet) [m]."""
    closed_form_residual: float
    """RMS distance of the closed-form point from the wheel axes [m] (0: no slip needed)."""
    centre_error: float
    """|measured − closed form| / wheelbase (NaN when either is at infinity)."""
    slip_measured: FloatArray
    """(n, 2) (lateral, longitudinal) velocity of each wheel's material contact point [m/s]."""
    slip_closed_form: FloatArray
    """(n, 2) the same from :func:`~bikesim.vehicles.kinematics.slip_velocities` given the
    measured chassis velocity and wheel rolling speeds [m/s]."""
    rolling_speeds: FloatArray
    """(n,) wheel spin rate × radius [m/s]."""
    required_speeds: FloatArray
    """(n,) the differential requirement: :func:`~bikesim.vehicles.kinematics.wheel_speeds`
    about the closed-form centre at the measured yaw rate (straight: the chassis speed
    along each heading) [m/s]."""
    loads: FloatArray
    """(n,) normal force on each wheel [N]."""

    @property
    def slip_speeds(self) -> FloatArray:
        """(n,) horizontal slip speed of each wheel [m/s]."""
        return np.hypot(self.slip_measured[:, 0], self.slip_measured[:, 1])

    @property
    def speed_errors(self) -> FloatArray:
        """(n,) rolling speed minus the differential requirement [m/s]."""
        return self.rolling_speeds - self.required_speeds


def measure_turn(
    params: VehicleParameters,
    steer: float,
    steering: str = "ackermann",
    speed: float = 2.0,
    duration: float = 1.0,
    options: VehicleOptions | None = None,
    window: float = 0.1,
    progress: Callable[[float], None] | None = None,
) -> TurnMeasurement:
    """Coast for ``duration`` from a no-slip start at ``speed`` with the steer inputs of
    :meth:`VehicleParameters.steer_angles`, then measure the turn against the closed form.
    ``progress(t)``, if given, is called with the simulated time every 1000 steps.

    The measured quantities are means over the last ``window`` seconds (every step): a
    sliding wheel's soft contact chatters, so one step's values are noisy.
    """
    for name, given in (("duration", duration), ("window", window)):
        if not (math.isfinite(given) and given > 0.0):
            raise ParameterError(f"{name}: must be finite and > 0, got {given!r}")
    if not window <= duration:
        raise ParameterError(f"window: must be <= duration ({duration!r} s), got {window!r}")
    commanded = params.steer_angles(steer, steering)
    sim = VehicleSimulation(params, options=options)
    sim.set_state(speed, commanded)
    averaged = max(1, round(window / sim.timestep))
    coast = max(1, round(duration / sim.timestep) - averaged)
    for done in range(0, coast, 1000):  # the same steps as one sim.step(coast), in chunks
        sim.step(min(1000, coast - done))
        if progress is not None:
            progress((done + min(1000, coast - done)) * sim.timestep)
    sums: dict[str, FloatArray] = {}
    for _ in range(averaged):
        sim.step()
        for key, value in (
            ("velocity", np.array(sim.chassis_velocity())),
            ("slip", sim.wheel_slip_velocities()),
            ("rolling", sim.wheel_rolling_speeds()),
            ("loads", sim.wheel_loads()),
            ("steer", sim.steer_angles()),
        ):
            sums[key] = sums[key] + value if key in sums else value.copy()
    mean = {key: value / averaged for key, value in sums.items()}
    vx, vy, yaw_rate = (float(x) for x in mean["velocity"])
    wheels = params.wheels(mean["steer"])
    measured = zero_velocity_point(vx, vy, yaw_rate, params.wheelbase)
    closed = instant_centre(wheels)
    cf = None if closed.point is None else (float(closed.point[0]), float(closed.point[1]))
    error = math.nan if (cf is None or measured is None) else math.dist(measured, cf) / params.wheelbase
    rolling = mean["rolling"]
    if cf is None:
        contacts = contact_velocities(wheels, (vx, vy), 0.0)
        required = np.array([w.heading @ c for w, c in zip(wheels, contacts, strict=True)])
    else:
        required = wheel_speeds(wheels, cf, yaw_rate)
    return TurnMeasurement(
        kind=params.kind,
        steering=steering,
        steer=float(steer),
        speed=float(speed),
        duration=sim.time,
        window=averaged * sim.timestep,
        timestep=sim.timestep,
        wheel_names=params.wheel_names,
        steer_commanded=np.array(commanded),
        steer_measured=mean["steer"],
        chassis_velocity=(vx, vy, yaw_rate),
        centre_measured=measured,
        centre_closed_form=cf,
        closed_form_residual=closed.residual,
        centre_error=error,
        slip_measured=mean["slip"],
        slip_closed_form=slip_velocities(wheels, (vx, vy), yaw_rate, list(rolling)),
        rolling_speeds=rolling,
        required_speeds=required,
        loads=mean["loads"],
    )


@dataclass(frozen=True)
class Trajectory:
    """A sampled coasting run in the ground frame (paper axes, seen from above)."""

    t: FloatArray
    """(k,) sample times [s]."""
    pose: FloatArray
    """(k, 3) chassis origin (x, y) [m] and yaw ψ [rad] (unwrapped)."""
    centre: FloatArray
    """(k, 2) the measured instant centre in the ground frame [m] (NaN when straight)."""
    contacts: FloatArray
    """(k, n, 2) each wheel's contact point in the ground frame [m]."""
    headings: FloatArray
    """(k, n) each wheel's heading in the ground frame, ψ + steer [rad]."""
    speed: FloatArray
    """(k,) forward speed of the chassis origin [m/s]."""


def simulate_path(
    params: VehicleParameters,
    steer_angles: Sequence[float],
    speed: float,
    duration: float,
    sample: float = 0.05,
    options: VehicleOptions | None = None,
) -> Trajectory:
    """Coast from a no-slip start and sample the motion every ``sample`` seconds."""
    sim = VehicleSimulation(params, options=options)
    sim.set_state(speed, steer_angles)
    every = max(1, round(sample / sim.timestep))
    count = max(1, round(duration / (every * sim.timestep)))
    t, pose, centre, contacts, headings, forward = [], [], [], [], [], []
    for k in range(count + 1):
        if k:
            sim.step(every)
        x, y, psi = sim.chassis_pose()
        c, s = math.cos(psi), math.sin(psi)
        irc = sim.instant_centre()
        t.append(sim.time)
        pose.append((x, y, psi))
        centre.append(
            (math.nan, math.nan)
            if irc is None
            else (x + c * irc[0] - s * irc[1], y + s * irc[0] + c * irc[1])
        )
        wheels = sim.wheels()
        contacts.append([(x + c * w.x - s * w.y, y + s * w.x + c * w.y) for w in wheels])
        headings.append([psi + w.steer for w in wheels])
        forward.append(sim.chassis_velocity()[0])
    poses = np.array(pose)
    poses[:, 2] = np.unwrap(poses[:, 2])
    return Trajectory(
        np.array(t), poses, np.array(centre), np.array(contacts), np.array(headings), np.array(forward)
    )
