"""Tasks of the bicycle environments: targets, dense rewards and their terms.

A task sees the bicycle through :class:`Observation` (physical quantities in the
Meijaard conventions) and returns named reward terms; the environment's reward is
exactly their sum.  Rewards per control step:

* ``alive``   +w_alive while upright;
* ``lean``    −w_lean φ²                         [φ in rad];
* ``speed``   −w_speed (v − v_target)²            [m/s];
* ``heading`` −w_heading e_ψ²                     [e_ψ = wrapped heading error, rad];
* ``progress`` +w_progress × (metres gained towards the next waypoint) (``path`` only);
* ``effort``  −w_effort Σ (u_i / u_max,i)²        [actions as fractions of their ranges].
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bikesim.states import BicycleMotion

FloatArray = NDArray[np.float64]

TASKS = ("balance", "heading", "path")
#: Steps of the ``heading`` task's commanded heading drawn at each reset (4 s apart: 256 s).
HEADING_STEPS = 64


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the reward terms (see the module docstring)."""

    alive: float = 1.0
    lean: float = 10.0
    speed: float = 0.1
    heading: float = 1.0
    progress: float = 1.0
    effort: float = 0.01

    @classmethod
    def from_any(cls, value: RewardWeights | dict[str, float] | None) -> RewardWeights:
        if value is None:
            return cls()
        if isinstance(value, RewardWeights):
            return value
        if not isinstance(value, Mapping):
            raise ValueError(
                f"reward_weights: must be None, a RewardWeights or a dict of term weights, got {value!r}"
            )
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(value) - known)
        if unknown:
            raise ValueError(
                f"reward_weights: unknown term {unknown[0]!r}; the terms are {', '.join(sorted(known))}"
            )
        for k, v in value.items():
            if not (isinstance(v, int | float) and math.isfinite(v)):
                raise ValueError(f"reward_weights: {k} must be a finite number, got {v!r}")
        return cls(**value)


#: What a task needs from the bicycle at one control step (:meth:`Simulation.motion`).
Observation = BicycleMotion


@dataclass(frozen=True)
class ArrayOps:
    """The few operations the task formulas need, for one backend: Python floats here
    (:data:`FLOAT_OPS`, the gymnasium envs), ``jax.numpy`` arrays in :mod:`bikesim.mjx` —
    so that both backends evaluate the same formulas, written once below."""

    atan2: Callable[[Any, Any], Any]
    hypot: Callable[[Any, Any], Any]
    where: Callable[[Any, Any, Any], Any]
    """``where(condition, if_true, if_false)``."""


FLOAT_OPS = ArrayOps(math.atan2, math.hypot, lambda c, a, b: a if c else b)


def wrap_angle(a: Any) -> Any:
    """a wrapped to (−π, π] (floats or arrays: ``%`` is the floored modulo in both)."""
    return math.pi - (math.pi - a) % (2 * math.pi)


def reward_terms(
    task: str,
    weights: RewardWeights,
    lean: Any,
    speed: Any,
    target_speed: Any,
    heading_error: Any,
    progress: Any,
    effort: Any,
) -> dict[str, Any]:
    """The reward terms of the module docstring (the ``heading`` term is zero in ``balance``).
    Squares are products: ``x * x`` rounds alike in Python, numpy and JAX, where Python's
    ``x**2`` (libm's ``pow``) differs from it in the last bit for about one number in a thousand."""
    w = weights
    speed_error = speed - target_speed
    return {
        "alive": w.alive + 0.0 * lean,
        "lean": -w.lean * (lean * lean),
        "speed": -w.speed * (speed_error * speed_error),
        "heading": -w.heading * (heading_error * heading_error) if task != "balance" else 0.0 * lean,
        "progress": w.progress * progress,
        "effort": -w.effort * effort,
    }


def heading_change(
    target: Any, next_change: Any, count: Any, changes: Any, time: Any, period: float, ops: ArrayOps
) -> tuple[Any, Any, Any, Any]:
    """One due step of the commanded heading (``heading`` task): whether it is due at
    ``time``, and the new (target, next change time, number of changes so far).  The steps
    are drawn at reset (``changes``, used in turn and again from the start after the last)."""
    due = time >= next_change
    step = changes[count % len(changes)]
    return (
        due,
        ops.where(due, wrap_angle(target + step), target),
        ops.where(due, next_change + period, next_change),
        ops.where(due, count + 1, count),
    )


def waypoint_distance(target_x: Any, target_y: Any, x: Any, y: Any, ops: ArrayOps) -> Any:
    """Distance on the ground from the rear wheel centre (x, y) to a waypoint [m]."""
    return ops.hypot(target_x - x, target_y - y)


def bearing_error(target_x: Any, target_y: Any, x: Any, y: Any, yaw: Any, ops: ArrayOps) -> Any:
    """Bearing to a waypoint less the heading, wrapped [rad] (Meijaard ground frame: x
    forward, y right; heading ψ measured from x towards y)."""
    return wrap_angle(ops.atan2(target_y - y, target_x - x) - yaw)


def waypoints(x: Any, y: Any, yaw: Any, turns: Any, spacing: float, xp: Any) -> tuple[Any, Any]:
    """The ``path`` task's waypoints, ``spacing`` apart, the first straight ahead of (x, y)
    and each later one turned by the next of ``turns`` [rad]: (xs, ys), ``len(turns) + 1``
    each (``xp``: numpy or ``jax.numpy``)."""
    headings = yaw + xp.cumsum(xp.concatenate([xp.zeros(1), turns]))
    return x + xp.cumsum(spacing * xp.cos(headings)), y + xp.cumsum(spacing * xp.sin(headings))


def fell(
    lean: Any,
    fall_lean: float,
    touches_ground: Any,
    speed_error: Any = 0.0,
    speed_tolerance: float = math.inf,
) -> Any:
    """The termination condition: |lean| beyond ``fall_lean``, a body on the ground, or the
    speed more than ``speed_tolerance`` [m/s] from the target (``speed_error`` = v − v_target;
    a task that asks to stand or creep is failed by riding away)."""
    return (abs(lean) > fall_lean) | touches_ground | (abs(speed_error) > speed_tolerance)


class Task:
    """``balance``: stay upright at a target speed, heading free."""

    name = "balance"

    def __init__(self, target_speed: float, weights: RewardWeights) -> None:
        self.target_speed = target_speed
        self.weights = weights

    def reset(self, rng: np.random.Generator, obs: Observation) -> None:
        del rng, obs

    def heading_error(self, obs: Observation) -> float:
        return 0.0

    def target_distance(self, obs: Observation) -> float:
        return 0.0

    def update(self, obs: Observation, time: float) -> None:
        """Advance the task's own state (changing targets, waypoints) to ``time``."""
        del obs, time

    def reward_terms(self, obs: Observation, effort: float, progress: float = 0.0) -> dict[str, float]:
        return reward_terms(
            self.name,
            self.weights,
            obs.lean,
            obs.speed,
            self.target_speed,
            self.heading_error(obs),
            progress,
            effort,
        )

    def chunk(self, motion: Observation, times: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """The task over consecutive control steps at once (``motion``'s fields arrays, one
        entry per step at ``times``), advanced as :meth:`update` and :meth:`reward_terms` step
        by step would: each step's heading error, waypoint distance and progress, equal to the
        step-by-step values bit for bit (the batched rollouts)."""
        zeros = np.zeros(len(times))
        return zeros, zeros, zeros

    def state(self) -> dict[str, Any]:
        return {}

    def set_state(self, state: dict[str, Any]) -> None:
        del state


class HeadingTask(Task):
    """``heading``: track a commanded heading that steps to a new random value every
    ``period`` seconds (uniform in ±``max_change`` from the current one; the
    :data:`HEADING_STEPS` steps are drawn at reset and used in turn)."""

    name = "heading"

    def __init__(
        self,
        target_speed: float,
        weights: RewardWeights,
        period: float = 4.0,
        max_change: float = math.radians(45.0),
    ) -> None:
        super().__init__(target_speed, weights)
        self.period, self.max_change = period, max_change
        self.target = 0.0
        self._next_change = period
        self._count = 0
        self.changes = np.zeros(HEADING_STEPS)

    def reset(self, rng: np.random.Generator, obs: Observation) -> None:
        self.changes = rng.uniform(-self.max_change, self.max_change, HEADING_STEPS)
        self.target = obs.yaw
        self._next_change = self.period
        self._count = 0

    def update(self, obs: Observation, time: float) -> None:
        due = True
        while due:
            due, self.target, self._next_change, self._count = heading_change(
                self.target, self._next_change, self._count, self.changes, time, self.period, FLOAT_OPS
            )

    def heading_error(self, obs: Observation) -> float:
        return wrap_angle(self.target - obs.yaw)

    def chunk(self, motion: Observation, times: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        targets, start, n = np.empty(len(times)), 0, len(times)
        while start < n:  # up to the step at which the next change is due, then that step
            due = max(start, int(np.searchsorted(times, self._next_change, side="left")))
            targets[start:due] = self.target
            if due < n:
                self.update(motion, float(times[due]))
                targets[due] = self.target
            start = due + 1
        zeros = np.zeros(n)
        return wrap_angle(targets - motion.yaw), zeros, zeros

    def state(self) -> dict[str, Any]:
        return {
            "target": self.target,
            "next_change": self._next_change,
            "count": self._count,
            "changes": self.changes.copy(),
        }

    def set_state(self, state: dict[str, Any]) -> None:
        """Restore a :meth:`state` (keys left out keep their values)."""
        self.target = state.get("target", self.target)
        self._next_change = state.get("next_change", self._next_change)
        self._count = state.get("count", self._count)
        self.changes = np.array(state.get("changes", self.changes), dtype=float)


class PathTask(Task):
    """``path``: follow waypoints on the ground; the heading target is the bearing to
    the next waypoint, which advances when the rear contact comes within ``reach``."""

    name = "path"

    def __init__(
        self,
        target_speed: float,
        weights: RewardWeights,
        spacing: float = 15.0,
        max_turn: float = math.radians(40.0),
        reach: float = 2.0,
        count: int = 50,
    ) -> None:
        super().__init__(target_speed, weights)
        self.spacing, self.max_turn, self.reach, self.count = spacing, max_turn, reach, count
        self.waypoints = np.zeros((count, 2))
        self.index = 0
        self._distance = 0.0

    def reset(self, rng: np.random.Generator, obs: Observation) -> None:
        turns = rng.uniform(-self.max_turn, self.max_turn, self.count - 1)
        self.waypoints = np.stack(waypoints(obs.x, obs.y, obs.yaw, turns, self.spacing, np), axis=1)
        self.index = 0
        self._distance = self.target_distance(obs)

    def _target(self) -> tuple[float, float]:
        x, y = self.waypoints[self.index].tolist()
        return x, y

    def target_distance(self, obs: Observation) -> float:
        return float(waypoint_distance(*self._target(), obs.x, obs.y, FLOAT_OPS))

    def heading_error(self, obs: Observation) -> float:
        return float(bearing_error(*self._target(), obs.x, obs.y, obs.yaw, FLOAT_OPS))

    def update(self, obs: Observation, time: float) -> None:
        del time
        if self.target_distance(obs) < self.reach and self.index < self.count - 1:
            self.index += 1
            self._distance = self.target_distance(obs)

    def reward_terms(self, obs: Observation, effort: float, progress: float = 0.0) -> dict[str, float]:
        distance = self.target_distance(obs)
        progress, self._distance = self._distance - distance, distance
        return super().reward_terms(obs, effort, progress)

    def chunk(self, motion: Observation, times: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        n, xs, ys = len(times), np.asarray(motion.x).tolist(), np.asarray(motion.y).tolist()
        distance, previous, tx, ty = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
        k = 0
        while k < n:  # the steps to the next waypoint reached, then the step that reaches it
            x, y = self._target()
            ahead = [math.hypot(x - a, y - b) for a, b in zip(xs[k:], ys[k:], strict=True)]
            last = self.index >= self.count - 1
            reached = next((j for j, d in enumerate(ahead) if d < self.reach), None) if not last else None
            end = n if reached is None else k + reached
            if end > k:
                distance[k:end], previous[k:end] = ahead[: end - k], [self._distance, *ahead[: end - k - 1]]
                tx[k:end], ty[k:end] = x, y
                self._distance = ahead[end - k - 1]
            if end < n:  # the waypoint reached: its successor's distance, no progress
                self.index += 1
                tx[end], ty[end] = self._target()
                self._distance = distance[end] = previous[end] = math.hypot(
                    tx[end] - xs[end], ty[end] - ys[end]
                )
            k = end + 1
        bearing = [
            math.atan2(b, a) for a, b in zip((tx - motion.x).tolist(), (ty - motion.y).tolist(), strict=True)
        ]
        return wrap_angle(np.array(bearing) - motion.yaw), distance, previous - distance

    def state(self) -> dict[str, Any]:
        return {"waypoints": self.waypoints.copy(), "index": self.index, "distance": self._distance}

    def set_state(self, state: dict[str, Any]) -> None:
        self.waypoints, self.index, self._distance = (
            state["waypoints"].copy(),
            state["index"],
            state["distance"],
        )


#: The options each task takes (``task_options`` of the envs): name → (low, high).
TASK_OPTIONS: dict[str, dict[str, tuple[float, float]]] = {
    "balance": {},
    "heading": {"period": (0.02, 1e4), "max_change": (0.0, math.pi)},
    "path": {"spacing": (0.1, 1e4), "max_turn": (0.0, math.pi), "reach": (0.01, 1e3), "count": (2, 10_000)},
}


def make_task(
    name: str, target_speed: float, weights: RewardWeights, options: dict[str, Any] | None = None
) -> Task:
    """The task ``name`` with its ``options`` (:data:`TASK_OPTIONS`: heading ``period`` [s] and
    ``max_change`` [rad]; path ``spacing``, ``reach`` [m], ``max_turn`` [rad], ``count``),
    each checked against its range."""
    if name not in TASKS:
        raise ValueError(f"task: must be one of {', '.join(TASKS)}, got {name!r}")
    if options is not None and not isinstance(options, dict):
        raise ValueError(f"task_options: must be None or a dict, got {type(options).__name__}")
    options = dict(options or {})
    allowed = TASK_OPTIONS[name]
    for key, value in options.items():
        if key not in allowed:
            known = ", ".join(allowed) or "none"
            raise ValueError(f"task_options: unknown option {key!r} for task {name!r}; its options: {known}")
        low, high = allowed[key]
        integral = key == "count"
        kind = int if integral else (int, float)
        if isinstance(value, bool) or not isinstance(value, kind) or not low <= value <= high:
            what = "an integer" if integral else "a number"
            raise ValueError(f"task_options: {key} must be {what} in [{low:g}, {high:g}], got {value!r}")
    if name == "heading":
        return HeadingTask(target_speed, weights, **options)
    if name == "path":
        return PathTask(target_speed, weights, **options)
    return Task(target_speed, weights)
