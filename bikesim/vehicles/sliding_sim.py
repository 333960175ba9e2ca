"""The §V single-track model of :mod:`bikesim.vehicles.sliding` simulated through its switches
between rolling and sliding.

:func:`simulate` integrates the equations of motion (:func:`~bikesim.vehicles.sliding.dynamics`)
with ``solve_ivp``, the case of §V.A.6.b chosen at every switch (:func:`select_mode`): a rolling
wheel starts to slide when its constraint force reaches its friction limit, a sliding wheel
sticks again when its slip velocity vanishes and the force it then needs is within the limit.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from bikesim.vehicles.sliding import (
    AXLES,
    CASES,
    ROLLING,
    Schedule,
    SingleTrackParameters,
    dynamics,
    slip_jacobians,
)

FloatArray = NDArray[np.float64]


@dataclass
class SlidingRun:
    """Time series of :func:`simulate` (samples at the requested spacing plus every switch)."""

    t: FloatArray
    state: FloatArray
    """(n, 6) in the order of :data:`STATE`."""
    forces: FloatArray
    """(n, 2) lateral forces (F_f, F_r) [N]."""
    slips: FloatArray
    """(n, 2) lateral slip velocities (s_f, s_r) [m/s]."""
    modes: NDArray[np.int64]
    """(n, 2) the mode of each axle (0 rolling, ±1 sliding)."""
    friction_work: FloatArray
    """(n,) ∫ Σ F_k s_k dt [J], ≤ 0: the energy the sliding friction has taken."""
    drive_work: FloatArray
    """(n,) ∫ D u dt [J]: the work of the rear longitudinal force."""
    switches: list[tuple[float, tuple[int, int]]] = field(default_factory=list)
    """(time, new mode) at every change of case."""

    def onset_time(self, axle: str) -> float | None:
        """First time [s] the axle (``"front"``/``"rear"``) slides, ``None`` if it never does."""
        k = AXLES.index(axle)
        sliding = np.nonzero(self.modes[:, k] != ROLLING)[0]
        return float(self.t[sliding[0]]) if sliding.size else None

    def case(self, i: int) -> str:
        """The §V.A.6.b case of sample ``i``."""
        front, rear = self.modes[i]
        return CASES[(bool(front), bool(rear))]


def _schedule(value: Schedule, name: str) -> Callable[[float], float]:
    if callable(value):
        return value
    number = float(value)
    if not math.isfinite(number):
        raise ValueError(f"{name}: must be finite (got {value!r})")
    return lambda t: number


def select_mode(
    p: SingleTrackParameters,
    velocity: FloatArray,
    steer: float,
    steer_rate: float,
    drive: float,
    slip_tol: float,
) -> tuple[int, int]:
    """The consistent case at a state (Coulomb's law at each axle).

    An axle whose slip exceeds ``slip_tol`` slides that way.  For the others, rolling is
    preferred when its force is within the limit; otherwise the axle slides in the
    direction its slip then starts to grow (friction opposing it).
    """
    slips = slip_jacobians(p, steer) @ velocity
    options: list[list[int]] = []
    for k in range(2):
        options.append([int(np.sign(slips[k]))] if abs(slips[k]) > slip_tol else [ROLLING, 1, -1])
    candidates = [(f, r) for f in options[0] for r in options[1]]
    candidates.sort(key=lambda m: (m[0] != ROLLING) + (m[1] != ROLLING))
    for mode in candidates:
        d = dynamics(p, velocity, steer, steer_rate, drive, mode)
        ok = True
        for k in range(2):
            if mode[k] == ROLLING:
                ok &= abs(d.forces[k]) <= d.limits[k] * (1.0 + 1e-12)
            elif abs(slips[k]) <= slip_tol:
                ok &= d.slip_rates[k] * mode[k] >= 0.0
        if ok:
            return mode
    raise RuntimeError(f"no consistent Coulomb case at velocity {velocity} (steer {steer}, drive {drive})")


def simulate(
    p: SingleTrackParameters,
    velocity0: FloatArray,
    t_end: float,
    steer: Schedule,
    drive: Schedule = 0.0,
    steer_rate: Callable[[float], float] | None = None,
    dt: float = 0.01,
    pose0: tuple[float, float, float] = (0.0, 0.0, 0.0),
    rtol: float = 1e-10,
    atol: float = 1e-10,
    max_switches: int = 1000,
) -> SlidingRun:
    """Integrate the §V model from (u, v, r) = ``velocity0`` at ``pose0`` = (X, Y, ψ).

    ``steer`` δ(t) [rad] and ``drive`` D(t) [N] are constants or functions of time; for a
    steer function, ``steer_rate`` δ̇(t) (default: central differences).  The case changes
    are events of ``solve_ivp`` (rolling → sliding when a force reaches its limit, sliding
    → rolling when the slip returns to zero and Coulomb's law allows sticking); at a
    switch to rolling the velocity is projected onto the constraint (a vanishing change:
    the slip is zero there).  Sampled every ``dt`` seconds.
    """
    for name, value in (("t_end", t_end), ("dt", dt)):
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(f"{name}: must be finite and > 0 (got {value!r})")
    vel0 = np.asarray(velocity0, dtype=float)
    if vel0.shape != (3,) or not np.all(np.isfinite(vel0)):
        raise ValueError(f"velocity0: must be finite (u, v, r) (got {velocity0!r})")
    delta = _schedule(steer, "steer")
    force = _schedule(drive, "drive")
    delta_rate = steer_rate if steer_rate is not None else _rate(steer)
    slip_tol = 1e-9 * max(1.0, float(np.max(np.abs(vel0))))

    y = np.concatenate([np.asarray(pose0, dtype=float), vel0, [0.0, 0.0]])
    t0 = 0.0
    mode = select_mode(p, vel0, delta(0.0), delta_rate(0.0), force(0.0), slip_tol)
    y[3:6] = _project(p, y[3:6], delta(0.0), mode)
    grid = np.arange(0.0, t_end, dt)
    ts: list[FloatArray] = []
    ys: list[FloatArray] = []
    ms: list[NDArray[np.int64]] = []
    switches = [(0.0, mode)]

    while True:
        current = mode

        def rhs(t: float, s: FloatArray, current: tuple[int, int] = current) -> FloatArray:
            psi, u, v = s[2], s[3], s[4]
            d = dynamics(p, s[3:6], delta(t), delta_rate(t), force(t), current)
            return np.array(
                [
                    u * math.cos(psi) - v * math.sin(psi),
                    u * math.sin(psi) + v * math.cos(psi),
                    s[5],
                    *d.accelerations,
                    float(d.forces @ d.slips),
                    force(t) * u,
                ]
            )

        events = [_event(p, delta, delta_rate, force, current, k) for k in range(2)]
        t_eval = np.concatenate([[t0], grid[(grid > t0) & (grid < t_end)], [t_end]])
        sol = solve_ivp(
            rhs, (t0, t_end), y, method="DOP853", t_eval=t_eval, events=events, rtol=rtol, atol=atol
        )
        if sol.status == -1:
            raise RuntimeError(f"sliding simulation failed after t = {t0} s: {sol.message}")
        ts.append(sol.t)
        ys.append(sol.y.T)
        ms.append(np.tile(np.array(current, dtype=np.int64), (sol.t.size, 1)))
        if sol.status == 0:
            break
        k_hit = next(k for k in range(2) if sol.t_events[k].size)
        t0 = float(sol.t_events[k_hit][0])
        y = np.array(sol.y_events[k_hit][0], dtype=float)
        ts.append(np.array([t0]))
        ys.append(y[None, :].copy())
        ms.append(np.array([current], dtype=np.int64))
        mode = _switch(p, y[3:6], delta(t0), delta_rate(t0), force(t0), current, k_hit, slip_tol)
        slips = slip_jacobians(p, delta(t0)) @ y[3:6]
        other = 1 - k_hit
        if current[other] != ROLLING and mode[other] != ROLLING and abs(slips[other]) <= slip_tol:
            # The other axle's slip reached zero at the same instant (its event may fall a
            # rounding error later and not be reported): Coulomb's law at both axles at once.
            mode = select_mode(p, y[3:6], delta(t0), delta_rate(t0), force(t0), slip_tol)
        y[3:6] = _project(p, y[3:6], delta(t0), mode)
        switches.append((t0, mode))
        if len(switches) > max_switches:
            raise RuntimeError(f"more than {max_switches} case switches by t = {t0} s (stick-slip chatter)")

    t = np.concatenate(ts)
    states = np.concatenate(ys)
    modes = np.concatenate(ms)
    forces = np.empty((t.size, 2))
    slips = np.empty((t.size, 2))
    for i in range(t.size):
        mode_i = (int(modes[i, 0]), int(modes[i, 1]))
        d = dynamics(p, states[i, 3:6], delta(t[i]), delta_rate(t[i]), force(t[i]), mode_i)
        forces[i], slips[i] = d.forces, d.slips
    return SlidingRun(
        t=t,
        state=states[:, :6],
        forces=forces,
        slips=slips,
        modes=modes,
        friction_work=states[:, 6],
        drive_work=states[:, 7],
        switches=switches,
    )


def _rate(steer: Schedule) -> Callable[[float], float]:
    """δ̇(t): zero for a constant steer, central differences for a function of time."""
    if not callable(steer):
        return lambda t: 0.0
    fn = steer

    def rate(t: float) -> float:
        return (fn(t + 1e-6) - fn(t - 1e-6)) / 2e-6

    return rate


def _event(
    p: SingleTrackParameters,
    delta: Callable[[float], float],
    delta_rate: Callable[[float], float],
    force: Callable[[float], float],
    mode: tuple[int, int],
    k: int,
) -> Callable[[float, FloatArray], float]:
    """Event of axle k: a rolling axle's force reaching its limit, a sliding axle's slip reaching 0."""
    if mode[k] == ROLLING:

        def reach_limit(t: float, s: FloatArray) -> float:
            d = dynamics(p, s[3:6], delta(t), delta_rate(t), force(t), mode)
            return float(d.limits[k] - abs(d.forces[k]))

        fn = reach_limit
    else:
        sign = mode[k]

        def stop_sliding(t: float, s: FloatArray) -> float:
            return float(sign * (slip_jacobians(p, delta(t))[k] @ s[3:6]))

        fn = stop_sliding
    fn.terminal = True  # type: ignore[attr-defined]
    fn.direction = -1.0  # type: ignore[attr-defined]
    return fn


def _switch(
    p: SingleTrackParameters,
    velocity: FloatArray,
    steer: float,
    steer_rate: float,
    drive: float,
    current: tuple[int, int],
    k: int,
    slip_tol: float,
) -> tuple[int, int]:
    """The case after axle k's event, by Coulomb's law at that axle.

    A rolling axle whose force reached its limit slides against the force it needed
    (friction opposes the slip: σ = −sign F).  A sliding axle whose slip reached zero sticks
    if the force that rolling needs is within the limit, else slides the other way.
    """

    def with_axle(m: int) -> tuple[int, int]:
        return (m, current[1]) if k == 0 else (current[0], m)

    if current[k] == ROLLING:
        d = dynamics(p, velocity, steer, steer_rate, drive, current)
        return with_axle(-int(np.sign(d.forces[k])) or 1)
    d = dynamics(p, velocity, steer, steer_rate, drive, with_axle(ROLLING))
    if abs(d.forces[k]) <= d.limits[k]:
        return with_axle(ROLLING)
    reverse = with_axle(-current[k])
    if dynamics(p, velocity, steer, steer_rate, drive, reverse).slip_rates[k] * -current[k] > 0.0:
        return reverse
    return select_mode(p, velocity, steer, steer_rate, drive, slip_tol)


def _project(
    p: SingleTrackParameters, velocity: FloatArray, steer: float, mode: tuple[int, int]
) -> FloatArray:
    """Mass-weighted projection of (u, v, r) onto the rolling axles' constraints."""
    rolling = [k for k in range(2) if mode[k] == ROLLING]
    if not rolling:
        return velocity
    M = np.array([p.mass, p.mass, p.yaw_inertia])
    J = slip_jacobians(p, steer)[rolling]
    lam = np.linalg.solve((J / M) @ J.T, J @ velocity)
    return np.asarray(velocity - (J.T @ lam) / M)
