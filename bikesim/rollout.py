"""Batches of episodes of a bikesim environment, recorded to an ``.npz`` file with a JSON sidecar.

:func:`write_rollouts` (the ``bikesim rollout`` command) runs N episodes of at most T
control steps of ``bikesim/Bicycle-v0`` (or another id registered with a
:class:`bikesim.env.BicycleEnv` entry point) under a policy, and writes

* ``PATH`` (``.npz``, compressed) — the arrays below;
* ``PATH.with_suffix(".json")`` — the sidecar: versions of bikesim, MuJoCo, gymnasium,
  NumPy and Python, the env id, the keyword arguments given to ``gymnasium.make`` and
  the resolved settings (mode, task, target speed, timestep, frame skip, control step,
  step limit), the parameter set (``WhippleParameters.to_dict()``; for the unmanned bicycle
  also its ``mechanism``, else null), the policy, seed,
  episodes, steps, which episodes ran on which path, every array's shape, dtype, unit
  and meaning, and the creation time (UTC, ISO 8601);
* optionally an ``.mp4`` of episode 0 (``video=``).

Every file is written to a temporary file in its own directory and moved into place with
``os.replace`` only after the whole run has succeeded, so an interrupted or failed run
leaves no partial file (and keeps any older file of the same name intact).

File format
-----------
N = episodes, T = steps, ``obs_dim`` = 9, ``nu`` = 2 (``bikesim/UnmannedBicycle-v0``:
13 and 3, the sidecar's ``observation_units`` name them).  Episode ``i`` is reset with seed
``seed + i``.  ``lengths[i]`` is the number of control steps it actually ran (≤ T; fewer
when it terminated, or when the env's ``TimeLimit`` truncated it); every float array is
NaN after the end (``times``/``observations`` from index ``lengths[i] + 1``, the others
from ``lengths[i]``).  Index 0 of ``times`` and ``observations`` is the reset; index k+1
follows action k.

=========================  ==================  ========================================================
array                      shape               unit
=========================  ==================  ========================================================
``times``                  (N, T+1)            s (simulation time)
``observations``           (N, T+1, obs_dim)   rad, rad, rad/s, rad/s, m/s, m/s, rad/s, rad, m
                                               (:data:`bikesim.env.OBSERVATION`)
``actions``                (N, T, nu)          N m: [pedal, steer] as given to ``env.step``
                                               (the env clips them to the action space)
``rewards``                (N, T)              1 (dimensionless)
``lengths``                (N,)                steps (int64)
``terminated``             (N,)                bool: fell (or diverged) at the last step
``truncated``              (N,)                bool: the env's ``TimeLimit`` ended it; reaching T
                                               alone sets neither flag
``info_lean``              (N, T)              rad
``info_steer``             (N, T)              rad
``info_speed``             (N, T)              m/s
``info_heading_error``     (N, T)              rad
``info_slip``              (N, T)              m/s (largest tyre slip speed)
``info_energy``            (N, T)              J (kinetic + potential)
``info_diverged``          (N, T)              1 (0.0 or 1.0; NaN padded)
``info_time``              (N, T)              s (equal to ``times[:, 1:]``)
``info_reward_<term>``     (N, T)              1, for each term of :mod:`bikesim.tasks`: alive, lean,
                                               speed, heading, progress, effort
=========================  ==================  ========================================================

Policies
--------
``zero``
    No torque.
``random``
    Uniform samples of the action space, seeded with ``seed + i`` for episode i
    (``env.action_space.seed(seed + i)``, then one ``sample()`` per step).
``lqr``
    :class:`bikesim.control.BicyclePolicy` (LQR balance, heading loop and speed PI),
    built as ``BicyclePolicy(params, task)`` and ``reset()`` at each episode start.
a path to an ``.npz`` file
    Open-loop actions: the file's ``actions`` array, shape (T_file, nu) with
    T_file ≥ T, finite, in N m; row k is applied at step k of every episode
    (rows past T are ignored).

Batched path
------------
The open-loop policies (``zero``, ``random``, a file) run on :func:`mujoco.rollout.rollout`
(one ``MjData`` per CPU, ``nthread = os.cpu_count()``) from the FULLPHYSICS states and
warm starts that ``env.reset(seed=seed + i)`` produces, with each action repeated over
the env's ``frame_skip`` physics steps.  The states at the control steps are then put
back into the env's ``MjData`` (``mj_setState``, ``mj_forward``) and the observations,
rewards, termination and infos are computed by the env's own helpers, in the order
``env.step`` uses (task update, reward terms, observation, fall test), so the file means
the same as the stepping loop's.  In both contact modes the states, and hence every array,
are bit-identical to the stepping loop's (``tests/test_rollout.py`` checks it).  MuJoCo's
rollout freezes a trajectory at its first warning; an episode that shows a frozen or
non-finite state before it ends is run again with the stepping loop (the JSON lists it
under ``stepped_episodes``), so a divergence is reported exactly as ``env.step`` reports
it.  ``batch=False`` (``--no-batch``) forces the stepping loop for every episode.

The physics dominates the cost (about 10 µs per MuJoCo step of this model, 40 per control
step), and the replay still runs the env's Python helpers once per control step (in the
exact mode its slip speed, from :mod:`bikesim.rolling`, is the largest part), so the
batched path gains mainly by running episodes on parallel threads: on a busy 2-CPU
machine 8 episodes × 500 steps took about the same time on both paths (1.7–1.9 s fast,
4.3–4.8 s exact); the gain grows with the free cores.
"""

from __future__ import annotations

import contextlib
import dataclasses
import datetime
import hashlib
import json
import os
import platform
import sys
import tempfile
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from bikesim import __version__
from bikesim.parameters import WhippleParameters

if TYPE_CHECKING:
    import gymnasium as gym

    from bikesim.env import BicycleEnv

__all__ = [
    "ARRAY_UNITS",
    "DEFAULT_ENV",
    "POLICIES",
    "RolloutError",
    "RolloutInputError",
    "RolloutResult",
    "load_action_file",
    "run_rollouts",
    "write_rollouts",
]

FloatArray = NDArray[np.float64]

DEFAULT_ENV = "bikesim/Bicycle-v0"
#: The built-in policies (anything else must be the path of an ``.npz`` action file).
POLICIES = ("zero", "random", "lqr")
#: Memory for the states of one batch of rolled-out episodes [bytes].
BATCH_MEMORY = 256 * 2**20
#: Format tag written to the JSON sidecar.
FORMAT = "bikesim-rollout/1"

#: (unit, meaning) of the fixed arrays.
ARRAY_UNITS: dict[str, tuple[str, str]] = {
    "times": ("s", "simulation time; index 0 is the reset, k+1 follows action k"),
    "observations": ("see observation_units", "env observations; index 0 is the reset"),
    "actions": ("N m", "[pedal, steer] torques as given to env.step (the env clips them)"),
    "rewards": ("1", "reward of each step"),
    "lengths": ("steps", "control steps actually run"),
    "terminated": ("bool", "the env terminated the episode (a fall or a divergence)"),
    "truncated": ("bool", "the env's TimeLimit truncated the episode"),
}
#: Units of the info entries (``info_<key>``); reward terms are dimensionless.
INFO_UNITS = {
    "lean": "rad",
    "steer": "rad",
    "speed": "m/s",
    "heading_error": "rad",
    "slip": "m/s",
    "energy": "J",
    "diverged": "1 (0.0 or 1.0)",
    "time": "s",
}


class RolloutInputError(ValueError):
    """Bad input (an unknown env id or policy, an unreadable action file, a bad path);
    ``option`` names the argument at fault (``"policy"``, ``"out"``, ...)."""

    def __init__(self, message: str, option: str | None = None) -> None:
        super().__init__(message if option is None else f"{option}: {message}")
        self.option, self.detail = option, message


class RolloutError(RuntimeError):
    """A rollout that could not be done (a missing optional dependency, no GL for video)."""


# -- policies ---------------------------------------------------------------------------------


@dataclass
class _Policy:
    """A policy as the rollout loop sees it."""

    name: str
    open_loop: bool
    nu: int
    actions: FloatArray | None = None
    """File policy: the (T_file, nu) open-loop actions."""
    file: str | None = None
    sha256: str | None = None
    closed_loop: Callable[[FloatArray], Any] | None = None

    def begin(self, env: gym.Env, seed: int) -> None:
        """Prepare for an episode reset with ``seed``."""
        if self.name == "random":
            env.action_space.seed(seed)
        elif self.closed_loop is not None:
            reset = getattr(self.closed_loop, "reset", None)
            if callable(reset):
                reset()

    def act(self, env: gym.Env, obs: FloatArray, k: int) -> FloatArray:
        if self.name == "zero":
            return np.zeros(self.nu)
        if self.name == "random":
            return np.asarray(env.action_space.sample(), dtype=np.float64)
        if self.actions is not None:
            return self.actions[k].copy()
        assert self.closed_loop is not None
        return np.asarray(self.closed_loop(obs), dtype=np.float64).reshape(self.nu)

    def plan(self, env: gym.Env, seed: int, n: int) -> FloatArray:
        """Open-loop policies: the actions of the first ``n`` steps of the episode of ``seed``."""
        self.begin(env, seed)
        return np.array([self.act(env, np.zeros(0), k) for k in range(n)]).reshape(n, self.nu)

    def describe(self) -> dict[str, Any]:
        out: dict[str, Any] = {"name": self.name, "open_loop": self.open_loop}
        if self.file is not None:
            out.update(
                file=self.file, sha256=self.sha256, rows=len(self.actions) if self.actions is not None else 0
            )
        if self.name == "lqr":
            out["class"] = "bikesim.control.BicyclePolicy"
        return out


def load_action_file(path: str | Path, steps: int, nu: int) -> FloatArray:
    """The ``actions`` array of an ``.npz`` file, checked: shape (T_file, nu), T_file ≥ ``steps``,
    finite.  Raises :class:`RolloutInputError` with a one-line message."""
    path = Path(path)
    name = repr(str(path))
    try:
        with np.load(path, allow_pickle=False) as npz:
            if "actions" not in npz.files:
                has = ", ".join(npz.files) or "none"
                raise RolloutInputError(f"file {name} has no 'actions' array (it has: {has})", "policy")
            actions = np.asarray(npz["actions"])
    except RolloutInputError:
        raise
    except Exception as exc:
        raise RolloutInputError(f"{name} is not a readable .npz file: {exc}", "policy") from None
    if actions.ndim != 2 or actions.shape[1] != nu:
        raise RolloutInputError(f"{name}: 'actions' must have shape (T, {nu}), got {actions.shape}", "policy")
    if not np.issubdtype(actions.dtype, np.number) or np.issubdtype(actions.dtype, np.complexfloating):
        raise RolloutInputError(
            f"{name}: 'actions' must be real numbers, got dtype {actions.dtype}", "policy"
        )
    actions = actions.astype(np.float64)
    if len(actions) < steps:
        raise RolloutInputError(
            f"{name}: 'actions' has {len(actions)} rows, fewer than the {steps} steps", "policy"
        )
    if not np.all(np.isfinite(actions)):
        raise RolloutInputError(f"{name}: 'actions' must be finite", "policy")
    return actions


def _resolve_policy(spec: str, steps: int, nu: int) -> _Policy:
    if spec in ("zero", "random"):
        return _Policy(spec, open_loop=True, nu=nu)
    if spec == "lqr":
        return _Policy("lqr", open_loop=False, nu=nu)
    path = Path(spec)
    if not path.is_file():
        raise RolloutInputError(
            f"must be {', '.join(POLICIES)} or an existing .npz action file, got {spec!r}", "policy"
        )
    actions = load_action_file(path, steps, nu)
    digest = hashlib.sha256(path.read_bytes()).hexdigest()
    return _Policy("file", open_loop=True, nu=nu, actions=actions, file=str(path), sha256=digest)


def _lqr_policy(u: BicycleEnv) -> Callable[[FloatArray], Any]:
    try:
        from bikesim.control import BicyclePolicy
    except ImportError as exc:
        raise RolloutError(f"the lqr policy needs bikesim.control, which cannot be imported: {exc}") from None
    policy: Callable[[FloatArray], Any] = BicyclePolicy(u, u.task.name)
    return policy


# -- recording --------------------------------------------------------------------------------


class _Recorder:
    """The arrays of N episodes of at most T steps, NaN-padded."""

    def __init__(self, episodes: int, steps: int, obs_dim: int, nu: int) -> None:
        self.N, self.T = episodes, steps
        self.times = np.full((episodes, steps + 1), np.nan)
        self.observations = np.full((episodes, steps + 1, obs_dim), np.nan)
        self.actions = np.full((episodes, steps, nu), np.nan)
        self.rewards = np.full((episodes, steps), np.nan)
        self.lengths = np.zeros(episodes, dtype=np.int64)
        self.terminated = np.zeros(episodes, dtype=bool)
        self.truncated = np.zeros(episodes, dtype=bool)
        self.info: dict[str, FloatArray] = {}

    def clear(self, i: int) -> None:
        for array in (self.times, self.observations, self.actions, self.rewards, *self.info.values()):
            array[i] = np.nan
        self.lengths[i], self.terminated[i], self.truncated[i] = 0, False, False

    def start(self, i: int, obs: FloatArray, info: Mapping[str, Any]) -> None:
        self.observations[i, 0] = obs
        self.times[i, 0] = info["time"]

    def step(
        self, i: int, k: int, action: FloatArray, obs: FloatArray, reward: float, info: Mapping[str, Any]
    ) -> None:
        self.actions[i, k] = action
        self.observations[i, k + 1] = obs
        self.rewards[i, k] = reward
        self.times[i, k + 1] = info["time"]
        for key, value in info.items():
            if isinstance(value, bool | int | float | np.bool_ | np.integer | np.floating):
                if key not in self.info:
                    self.info[key] = np.full((self.N, self.T), np.nan)
                self.info[key][i, k] = float(value)
        self.lengths[i] = k + 1

    def end(self, i: int, terminated: bool, truncated: bool) -> None:
        self.terminated[i], self.truncated[i] = terminated, truncated

    def arrays(self) -> dict[str, np.ndarray]:
        out: dict[str, np.ndarray] = {
            "times": self.times,
            "observations": self.observations,
            "actions": self.actions,
            "rewards": self.rewards,
            "lengths": self.lengths,
            "terminated": self.terminated,
            "truncated": self.truncated,
        }
        out.update({f"info_{key}": value for key, value in self.info.items()})
        return out


class _NoBar:
    def update(self, n: int = 1) -> None:
        del n

    def close(self) -> None:
        pass


def _progress_bar(total: int, enabled: bool) -> Any:
    """A tqdm bar on stderr, or a silent stand-in (disabled, or tqdm not installed)."""
    if not enabled:
        return _NoBar()
    try:
        from tqdm import tqdm
    except ImportError:
        return _NoBar()
    return tqdm(total=total, unit="step", file=sys.stderr, desc="bikesim rollout", dynamic_ncols=True)


class _VideoWriter:
    """Frames of episode 0 streamed to an mp4 with imageio (the ``video`` extra)."""

    def __init__(self, path: Path, fps: int) -> None:
        imageio = _import_imageio()
        self.path, self.fps, self.frames = path, fps, 0
        self._writer = imageio.get_writer(str(path), format="FFMPEG", fps=fps, ffmpeg_log_level="error")

    def add(self, env: gym.Env) -> None:
        self._writer.append_data(np.asarray(env.render()))
        self.frames += 1

    def close(self) -> None:
        self._writer.close()


def _import_imageio() -> Any:
    try:
        import imageio
        import imageio_ffmpeg  # noqa: F401  (the ffmpeg binary imageio writes mp4 with)
    except ImportError as exc:
        raise RolloutError(
            f"--video needs imageio and imageio-ffmpeg ({exc}); pip install 'bikesim[video]'"
        ) from None
    return imageio


# -- the environment --------------------------------------------------------------------------


def _prepare_gl() -> None:
    """Headless rendering: MUJOCO_GL=egl unless set, if mujoco is not imported yet (it reads
    the variable on import)."""
    if "mujoco" not in sys.modules:
        os.environ.setdefault("MUJOCO_GL", "egl")


def _make_env(env_id: str, env_kwargs: Mapping[str, Any], render_mode: str | None) -> gym.Env:
    import gymnasium as gym

    import bikesim  # noqa: F401  (registers the bikesim environments)
    from bikesim.env import BicycleEnv

    if env_id not in gym.registry:
        known = ", ".join(sorted(k for k in gym.registry if k.startswith("bikesim/")))
        raise RolloutInputError(
            f"unknown environment id {env_id!r}; the bikesim environments are: {known}", "env"
        )
    kwargs = dict(env_kwargs)
    if render_mode is not None:
        kwargs["render_mode"] = render_mode
    try:
        env = gym.make(env_id, **kwargs)
    except (TypeError, ValueError) as exc:
        raise RolloutInputError(f"cannot make {env_id!r} with {dict(env_kwargs)!r}: {exc}", "env") from None
    if not isinstance(env.unwrapped, BicycleEnv):
        env.close()
        raise RolloutInputError(f"{env_id!r} is not a bikesim environment (bikesim.env.BicycleEnv)", "env")
    return env


def _bicycle(env: gym.Env) -> BicycleEnv:
    from bikesim.env import BicycleEnv

    u = env.unwrapped
    assert isinstance(u, BicycleEnv)
    return u


def _action_bounds(u: BicycleEnv) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) of the action space, as the env holds them (float32)."""
    from gymnasium import spaces

    box = u.action_space
    assert isinstance(box, spaces.Box)
    return box.low, box.high


def _step_limit(env: gym.Env) -> int | None:
    spec = env.spec
    return None if spec is None or spec.max_episode_steps is None else int(spec.max_episode_steps)


# -- the two paths ----------------------------------------------------------------------------


@dataclass
class _Run:
    env: gym.Env
    policy: _Policy
    steps: int
    recorder: _Recorder
    bar: Any
    video: _VideoWriter | None = None
    stepped: list[int] = field(default_factory=list)
    batched: list[int] = field(default_factory=list)
    nthread: int = 0


def _step_episode(run: _Run, i: int, seed: int) -> None:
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


def _after_step(u: BicycleEnv, action: FloatArray) -> tuple[FloatArray, float, bool, dict[str, Any]]:
    """What :meth:`BicycleEnv.step` computes after its physics steps (same calls, same order),
    for the state now in ``u.sim.data`` and the clipped ``action``."""
    state = u._task_observation()
    u.task.update(state, u.sim.time)
    effort = float(np.sum((action / _action_bounds(u)[1]) ** 2))
    terms = u.task.reward_terms(state, effort)
    obs = u._observation(state)
    u._last_obs = obs
    fallen = abs(state.lean) > u.fall_lean or u._touches_ground()
    info = u._info(state, diverged=False)
    info.update({f"reward_{k}": v for k, v in terms.items()})
    return obs, float(sum(terms.values())), bool(fallen), info


def _first_bad_step(states: FloatArray, time0: float, frame_skip: int) -> int:
    """The first control step that a MuJoCo warning may have touched (``sys.maxsize`` if none).

    ``mujoco.rollout`` stops advancing a trajectory after a warning (the states repeat) and
    MuJoCo resets the data on a bad acceleration (the time drops), so the first physics
    step whose time does not increase, or whose state is not finite, marks it.
    """
    t = states[:, 0]
    previous = np.concatenate(([time0], t[:-1]))
    bad = ~np.all(np.isfinite(states), axis=1) | ~(t > previous)
    if not bad.any():
        return sys.maxsize
    b = int(np.argmax(bad))
    return 0 if b == 0 else (b - 1) // frame_skip


def _batched_episodes(run: _Run, seeds: Sequence[int]) -> None:
    """All episodes of an open-loop policy on ``mujoco.rollout``, replayed through the env."""
    import mujoco
    from mujoco import rollout as mj_rollout

    env, policy = run.env, run.policy
    u = _bicycle(env)
    sim = u.sim
    m, d = sim.model, sim.data
    fs = u.frame_skip
    full = mujoco.mjtState.mjSTATE_FULLPHYSICS
    nstate = mujoco.mj_stateSize(m, full)
    limit = _step_limit(env)
    n = run.steps if limit is None else min(run.steps, limit)
    nsub = n * fs + 1  # one more physics step shows a warning in the last one
    low, high = _action_bounds(u)
    per_episode = 8 * nsub * (nstate + m.nu)
    chunk = max(1, min(len(seeds), BATCH_MEMORY // per_episode))
    datas = [mujoco.MjData(m) for _ in range(max(1, min(os.cpu_count() or 1, chunk)))]
    run.nthread = len(datas)
    for start in range(0, len(seeds), chunk):
        episodes = list(range(start, min(len(seeds), start + chunk)))
        state0 = np.empty((len(episodes), nstate))
        warm0 = np.empty((len(episodes), m.nv))
        plans = np.empty((len(episodes), n, m.nu))
        for j, i in enumerate(episodes):
            env.reset(seed=seeds[i])
            mujoco.mj_getState(m, d, state0[j], full)
            warm0[j] = d.qacc_warmstart
            plans[j] = policy.plan(env, seeds[i], n)
        clipped = np.clip(plans, low, high)
        control = np.zeros((len(episodes), nsub, m.nu))
        control[:, : n * fs] = np.repeat(clipped, fs, axis=1)
        states, _ = mj_rollout.rollout(m, datas, state0, control, initial_warmstart=warm0)
        for j, i in enumerate(episodes):
            bad = _first_bad_step(states[j], float(state0[j, 0]), fs)
            if bad < n and (i == 0 and run.video is not None):
                _step_episode(run, i, seeds[i])  # keep the video's frames in one pass
            elif not _replay(run, i, seeds[i], states[j], plans[j], clipped[j], bad, limit):
                _step_episode(run, i, seeds[i])


def _replay(
    run: _Run,
    i: int,
    seed: int,
    states: FloatArray,
    plan: FloatArray,
    clipped: FloatArray,
    bad: int,
    limit: int | None,
) -> bool:
    """Episode ``i`` from its rolled-out ``states``; False (row cleared) if it reaches a step
    that a warning may have touched before it ends."""
    import mujoco

    env, rec = run.env, run.recorder
    u = _bicycle(env)
    sim = u.sim
    m, d = sim.model, sim.data
    fs = u.frame_skip
    full = mujoco.mjtState.mjSTATE_FULLPHYSICS
    obs, info = env.reset(seed=seed)  # the task's and the rng's state, as the stepping loop has them
    rec.clear(i)
    rec.start(i, obs, info)
    video = run.video if i == 0 else None
    if video is not None:
        video.add(env)
    terminated = truncated = False
    n = len(plan)
    for k in range(n):
        if k >= bad:
            rec.clear(i)
            return False
        mujoco.mj_setState(m, d, states[(k + 1) * fs - 1], full)
        d.ctrl[:] = clipped[k]
        sim.forward()
        obs, reward, terminated, info = _after_step(u, clipped[k])
        truncated = limit is not None and k + 1 >= limit
        rec.step(i, k, plan[k], obs, reward, info)
        if video is not None:
            video.add(env)
        if terminated or truncated:
            break
    rec.end(i, terminated, truncated)
    run.bar.update(run.steps)
    run.batched.append(i)
    return True


# -- the public API ---------------------------------------------------------------------------


@dataclass
class RolloutResult:
    """The arrays of :func:`run_rollouts` and the metadata of the JSON sidecar."""

    arrays: dict[str, np.ndarray]
    metadata: dict[str, Any]

    def summary(self) -> dict[str, Any]:
        """Episodes, mean length and return, terminations, truncations, path, run time."""
        lengths = self.arrays["lengths"]
        returns = np.nansum(self.arrays["rewards"], axis=1)
        return {
            "episodes": len(lengths),
            "steps": int(self.metadata["steps"]),
            "mean_length": float(np.mean(lengths)),
            "mean_return": float(np.mean(returns)),
            "terminated": int(np.sum(self.arrays["terminated"])),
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
    steps: int = 1000,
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
        _import_imageio()
        _prepare_gl()
    env = _make_env(env_id, kwargs, "rgb_array" if video is not None else None)
    started = time.perf_counter()
    try:
        u = _bicycle(env)
        obs_dim = int(env.observation_space.shape[0])  # type: ignore[index]
        nu = int(env.action_space.shape[0])  # type: ignore[index]
        pol = _resolve_policy(policy, steps, nu)
        if pol.name == "lqr":
            pol.closed_loop = _lqr_policy(u)
        writer: _VideoWriter | None = None
        if video is not None:
            env.reset(seed=seed)
            try:
                env.render()
            except Exception as exc:
                raise RolloutError(
                    f"--video: cannot render (MUJOCO_GL={os.environ.get('MUJOCO_GL', '')!r}; headless "
                    f"rendering needs MUJOCO_GL=egl or osmesa): {type(exc).__name__}: {exc}"
                ) from None
            writer = _VideoWriter(Path(video), int(env.metadata["render_fps"]))
        seeds = [seed + i for i in range(episodes)]
        recorder = _Recorder(episodes, steps, obs_dim, nu)
        bar = _progress_bar(episodes * steps, progress)
        run = _Run(env, pol, steps, recorder, bar, writer)
        try:
            if batch and pol.open_loop and getattr(env.unwrapped, "supports_batched_rollout", True):
                _batched_episodes(run, seeds)
            else:
                for i, s in enumerate(seeds):
                    _step_episode(run, i, s)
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
    policy: _Policy,
    seed: int,
    episodes: int,
    steps: int,
    run: _Run,
    arrays: dict[str, np.ndarray],
    wall: float,
) -> dict[str, Any]:
    u = _bicycle(env)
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
            "max_episode_steps": _step_limit(env),
            "action_low": [float(x) for x in _action_bounds(u)[0]],
            "action_high": [float(x) for x in _action_bounds(u)[1]],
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
        "observation_units": [{"name": name, "unit": unit} for name, unit, _, _ in u.observation_spec],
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


@contextlib.contextmanager
def _atomic_files(paths: Sequence[Path]) -> Iterator[dict[Path, Path]]:
    """Temporary files beside ``paths``, moved onto them (``os.replace``) if the block
    succeeds and removed if it does not."""
    temps: dict[Path, Path] = {}
    try:
        umask = os.umask(0)
        os.umask(umask)
        for path in paths:
            fd, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=f".tmp{path.suffix}")
            os.close(fd)
            os.chmod(name, 0o666 & ~umask)
            temps[path] = Path(name)
        yield temps
        for path in paths:
            os.replace(temps[path], path)
    finally:
        for temp in temps.values():
            with contextlib.suppress(FileNotFoundError):
                temp.unlink()


def _write_npz(path: Path, arrays: Mapping[str, np.ndarray]) -> None:
    with open(path, "wb") as f:
        np.savez_compressed(f, **arrays)  # type: ignore[arg-type]
        f.flush()
        os.fsync(f.fileno())


def _write_json(path: Path, payload: Mapping[str, Any]) -> None:
    with open(path, "w", encoding="utf-8") as f:
        json.dump(payload, f, indent=2, allow_nan=False)
        f.write("\n")
        f.flush()
        os.fsync(f.fileno())


def _check_output(path: Path, suffix: str, option: str) -> None:
    if path.suffix.lower() != suffix:
        raise RolloutInputError(f"must end in {suffix}, got {str(path)!r}", option)
    if not path.parent.is_dir():
        raise RolloutInputError(f"directory {str(path.parent)!r} does not exist", option)
    if path.is_dir():
        raise RolloutInputError(f"{str(path)!r} is a directory", option)


def write_rollouts(
    out: str | Path,
    env_id: str = DEFAULT_ENV,
    env_kwargs: Mapping[str, Any] | None = None,
    policy: str = "zero",
    episodes: int = 1,
    steps: int = 1000,
    seed: int = 0,
    *,
    batch: bool = True,
    video: str | Path | None = None,
    progress: bool = False,
) -> RolloutResult:
    """:func:`run_rollouts`, written to ``out`` (``.npz``), ``out.with_suffix(".json")`` and
    ``video`` (``.mp4``), each atomically: nothing is written unless the whole run succeeds."""
    out = Path(out)
    _check_output(out, ".npz", "out")
    video_path = None if video is None else Path(video)
    targets = [out, out.with_suffix(".json")]
    if video_path is not None:
        _check_output(video_path, ".mp4", "video")
        if video_path.resolve() in {t.resolve() for t in targets}:
            raise RolloutInputError(f"{str(video_path)!r} is also a data file", "video")
        targets.insert(0, video_path)
    with _atomic_files(targets) as temps:
        result = run_rollouts(
            env_id,
            env_kwargs,
            policy,
            episodes,
            steps,
            seed,
            batch=batch,
            video=None if video_path is None else temps[video_path],
            progress=progress,
        )
        result.metadata["npz"] = out.name
        if video_path is not None:
            result.metadata["video"]["file"] = video_path.name
        _write_npz(temps[out], result.arrays)
        _write_json(temps[targets[-1]], result.metadata)
    return result
