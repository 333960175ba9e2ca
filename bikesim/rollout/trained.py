"""Trained policies, loaded with one call: :func:`load_policy` (the ``rl`` extra).

A trained policy is two files side by side:

* ``NAME.zip`` — the stable-baselines3 model (``model.save``), of which only the policy's
  weights (``policy.pth``) are read;
* ``NAME.json`` — what the model needs to act in the env it was trained in (format
  :data:`POLICY_FORMAT`): the env id and its ``gymnasium.make`` keyword arguments, the
  observation normalization (stable-baselines3's ``VecNormalize`` running mean and variance,
  its ε and clip), the env's action bounds and the training run (steps, wall time, seed).

The model acts on normalized observations, ``clip((obs − mean) / sqrt(var + ε), ±clip)``,
and returns actions in [−1, 1] (it was trained through gymnasium's ``RescaleAction``);
:class:`TrainedPolicy` maps them back to the env's units (N m), so that it is called like
every other bikesim policy: ``action = policy(obs)`` on the raw observation.

Loading never runs code from the files.  stable-baselines3's ``load`` unpickles the model
file's ``data`` entry (cloudpickled spaces, schedules, policy classes), so a crafted zip
could run anything; :func:`load_policy` does not call it.  It reads ``policy.pth`` with
``torch.load(weights_only=True)`` — PyTorch's restricted unpickler, which builds tensors and
refuses every other object — and evaluates the actor, ``action_net(tanh(… tanh(W₁ z +
b₁) …))`` (the deterministic action of an SB3 ``MlpPolicy``: its default activation, tanh),
in numpy; the layer sizes come from the weights' shapes.  The JSON keeps the normalization as
numbers rather than a pickle.
"""

from __future__ import annotations

import io
import itertools
import json
import warnings
import zipfile
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from bikesim.inputfiles import InputFileError, read_small_text
from bikesim.rollout.errors import RolloutInputError

if TYPE_CHECKING:
    import gymnasium as gym

FloatArray = NDArray[np.float64]

#: Format tag of a trained policy's JSON.
POLICY_FORMAT = "bikesim-policy/1"
#: The algorithms whose deterministic action is the ``MlpPolicy`` actor :func:`read_actor` reads.
ACTOR_ALGORITHMS = ("PPO", "A2C")
#: Largest magnitude of a number in a policy's normalization or action bounds (the envs' largest
#: observation bound is 1e4, their largest action 50 N m).
MAX_POLICY_VALUE = 1e6
#: ``env_kwargs`` a policy's JSON may not set: rendering is the rollout's choice (``--video``).
POLICY_ENV_KWARGS_REFUSED = ("render_mode",)


def metadata_path(path: str | Path) -> Path:
    """The JSON that goes with the model file ``path`` (``NAME.zip`` → ``NAME.json``)."""
    return Path(path).with_suffix(".json")


def _import_torch(purpose: str) -> Any:
    try:
        import torch
    except ImportError as exc:
        raise RolloutInputError(
            f"{purpose} needs the rl extra (pip install 'bikesim[rl]'): {exc}", "policy"
        ) from None
    return torch


@dataclass(frozen=True)
class MlpActor:
    """The deterministic actor of a stable-baselines3 ``MlpPolicy``: hidden layers
    ``x ← tanh(W x + b)``, then the linear ``action_net``; float32 weights."""

    hidden: tuple[tuple[NDArray[np.float32], NDArray[np.float32]], ...]
    output: tuple[NDArray[np.float32], NDArray[np.float32]]

    @property
    def n_obs(self) -> int:
        return int((self.hidden[0][0] if self.hidden else self.output[0]).shape[1])

    @property
    def n_act(self) -> int:
        return int(self.output[0].shape[0])

    def __call__(self, z: Any) -> NDArray[np.float32]:
        x = np.asarray(z, dtype=np.float32)
        for w, b in self.hidden:
            x = np.tanh(w @ x + b)
        w, b = self.output
        return np.asarray(w @ x + b, dtype=np.float32)


#: The state-dict keys of an SB3 actor: ``mlp_extractor.policy_net.<i>.weight`` (linear layers
#: at even indices, tanh between) and ``action_net.weight``.
_HIDDEN, _OUTPUT = "mlp_extractor.policy_net.", "action_net."


def read_actor(path: Path) -> MlpActor:
    """The actor of the stable-baselines3 model file ``path``, its ``policy.pth`` read with
    PyTorch's weights-only unpickler (nothing else in the zip is read)."""
    torch = _import_torch("a trained policy")
    name = repr(str(path))
    try:
        with zipfile.ZipFile(path) as archive:
            raw = archive.read("policy.pth")
    except (OSError, KeyError, zipfile.BadZipFile) as exc:
        raise RolloutInputError(f"{name} is not a stable-baselines3 model file: {exc}", "policy") from None
    try:
        with warnings.catch_warnings():  # SB3 saves with pickle protocol 4; torch notes it
            warnings.simplefilter("ignore", UserWarning)
            state = torch.load(io.BytesIO(raw), map_location="cpu", weights_only=True)
    except Exception as exc:  # the weights-only unpickler refuses anything but tensors
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise RolloutInputError(f"{name}: policy.pth refused (weights only): {first}", "policy") from None
    if not isinstance(state, dict) or not all(isinstance(v, torch.Tensor) for v in state.values()):
        raise RolloutInputError(f"{name}: policy.pth must hold a table of tensors", "policy")
    arrays = {str(k): v.detach().cpu().numpy().astype(np.float32) for k, v in state.items()}

    def layer(prefix: str) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
        w, b = arrays.get(prefix + "weight"), arrays.get(prefix + "bias")
        if w is None or b is None or w.ndim != 2 or b.shape != (w.shape[0],):
            raise RolloutInputError(f"{name}: policy.pth has no linear layer {prefix[:-1]!r}", "policy")
        if not (np.all(np.isfinite(w)) and np.all(np.isfinite(b))):
            raise RolloutInputError(f"{name}: layer {prefix[:-1]!r} must be finite", "policy")
        return w, b

    indices = sorted({int(k[len(_HIDDEN) :].split(".")[0]) for k in arrays if k.startswith(_HIDDEN)})
    hidden = tuple(layer(f"{_HIDDEN}{i}.") for i in indices)
    output = layer(_OUTPUT)
    sizes = [w.shape for w, _ in (*hidden, output)]
    if any(a[0] != b[1] for a, b in itertools.pairwise(sizes)):
        raise RolloutInputError(f"{name}: the actor's layer sizes do not chain: {sizes}", "policy")
    return MlpActor(hidden, output)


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
    actor: MlpActor | None = None

    def normalize(self, obs: Any) -> FloatArray:
        """The observation as the model saw it in training."""
        z = (np.asarray(obs, dtype=np.float64) - self.obs_mean) / np.sqrt(self.obs_var + self.epsilon)
        return np.clip(z, -self.clip_obs, self.clip_obs)

    def __call__(self, obs: Any) -> NDArray[np.float32]:
        assert self.actor is not None
        a = np.clip(self.actor(self.normalize(obs).astype(np.float32)).astype(np.float64), -1.0, 1.0)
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


def _vector(
    meta: Mapping[str, Any], key: str, n: int, where: str, bound: float = MAX_POLICY_VALUE
) -> FloatArray:
    try:
        value = np.asarray(meta.get(key), dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        value = np.full(0, np.nan)
    if value.shape != (n,) or not np.all(np.isfinite(value)) or not np.all(np.abs(value) <= bound):
        raise RolloutInputError(
            f"{where}: {key} must be {n} finite numbers of magnitude <= {bound:g}", "policy"
        )
    return value


def _metadata(path: Path) -> dict[str, Any]:
    meta_file = metadata_path(path)
    where = repr(str(meta_file))
    if path.suffix != ".zip" or not path.is_file():
        raise RolloutInputError(
            f"a trained policy must be an existing .zip file, got {str(path)!r}", "policy"
        )
    if not meta_file.exists():
        raise RolloutInputError(
            f"{str(path)!r} has no {where} beside it (env and observation normalization)", "policy"
        )
    try:
        meta = json.loads(read_small_text(meta_file, "a policy's JSON"))
    except InputFileError as exc:
        raise RolloutInputError(str(exc), "policy") from None
    except json.JSONDecodeError as exc:
        raise RolloutInputError(f"{where} is not readable JSON: {exc}", "policy") from None
    except (RecursionError, ValueError) as exc:  # nested too deeply; too many digits
        raise RolloutInputError(f"{where} is not a policy's JSON: {type(exc).__name__}", "policy") from None
    if not isinstance(meta, dict) or meta.get("format") != POLICY_FORMAT:
        raise RolloutInputError(f"{where}: format must be {POLICY_FORMAT!r}", "policy")
    env_id, env_kwargs = meta.get("env_id"), meta.get("env_kwargs")
    if not isinstance(env_id, str) or not isinstance(env_kwargs, dict):
        raise RolloutInputError(f"{where}: env_id must be a string and env_kwargs a table", "policy")
    for key in POLICY_ENV_KWARGS_REFUSED:
        if key in env_kwargs:
            raise RolloutInputError(
                f"{where}: env_kwargs: {key} is not a setting of the policy (a rollout renders with --video)",
                "policy",
            )
    return meta


def _variance(norm: Mapping[str, Any], n: int, where: str) -> FloatArray:
    var = _vector(norm, "var", n, where)
    if np.any(var < 0):
        raise RolloutInputError(f"{where}: var must be >= 0 (a variance), got {float(var.min())!r}", "policy")
    return var


def trained_env(path: str | Path) -> tuple[str, dict[str, Any]]:
    """(env id, ``gymnasium.make`` keyword arguments) a policy was trained in, from its JSON alone."""
    meta = _metadata(Path(path))
    return meta["env_id"], dict(meta["env_kwargs"])


def load_policy(path: str | Path) -> TrainedPolicy:
    """Load ``NAME.zip`` (its actor's weights only, :func:`read_actor`) and ``NAME.json`` into a
    :class:`TrainedPolicy`; no code from either file runs.

    Raises :class:`RolloutInputError` (option ``policy``) with a one-line message when a file
    is missing or malformed, or the ``rl`` extra (PyTorch, to read the weights) is not
    installed."""
    path = Path(path)
    meta = _metadata(path)
    where = repr(str(metadata_path(path)))
    algorithm = meta.get("algorithm")
    if algorithm not in ACTOR_ALGORITHMS:
        raise RolloutInputError(
            f"{where}: algorithm must be one of {', '.join(ACTOR_ALGORITHMS)}, got {algorithm!r}", "policy"
        )
    actor = read_actor(path)
    n_obs, n_act = actor.n_obs, actor.n_act
    norm = meta.get("observation_normalization")
    if not isinstance(norm, dict):
        raise RolloutInputError(f"{where}: observation_normalization must be a table", "policy")
    epsilon, clip = norm.get("epsilon"), norm.get("clip")
    if not all(
        isinstance(x, int | float) and not isinstance(x, bool) and 0 < x <= MAX_POLICY_VALUE  # NaN fails too
        for x in (epsilon, clip)
    ):
        raise RolloutInputError(
            f"{where}: epsilon and clip must be positive numbers <= {MAX_POLICY_VALUE:g}", "policy"
        )
    low, high = _vector(meta, "action_low", n_act, where), _vector(meta, "action_high", n_act, where)
    if not np.all(low < high):
        raise RolloutInputError(f"{where}: action_low must be below action_high in every entry", "policy")
    return TrainedPolicy(
        path=path,
        env_id=meta["env_id"],
        env_kwargs=dict(meta["env_kwargs"]),
        algorithm=algorithm,
        obs_mean=_vector(norm, "mean", n_obs, where),
        obs_var=_variance(norm, n_obs, where),
        epsilon=float(epsilon),  # type: ignore[arg-type]
        clip_obs=float(clip),  # type: ignore[arg-type]
        action_low=low,
        action_high=high,
        training=dict(meta.get("training") or {}),
        actor=actor,
    )
