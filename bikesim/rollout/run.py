"""Run the episodes of a rollout and describe them: :func:`run_rollouts` and its metadata."""

from __future__ import annotations

import dataclasses
import datetime
import os
import platform
import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from bikesim import __version__
from bikesim.envs.defaults import BICYCLE
from bikesim.parameters import WhippleParameters
from bikesim.rollout.batched import batched_episodes
from bikesim.rollout.episodes import (
    RolloutRun,
    action_bounds,
    bicycle_env,
    make_env,
    step_episode,
    step_limit,
)
from bikesim.rollout.errors import RolloutError, RolloutInputError
from bikesim.rollout.policies import RolloutPolicy, lqr_policy, resolve_policy
from bikesim.rollout.recorder import ARRAY_UNITS, INFO_UNITS, Recorder
from bikesim.rollout.video import VideoWriter, import_imageio, prepare_gl, progress_bar

if TYPE_CHECKING:
    import gymnasium as gym

DEFAULT_ENV = "bikesim/Bicycle-v0"
#: Default control steps per episode: the envs' whole episode at their defaults (10 s).
DEFAULT_STEPS = BICYCLE.max_episode_steps
#: Format tag written to the JSON sidecar.
FORMAT = "bikesim-rollout/1"


@dataclass
class RolloutResult:
    """The arrays of :func:`run_rollouts` and the metadata of the JSON sidecar."""

    arrays: dict[str, np.ndarray]
    metadata: dict[str, Any]

    def summary(self) -> dict[str, Any]:
        """Episodes, mean length and return, terminations, divergences (episodes), truncations,
        path, run time."""
        lengths = self.arrays["lengths"]
        returns = np.nansum(self.arrays["rewards"], axis=1)
        return {
            "episodes": len(lengths),
            "steps": int(self.metadata["steps"]),
            "mean_length": float(np.mean(lengths)),
            "mean_return": float(np.mean(returns)),
            "terminated": int(np.sum(self.arrays["terminated"])),
            "diverged": int(np.sum(np.nanmax(self.arrays["info_diverged"], axis=1) > 0)),
            "truncated": int(np.sum(self.arrays["truncated"])),
            "batched_episodes": len(self.metadata["batched_episodes"]),
            "stepped_episodes": len(self.metadata["stepped_episodes"]),
            "wall_time_s": float(self.metadata["wall_time_s"]),
        }


def _versions() -> dict[str, str]:
    import gymnasium
    import mujoco

    return {
        "bikesim": __version__,
        "mujoco": mujoco.__version__,
        "gymnasium": gymnasium.__version__,
        "numpy": np.__version__,
        "python": platform.python_version(),
    }


def _check_count(name: str, value: int, minimum: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < minimum:
        raise RolloutInputError(f"must be an integer >= {minimum}, got {value!r}", name)


def run_rollouts(
    env_id: str = DEFAULT_ENV,
    env_kwargs: Mapping[str, Any] | None = None,
    policy: str = "zero",
    episodes: int = 1,
    steps: int = DEFAULT_STEPS,
    seed: int = 0,
    *,
    batch: bool = True,
    video: str | Path | None = None,
    progress: bool = False,
) -> RolloutResult:
    """Run ``episodes`` episodes of at most ``steps`` control steps (episode i reset with seed
    ``seed + i``) and return their arrays and metadata (see the module docstring).

    ``video``: write episode 0 as an mp4 to this path (directly: :func:`write_rollouts`
    makes it atomic).  ``progress``: a tqdm bar on stderr.  Raises
    :class:`RolloutInputError` for bad input and :class:`RolloutError` when a rollout
    cannot be done.
    """
    _check_count("episodes", episodes, 1)
    _check_count("steps", steps, 1)
    _check_count("seed", seed, 0)
    kwargs = dict(env_kwargs or {})
    if video is not None:
        import_imageio()
        prepare_gl()
    env = make_env(env_id, kwargs, "rgb_array" if video is not None else None)
    started = time.perf_counter()
    try:
        u = bicycle_env(env)
        obs_dim = int(env.observation_space.shape[0])  # type: ignore[index]
        nu = int(env.action_space.shape[0])  # type: ignore[index]
        pol = resolve_policy(policy, steps, nu, obs_dim)
        if pol.name == "lqr":
            pol.closed_loop = lqr_policy(u)
        writer: VideoWriter | None = None
        if video is not None:
            env.reset(seed=seed)
            try:
                env.render()
            except Exception as exc:
                raise RolloutError(
                    f"--video: cannot render (MUJOCO_GL={os.environ.get('MUJOCO_GL', '')!r}; headless "
                    f"rendering needs MUJOCO_GL=egl or osmesa): {type(exc).__name__}: {exc}"
                ) from None
            writer = VideoWriter(
                Path(video), int(env.metadata["render_fps"]), frames=steps + 1, progress=progress
            )
        seeds = [seed + i for i in range(episodes)]
        recorder = Recorder(episodes, steps, obs_dim, nu)
        bar = progress_bar(episodes * steps, progress)
        run = RolloutRun(env, pol, steps, recorder, bar, writer)
        try:
            if batch and pol.open_loop and getattr(env.unwrapped, "supports_batched_rollout", True):
                batched_episodes(run, seeds)
            else:
                for i, s in enumerate(seeds):
                    step_episode(run, i, s)
        finally:
            bar.close()
            if writer is not None:
                writer.close()
        wall = time.perf_counter() - started
        arrays = recorder.arrays()
        metadata = _metadata(env, env_id, kwargs, pol, seed, episodes, steps, run, arrays, wall)
        if writer is not None:
            metadata["video"] = {"episode": 0, "frames": writer.frames, "fps": writer.fps}
    finally:
        env.close()
    return RolloutResult(arrays, metadata)


def _metadata(
    env: gym.Env,
    env_id: str,
    env_kwargs: dict[str, Any],
    policy: RolloutPolicy,
    seed: int,
    episodes: int,
    steps: int,
    run: RolloutRun,
    arrays: dict[str, np.ndarray],
    wall: float,
) -> dict[str, Any]:
    u = bicycle_env(env)
    mechanism = getattr(u, "mechanism", None)
    described: dict[str, Any] = {}
    for name, array in arrays.items():
        if name.startswith("info_"):
            key = name.removeprefix("info_")
            unit = INFO_UNITS.get(key, "1")
            meaning = f"info[{key!r}] after each step"
        else:
            unit, meaning = ARRAY_UNITS[name]
        described[name] = {"shape": list(array.shape), "dtype": str(array.dtype), "unit": unit,
                           "description": meaning}  # fmt: skip
    return {
        "format": FORMAT,
        "created": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "versions": _versions(),
        "env_id": env_id,
        "env_kwargs": {key: _jsonable(value) for key, value in env_kwargs.items()},
        "env": {
            "mode": u.sim.mode,
            "task": u.task.name,
            "target_speed": u.target_speed,
            "initial_speed": u.initial_speed,
            "timestep": u.sim.timestep,
            "frame_skip": u.frame_skip,
            "dt": u.dt,
            "max_episode_steps": step_limit(env),
            "action_low": [float(x) for x in action_bounds(u)[0]],
            "action_high": [float(x) for x in action_bounds(u)[1]],
        },
        "params": u.params.to_dict(),
        "mechanism": None if mechanism is None else dataclasses.asdict(mechanism),
        "policy": policy.describe(),
        "seed": seed,
        "seeds": f"seed + i for episode i = 0 .. {episodes - 1}",
        "episodes": episodes,
        "steps": steps,
        "batched_episodes": sorted(run.batched),
        "stepped_episodes": sorted(run.stepped),
        "rollout_threads": run.nthread,
        "observation_units": [{"key": o.key, "name": o.label, "unit": o.unit} for o in u.observation_spec],
        "arrays": described,
        "padding": "NaN after an episode's end: times and observations from index lengths + 1, "
        "the other (N, T) arrays from index lengths",
        "wall_time_s": wall,
    }


def _jsonable(value: Any) -> Any:
    """An env option as the sidecar records it: parameter objects as their tables."""
    if isinstance(value, WhippleParameters):
        return value.to_dict()
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return dataclasses.asdict(value)
    return value
