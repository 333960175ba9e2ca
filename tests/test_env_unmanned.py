"""``bikesim/UnmannedBicycle-v0``: pedal, steer and tilt torques on the unmanned bicycle."""

from __future__ import annotations

import pickle

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import bikesim  # noqa: F401  (registers the environments)
from bikesim.control import BicyclePolicy, ZeroPolicy
from bikesim.env_unmanned import UnmannedBicycleEnv
from bikesim.mechanism import MechanismParameters, Pose, available_tilt_torque

ENV_ID = "bikesim/UnmannedBicycle-v0"


def _run(env: gym.Env, policy, steps: int, seed: int = 0) -> tuple[int, bool, np.ndarray]:
    obs, _ = env.reset(seed=seed)
    for k in range(steps):
        obs, _, terminated, truncated, _ = env.step(policy(obs))
        if terminated or truncated:
            return k + 1, terminated, obs
    return steps, False, obs


def test_passes_gymnasium_checks() -> None:
    env = gym.make(ENV_ID)
    check_env(env.unwrapped, skip_render_check=True)
    assert env.observation_space.shape == (13,)


def test_tilt_range_is_what_the_actuators_deliver() -> None:
    env = UnmannedBicycleEnv()
    m = MechanismParameters()
    tilt = available_tilt_torque(m, Pose(0.0, 0.0, 0.0), (m.m_platform + m.m_load) * env.params.g)
    assert env.action_space.shape == (3,)
    assert env.action_space.high[2] == pytest.approx(tilt, rel=1e-6)
    assert env.action_space.low[2] == pytest.approx(-tilt, rel=1e-6)
    assert env.action_space.high[:2].tolist() == [50.0, 20.0]


def test_lqr_policy_balances_and_zero_action_falls() -> None:
    env = gym.make(ENV_ID, target_speed=3.0, max_episode_steps=500)
    steps, fell, obs = _run(env, BicyclePolicy(env), 500)
    assert (steps, fell) == (500, False)
    assert abs(obs[9]) < 1e-3 and abs(obs[10]) < 1e-3  # a zero tilt command keeps the platform level
    steps, fell, _ = _run(env, ZeroPolicy(3), 500)
    assert fell and steps < 500


def test_tilt_torque_turns_the_platform_and_leans_the_frame_the_other_way() -> None:
    env = UnmannedBicycleEnv(target_speed=0.0, reset_noise_scale=0.0)
    env.reset(seed=0)
    for _ in range(5):
        obs, *_ = env.step(np.array([0.0, 0.0, 10.0], dtype=np.float32))
    assert obs[10] > 0.05  # B: right end down
    assert obs[0] < -1e-3  # the reaction leans the bicycle left


def test_seeded_episodes_and_pickled_copies_are_bit_identical() -> None:
    action = np.array([1.0, 0.5, 2.0], dtype=np.float32)
    a, b = UnmannedBicycleEnv(), UnmannedBicycleEnv()
    a.reset(seed=3)
    b.reset(seed=3)
    for _ in range(3):
        a.step(action)
        b.step(action)
    copy = pickle.loads(pickle.dumps(a))
    np.testing.assert_array_equal(a.step(action)[0], copy.step(action)[0])
    b.step(action)
    np.testing.assert_array_equal(a.step(action)[0], b.step(action)[0])


def test_nan_action_is_refused() -> None:
    env = UnmannedBicycleEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(np.array([0.0, np.nan, 0.0]))


def test_rollouts_step_the_unmanned_bicycle_instead_of_batching() -> None:
    from bikesim.rollout import run_rollouts

    result = run_rollouts(ENV_ID, policy="lqr", episodes=2, steps=50, seed=0)
    assert result.metadata["batched_episodes"] == []
    assert result.arrays["observations"].shape == (2, 51, 13)
    assert not result.arrays["terminated"].any()
