"""The environments keep their own contract (issue #13 item 4): reset options and render
arguments are checked, rendering says how to get a GL backend, and long random-action runs
stay inside the observation space without a divergence or a MuJoCo warning."""

from __future__ import annotations

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import bikesim  # noqa: F401  (registers the environments)
from bikesim.envs.registration import ENV_IDS
from bikesim.states import UprightState
from bikesim.validation.stress import random_action_stress


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"speed": -1.0}, r"options: unknown key 'speed'; the keys are initial_state"),
        ({"initial_state": {"speed": 3.0, "yaw_rate": 1.0}}, r"unknown field 'yaw_rate'"),
        ({"initial_state": "upright"}, r"must be an UprightState or a dict, got str"),
        ({"initial_state": {"speed": -1.0}}, r"speed: must be in \[0, 100\] m/s"),
        ({"initial_state": UprightState(speed=3.0, lean=1.0)}, r"lean: must satisfy \|lean\| < fall_lean"),
        ({"initial_state": UprightState(speed=3.0, lean_rate=1e9)}, r"lean_rate: must satisfy"),
        ({"initial_state": {"speed": float("nan")}}, r"speed: must be a finite number"),
        ("initial_state", r"options: must be a dict"),
    ],
)
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_bad_reset_options_are_refused(env_id: str, options, message: str) -> None:
    env = gym.make(env_id).unwrapped
    with pytest.raises(ValueError, match=message):
        env.reset(seed=0, options=options)


def test_initial_state_as_a_dict() -> None:
    env = gym.make("bikesim/Bicycle-v0")
    obs, _ = env.reset(seed=0, options={"initial_state": {"speed": 3.0, "lean": 0.1}})
    assert obs[0] == pytest.approx(0.1) and obs[4] == pytest.approx(3.0)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [({"width": 0}, "width"), ({"height": 10_000}, "height"), ({"width": 2.5}, "width"),
     ({"initial_speed": -1.0}, "initial_speed")],
)  # fmt: skip
def test_bad_render_size_and_speed(kwargs, name: str) -> None:
    with pytest.raises(ValueError, match=f"^{name}: must be"):
        gym.make("bikesim/Bicycle-v0", **kwargs)


def test_rendering_without_a_backend_says_how_to_set_one(monkeypatch: pytest.MonkeyPatch) -> None:
    def no_gl(*_args, **_kwargs):
        raise mujoco.FatalError("gladLoadGL error")

    monkeypatch.setattr(mujoco, "Renderer", no_gl)
    env = gym.make("bikesim/Bicycle-v0", render_mode="rgb_array")
    env.reset(seed=0)
    with pytest.raises(RuntimeError, match=r"MUJOCO_GL=egl \(Debian: libegl1\) or MUJOCO_GL=osmesa"):
        env.render()


@pytest.mark.parametrize("env_id", ["bikesim/UnmannedBicycle-v1", "bikesim/UnmannedBicycle-v0"])
def test_short_random_action_run_keeps_the_contract(env_id: str) -> None:
    result = random_action_stress(env_id, "exact", 2000)
    assert (result.outside_space, result.diverged, result.mujoco_warnings) == (0, 0, 0)
    assert result.falls > 5


@pytest.mark.slow
@pytest.mark.parametrize("mode", ["exact", "fast"])
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_a_hundred_thousand_random_steps_keep_the_contract(env_id: str, mode: str) -> None:
    result = random_action_stress(env_id, mode, 100_000)
    assert (result.outside_space, result.diverged, result.mujoco_warnings) == (0, 0, 0), result.as_dict()
    assert result.falls > 100
    assert max(result.largest_ratio.values()) <= 1.0
    assert np.isfinite(list(result.largest_ratio.values())).all()


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (
            {"bogus": 1, "zz": 2},
            r"^bogus: not an argument of \w+ \(unknown: bogus, zz\); the arguments are .*frame_skip",
        ),
        ({"reward_weights": 5}, r"^reward_weights: must be None, a RewardWeights or a dict"),
        (
            {"frame_skip": 10**9},
            r"^frame_skip: must be an integer in \[1, 200\] \(a control period of at most 1 s",
        ),
        ({"frame_skip": 0}, r"^frame_skip: must be an integer"),
        ({"frame_skip": True}, r"^frame_skip: must be an integer"),
        ({"timestep": 1e-300}, r"^timestep: must be in \[1e-06, 0.1\] s"),
    ],
)
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_bad_constructor_arguments_name_the_argument(env_id: str, kwargs, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        gym.make(env_id, **kwargs)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_stepping_on_past_a_fall_keeps_observations_in_the_space(env_id: str) -> None:
    """Without a reset after a fall, full pedal drives the speed past its ±200 m/s bound: the
    observation is clipped to the space and every such step is terminated."""
    env = gym.make(env_id, max_episode_steps=-1).unwrapped
    env.reset(seed=0)
    box = env.observation_space
    action = env.action_space.high.copy()
    outside = 0
    for _ in range(3000):
        obs, _, terminated, _, info = env.step(action)
        assert box.contains(obs)
        if info["speed"] > box.high[4]:
            outside += 1
            assert terminated
    assert outside > 0, "the run never left the space: the test would not test the clipping"
