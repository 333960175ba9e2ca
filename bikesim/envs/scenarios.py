"""The unmanned bicycle's scenarios: tasks where the mechanism does what steering cannot (no mujoco).

Each :class:`Scenario` is a set of ``UnmannedBicycle-v1`` arguments (a task, its speed, its
disturbances, the steer's freedom, the episode length) and a success criterion, chosen from
the design study's authority figures (``docs/unmanned_design.md``): the disturbances sit where
the steer-and-mechanism LQR holds them and the steer alone does not.  Make one with
:func:`bikesim.envs.make_scenario` (``gymnasium.make`` of ``UnmannedBicycle-v1`` with these
arguments; any of them can be overridden); ``scripts/train/mechanism_tasks.py`` evaluates the LQR
baselines and the trained policies on them (``docs/rl/unmanned/mechanism_tasks.md``).

* ``standstill`` — a track stand: at rest (target speed 0), steer free, pushed sideways at
  random (impulses uniform in ±1 N s across the rear frame, 2 s apart on average); success:
  the lean stays within 0.2 rad and the speed within 0.1 m/s of rest for the 10 s (riding
  away, where the steer has authority, is a failure: ``speed_tolerance``; the pedal is the
  env's speed loop, ``speed_hold``, as in the LQR baselines, so that steer and load are what
  balances).  From rest the
  steer has almost no authority (its LQR rejects a single push of 0.14 N s; with the
  mechanism, 2.1 N s).
* ``low-speed`` — the same at 0.25 m/s (± 0.1 m/s) with pushes of ±6 N s (steer alone
  rejects 4.7 N s, steer and mechanism 12 N s).
* ``hands-free-heading`` — riding no-hands at 5.5 m/s (inside the prototype's self-stable
  range 4.85–7.01 m/s): no steer torque (the steer free), the commanded heading stepping by up
  to ±0.35 rad every 5 s, 20 s episodes; success: upright and a mean |heading error| of at
  most 0.1 rad over the second half of every heading period.  Without the mechanism nothing
  but the pedal acts.
* ``hands-free-carry`` — the same no-hands ride carrying a 5 kg pannier 0.2 m off the
  frame's mid-plane (``cargo``; its side drawn at each reset and not observed), the target
  course straight ahead (the heading task with no steps); success: upright for the 20 s (the
  heading error is reported, not judged: holding it with no steady error takes integral
  action, which the LQR baseline has and a feed-forward policy lacks).  The cargo's 9.8 N m about
  the contact line is what the load has to carry away (15 kg about 67 mm to the other side):
  without it the bicycle spirals to the cargo's side and falls.  The heading's reward weight
  is 0.1 (not hands-free-heading's 10): spiralling, the heading error sweeps to ±π, and with
  a weight above 1/π² the step's reward turns negative, so that PPO learned to fall sooner.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

#: The gymnasium id the scenarios are set on.
SCENARIO_ENV_ID = "bikesim/UnmannedBicycle-v1"


@dataclass(frozen=True)
class Scenario:
    """A named task of the unmanned bicycle (module docstring)."""

    name: str
    summary: str
    env_kwargs: Mapping[str, Any]
    """``gymnasium.make`` arguments of :data:`SCENARIO_ENV_ID` (``max_episode_steps`` included)."""
    heading_tolerance: float | None = None
    """With a value [rad]: success also needs the settled heading error within it."""
    baseline_inputs: tuple[str, ...] = field(default=("steer", "mechanism"))
    """The inputs the LQR baseline may use (:class:`bikesim.control.MechanismLQRPolicy`)."""
    baseline_integral: bool = False
    """Whether the LQR baseline also integrates the heading error (``integral=True``: a
    constant moment, such as a cargo's, to cancel without a steady heading error)."""

    @property
    def episode_steps(self) -> int:
        return int(self.env_kwargs["max_episode_steps"])

    def succeeded(self, terminated: bool, settled_heading_error: float) -> bool:
        """Whether an episode that ``terminated`` (fell) or not, with the mean |heading error|
        over the second half of each heading period [rad], meets the criterion."""
        if terminated:
            return False
        if self.heading_tolerance is None:
            return True
        return math.isfinite(settled_heading_error) and settled_heading_error <= self.heading_tolerance


SCENARIOS: dict[str, Scenario] = {
    "standstill": Scenario(
        "standstill",
        "at rest, steer free, pushed sideways (±1 N s, every 2 s on average); stay within 0.2 rad of upright "
        "and within 0.1 m/s of rest",
        {
            "target_speed": 0.0,
            "speed_tolerance": 0.1,
            "speed_hold": True,
            "fall_lean": 0.2,
            "reset_noise_scale": 0.0,
            "pushes": {"impulse": 1.0, "interval": 2.0},
            "max_episode_steps": 500,
        },
    ),
    "low-speed": Scenario(
        "low-speed",
        "0.25 m/s, pushed sideways (±6 N s, every 2 s on average); stay within 0.2 rad of upright and "
        "within 0.1 m/s of the speed",
        {
            "target_speed": 0.25,
            "speed_tolerance": 0.1,
            "speed_hold": True,
            "fall_lean": 0.2,
            "reset_noise_scale": 0.0,
            "pushes": {"impulse": 6.0, "interval": 2.0},
            "max_episode_steps": 500,
        },
    ),
    "hands-free-heading": Scenario(
        "hands-free-heading",
        "no steer torque at 5.5 m/s; follow heading steps of up to ±0.35 rad every 5 s by moving the load",
        {
            "target_speed": 5.5,
            "task": "heading",
            "task_options": {"period": 5.0, "max_change": 0.35},
            "hands_free": True,
            "reward_weights": {"heading": 10.0},
            "max_episode_steps": 1000,
        },
        heading_tolerance=0.1,
        baseline_inputs=("mechanism",),
    ),
    "hands-free-carry": Scenario(
        "hands-free-carry",
        "no steer torque at 5.5 m/s with a 5 kg pannier 0.2 m to a side drawn at random; stay upright "
        "for 20 s, the course kept near straight ahead, by moving the load",
        {
            "target_speed": 5.5,
            "task": "heading",
            "task_options": {"period": 5.0, "max_change": 0.0},
            "hands_free": True,
            "cargo": {"mass": 5.0, "offset": 0.2},
            "reward_weights": {"heading": 0.1},
            "max_episode_steps": 1000,
        },
        baseline_inputs=("mechanism",),
        baseline_integral=True,
    ),
}


def scenario(name: str) -> Scenario:
    """The scenario ``name`` (``ValueError`` naming the choices otherwise)."""
    if name not in SCENARIOS:
        raise ValueError(f"scenario: must be one of {', '.join(SCENARIOS)}, got {name!r}")
    return SCENARIOS[name]
