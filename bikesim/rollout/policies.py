"""The policies of a rollout: ``zero``, ``random``, ``lqr``, open-loop action files and trained
policies (``.zip``, :mod:`bikesim.rollout.trained`)."""

from __future__ import annotations

import hashlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from bikesim.rollout.errors import RolloutError, RolloutInputError

if TYPE_CHECKING:
    import gymnasium as gym

    from bikesim.envs.bicycle import BicycleEnv

FloatArray = NDArray[np.float64]

#: The built-in policies (anything else must be the path of an ``.npz`` action file or of a
#: trained policy's ``.zip``).
POLICIES = ("zero", "random", "lqr")


@dataclass
class RolloutPolicy:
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
        if self.name == "random" and _uniform_box(env.action_space):
            # What n calls of Box.sample() draw (a bounded float box: uniform(low, high) each),
            # in one call: tests/rollout/test_rollout.py holds the two equal.
            box: Any = env.action_space
            draws = box.np_random.uniform(box.low, box.high, size=(n, self.nu))
            return draws.astype(box.dtype).astype(np.float64)
        return np.array([self.act(env, np.zeros(0), k) for k in range(n)]).reshape(n, self.nu)

    def describe(self) -> dict[str, Any]:
        out: dict[str, Any] = {"name": self.name, "open_loop": self.open_loop}
        if self.name == "file":
            out.update(
                file=self.file, sha256=self.sha256, rows=len(self.actions) if self.actions is not None else 0
            )
        if self.name == "lqr":
            out["class"] = "bikesim.control.BicyclePolicy"
        if self.name == "trained":
            out.update(file=self.file, sha256=self.sha256, **getattr(self.closed_loop, "describe", dict)())
        return out


def _uniform_box(space: Any) -> bool:
    """Whether ``space`` is a float ``Box`` bounded on both sides (Box.sample: uniform draws)."""
    from gymnasium import spaces

    return isinstance(space, spaces.Box) and space.dtype.kind == "f" and bool(space.is_bounded("both"))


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


def resolve_policy(spec: str, steps: int, nu: int, obs_dim: int | None = None) -> RolloutPolicy:
    if spec in ("zero", "random"):
        return RolloutPolicy(spec, open_loop=True, nu=nu)
    if spec == "lqr":
        return RolloutPolicy("lqr", open_loop=False, nu=nu)
    path = Path(spec)
    if not path.is_file():
        raise RolloutInputError(
            f"must be {', '.join(POLICIES)}, an existing .npz action file or a trained policy's .zip, "
            f"got {spec!r}",
            "policy",
        )
    if path.suffix == ".zip":
        return trained_policy(path, nu, obs_dim)
    actions = load_action_file(path, steps, nu)
    digest = hashlib.sha256(path.read_bytes()).hexdigest()
    return RolloutPolicy("file", open_loop=True, nu=nu, actions=actions, file=str(path), sha256=digest)


def trained_policy(path: Path, nu: int, obs_dim: int | None) -> RolloutPolicy:
    """A trained policy (:func:`bikesim.rollout.trained.load_policy`), checked against the env's
    action and observation sizes."""
    from bikesim.rollout.trained import load_policy

    policy = load_policy(path)
    sizes = {"actions": (len(policy.action_low), nu), "observations": (len(policy.obs_mean), obs_dim)}
    for what, (own, env) in sizes.items():
        if env is not None and own != env:
            raise RolloutInputError(
                f"{str(path)!r} was trained on {own} {what}, this env has {env} (trained in "
                f"{policy.env_id} with {policy.env_kwargs})",
                "policy",
            )
    digest = hashlib.sha256(path.read_bytes()).hexdigest()
    return RolloutPolicy("trained", open_loop=False, nu=nu, file=str(path), sha256=digest, closed_loop=policy)


def lqr_policy(u: BicycleEnv) -> Callable[[FloatArray], Any]:
    try:
        from bikesim.control import BicyclePolicy
    except ImportError as exc:
        raise RolloutError(f"the lqr policy needs bikesim.control, which cannot be imported: {exc}") from None
    policy: Callable[[FloatArray], Any] = BicyclePolicy(u, u.task.name)
    return policy
