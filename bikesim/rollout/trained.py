"""Trained policies, loaded with one call: :func:`load_policy` (the ``rl`` extra).

A trained policy is two files side by side:

* ``NAME.zip`` — the stable-baselines3 model (``model.save``);
* ``NAME.json`` — what the model needs to act in the env it was trained in (format
  :data:`POLICY_FORMAT`): the env id and its ``gymnasium.make`` keyword arguments, the
  observation normalization (stable-baselines3's ``VecNormalize`` running mean and variance,
  its ε and clip), the env's action bounds and the training run (steps, wall time, seed).

The model acts on normalized observations, ``clip((obs − mean) / sqrt(var + ε), ±clip)``,
and returns actions in [−1, 1] (it was trained through gymnasium's ``RescaleAction``);
:class:`TrainedPolicy` maps them back to the env's units (N m), so that it is called like
every other bikesim policy: ``action = policy(obs)`` on the raw observation.  The JSON keeps
the normalization as numbers rather than a pickle, so loading runs no pickled code beyond
stable-baselines3's own model file.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from bikesim.rollout.errors import RolloutInputError

if TYPE_CHECKING:
    import gymnasium as gym

FloatArray = NDArray[np.float64]

#: Format tag of a trained policy's JSON.
POLICY_FORMAT = "bikesim-policy/1"


def metadata_path(path: str | Path) -> Path:
    """The JSON that goes with the model file ``path`` (``NAME.zip`` → ``NAME.json``)."""
    return Path(path).with_suffix(".json")


def _import_sb3(purpose: str) -> Any:
    try:
        import stable_baselines3
    except ImportError as exc:
        raise RolloutInputError(
            f"{purpose} needs the rl extra (pip install 'bikesim[rl]'): {exc}", "policy"
        ) from None
    return stable_baselines3


@dataclass
class TrainedPolicy:
    """A trained policy on raw observations: ``policy(obs)`` → action [N m] (float32)."""

    path: Path
    env_id: str
    env_kwargs: dict[str, Any]
    algorithm: str
    obs_mean: FloatArray
    obs_var: FloatArray
    epsilon: float
    clip_obs: float
    action_low: FloatArray
    action_high: FloatArray
    training: dict[str, Any] = field(default_factory=dict)
    model: Any = None

    def normalize(self, obs: Any) -> FloatArray:
        """The observation as the model saw it in training."""
        z = (np.asarray(obs, dtype=np.float64) - self.obs_mean) / np.sqrt(self.obs_var + self.epsilon)
        return np.clip(z, -self.clip_obs, self.clip_obs)

    def __call__(self, obs: Any) -> NDArray[np.float32]:
        action, _ = self.model.predict(self.normalize(obs).astype(np.float32), deterministic=True)
        a = np.clip(np.asarray(action, dtype=np.float64).reshape(-1), -1.0, 1.0)
        return (self.action_low + 0.5 * (a + 1.0) * (self.action_high - self.action_low)).astype(np.float32)

    def reset(self) -> None:
        """Episode start (the policy has no state)."""

    def make_env(self, **overrides: Any) -> gym.Env:
        """The env it was trained in (``gymnasium.make(env_id, **env_kwargs)``), with ``overrides``."""
        import gymnasium as gym

        import bikesim  # noqa: F401  (registers the environments)

        return gym.make(self.env_id, **{**self.env_kwargs, **overrides})

    def describe(self) -> dict[str, Any]:
        return {
            "algorithm": self.algorithm,
            "trained_env_id": self.env_id,
            "trained_env_kwargs": self.env_kwargs,
            "training": self.training,
        }


def policy_metadata(
    env_id: str,
    env_kwargs: Mapping[str, Any],
    vecnormalize: Any,
    action_low: Any,
    action_high: Any,
    algorithm: str = "PPO",
    training: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """The JSON of a trained policy from its training set-up and ``VecNormalize`` wrapper."""
    rms = vecnormalize.obs_rms
    return {
        "format": POLICY_FORMAT,
        "algorithm": algorithm,
        "env_id": env_id,
        "env_kwargs": dict(env_kwargs),
        "observation_normalization": {
            "mean": [float(x) for x in rms.mean],
            "var": [float(x) for x in rms.var],
            "epsilon": float(vecnormalize.epsilon),
            "clip": float(vecnormalize.clip_obs),
        },
        "action_low": [float(x) for x in np.asarray(action_low, dtype=np.float64)],
        "action_high": [float(x) for x in np.asarray(action_high, dtype=np.float64)],
        "training": dict(training or {}),
    }


def save_policy(path: str | Path, model: Any, metadata: Mapping[str, Any]) -> Path:
    """Write ``path`` (the model, ``.zip``) and its JSON (:func:`policy_metadata`)."""
    path = Path(path)
    if path.suffix != ".zip":
        raise ValueError(f"path: a trained policy is a .zip file, got {str(path)!r}")
    model.save(path)
    metadata_path(path).write_text(json.dumps(dict(metadata), indent=2) + "\n")
    return path


def _vector(meta: Mapping[str, Any], key: str, n: int, where: str) -> FloatArray:
    value = np.asarray(meta.get(key), dtype=np.float64)
    if value.shape != (n,) or not np.all(np.isfinite(value)):
        raise RolloutInputError(f"{where}: {key} must be {n} finite numbers", "policy")
    return value


def _metadata(path: Path) -> dict[str, Any]:
    meta_file = metadata_path(path)
    where = repr(str(meta_file))
    if path.suffix != ".zip" or not path.is_file():
        raise RolloutInputError(
            f"a trained policy must be an existing .zip file, got {str(path)!r}", "policy"
        )
    try:
        meta = json.loads(meta_file.read_text())
    except FileNotFoundError:
        raise RolloutInputError(
            f"{str(path)!r} has no {where} beside it (env and observation normalization)", "policy"
        ) from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise RolloutInputError(f"{where} is not readable JSON: {exc}", "policy") from None
    if not isinstance(meta, dict) or meta.get("format") != POLICY_FORMAT:
        raise RolloutInputError(f"{where}: format must be {POLICY_FORMAT!r}", "policy")
    env_id, env_kwargs = meta.get("env_id"), meta.get("env_kwargs")
    if not isinstance(env_id, str) or not isinstance(env_kwargs, dict):
        raise RolloutInputError(f"{where}: env_id must be a string and env_kwargs a table", "policy")
    return meta


def trained_env(path: str | Path) -> tuple[str, dict[str, Any]]:
    """(env id, ``gymnasium.make`` keyword arguments) a policy was trained in, from its JSON alone."""
    meta = _metadata(Path(path))
    return meta["env_id"], dict(meta["env_kwargs"])


def load_policy(path: str | Path) -> TrainedPolicy:
    """Load ``NAME.zip`` and ``NAME.json`` into a :class:`TrainedPolicy`.

    Raises :class:`RolloutInputError` (option ``policy``) with a one-line message when a file
    is missing or malformed, or the ``rl`` extra is not installed."""
    path = Path(path)
    meta = _metadata(path)
    where = repr(str(metadata_path(path)))
    sb3 = _import_sb3("a trained policy")
    algorithm = meta.get("algorithm")
    cls = getattr(sb3, algorithm, None) if isinstance(algorithm, str) else None
    if cls is None or not isinstance(algorithm, str):
        raise RolloutInputError(f"{where}: unknown algorithm {algorithm!r}", "policy")
    try:
        model = cls.load(path, device="cpu")
    except Exception as exc:
        raise RolloutInputError(
            f"{str(path)!r} is not a loadable {algorithm} model: {exc}", "policy"
        ) from None
    n_obs = int(np.prod(model.observation_space.shape))
    n_act = int(np.prod(model.action_space.shape))
    norm = meta.get("observation_normalization")
    if not isinstance(norm, dict):
        raise RolloutInputError(f"{where}: observation_normalization must be a table", "policy")
    epsilon, clip = norm.get("epsilon"), norm.get("clip")
    if not all(isinstance(x, int | float) and math.isfinite(x) and x > 0 for x in (epsilon, clip)):
        raise RolloutInputError(f"{where}: epsilon and clip must be positive numbers", "policy")
    return TrainedPolicy(
        path=path,
        env_id=meta["env_id"],
        env_kwargs=dict(meta["env_kwargs"]),
        algorithm=algorithm,
        obs_mean=_vector(norm, "mean", n_obs, where),
        obs_var=_vector(norm, "var", n_obs, where),
        epsilon=float(epsilon),  # type: ignore[arg-type]
        clip_obs=float(clip),  # type: ignore[arg-type]
        action_low=_vector(meta, "action_low", n_act, where),
        action_high=_vector(meta, "action_high", n_act, where),
        training=dict(meta.get("training") or {}),
        model=model,
    )
