"""The model-based controllers of bikesim.control: LQR on the linear reference, and closed
loops on the MuJoCo environment (fast mode)."""

from __future__ import annotations

import math

import gymnasium
import numpy as np
import pytest

import bikesim  # noqa: F401  (registers bikesim/Bicycle-v0)
from bikesim.control import (
    BicyclePolicy,
    HeadingController,
    LQRController,
    SpeedController,
    ZeroPolicy,
    run_episode,
)
from bikesim.control import bicycle as control
from bikesim.envs.observations import OBSERVATION
from bikesim.parameters import BENCHMARK


@pytest.fixture(scope="module")
def lqr() -> LQRController:
    return LQRController(BENCHMARK)


@pytest.mark.parametrize("v", [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0])
def test_lqr_closed_loop_on_linear_reference_is_stable(lqr: LQRController, v: float) -> None:
    A, b = lqr.linear_system(v)
    closed = np.linalg.eigvals(A - np.outer(b, lqr.gains(v)))
    assert np.all(closed.real < 0.0), closed


@pytest.mark.parametrize("v", [0.2, 0.75, 2.3, 4.6, 9.9, 11.7])
def test_interpolated_and_clamped_gains_stabilize_the_design_speed(lqr: LQRController, v: float) -> None:
    """Between grid points the interpolated gains still stabilize; below 0.5 m/s the
    schedule holds the 0.5 m/s gains."""
    A, b = lqr.linear_system(max(v, 0.5))
    assert np.all(np.linalg.eigvals(A - np.outer(b, lqr.gains(v))).real < 0.0)
    if v < 0.5:
        np.testing.assert_array_equal(lqr.gains(v), lqr.K[0])


def test_gain_signs_steer_into_the_fall(lqr: LQRController) -> None:
    # T_δ = −K x: a lean to the right (φ > 0) calls for a steer torque to the right.
    for v in (2.0, 5.0, 10.0):
        assert lqr.steer_torque(v, [0.01, 0.0, 0.0, 0.0]) > 0.0


@pytest.mark.parametrize("v", [2.0, 5.0, 8.0])
def test_turn_reference_is_an_equilibrium_of_the_linear_model(lqr: LQRController, v: float) -> None:
    x_ref, t_ref = lqr.reference(v, 0.1)
    A, b = lqr.linear_system(v)
    np.testing.assert_allclose(A @ x_ref + b * t_ref, 0.0, atol=1e-12)
    assert x_ref[0] == 0.1 and x_ref[1] > 0.0  # a right turn steers right
    # at the reference the controller applies exactly the holding torque
    assert lqr.steer_torque(v, x_ref, lean_ref=0.1) == pytest.approx(t_ref)
    # below turn_min_speed the reference is ignored
    assert lqr.reference(0.8, 0.1)[1] == 0.0


def test_observation_indices_follow_the_environment() -> None:
    assert [OBSERVATION[i].key for i in control.OBS_STATE] == ["lean", "steer", "lean_rate", "steer_rate"]
    assert OBSERVATION[control.OBS_SPEED].unit == "m/s"
    assert OBSERVATION[control.OBS_HEADING_ERROR].key == "heading_error"


def test_policy_from_parameters_is_clipped() -> None:
    policy = BicyclePolicy(BENCHMARK, "balance")
    obs = np.zeros(len(OBSERVATION))
    obs[control.OBS_SPEED] = 5.0
    obs[control.OBS_LEAN] = 1.0  # far outside the linear range: saturates the steer torque
    action = policy(obs)
    assert action.dtype == np.float32 and action.shape == (2,)
    assert action[1] == pytest.approx(20.0)
    assert np.all(ZeroPolicy()(obs) == 0.0)
    with pytest.raises(ValueError, match="task"):
        BicyclePolicy(BENCHMARK, "unicycle")


def test_speed_pi_anti_windup() -> None:
    pi = SpeedController(limit=50.0, dt=0.01)
    for _ in range(10_000):  # 100 s far below the target: saturated forward
        assert pi(-10.0) == 50.0
    assert abs(pi.ki * pi.integral) <= 50.0
    # once the error reverses, the output leaves saturation at once (no wound-up integral)
    assert pi(0.5) < 50.0


def test_heading_lean_reference_signs_and_saturation() -> None:
    h = HeadingController()
    assert h.lean_reference(5.0, 0.1) > 0.0  # target to the right: lean right
    assert h.lean_reference(5.0, -0.1) < 0.0
    assert h.lean_reference(10.0, math.pi) == pytest.approx(h.lean_max)
    assert h.lean_reference(5.0, 0.1) == pytest.approx(math.atan(5.0 * h.k_psi * 0.1 / BENCHMARK.g))


def test_lqr_balances_where_zero_action_falls() -> None:
    """At 3 m/s (below the weave speed 4.29 m/s) the uncontrolled bicycle falls."""
    env = gymnasium.make("bikesim/Bicycle-v0", task="balance", target_speed=3.0)
    try:
        for seed in range(3):
            with_lqr = run_episode(env, BicyclePolicy(env), seed)
            steps = env.spec.max_episode_steps  # type: ignore[union-attr]
            assert not with_lqr.terminated and with_lqr.steps == steps
            assert with_lqr.max_abs_steer_torque < 20.0
            without = run_episode(env, ZeroPolicy(), seed)
            assert without.terminated and without.steps < steps
    finally:
        env.close()


def test_heading_step_is_tracked() -> None:
    """A 0.5 rad step of the commanded heading at 5 m/s: turn right (lean right, positive
    yaw rate) and within 0.1 rad of the target after 4 s."""
    env = gymnasium.make("bikesim/Bicycle-v0", task="heading", target_speed=5.0)
    try:
        policy = BicyclePolicy(env)
        obs, _ = env.reset(seed=0)
        policy.reset()
        task = env.unwrapped.task  # type: ignore[attr-defined]
        yaw = env.unwrapped.sim.yaw_roll_pitch()[0]  # type: ignore[attr-defined]
        task.set_state({"target": yaw + 0.5, "next_change": 1e9})  # a single step, no new targets
        leans, yaw_rates = [], []
        for _ in range(400):
            obs, _, terminated, _, _ = env.step(policy(obs))
            assert not terminated
            leans.append(obs[control.OBS_LEAN])
            yaw_rates.append(obs[control.OBS_YAW_RATE])
        assert max(leans) > 0.1 and max(yaw_rates) > 0.3
        assert abs(obs[control.OBS_HEADING_ERROR]) < 0.1
    finally:
        env.close()


def test_speed_loop_holds_the_speed() -> None:
    """Starting 0.5 m/s slow, the pedal PI loop brings the speed within 0.2 m/s of the
    target in 3 s and holds it there."""
    env = gymnasium.make("bikesim/Bicycle-v0", task="balance", target_speed=5.0, initial_speed=4.5)
    try:
        policy = BicyclePolicy(env)
        obs, _ = env.reset(seed=1)
        policy.reset()
        errors = []
        for _ in range(1000):
            obs, _, terminated, _, _ = env.step(policy(obs))
            assert not terminated
            errors.append(obs[control.OBS_SPEED_ERROR])
        assert errors[0] < -0.3
        assert np.max(np.abs(errors[300:])) < 0.2
        assert abs(errors[-1]) < 0.05
    finally:
        env.close()
