"""The environment of a rollout and the plain stepping loop of one episode."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from bikesim.rollout.errors import RolloutInputError
from bikesim.rollout.policies import RolloutPolicy
from bikesim.rollout.recorder import Recorder
from bikesim.rollout.video import VideoWriter

if TYPE_CHECKING:
    import gymnasium as gym

    from bikesim.envs.bicycle import BicycleEnv

FloatArray = NDArray[np.float64]
#: The longest episode an env of a rollout may be made with [control steps] (a day at 20 ms).
MAX_EPISODE_STEPS = 4_320_000


def make_env(env_id: str, env_kwargs: Mapping[str, Any], render_mode: str | None) -> gym.Env:
    import gymnasium as gym

    import bikesim  # noqa: F401  (registers the bikesim environments)
    from bikesim.envs.bicycle import BicycleEnv

    if env_id not in gym.registry:
        known = ", ".join(sorted(k for k in gym.registry if k.startswith("bikesim/")))
        raise RolloutInputError(
            f"unknown environment id {env_id!r}; the bikesim environments are: {known}", "env"
        )
    kwargs = dict(env_kwargs)
    steps = kwargs.get("max_episode_steps")
    if steps is not None and (
        isinstance(steps, bool)
        or not isinstance(steps, int)
        or not (steps == -1 or 1 <= steps <= MAX_EPISODE_STEPS)
    ):
        raise RolloutInputError(
            f"cannot make {env_id!r}: max_episode_steps: must be an integer in [1, {MAX_EPISODE_STEPS}] "
            f"or -1 (gymnasium's: no time limit), got {steps!r}",
            "env",
        )
    if render_mode is not None:
        kwargs["render_mode"] = render_mode
    try:
        env = gym.make(env_id, **kwargs)
    except (TypeError, ValueError) as exc:
        raise RolloutInputError(f"cannot make {env_id!r}: {exc}", "env") from None
    if not isinstance(env.unwrapped, BicycleEnv):
        env.close()
        raise RolloutInputError(
            f"{env_id!r} is not a bikesim environment (bikesim.envs.bicycle.BicycleEnv)", "env"
        )
    return env


def bicycle_env(env: gym.Env) -> BicycleEnv:
    from bikesim.envs.bicycle import BicycleEnv

    u = env.unwrapped
    assert isinstance(u, BicycleEnv)
    return u


def action_bounds(u: BicycleEnv) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) of the action space, as the env holds them (float32)."""
    from gymnasium import spaces

    box = u.action_space
    assert isinstance(box, spaces.Box)
    return box.low, box.high


def step_limit(env: gym.Env) -> int | None:
    spec = env.spec
    return None if spec is None or spec.max_episode_steps is None else int(spec.max_episode_steps)


@dataclass
class RolloutRun:
    env: gym.Env
    policy: RolloutPolicy
    steps: int
    recorder: Recorder
    bar: Any
    video: VideoWriter | None = None
    stepped: list[int] = field(default_factory=list)
    batched: list[int] = field(default_factory=list)
    nthread: int = 0


def step_episode(run: RolloutRun, i: int, seed: int) -> None:
    """Episode ``i`` with the plain ``env.reset`` / ``env.step`` loop."""
    env, rec = run.env, run.recorder
    rec.clear(i)
    obs, info = env.reset(seed=seed)
    run.policy.begin(env, seed)
    rec.start(i, obs, info)
    video = run.video if i == 0 else None
    if video is not None:
        video.add(env)
    done = 0
    terminated = truncated = False
    for k in range(run.steps):
        action = run.policy.act(env, obs, k)
        obs, reward, terminated, truncated, info = env.step(action)
        rec.step(i, k, action, obs, float(reward), info)
        if video is not None:
            video.add(env)
        run.bar.update(1)
        done += 1
        if terminated or truncated:
            break
    rec.end(i, bool(terminated), bool(truncated))
    run.bar.update(run.steps - done)
    run.stepped.append(i)
