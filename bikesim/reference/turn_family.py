"""Families of steady turns, followed by pseudo-arclength continuation, with their folds and
changes of stability.

A steady turn has four quantities — lean φ, steer δ, speed v, steer torque T_δ — tied by the
two equations φ̈ = δ̈ = 0 (:mod:`bikesim.reference.steady_turn`).  Fixing one of them leaves a
curve: the hands-free family (T_δ = 0, as Basu-Mandal, Chatterjee & Papadopoulos 2007 follow
it), the turns at one lean over speed, the turns at one speed over lean.  The curve is
followed in the other three quantities u by pseudo-arclength continuation (Keller): from a
turn u₀ with unit tangent t₀ (the null vector of the 2 × 3 Jacobian of (φ̈, δ̈), oriented as
the last one), the predictor u₀ + s t₀ is corrected by Newton's method on
(φ̈, δ̈, t₀ · (u − u₀) − s) = 0; the step s grows after easy corrections and halves after a
failed one.  Lengths are measured in scaled quantities (1 rad, 1 rad, :data:`SPEED_SCALE`,
:data:`TORQUE_SCALE`) so that none of them dominates the arclength.

Along the way:

* a **fold** of the family in its parameter (the quantity it is plotted against, e.g. the
  speed) is where that quantity's tangent component changes sign — the family turns back, and
  two turns exist on one side of it (located between the two turns that bracket it);
* a **stability change** is where the turn's stability (every root of its linearization but
  the neutral one in the left half-plane, :class:`~bikesim.reference.steady_turn.SteadyTurn`)
  differs between consecutive turns;
* the continuation ends where the next turn leaves the physical domain
  (:mod:`bikesim.reference.turn_domain`), a quantity leaves its bounds, or after ``steps``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import root

from bikesim.reference.steady_turn import QUANTITIES, SteadyTurn, SteadyTurnSolver
from bikesim.reference.turn_domain import HANDLEBARS, domain_violation

FloatArray = NDArray[np.float64]

#: Scale of the speed in the arclength [m/s per scaled unit] (a radian of lean is one unit).
SPEED_SCALE = 10.0
#: Scale of the steer torque in the arclength [N m per scaled unit].
TORQUE_SCALE = 10.0
_SCALE = {"lean": 1.0, "steer": 1.0, "speed": SPEED_SCALE, "steer_torque": TORQUE_SCALE}
#: Bounds of the quantities along a family: |angles| < 89°, 0 < v ≤ 100 m/s, |T_δ| ≤ 1000 N m.
BOUNDS = {
    "lean": (-math.radians(89.0), math.radians(89.0)),
    "steer": (-math.radians(89.0), math.radians(89.0)),
    "speed": (1e-3, 100.0),
    "steer_torque": (-1000.0, 1000.0),
}
#: The steer's bounds with the handlebar turned round: within 89° of π.
REVERSED_STEER = (math.radians(91.0), math.radians(269.0))
#: The bounds with the handlebar either way ("any"): the steer within 179° of straight, and
#: the rear wheel free to roll backwards (v < 0: past a pivot about a still rear wheel).
ANY_BOUNDS = {**BOUNDS, "steer": (-math.radians(179.0), math.radians(179.0)), "speed": (-30.0, 30.0)}


@dataclass(frozen=True)
class TurnFamily:
    """A followed family: its turns in order of arclength, and what happened along it."""

    fixed: tuple[str, float]
    """The quantity held along the family and its value (SI units)."""
    parameter: str
    """The quantity the folds are counted in."""
    turns: list[SteadyTurn]
    folds: list[int] = field(default_factory=list)
    """i: the family turns back in ``parameter`` between turns i and i + 1."""
    stability_changes: list[int] = field(default_factory=list)
    """i: turns i and i + 1 differ in stability."""
    ended: str = ""
    """Why the continuation stopped."""

    def values(self, name: str) -> FloatArray:
        """One quantity along the family (an attribute of :class:`SteadyTurn`)."""
        return np.array([getattr(t, name) for t in self.turns])

    def stable_ranges(self) -> list[tuple[float, float]]:
        """The ``parameter`` intervals of the family's stable stretches (their end turns)."""
        out, start = [], None
        for i, turn in enumerate(self.turns):
            if turn.stable and start is None:
                start = i
            if start is not None and (not turn.stable or i == len(self.turns) - 1):
                end = i if turn.stable else i - 1
                out.append(
                    (getattr(self.turns[start], self.parameter), getattr(self.turns[end], self.parameter))
                )
                start = None
        return out


class TurnContinuation:
    """Follows a family of steady turns of one bicycle (module docstring)."""

    def __init__(
        self,
        solver: SteadyTurnSolver,
        fixed: str,
        value: float,
        parameter: str,
        handlebar: str = "forward",
        bilateral: bool = False,
    ) -> None:
        if fixed not in QUANTITIES or parameter not in QUANTITIES or parameter == fixed:
            raise ValueError(
                f"turn family: fixed and parameter must be two different ones of {', '.join(QUANTITIES)}, "
                f"got {fixed!r} and {parameter!r}"
            )
        if handlebar not in HANDLEBARS:
            raise ValueError(
                f"turn family: handlebar must be one of {', '.join(HANDLEBARS)}, got {handlebar!r}"
            )
        self.solver, self.fixed, self.value, self.parameter = solver, fixed, float(value), parameter
        self.handlebar, self.bilateral = handlebar, bilateral
        self._bounds = {
            "forward": BOUNDS,
            "reversed": {**BOUNDS, "steer": REVERSED_STEER},
            "any": ANY_BOUNDS,
        }[handlebar]
        self.free = [k for k in QUANTITIES if k != fixed]
        self._w = np.array([1.0 / _SCALE[k] for k in self.free])

    # -- the curve in scaled quantities y = u / scale ------------------------------------------

    def _values(self, y: FloatArray) -> dict[str, float]:
        u = y / self._w
        return {self.fixed: self.value, **{k: float(x) for k, x in zip(self.free, u, strict=True)}}

    def _residual(self, y: FloatArray) -> FloatArray:
        v = self._values(y)
        return self.solver.accelerations(v["lean"], v["steer"], v["speed"], v["steer_torque"])[:2]

    def _tangent(self, y: FloatArray, previous: FloatArray | None) -> FloatArray:
        jac = np.empty((2, 3))
        for j in range(3):
            h = 1e-7 * max(1.0, abs(y[j]))
            dy = np.zeros(3)
            dy[j] = h
            jac[:, j] = (self._residual(y + dy) - self._residual(y - dy)) / (2 * h)
        t = np.linalg.svd(jac)[2][-1]
        if previous is not None and float(t @ previous) < 0.0:
            t = -t
        return np.asarray(t / np.linalg.norm(t))

    def _correct(self, y_pred: FloatArray, t: FloatArray) -> FloatArray | None:
        def equations(y: FloatArray) -> FloatArray:
            return np.append(self._residual(y), t @ (y - y_pred))

        try:
            sol = root(equations, y_pred, method="hybr", options={"xtol": 1e-13})
        except (ValueError, np.linalg.LinAlgError, FloatingPointError):
            return None
        if not np.all(np.isfinite(sol.x)) or float(np.max(np.abs(self._residual(sol.x)))) > 1e-10:
            return None
        return np.asarray(sol.x)

    def _why_not(self, y: FloatArray) -> str | None:
        """None for a physical turn within the bounds, else why not."""
        v = self._values(y)
        for k in self.free:
            low, high = self._bounds[k]
            if not low <= v[k] <= high:
                return f"{k} left its bounds [{low:g}, {high:g}] ({v[k]:.6g})"
        q, qd = self.solver.state(v["lean"], v["steer"], v["speed"])
        return domain_violation(self.solver.model, q, qd, v["steer_torque"], self.handlebar, self.bilateral)

    # -- following ----------------------------------------------------------------------

    def follow(
        self,
        start: SteadyTurn,
        increasing: bool = True,
        steps: int = 200,
        step: float = 0.01,
        max_step: float = 0.05,
        min_step: float = 1e-5,
        along: str | None = None,
    ) -> TurnFamily:
        """Follow the family from ``start`` (a solved turn with the fixed quantity's value) for
        at most ``steps`` turns, setting out with ``along`` (default: the parameter) increasing
        (or decreasing)."""
        if not math.isclose(getattr(start, self.fixed), self.value, rel_tol=1e-9, abs_tol=1e-12):
            raise ValueError(f"turn family: the start's {self.fixed} is not {self.value!r}")
        along = self.parameter if along is None else along
        if along not in self.free:
            raise ValueError(f"turn family: along must be one of {', '.join(self.free)}, got {along!r}")
        y = np.array([getattr(start, k) for k in self.free]) * self._w
        p = self.free.index(self.parameter)
        t = self._tangent(y, None)
        if (t[self.free.index(along)] > 0.0) != increasing:
            t = -t
        turns, ds, ended = [start], step, f"{steps} steps"
        tangents = [t]
        while len(turns) <= steps:
            y_new = self._correct(y + ds * t, t)
            why = None if y_new is None else self._why_not(y_new)
            if y_new is None or why is not None:
                if ds / 2 < min_step:
                    ended = why or "the corrector failed at the smallest step"
                    break
                ds /= 2
                continue
            t_new = self._tangent(y_new, t)
            v = self._values(y_new)
            turns.append(self.solver.describe(v))
            tangents.append(t_new)
            y, t = y_new, t_new
            ds = min(max_step, ds * 1.5)
        folds = [i for i in range(len(tangents) - 1) if tangents[i][p] * tangents[i + 1][p] < 0.0]
        changes = [i for i in range(len(turns) - 1) if turns[i].stable != turns[i + 1].stable]
        return TurnFamily((self.fixed, self.value), self.parameter, turns, folds, changes, ended)


def hands_free_family(
    solver: SteadyTurnSolver, start_lean: float, increasing_lean: bool = True, steps: int = 200
) -> TurnFamily:
    """The hands-free turns (T_δ = 0) through the one solved at ``start_lean`` [rad] (near the
    capsize speed for a small lean), followed with the lean growing (or shrinking); folds in
    the speed."""
    first = solver.solve(lean=start_lean, steer_torque=0.0)
    continuation = TurnContinuation(solver, "steer_torque", 0.0, "speed")
    return continuation.follow(first, increasing=increasing_lean, steps=steps, along="lean")


def capsize_speed(
    solver: SteadyTurnSolver, handlebar: str = "forward", speeds: tuple[float, float] = (0.2, 30.0)
) -> tuple[float, float]:
    """(v, dδ/dφ): the speed at which hands-free turns branch off straight running with the
    handlebar ``forward`` (δ = 0: the capsize speed of the linear model) or ``reversed``
    (δ = π), and the direction they leave in — where the static lean–steer Jacobian of
    (φ̈, δ̈) at zero rates is singular, found by bracketing over ``speeds`` and ``brentq``."""
    from scipy.optimize import brentq

    base = 0.0 if handlebar == "forward" else math.pi

    def jacobian(v: float, h: float = 1e-6) -> FloatArray:
        columns = []
        for d_lean, d_steer in ((h, 0.0), (0.0, h)):
            plus = solver.accelerations(d_lean, base + d_steer, v, 0.0)[:2]
            minus = solver.accelerations(-d_lean, base - d_steer, v, 0.0)[:2]
            columns.append((plus - minus) / (2 * h))
        return np.column_stack(columns)

    grid = np.linspace(*speeds, 120)
    dets = [float(np.linalg.det(jacobian(float(v)))) for v in grid]
    for a, b, da, db in zip(grid[:-1], grid[1:], dets[:-1], dets[1:], strict=True):
        if da * db < 0.0:
            v = float(brentq(lambda v: float(np.linalg.det(jacobian(v))), a, b, xtol=1e-14))
            null = np.linalg.svd(jacobian(v))[2][-1]
            return v, float(null[1] / null[0])
    raise ValueError(f"turn family: no capsize speed with the handlebar {handlebar} in {speeds} m/s")


def reversed_hands_free_family(
    solver: SteadyTurnSolver, start_lean: float = 0.01, steps: int = 200
) -> TurnFamily:
    """Basu-Mandal et al.'s (2007) handlebar-reversed hands-free family: from the capsize
    bifurcation of straight running with the handlebar turned round (:func:`capsize_speed`),
    its first turn solved at ``start_lean`` [rad], followed with the lean growing."""
    speed, ratio = capsize_speed(solver, "reversed")

    def residual(x: FloatArray) -> FloatArray:
        return solver.accelerations(start_lean, float(x[0]), float(x[1]), 0.0)[:2]

    sol = root(residual, [math.pi + ratio * start_lean, speed], method="hybr", options={"xtol": 1e-14})
    if float(np.max(np.abs(residual(sol.x)))) > 1e-10:  # (hybr may say it made no progress from a good guess)
        raise ValueError(
            f"turn family: no reversed hands-free turn near the capsize speed at lean {start_lean!r}"
        )
    first = solver.describe(
        {"lean": start_lean, "steer": float(sol.x[0]), "speed": float(sol.x[1]), "steer_torque": 0.0}
    )
    continuation = TurnContinuation(solver, "steer_torque", 0.0, "speed", handlebar="reversed")
    return continuation.follow(first, increasing=True, steps=steps, along="lean")


def crossing_hands_free_family(
    solver: SteadyTurnSolver,
    through_lean: float = math.radians(50.0),
    steps: int = 300,
    bilateral: bool = False,
) -> TurnFamily:
    """Basu-Mandal et al.'s (2007) third hands-free family: through the hands-free turn at
    ``through_lean`` [rad] (handlebar forward), followed with the lean shrinking and the
    handlebar free to cross 90° — through a pivot about a still rear wheel (v = 0) into the
    handlebar-reversed turns that circle ever faster (its other end, lying flat and spinning,
    is the family followed with the lean growing).  ``bilateral``: past where a wheel's normal
    force would turn negative (:func:`~bikesim.reference.turn_domain.domain_violation`)."""
    first = solver.solve(lean=through_lean, steer_torque=0.0)
    continuation = TurnContinuation(
        solver, "steer_torque", 0.0, "speed", handlebar="any", bilateral=bilateral
    )
    return continuation.follow(first, increasing=False, steps=steps, along="lean")
