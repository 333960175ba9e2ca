"""Sampled runs of a MuJoCo bicycle: :func:`sample_run`, which is :meth:`Simulation.run`.

A run samples lean, steer, yaw, speed and energy every ``sample`` seconds from the current
state until a duration or a fall, as
:meth:`bikesim.reference.simulate.ReferenceSimulator.run` does for the reference.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Protocol, TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bikesim.parameters import ParameterError
from bikesim.sim.physics import SimulationDiverged
from bikesim.states import UprightState


class Sampled(Protocol):
    """What :func:`sample_run` reads of a simulation (:class:`~bikesim.sim.Simulation` and
    :class:`~bikesim.sim.UnmannedSimulation` have it): its clock, stepping, the upright start
    and the physical accessors, in Meijaard's conventions."""

    @property
    def timestep(self) -> float: ...
    @property
    def time(self) -> float: ...
    def step(self, nstep: int = 1) -> None: ...
    def set_upright(self, state: UprightState) -> None: ...
    def lean(self) -> float: ...
    def steer(self) -> float: ...
    def yaw_roll_pitch(self) -> tuple[float, float, float]: ...
    def forward_speed(self) -> float: ...
    def energy(self) -> float: ...
    def unforced(self) -> bool: ...
    def frame_on_ground(self) -> bool: ...


#: The simulation type a run's controls and measures are called with.
S = TypeVar("S", bound=Sampled)
FloatArray = NDArray[np.float64]

#: An interval may miss a whole number of timesteps (or of control periods) by this
#: fraction of itself (round-off).
INTERVAL_TOL = 1e-9
#: The rise of the energy, as a fraction of the start's (at least 1 J), past which an unforced
#: run has diverged while only the tyres touch the floor: the exact mode conserves it to ~1e-13
#: of it, the fast mode's tyre contacts only dissipate (the largest rise seen over the three
#: preset sets, 0.5–10 m/s: 1e-7 of it).
ENERGY_RISE_TOL = 1e-4
#: The same once the bicycle has fallen — a frame, fork or rider geom on the floor, or the lean
#: past :data:`FALLEN_LEAN` (a run on with ``fall_lean=None``): impacts on the floor and on the
#: steer stops, soft in MuJoCo, gained up to 1.3e-3 of it at a 10 ms step.
ENERGY_RISE_TOL_GROUNDED = 1e-2
#: The lean [rad] past which a run counts as fallen for :data:`ENERGY_RISE_TOL_GROUNDED`.
FALLEN_LEAN = math.pi / 4


def steps_per(interval: float, unit: float, name: str, unit_name: str = "timestep") -> int:
    """How many ``unit`` [s] make up ``interval`` [s]: a whole number >= 1, else
    :class:`~bikesim.parameters.ParameterError` naming ``name``."""
    steps = round(interval / unit)
    if steps < 1 or abs(steps * unit - interval) > INTERVAL_TOL * interval:
        raise ParameterError(f"{name}: {interval!r} s is not a multiple of the {unit_name} {unit!r} s")
    return steps


#: A quantity sampled by :meth:`Simulation.run`: a function of the simulation (a number or an array).
Measure = Callable[[S], "float | ArrayLike"]
#: A controller called by :meth:`Simulation.run` at the start of every control period with
#: the simulation and the period's start time ``k × period`` [s]; it sets ``data.ctrl``.
Control = Callable[[S, float], None]


@dataclass(frozen=True)
class SimulationRun:
    """A MuJoCo run sampled at ``t`` (:meth:`Simulation.run`); angles in rad, Meijaard signs."""

    t: FloatArray
    """Sample times k × sample [s] from the start of the run (index 0: the start)."""
    lean: FloatArray
    steer: FloatArray
    yaw: FloatArray
    """Heading ψ, continuous (not wrapped to (−π, π], as the reference's)."""
    speed: FloatArray
    """v = r_R × rear wheel spin rate [m/s]."""
    energy: FloatArray
    """Kinetic + gravitational potential energy [J]."""
    measured: dict[str, FloatArray] = field(default_factory=dict)
    """The ``measure=`` quantities, one row per sample."""
    stopped: str | None = None
    """Why the run ended early (the fall limit was reached), or None."""
    stopped_at: float | None = None
    """Simulation time of the sample at which it stopped [s], or None."""


def sample_run(
    sim: S,
    initial: UprightState | None,
    duration: float,
    sample: float = 0.01,
    *,
    fall_lean: float | None = math.radians(45.0),
    control: Control[S] | None = None,
    period: float | None = None,
    measure: Mapping[str, Measure[S]] | None = None,
) -> SimulationRun:
    """Step for ``duration`` s from ``initial`` (:meth:`Simulation.set_upright`, which also zeroes the
    controls; ``None``: from the current state), sampling every ``sample`` s, until the
    end or a fall.

    Mirrors :meth:`bikesim.reference.simulate.ReferenceSimulator.run`: samples at
    t = 0, sample, …, n × sample with n = ⌊duration / sample⌋ (a duration a hair short of
    one more sample counts it), lean, steer, yaw, speed and energy at each, and the run
    stops at the first sample with |lean| ≥ ``fall_lean`` [rad] or a frame, fork or rider
    geom on the ground (``None``: never).
    ``sample`` must be a multiple of the timestep.  ``control(sim, t)`` is called at the
    start of every ``period`` s (default: every sample; a multiple of the timestep that
    divides ``sample``) and sets the controls, which are held over the period;
    ``measure`` adds named quantities to the samples (:attr:`SimulationRun.measured`).
    Raises :class:`~bikesim.sim.physics.SimulationDiverged` if the simulation diverges, or
    if with nothing ever acting on it (:meth:`Simulation.unforced` after every control call
    and at every sample; a ``control`` that only watches, as a progress bar, leaves it so) its energy
    rises by more than :data:`ENERGY_RISE_TOL` of the start's (:data:`ENERGY_RISE_TOL_GROUNDED`
    once it has fallen): energy from nowhere.
    """
    if initial is not None:
        sim.set_upright(initial)
    dt = sim.timestep
    steps_per(sample, dt, "sample")  # a whole number of steps (checked)
    control_period = sample if period is None else period
    per_period = steps_per(control_period, dt, "period")
    periods = steps_per(sample, control_period, "sample", "control period")
    n = math.floor(duration / sample + INTERVAL_TOL)
    grid = np.linspace(0.0, n * sample, n + 1)
    extra = dict(measure or {})
    rows: list[tuple[float, ...]] = []
    measured: dict[str, list[object]] = {name: [] for name in extra}
    stopped, stopped_at = None, None
    grounded = False
    forced = False  # once anything acted (a control, a push, a servo), the energy may rise
    k_control = 0
    for k in range(n + 1):
        if k > 0:
            for _ in range(periods):
                if control is not None:
                    control(sim, k_control * control_period)
                    forced = forced or not sim.unforced()
                k_control += 1
                sim.step(per_period)
        lean = sim.lean()
        rows.append((lean, sim.steer(), sim.yaw_roll_pitch()[0], sim.forward_speed(), sim.energy()))
        for name, quantity in extra.items():
            measured[name].append(quantity(sim))
        on_ground = sim.frame_on_ground()
        grounded = grounded or on_ground or abs(lean) >= FALLEN_LEAN
        energy, start = rows[-1][4], rows[0][4]
        tol = ENERGY_RISE_TOL_GROUNDED if grounded else ENERGY_RISE_TOL
        forced = forced or not sim.unforced()
        if not forced and energy > start + tol * max(1.0, abs(start)):
            raise SimulationDiverged(
                f"simulation diverged: the energy rose from {start:.6g} J to {energy:.6g} J by t = "
                f"{grid[k]:.6g} s with nothing acting on the bicycle"
            )
        if fall_lean is not None and abs(lean) >= fall_lean:
            stopped = f"lean reached {math.degrees(fall_lean):g} deg at t = {grid[k]:.6g} s"
        elif fall_lean is not None and on_ground:
            stopped = f"the frame, fork or rider touched the ground at t = {grid[k]:.6g} s"
        if stopped is not None:
            stopped_at = sim.time
            break
    lean_s, steer_s, yaw_s, speed_s, energy_s = (np.array(column) for column in zip(*rows, strict=True))
    return SimulationRun(
        t=grid[: len(rows)],
        lean=lean_s,
        steer=steer_s,
        yaw=np.unwrap(yaw_s),
        speed=speed_s,
        energy=energy_s,
        measured={name: np.array(values) for name, values in measured.items()},
        stopped=stopped,
        stopped_at=stopped_at,
    )
