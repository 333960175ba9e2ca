"""Random bounded actions at the environments' defaults (issue #11): no divergence, before
or after a fall, and observations inside the observation space."""

from __future__ import annotations

import gymnasium as gym
import pytest

import bikesim  # noqa: F401  (registers the environments)
from bikesim.envs.registration import ENV_IDS


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_random_actions_never_diverge(env_id: str) -> None:
    """Five episodes of uniform random actions, each stepped 150 steps past its end (the
    bicycle lying on the floor, wheels released or spinning): never a diverged simulation."""
    env = gym.make(env_id).unwrapped
    env.action_space.seed(0)
    ended = 0
    for episode in range(5):
        obs, _ = env.reset(seed=episode)
        over = 0
        for _ in range(gym.spec(env_id).max_episode_steps or 500):
            obs, _, terminated, _, info = env.step(env.action_space.sample())
            assert not info["diverged"], info
            if over == 0:
                assert env.observation_space.contains(obs)
            if terminated:
                over += 1
                if over > 150:
                    break
        ended += over > 0
    assert ended >= 3  # random torques do make it fall
