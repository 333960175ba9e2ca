"""The three-input LQR of the unmanned bicycle (steer and tilt torque from one design on the
linearized reference) in ``UnmannedBicycle-v0`` at 1.5 m/s, below its self-stable range."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import bikesim  # noqa: F401  (registers the environments)
from bikesim.control import ZeroPolicy
from bikesim.control.tilt_lqr import TiltLQRPolicy
from bikesim.states import UprightState

TASK = {"task": "balance", "target_speed": 1.5, "max_episode_steps": 250}


def _episode(env: gym.Env, policy, lean: float) -> tuple[bool, np.ndarray]:
    obs, _ = env.reset(seed=0, options={"initial_state": UprightState(speed=1.5, lean=lean)})
    policy.reset()
    observations, actions = [obs], []
    while True:
        action = policy(obs)
        obs, _, terminated, truncated, _ = env.step(action)
        observations.append(obs)
        actions.append(action)
        if terminated or truncated:
            return not terminated, np.array(actions)


def test_design_is_stable_and_uses_both_inputs() -> None:
    env = gym.make("bikesim/UnmannedBicycle-v0", **TASK)
    policy = TiltLQRPolicy(env)
    assert max(abs(np.linalg.eigvals(policy.closed_loop))) < 1.0
    assert np.all(policy.gain != 0.0)
    assert max(e.real for e in policy.model.eigenvalues()) > 1.0  # the open loop is unstable
    steer_only = TiltLQRPolicy(env, tilt=False)
    assert np.all(steer_only.gain[1] == 0.0) and np.all(steer_only.gain[0] != 0.0)


@pytest.mark.parametrize("lean", [0.1, -0.2])
def test_holds_a_lean_with_steer_and_tilt_and_zero_action_falls(lean: float) -> None:
    env = gym.make("bikesim/UnmannedBicycle-v0", **TASK)
    held, actions = _episode(env, TiltLQRPolicy(env), lean)
    assert held
    assert np.max(np.abs(actions[:, 2])) > 0.1  # the tilt torque is used
    unforced, _ = _episode(env, ZeroPolicy(3), lean)
    assert not unforced
