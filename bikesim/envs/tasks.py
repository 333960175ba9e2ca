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
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from bikesim.states import BicycleMotion

TASKS = ("balance", "heading", "path")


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


def wrap_angle(a: float) -> float:
    """a wrapped to (−π, π]."""
    return math.pi - (math.pi - a) % (2 * math.pi)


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

    def reward_terms(self, obs: Observation, effort: float) -> dict[str, float]:
        w = self.weights
        e_psi = self.heading_error(obs)
        return {
            "alive": w.alive,
            "lean": -w.lean * obs.lean**2,
            "speed": -w.speed * (obs.speed - self.target_speed) ** 2,
            "heading": -w.heading * e_psi**2 if self.name != "balance" else 0.0,
            "progress": 0.0,
            "effort": -w.effort * effort,
        }

    def state(self) -> dict[str, Any]:
        return {}

    def set_state(self, state: dict[str, Any]) -> None:
        del state


class HeadingTask(Task):
    """``heading``: track a commanded heading that steps to a new random value every
    ``period`` seconds (uniform in ±``max_change`` from the current one)."""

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
        self._rng = np.random.default_rng()

    def reset(self, rng: np.random.Generator, obs: Observation) -> None:
        self._rng = rng
        self.target = obs.yaw
        self._next_change = self.period

    def update(self, obs: Observation, time: float) -> None:
        while time >= self._next_change:
            self.target = wrap_angle(
                self.target + float(self._rng.uniform(-self.max_change, self.max_change))
            )
            self._next_change += self.period

    def heading_error(self, obs: Observation) -> float:
        return wrap_angle(self.target - obs.yaw)

    def state(self) -> dict[str, Any]:
        return {"target": self.target, "next_change": self._next_change}

    def set_state(self, state: dict[str, Any]) -> None:
        self.target, self._next_change = state["target"], state["next_change"]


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
        heading = obs.yaw
        point = np.array([obs.x, obs.y])
        for i in range(self.count):
            heading += float(rng.uniform(-self.max_turn, self.max_turn)) if i else 0.0
            point = point + self.spacing * np.array([math.cos(heading), math.sin(heading)])
            self.waypoints[i] = point
        self.index = 0
        self._distance = self.target_distance(obs)

    def _target(self) -> np.ndarray:
        return self.waypoints[min(self.index, self.count - 1)]

    def target_distance(self, obs: Observation) -> float:
        t = self._target()
        return float(math.hypot(t[0] - obs.x, t[1] - obs.y))

    def heading_error(self, obs: Observation) -> float:
        t = self._target()
        # Meijaard ground frame: x forward, y right; heading ψ measured from x towards y.
        return wrap_angle(math.atan2(t[1] - obs.y, t[0] - obs.x) - obs.yaw)

    def update(self, obs: Observation, time: float) -> None:
        del time
        if self.target_distance(obs) < self.reach and self.index < self.count - 1:
            self.index += 1
            self._distance = self.target_distance(obs)

    def reward_terms(self, obs: Observation, effort: float) -> dict[str, float]:
        terms = super().reward_terms(obs, effort)
        distance = self.target_distance(obs)
        terms["progress"] = self.weights.progress * (self._distance - distance)
        self._distance = distance
        return terms

    def state(self) -> dict[str, Any]:
        return {"waypoints": self.waypoints.copy(), "index": self.index, "distance": self._distance}

    def set_state(self, state: dict[str, Any]) -> None:
        self.waypoints, self.index, self._distance = (
            state["waypoints"].copy(),
            state["index"],
            state["distance"],
        )


def make_task(name: str, target_speed: float, weights: RewardWeights) -> Task:
    if name == "balance":
        return Task(target_speed, weights)
    if name == "heading":
        return HeadingTask(target_speed, weights)
    if name == "path":
        return PathTask(target_speed, weights)
    raise ValueError(f"task: must be one of {', '.join(TASKS)}, got {name!r}")
