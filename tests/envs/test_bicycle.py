"""bikesim/Bicycle-v0: gymnasium API conformance, determinism, rewards, bad input."""

from __future__ import annotations

import math
import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.wrappers import RescaleAction

import bikesim  # noqa: F401  (registers the environments)
from bikesim.envs.bicycle import BicycleEnv
from bikesim.envs.observations import OBSERVATION
from bikesim.parameters import ParameterError
from bikesim.sim import UprightState

ENV_ID = "bikesim/Bicycle-v0"


def _warnings_of(fn: object, *args: object, **kwargs: object) -> list[str]:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        fn(*args, **kwargs)  # type: ignore[operator]
    return [str(w.message) for w in caught]


def test_check_env_physical_units() -> None:
    """The env itself passes; its one advisory is gymnasium's advice to normalize the
    action space, which the env declines on purpose (torques in N m, issue #5 item 3)."""
    env = gym.make(ENV_ID)
    messages = _warnings_of(check_env, env.unwrapped, skip_render_check=True)
    assert len(messages) == 1 and "symmetric and normalized space" in messages[0]


def test_check_env_normalized_actions_has_no_warnings() -> None:
    env = RescaleAction(gym.make(ENV_ID).unwrapped, np.float32(-1.0), np.float32(1.0))
    messages = [
        m
        for m in _warnings_of(check_env, env, skip_render_check=True)
        if "different from the unwrapped" not in m
    ]
    assert messages == []


def test_spaces_come_from_the_model() -> None:
    env = gym.make(ENV_ID).unwrapped
    np.testing.assert_array_equal(env.action_space.low, env.sim.model.actuator_ctrlrange[:, 0])
    np.testing.assert_array_equal(env.action_space.high, env.sim.model.actuator_ctrlrange[:, 1])
    assert env.observation_space.shape == (len(OBSERVATION),)
    obs, _ = env.reset(seed=1)
    for _ in range(50):
        obs, *_ = env.step(env.action_space.sample())
        assert env.observation_space.contains(obs)


def test_rgb_array_rendering() -> None:
    env = gym.make(ENV_ID, render_mode="rgb_array", width=160, height=120)
    env.reset(seed=0)
    try:
        image = env.render()
    except Exception as exc:  # no offscreen GL on this machine
        pytest.skip(f"offscreen rendering unavailable: {exc}")
    assert image.shape == (120, 160, 3) and image.dtype == np.uint8 and image.std() > 0
    env.close()


@pytest.mark.parametrize("mode", ["fast", "exact"])
def test_same_seed_same_episode_bit_for_bit(mode: str) -> None:
    def episode(seed: int) -> np.ndarray:
        env = gym.make(ENV_ID, mode=mode, task="heading")
        obs, _ = env.reset(seed=seed)
        env.action_space.seed(seed)
        out = [obs]
        for _ in range(100):
            obs, *_ = env.step(env.action_space.sample() * 0.05)
            out.append(obs)
        return np.array(out)

    np.testing.assert_array_equal(episode(7), episode(7))
    assert not np.array_equal(episode(7), episode(8))


@pytest.mark.parametrize("task", ["balance", "heading", "path"])
def test_reward_is_the_sum_of_its_terms(task: str) -> None:
    env = gym.make(ENV_ID, task=task)
    env.reset(seed=3)
    for _ in range(30):
        _, reward, _, _, info = env.step(np.array([1.0, 0.3]))
        terms = [v for k, v in info.items() if k.startswith("reward_")]
        assert len(terms) == 6
        assert reward == sum(terms)
    for key in ("lean", "steer", "speed", "heading_error", "slip", "energy", "diverged"):
        assert key in info


def test_non_finite_action_is_an_error_and_range_is_clipped() -> None:
    env = gym.make(ENV_ID).unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action: must be finite"):
        env.step(np.array([0.0, math.nan]))
    with pytest.raises(ValueError, match="action: expected shape"):
        env.step(np.zeros(3))
    env.step(np.array([1e6, -1e6]))
    np.testing.assert_array_equal(env.sim.data.ctrl, env.action_space.high * [1, -1])


def test_bad_options_fail_at_construction(tmp_path) -> None:
    with pytest.raises(ValueError, match="^wheels: not an argument of BicycleEnv"):
        gym.make(ENV_ID, wheels=3)
    with pytest.raises(ValueError, match="^task: must be one of"):
        gym.make(ENV_ID, task="slalom")
    with pytest.raises(ValueError, match="^frame_skip"):
        gym.make(ENV_ID, frame_skip=0)
    # A timestep that does not divide the default 20 ms needs its frame skip given.
    with pytest.raises(
        ParameterError, match=r"^frame_skip: 0\.02 s is not a multiple of the timestep 0\.003 s"
    ):
        gym.make(ENV_ID, timestep=0.003)
    with pytest.raises(ValueError, match="^reward_weights: unknown term 'speeed'"):
        gym.make(ENV_ID, reward_weights={"speeed": 1.0})
    bad = tmp_path / "bike.toml"
    bad.write_text("w = 1.0\n")
    with pytest.raises(ParameterError, match="missing key"):
        gym.make(ENV_ID, params=str(bad))


def test_divergence_ends_the_episode_cleanly() -> None:
    env = gym.make(ENV_ID).unwrapped
    obs, _ = env.reset(seed=0)
    env.sim.data.qvel[0] = math.nan
    obs, _reward, terminated, truncated, info = env.step(np.zeros(2))
    assert terminated and not truncated and info["diverged"]
    assert np.all(np.isfinite(obs))


def test_a_slow_bicycle_falls_and_terminates() -> None:
    env = gym.make(ENV_ID, target_speed=1.0)
    env.reset(seed=0)
    steps = 0
    terminated = truncated = False
    while not (terminated or truncated):
        _, _, terminated, truncated, info = env.step(np.zeros(2))
        steps += 1
    assert terminated and steps < 400
    fallen_over = abs(info["lean"]) > math.pi / 4
    assert fallen_over or env.unwrapped.sim.frame_on_ground()


def test_self_stable_bicycle_runs_to_the_time_limit() -> None:
    env = gym.make(ENV_ID, target_speed=5.0)
    env.reset(seed=0)
    for _ in range(1000):
        _, _, terminated, truncated, _ = env.step(np.zeros(2))
        if terminated or truncated:
            break
    assert truncated and not terminated


def test_pickle_round_trip_continues_identically() -> None:
    env = gym.make(ENV_ID, task="path").unwrapped
    env.reset(seed=5)
    for _ in range(10):
        env.step(np.array([2.0, 0.1]))
    clone = pickle.loads(pickle.dumps(env))
    a = env.step(np.array([1.0, -0.2]))
    b = clone.step(np.array([1.0, -0.2]))
    np.testing.assert_array_equal(a[0], b[0])
    assert a[1] == b[1]


@pytest.mark.parametrize("mode", ["sync", "async"])
def test_vector_envs(mode: str) -> None:
    envs = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode=mode)
    obs, _ = envs.reset(seed=[0, 1])
    assert obs.shape == (2, len(OBSERVATION))
    for _ in range(5):
        obs, reward, _terminated, _truncated, _ = envs.step(np.zeros((2, 2)))
    assert reward.shape == (2,)
    envs.close()


def test_tasks_move_their_targets() -> None:
    env = gym.make(ENV_ID, task="heading").unwrapped
    env.reset(seed=2)
    errors = []
    for _ in range(450):  # past the first 4 s heading change
        obs, *_ = env.step(np.zeros(2))
        errors.append(obs[7])
    assert errors[0] == pytest.approx(0.0, abs=0.05) and abs(errors[-1]) > 0.01
    env = gym.make(ENV_ID, task="path").unwrapped
    obs, _ = env.reset(seed=2)
    assert obs[8] == pytest.approx(15.0, abs=0.5)  # first waypoint 15 m ahead


def test_initial_state_option() -> None:
    env = gym.make(ENV_ID).unwrapped
    obs, _ = env.reset(seed=0, options={"initial_state": UprightState(speed=4.0, lean=0.1)})
    assert obs[0] == pytest.approx(0.1) and obs[4] == pytest.approx(4.0)


def test_direct_construction_matches_make() -> None:
    a = BicycleEnv()
    b = gym.make(ENV_ID).unwrapped
    np.testing.assert_array_equal(a.reset(seed=4)[0], b.reset(seed=4)[0])


HEADLESS_CHECK = """
import gymnasium as gym
from gymnasium.utils.env_checker import check_env
import bikesim
for env_id in ("bikesim/Bicycle-v0", "bikesim/UnmannedBicycle-v1"):
    env = gym.make(env_id)
    assert env.metadata["render_modes"] == ["rgb_array"], env.metadata
    check_env(env.unwrapped)  # renders every declared mode
try:
    bikesim.envs.BicycleEnv(render_mode="human")
except ValueError as exc:
    print(exc)
"""


def test_headless_check_env_renders_and_human_is_a_clear_error() -> None:
    """Without a display, gymnasium's ``check_env`` with its render check (every declared mode
    rendered) passes instead of ending the process in GLFW's initialization, and an env made
    with ``render_mode="human"`` is a one-line error (``gymnasium.make`` instead wraps the
    ``rgb_array`` mode in its ``HumanRendering``); a subprocess, the display unset there."""
    import os
    import subprocess
    import sys

    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env.setdefault("MUJOCO_GL", "egl")
    probe = subprocess.run(
        [sys.executable, "-c", "import mujoco; mujoco.Renderer(mujoco.MjModel.from_xml_string('<mujoco/>'))"],
        env=env, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    if probe.returncode != 0:
        pytest.skip(f"offscreen rendering unavailable: {probe.stderr.strip().splitlines()[-1:]}")
    cmd = [sys.executable, "-c", HEADLESS_CHECK]
    result = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr[-2000:]
    assert "render_mode: 'human' needs a display" in result.stdout
