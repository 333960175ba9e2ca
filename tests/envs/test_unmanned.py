"""``bikesim/UnmannedBicycle-v0`` (kept unchanged): pedal, steer and tilt torques on the 4 kg
mechanism.  ``-v1`` (the load-position action) is ``test_unmanned_v1.py``."""

from __future__ import annotations

import pickle

import gymnasium as gym
import numpy as np
import pytest
import scipy.linalg
from gymnasium.utils.env_checker import check_env

import bikesim  # noqa: F401  (registers the environments)
from bikesim.control import BicyclePolicy, ZeroPolicy
from bikesim.control.unmanned import StandstillTiltController
from bikesim.envs.unmanned import UnmannedBicycleEnvV0 as UnmannedBicycleEnv
from bikesim.mechanism import MechanismParameters, Pose, available_tilt_torque, workspace_travel
from bikesim.reference.standstill import standstill_lean_model, standstill_tilt_model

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
    assert isinstance(env.unwrapped, UnmannedBicycleEnv)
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


def test_open_loop_rollouts_batch_the_unmanned_bicycle_as_stepping_does() -> None:
    """The tilt torque is realized inside mj_step (native), so open-loop episodes run through
    multithreaded mujoco.rollout and give what stepping gives, bit for bit — a random policy
    (all three torques, falls included) as well as zero action; the LQR is stepped."""
    from bikesim.rollout import run_rollouts

    for policy in ("random", "zero"):
        args: dict[str, object] = dict(policy=policy, episodes=3, steps=120, seed=4)
        batched = run_rollouts(ENV_ID, **args)  # type: ignore[arg-type]
        stepped = run_rollouts(ENV_ID, **args, batch=False)  # type: ignore[arg-type]
        assert batched.metadata["batched_episodes"] == [0, 1, 2]
        assert stepped.metadata["stepped_episodes"] == [0, 1, 2]
        assert set(batched.arrays) == set(stepped.arrays)
        for key, value in batched.arrays.items():
            np.testing.assert_array_equal(value, stepped.arrays[key], err_msg=f"{policy}: {key}")
    closed = run_rollouts(ENV_ID, policy="lqr", episodes=2, steps=50, seed=0)
    assert closed.metadata["batched_episodes"] == [] and closed.arrays["observations"].shape == (2, 51, 13)
    assert not closed.arrays["terminated"].any()


# -- standstill: locked steer, initial-lean distribution, tilt-only LQR -------------------------

STANDSTILL = {"target_speed": 0.0, "lock_steer": True, "initial_lean_range": 0.003}


def test_standstill_episodes_start_at_rest_with_a_seeded_uniform_lean() -> None:
    env = UnmannedBicycleEnv(**STANDSTILL)
    leans = []
    for seed in range(5):
        obs, _ = env.reset(seed=seed)
        assert abs(obs[0]) <= 0.003
        assert np.max(np.abs(obs[[1, 2, 3, 4]])) < 1e-9  # steer, lean rate, steer rate, speed
        leans.append(obs[0])
    assert len(set(leans)) == 5
    assert env.reset(seed=3)[0][0] == leans[3]


def test_locked_steer_ignores_the_steer_action() -> None:
    steer = np.array([0.0, 5.0, 0.0], dtype=np.float32)
    free = UnmannedBicycleEnv(target_speed=0.0, reset_noise_scale=0.0)
    locked = UnmannedBicycleEnv(target_speed=0.0, reset_noise_scale=0.0, lock_steer=True)
    free.reset(seed=0)
    locked.reset(seed=0)
    for _ in range(10):
        obs_free, *_ = free.step(steer)
        obs_locked, *_ = locked.step(steer)
    assert abs(obs_free[1]) > 0.05
    assert abs(obs_locked[1]) < 1e-6


def test_zero_tilt_ignores_the_tilt_action() -> None:
    tilt = np.array([0.0, 0.0, 20.0], dtype=np.float32)
    free = UnmannedBicycleEnv(target_speed=0.0, reset_noise_scale=0.0, lock_steer=True)
    held = UnmannedBicycleEnv(target_speed=0.0, reset_noise_scale=0.0, lock_steer=True, zero_tilt=True)
    free.reset(seed=0)
    held.reset(seed=0)
    for _ in range(10):
        obs_free, *_ = free.step(tilt)
        obs_held, _, _, _, info = held.step(tilt)
    assert abs(obs_free[10]) > 0.1  # the platform turned
    assert abs(obs_held[10]) < 1e-6
    assert info["reward_effort"] < 0  # the ignored action still costs, as with lock_steer
    assert held.action_space.shape == (3,)
    assert pickle.loads(pickle.dumps(held)).zero_tilt


def test_standstill_options_survive_pickling() -> None:
    env = UnmannedBicycleEnv(**STANDSTILL)
    env.reset(seed=1)
    copy = pickle.loads(pickle.dumps(env))
    assert copy.lock_steer and copy.initial_lean_range == 0.003
    action = np.array([0.0, 3.0, 1.0], dtype=np.float32)
    np.testing.assert_array_equal(env.step(action)[0], copy.step(action)[0])


@pytest.mark.parametrize(
    ("key", "value"),
    [("initial_lean_range", -0.1), ("initial_lean_range", 1.0), ("lock_steer", 1), ("zero_tilt", "yes")],
)
def test_bad_standstill_options_are_refused(key: str, value: object) -> None:
    with pytest.raises(ValueError, match=key):
        UnmannedBicycleEnv(**{key: value})


def test_standstill_tilt_model_extends_the_shift_model() -> None:
    env = UnmannedBicycleEnv()
    shift = standstill_lean_model(env.params, env.mechanism)
    model = standstill_tilt_model(env.params, env.mechanism)
    np.testing.assert_array_equal(model.mass, model.mass.T)
    assert model.mass[0, 0] == shift.inertia
    assert model.mass_height == pytest.approx(shift.mass_height, rel=1e-12)
    assert model.stiffness[0, 1] / model.g == pytest.approx(shift.shift_moment, rel=1e-6)
    assert model.mass[1, 1] == pytest.approx(shift.shift_inertia, rel=1e-6)
    # The shift model's coupling leaves out the branch bars' y ∂z/∂u (4e-4 relative; 1.7e-3 in
    # β_u, a difference of nearly equal terms).
    assert model.mass[0, 1] == pytest.approx(shift.coupling, rel=1e-3)
    assert model.beta[0] == pytest.approx(shift.beta, rel=3e-3)
    # Turning the platform moves the lean far less than shifting it: the bound is a third.
    travel = workspace_travel(env.mechanism, "B")
    assert 0.7 < travel < 0.8
    assert (
        0.003
        < model.recoverable_lean(travel)
        < shift.recoverable_lean(workspace_travel(env.mechanism, "u")) / 2
    )


def test_standstill_tilt_model_predicts_the_response_to_a_tilt_pulse() -> None:
    """1 N m of tilt torque for 30 ms from rest, upright, steer locked: B and the lean after
    60 ms from MuJoCo and from the linear model closed with the env's tilt realization agree to
    0.4 % (the model ignores the tyres' and the steer lock's compliance and the stroke joints'
    second-order kinematics); 2 % allowed.  At 0.25 ms steps, 10 ms per env step: the model is
    continuous, and the realization's efforts are held over each physics step."""
    env = UnmannedBicycleEnv(
        target_speed=0.0, reset_noise_scale=0.0, lock_steer=True, mode="fast", frame_skip=40
    )
    env.reset(seed=0)
    for k in range(6):
        obs, *_ = env.step(np.array([0.0, 0.0, 1.0 if k < 3 else 0.0], dtype=np.float32))
    lqr = StandstillTiltController(env)
    A, b = lqr.model.system(env.servo)
    held = np.zeros((7, 7))  # exact solution: exp([[A, b], [0, 0]] t) with the torque held
    held[:6, :6], held[:6, 6] = A, b
    x = scipy.linalg.expm(A * 0.03) @ scipy.linalg.expm(held * 0.03)[:6, 6]
    assert obs[10] == pytest.approx(x[2], rel=0.02)
    assert obs[0] == pytest.approx(x[0], rel=0.02)


@pytest.mark.parametrize("seed", [0, 2, 3])
def test_tilt_lqr_balances_at_standstill_and_zero_action_falls(seed: int) -> None:
    env = gym.make(ENV_ID, max_episode_steps=300, **STANDSTILL)
    steps, fell, obs = _run(env, StandstillTiltController(env), 300, seed=seed)
    assert (steps, fell) == (300, False)
    assert abs(obs[0]) < 5e-4 and abs(obs[1]) < 1e-4  # lean coming back, steer held
    steps, fell, _ = _run(env, ZeroPolicy(3), 300, seed=seed)
    assert fell and steps < 300


def test_standstill_configuration_passes_gymnasium_checks() -> None:
    check_env(UnmannedBicycleEnv(**STANDSTILL), skip_render_check=True)
