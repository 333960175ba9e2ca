"""Seeded episodes of a policy on a bikesim environment, summarized (the controller evaluations).

:func:`run_episode` runs one episode and returns an :class:`EpisodeResult`;
``scripts/evaluate_controllers.py`` runs 100 seeded episodes per setting with it;
:func:`evaluate_policy` gives the success rate of a run of seeded episodes.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from bikesim.control.bicycle import OBS_HEADING_ERROR, OBS_SPEED_ERROR

__all__ = ["EpisodeResult", "evaluate_policy", "run_episode"]


@dataclass(frozen=True)
class EpisodeResult:
    """Summary of one seeded episode (see :func:`run_episode`)."""

    seed: int
    steps: int
    """Control steps taken (the episode's limit when not terminated)."""
    terminated: bool
    """Fell (or diverged) before the time limit."""
    diverged: bool
    mean_abs_heading_error: float
    """Mean |e_ψ| over the episode [rad] (0 for ``balance``)."""
    settled_abs_heading_error: float
    """Mean |e_ψ| over the second half of each heading period (``heading``: the last 2 s of
    each 4 s segment) [rad]; NaN when the episode has no such samples or no period."""
    max_abs_speed_error: float
    """Largest |v − v_target| after the first second [m/s] (NaN for shorter episodes)."""
    max_abs_steer_torque: float
    """Largest |applied steer torque| [N m]."""

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def run_episode(env: Any, policy: Callable[[Any], Any], seed: int) -> EpisodeResult:
    """Run ``policy`` on ``env`` (a gymnasium bikesim environment, wrapped or not) from
    ``env.reset(seed=seed)`` until it terminates or is truncated; calls ``policy.reset()``
    when it has one.  An unwrapped environment (no time limit) is run for 1000 steps."""
    obs, _ = env.reset(seed=seed)
    reset = getattr(policy, "reset", None)
    if callable(reset):
        reset()
    base = getattr(env, "unwrapped", env)
    period = getattr(base.task, "period", None)
    limit = getattr(getattr(env, "spec", None), "max_episode_steps", None) or 1000
    high = float(base.action_space.high[1])
    errors, settled, speed_errors = [], [], []
    steps, terminated, diverged, max_torque = 0, False, False, 0.0
    while steps < limit:
        action = np.asarray(policy(obs), dtype=float)
        max_torque = max(max_torque, min(abs(float(action[1])), high))
        obs, _, terminated, truncated, info = env.step(action)
        steps += 1
        if info.get("diverged", False):
            diverged = True
        else:
            t = float(info["time"])
            e = abs(float(obs[OBS_HEADING_ERROR]))
            errors.append(e)
            if period is not None and t % period >= period / 2:
                settled.append(e)
            if t > 1.0:
                speed_errors.append(abs(float(obs[OBS_SPEED_ERROR])))
        if terminated or truncated:
            break
    return EpisodeResult(
        seed=seed,
        steps=steps,
        terminated=bool(terminated),
        diverged=diverged,
        mean_abs_heading_error=float(np.mean(errors)) if errors else math.nan,
        settled_abs_heading_error=float(np.mean(settled)) if settled else math.nan,
        max_abs_speed_error=float(np.max(speed_errors)) if speed_errors else math.nan,
        max_abs_steer_torque=max_torque,
    )


def evaluate_policy(
    env: Any, policy: Callable[[Any], Any], episodes: int = 100, seed0: int = 10_000
) -> dict[str, Any]:
    """Success rate (the episode reached its time limit without terminating) and mean length
    [control steps] of ``episodes`` episodes seeded ``seed0``, ``seed0 + 1``, …"""
    results = [run_episode(env, policy, seed0 + i) for i in range(episodes)]
    return {
        "success_rate": sum(not r.terminated for r in results) / episodes,
        "mean_length": float(np.mean([r.steps for r in results])),
        "episodes": episodes,
        "diverged": sum(r.diverged for r in results),
    }
