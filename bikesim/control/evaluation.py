"""Seeded episodes of a policy on a bikesim environment, summarized (the controller evaluations).

:func:`run_episode` runs one episode and returns an :class:`EpisodeResult`;
``scripts/train/evaluate_controllers.py`` runs 100 seeded episodes per setting with it;
:func:`evaluate_policy` gives the success rate of a run of seeded episodes.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from bikesim.control.bicycle import OBS_HEADING_ERROR, OBS_LEAN, OBS_SPEED_ERROR
from bikesim.states import UprightState

__all__ = [
    "EpisodeResult",
    "evaluate_policy",
    "holds",
    "largest_held_lean",
    "largest_rejected_impulse",
    "run_episode",
]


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
    settled_abs_lean: float = math.nan
    """Mean |φ| over the second half of the episode's steps [rad] (NaN if it has none)."""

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
    errors, settled, speed_errors, leans = [], [], [], []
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
            leans.append(abs(float(obs[OBS_LEAN])))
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
        settled_abs_lean=float(np.mean(leans[len(leans) // 2 :])) if len(leans) > 1 else math.nan,
    )


def evaluate_policy(
    env: Any,
    policy: Callable[[Any], Any],
    episodes: int = 100,
    seed0: int = 10_000,
    success: Callable[[EpisodeResult], bool] | None = None,
) -> dict[str, Any]:
    """Success rate and mean length [control steps] of ``episodes`` episodes seeded ``seed0``,
    ``seed0 + 1``, …; success: ``success(result)``, by default that the episode reached its
    time limit without terminating."""
    results = [run_episode(env, policy, seed0 + i) for i in range(episodes)]
    succeeded = success or (lambda r: not r.terminated)
    return {
        "success_rate": sum(bool(succeeded(r)) for r in results) / episodes,
        "mean_length": float(np.mean([r.steps for r in results])),
        "episodes": episodes,
        "diverged": sum(r.diverged for r in results),
    }


def holds(
    env: Any,
    policy: Callable[[Any], Any],
    lean: float,
    speed: float | None = None,
    impulse: float = 0.0,
    settle: float | None = None,
) -> bool:
    """Whether ``policy`` keeps the bicycle up for the whole episode (``env``'s time limit, or
    1000 steps unwrapped) started upright-running at ``speed`` [m/s] (default the env's
    initial speed) with lean ``lean`` [rad], steer and rates zero; with ``impulse`` [N s], the
    rear frame is pushed sideways by that much during the first control step (a force
    ``impulse / env.dt`` across it at its centre of mass, positive to the right); with
    ``settle`` [rad], the lean must also end within ± that (brought back, not merely not
    fallen)."""
    base = getattr(env, "unwrapped", env)
    state = UprightState(speed=base.initial_speed if speed is None else float(speed), lean=float(lean))
    obs, _ = env.reset(seed=0, options={"initial_state": state})
    reset = getattr(policy, "reset", None)
    if callable(reset):
        reset()
    limit = getattr(getattr(env, "spec", None), "max_episode_steps", None) or 1000
    for k in range(limit):
        if impulse and k == 0:
            base.sim.push(impulse / base.dt)
        obs, _, terminated, truncated, _ = env.step(policy(obs))
        if impulse and k == 0:
            base.sim.push(0.0)
        if terminated:
            return False
        if truncated:
            break
    return settle is None or abs(float(np.asarray(obs)[OBS_LEAN])) <= settle


def largest_rejected_impulse(
    env: Any,
    policy: Callable[[Any], Any],
    speed: float | None = None,
    top: float = 200.0,
    rel_tol: float = 0.01,
    settle: float | None = None,
) -> float:
    """The largest J [N s] such that ``policy`` holds (:func:`holds`) the bicycle started upright
    at ``speed`` after a push of ±J (both signs) — bisection between 0 and ``top`` to
    ``rel_tol`` of the result, assuming the held impulses form one interval from 0; 0 when
    even a push of ``rel_tol`` × ``top`` / 1000 falls."""

    def both(j: float) -> bool:
        return holds(env, policy, 0.0, speed, j, settle) and holds(env, policy, 0.0, speed, -j, settle)

    low, high = 0.0, float(top)
    if both(high):
        return high
    if not both(high * rel_tol / 1000):
        return 0.0
    low = high * rel_tol / 1000
    while high - low > rel_tol * low:
        mid = math.sqrt(low * high)  # a geometric bisection: the impulses span decades
        low, high = (mid, high) if both(mid) else (low, mid)
    return low


def largest_held_lean(
    env: Any,
    policy: Callable[[Any], Any],
    speed: float | None = None,
    grid: float = 0.01,
    tol: float = 2.5e-4,
    settle: float | None = None,
) -> float:
    """The largest L [rad] such that ``policy`` holds (:func:`holds`) every start ±φ₀ on the
    ``grid`` up to L, and both ±L (bisection to ``tol`` past the first lost grid point)."""
    top = float(getattr(env, "unwrapped", env).fall_lean)

    def both(lean: float) -> bool:
        return holds(env, policy, lean, speed, settle=settle) and holds(
            env, policy, -lean, speed, settle=settle
        )

    held, lost = 0.0, None
    for lean in np.arange(grid, top, grid):
        if not both(float(lean)):
            lost = float(lean)
            break
        held = float(lean)
    if lost is None:
        return held
    while lost - held > tol:
        mid = 0.5 * (held + lost)
        held, lost = (mid, lost) if both(mid) else (held, mid)
    return held
