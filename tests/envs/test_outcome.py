"""A step's outcome from its motion rows: a chunk of steps at once (``StepOutcome.many``, the
batched rollouts) equals step by step (``StepOutcome.one``, ``env.step``) bit for bit, its
tasks advanced alike — heading changes and waypoints wherever they fall in a chunk."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import bikesim  # noqa: F401  (registers the environments)
from bikesim.envs.bicycle import BicycleEnv

CASES = [
    ("balance", {}),
    ("heading", {"period": 0.1}),
    ("heading", {"period": 0.02}),
    ("path", {"spacing": 0.1, "reach": 1.0, "count": 40}),
    ("path", {"spacing": 3.0, "reach": 0.9, "max_turn": 0.0}),
]


def _episode(
    env_id: str, task: str, options: dict[str, Any], steps: int
) -> tuple[BicycleEnv, np.ndarray, np.ndarray, dict[str, Any]]:
    """An env after its reset: the motion rows and clipped actions of ``steps`` small random
    steps from there, and its task's state at the reset (restored)."""
    env = gym.make(env_id, task=task, task_options=options).unwrapped
    assert isinstance(env, BicycleEnv)
    env.reset(seed=1)
    rng = np.random.default_rng(2)
    low, high = env.action_space.low, env.action_space.high  # type: ignore[attr-defined]
    actions = np.clip(rng.normal(0.0, 0.05, (steps, len(low))) * high, low, high).astype(np.float64)
    task_state = env.task.state()
    rows = []
    for a in actions:
        env.sim.data.ctrl[:] = env.control_vector(a)
        rows.append(env.sim.advance(env.frame_skip))
    env.task.set_state(task_state)
    return env, np.array(rows), actions, task_state


@pytest.mark.parametrize("env_id", ["bikesim/Bicycle-v0", "bikesim/UnmannedBicycle-v1"])
@pytest.mark.parametrize(("task", "options"), CASES)
def test_a_chunk_at_once_is_the_steps_one_by_one(env_id: str, task: str, options: dict[str, Any]) -> None:
    env, rows, actions, task_state = _episode(env_id, task, options, 90)
    one_by_one = [env._outcome.one(row.tolist(), a) for row, a in zip(rows, actions, strict=True)]
    for sizes in ([90], [1] * 5 + [85], [7, 64, 19], [3] * 30):
        env.task.set_state(task_state)
        obs: list[np.ndarray] = []
        rewards: list[np.ndarray] = []
        fallen: list[np.ndarray] = []
        info: dict[str, list[np.ndarray]] = {}
        start = 0
        for size in sizes:
            o, r, f, i = env.outcomes(rows[start : start + size], actions[start : start + size])
            obs.append(o)
            rewards.append(r)
            fallen.append(f)
            for key, values in i.items():
                info.setdefault(key, []).append(values)
            start += size
        assert np.concatenate(obs).tobytes() == np.array([s[0] for s in one_by_one]).tobytes()
        assert np.concatenate(rewards).tobytes() == np.array([s[1] for s in one_by_one]).tobytes()
        assert np.concatenate(fallen).tolist() == [s[2] for s in one_by_one]
        assert list(info) == list(one_by_one[0][3])
        for key, parts in info.items():
            expected = np.array([float(s[3][key]) for s in one_by_one])
            assert np.concatenate(parts).astype(float).tobytes() == expected.tobytes(), key
    if task != "balance":
        observations = np.array([s[0] for s in one_by_one])
        moves = np.abs(np.diff(observations[:, 7])) > 0.05
        moves |= np.diff(observations[:, 8]) > 0.05
        assert np.count_nonzero(moves) >= 2  # the targets did move within the steps
