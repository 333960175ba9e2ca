"""The unmanned bicycle's LQR on steer torque and mechanism command (one design on the
linearized reference, :class:`bikesim.control.MechanismLQRPolicy`): v0's tilt torque at
1.5 m/s, v1's load position at standstill and hands-free with the heading tracked."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import bikesim  # noqa: F401  (registers the environments)
from bikesim.control import MechanismLQRPolicy, ZeroPolicy
from bikesim.control.evaluation import holds, run_episode
from bikesim.envs import make_scenario
from bikesim.states import UprightState

TASK = {"task": "balance", "target_speed": 1.5, "max_episode_steps": 250}


def _episode(env: gym.Env, policy, lean: float) -> tuple[bool, np.ndarray]:
    obs, _ = env.reset(seed=0, options={"initial_state": UprightState(speed=1.5, lean=lean)})
    policy.reset()
    actions = []
    while True:
        action = policy(obs)
        obs, _, terminated, truncated, _ = env.step(action)
        actions.append(action)
        if terminated or truncated:
            return not terminated, np.array(actions)


def test_design_is_stable_and_uses_the_inputs_asked_for() -> None:
    env = gym.make("bikesim/UnmannedBicycle-v0", **TASK)
    policy = MechanismLQRPolicy(env)
    assert max(abs(np.linalg.eigvals(policy.closed_loop))) < 1.0
    assert np.all(policy.gain != 0.0)
    assert max(e.real for e in policy.model.eigenvalues()) > 1.0  # the open loop is unstable
    steer_only = MechanismLQRPolicy(env, inputs=("steer",))
    assert np.all(steer_only.gain[1] == 0.0) and np.all(steer_only.gain[0] != 0.0)
    with pytest.raises(ValueError, match="inputs"):
        MechanismLQRPolicy(env, inputs=("pedal",))


@pytest.mark.parametrize("lean", [0.1, -0.2])
def test_v0_holds_a_lean_with_steer_and_tilt_and_zero_action_falls(lean: float) -> None:
    env = gym.make("bikesim/UnmannedBicycle-v0", **TASK)
    held, actions = _episode(env, MechanismLQRPolicy(env), lean)
    assert held
    assert np.max(np.abs(actions[:, 2])) > 0.1  # the tilt torque is used
    unforced, _ = _episode(env, ZeroPolicy(3), lean)
    assert not unforced


def test_at_standstill_the_load_balances_what_the_steer_cannot() -> None:
    """At rest with the steer free, a 5 mrad lean: the steer-and-load LQR holds it, the
    steer-only LQR (the load held centred) does not (its limit is below 1 mrad)."""
    env = make_scenario("standstill", pushes=None)
    both, steer = MechanismLQRPolicy(env), MechanismLQRPolicy(env, inputs=("steer",))
    assert holds(env, both, 0.005) and holds(env, both, -0.005)
    assert not holds(env, steer, 0.005)


def test_hands_free_the_load_follows_the_heading() -> None:
    """No steer torque at 5.5 m/s: the load-only LQR with the heading in its state brings the
    heading error of a 0.35 rad step below 0.1 rad within the second half of the period."""
    env = make_scenario("hands-free-heading", max_episode_steps=500)
    policy = MechanismLQRPolicy(env, inputs=("mechanism",), heading=True)
    assert np.all(policy.gain[0] == 0.0)
    result = run_episode(env, policy, seed=3)
    assert not result.terminated
    assert result.settled_abs_heading_error < 0.1


def test_with_the_steer_locked_the_design_holds_the_lock_and_the_load_balances() -> None:
    """``lock_steer=True`` at rest: the design model carries the lock's spring and damper (a
    design without it, on the free steer, is a different plant), the steer is refused as an
    input, and the load alone holds a 10 mrad lean (its limit 12 mrad, as with the steer free)
    that the zero action lets fall."""
    env = make_scenario("standstill", pushes=None, lock_steer=True)
    locked = MechanismLQRPolicy(env, inputs=("mechanism",))
    free = MechanismLQRPolicy(make_scenario("standstill", pushes=None), inputs=("mechanism",))
    assert max(abs(np.linalg.eigvals(locked.closed_loop))) < 1.0
    assert not np.allclose(locked.gain, free.gain)
    with pytest.raises(ValueError, match="locked"):
        MechanismLQRPolicy(env)
    assert holds(env, locked, 0.01) and holds(env, locked, -0.01)
    assert not holds(env, ZeroPolicy(3), 0.01)


def test_carrying_a_cargo_hands_free_the_integral_takes_the_heading_error_away() -> None:
    """``hands-free-carry`` (a 5 kg pannier 0.2 m off-centre, the course held): the load-only
    LQR with the heading error's integral holds the course within 0.1 rad, without the
    integral a steady error of several tenths is left, and the zero action falls."""
    env = make_scenario("hands-free-carry", max_episode_steps=500)
    with pytest.raises(ValueError, match="integral"):
        MechanismLQRPolicy(env, inputs=("mechanism",), integral=True)
    integral = MechanismLQRPolicy(env, inputs=("mechanism",), heading=True, integral=True)
    assert max(abs(np.linalg.eigvals(integral.closed_loop))) < 1.0
    held = run_episode(env, integral, seed=1)
    assert not held.terminated and held.settled_abs_heading_error < 0.1
    proportional = run_episode(env, MechanismLQRPolicy(env, inputs=("mechanism",), heading=True), seed=1)
    assert not proportional.terminated and proportional.settled_abs_heading_error > 0.3
    assert run_episode(env, ZeroPolicy(3), seed=1).terminated
