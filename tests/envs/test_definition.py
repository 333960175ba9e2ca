"""``env.definition``: each environment as frozen, self-checking data, which is all the batched
twin reads of it (besides the task's formulas and the model); ``env.config``: its arguments as a
dataclass, which its docstring table and pickling come from."""

from __future__ import annotations

import math
import pickle
import re
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import bikesim  # registers the environments
from bikesim.envs.bicycle import BicycleEnv
from bikesim.envs.config import TABLE_MARKER, BicycleEnvConfig, UnmannedEnvConfig, UnmannedEnvV0Config
from bikesim.envs.definition import ActionMap, EnvDefinition
from bikesim.envs.observations import OBSERVATION
from bikesim.envs.unmanned import UnmannedBicycleEnv, UnmannedBicycleEnvV0


@pytest.mark.parametrize(
    ("env_id", "kwargs"),
    [
        ("bikesim/Bicycle-v0", {}),
        ("bikesim/UnmannedBicycle-v1", {}),
        ("bikesim/UnmannedBicycle-v1", {"hands_free": True, "zero_mechanism": True}),
        ("bikesim/UnmannedBicycle-v1", {"mechanism_action": "efforts"}),
        ("bikesim/UnmannedBicycle-v0", {"lock_steer": True, "zero_tilt": True}),
    ],
)
def test_the_definition_is_what_the_env_does(env_id: str, kwargs: dict) -> None:
    env = gym.make(env_id, **kwargs).unwrapped
    spec = env.definition
    assert isinstance(spec, EnvDefinition)
    assert spec.env_class == type(env).__name__
    assert spec.dt == env.dt and spec.frame_skip == env.frame_skip
    np.testing.assert_array_equal(spec.actions.low, env.action_space.low)
    np.testing.assert_array_equal(spec.actions.high, env.action_space.high)
    np.testing.assert_array_equal(spec.observation_low, env.observation_space.low)
    action = env.action_space.sample()
    np.testing.assert_array_equal(spec.actions.ctrl(action), env.control_vector(action))
    env.reset(seed=0)
    env.step(action)  # the step writes data.ctrl in place: the action on its actuators, the held ones 0
    expected = spec.actions.ctrl(np.clip(action, spec.actions.low, spec.actions.high).astype(np.float64))
    driven = [a for a in spec.actions.actuators if a not in spec.actions.zeroed]
    np.testing.assert_array_equal(env.sim.data.ctrl[driven], expected[driven])
    np.testing.assert_array_equal(env.sim.data.ctrl[list(spec.actions.zeroed)], 0.0)
    if kwargs.get("hands_free") or kwargs.get("lock_steer"):
        assert env.sim.model.actuator("steer").id in spec.actions.zeroed
    # The env re-made from the definition's arguments is the same env.
    again = type(env)(**spec.arguments).definition
    assert again.actions == spec.actions and again.arguments == spec.arguments
    assert pickle.loads(pickle.dumps(env)).definition.actions == spec.actions


def test_the_definition_is_frozen() -> None:
    spec = gym.make("bikesim/Bicycle-v0").unwrapped.definition
    with pytest.raises(AttributeError):
        spec.frame_skip = 2  # type: ignore[misc]
    with pytest.raises(TypeError):
        spec.arguments["task"] = "path"  # type: ignore[index]


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"actuators": (0, 0)}, "must be distinct"),
        ({"actuators": (0, 5)}, r"in \[0, 2\)"),
        ({"low": (1.0, 0.0)}, "low < high"),
        ({"high": (math.inf, 1.0)}, "finite"),
        ({"low": (0.0,)}, "2 actuators with 1 lower"),
    ],
)
def test_an_inconsistent_action_map_is_refused(kwargs: dict, message: str) -> None:
    fields = {"actuators": (0, 1), "low": (-1.0, -1.0), "high": (1.0, 1.0), "nu": 2, **kwargs}
    with pytest.raises(ValueError, match=message):
        ActionMap(**fields)


def test_an_inconsistent_definition_is_refused() -> None:
    actions = ActionMap((0, 1), (-1.0, -1.0), (1.0, 1.0), 2)
    good = dict(env_class="BicycleEnv", arguments={}, actions=actions, observations=OBSERVATION,
                timestep=0.005, frame_skip=4, target_speed=5.0, initial_speed=5.0,
                reset_noise_scale=1.0, fall_lean=0.7, speed_tolerance=math.inf)  # fmt: skip
    EnvDefinition(**good)  # type: ignore[arg-type]
    for change, message in (({"frame_skip": 0}, "must be positive"), ({"fall_lean": 2.0}, "fall_lean"),
                            ({"observations": OBSERVATION + OBSERVATION[:1]}, "unique")):  # fmt: skip
        with pytest.raises(ValueError, match=message):
            EnvDefinition(**{**good, **change})  # type: ignore[arg-type]


def test_the_batched_env_reads_no_private_attribute_of_the_gymnasium_env() -> None:
    source = (Path(bikesim.__file__).parent / "mjx" / "env.py").read_text()
    assert re.findall(r"\b(?:gym_env|env)\._[a-z]\w*", source) == []


@pytest.mark.parametrize(
    ("env_class", "config_class"),
    [
        (BicycleEnv, BicycleEnvConfig),
        (UnmannedBicycleEnv, UnmannedEnvConfig),
        (UnmannedBicycleEnvV0, UnmannedEnvV0Config),
    ],
)
def test_the_arguments_are_the_config_fields(env_class: type, config_class: type) -> None:
    """Every argument is a field of the env's config; the docstring's table lists them."""
    assert env_class.config_class is config_class
    doc = env_class.__doc__
    assert TABLE_MARKER not in doc
    for name in config_class.argument_names():
        if name not in BicycleEnvConfig.argument_names() or env_class is BicycleEnv:
            assert f"| ``{name}``" in doc, name
    with pytest.raises(ValueError, match=r"^bogus: not an argument of .*; the arguments are .*camera_name"):
        env_class(bogus=1)


def test_an_env_is_made_from_its_config_and_pickled_through_it() -> None:
    config = UnmannedEnvConfig(hands_free=True, target_speed=5.5)
    env = UnmannedBicycleEnv(config)
    assert env.config is config and env.hands_free and env.target_speed == 5.5
    state = env.__getstate__()
    assert state["config"] is config
    copy = pickle.loads(pickle.dumps(env))
    assert copy.config == config
    with pytest.raises(ValueError, match="^config: give a config dataclass or keyword arguments"):
        UnmannedBicycleEnv(config, task="heading")


@pytest.mark.parametrize(
    ("env_class", "kwargs"),
    [
        (BicycleEnv, {"task": "heading"}),
        (UnmannedBicycleEnv, {"hands_free": True, "cargo": {"mass": 5, "offset": 0.2}}),
        (UnmannedBicycleEnvV0, {"lock_steer": True, "zero_tilt": True}),
    ],
)
def test_the_build_is_what_the_env_is_made_of(env_class: type[BicycleEnv], kwargs: dict) -> None:
    """``build`` (no simulation) gives the env's definition and, array for array, its model."""
    build, env = env_class.build(**kwargs), env_class(**kwargs)
    assert build.definition == env.definition
    assert type(build.task) is type(env.task) and build.task.weights == env.task.weights
    model, built = env.sim.model, build.scene.model
    for name in (
        "body_mass",
        "body_pos",
        "jnt_stiffness",
        "dof_damping",
        "actuator_ctrlrange",
        "numeric_data",
    ):
        np.testing.assert_array_equal(getattr(built, name), getattr(model, name), err_msg=name)
    assert built.opt.timestep == model.opt.timestep and built.opt.integrator == model.opt.integrator


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [({"task": "fly"}, "^task: "), ({"mechanism_action": "push"}, "^mechanism_action: "),
     ({"initial_lean_range": 2.0}, "^initial_lean_range: "), ({"colour": 1}, "colour")],
)  # fmt: skip
def test_the_build_checks_the_arguments_as_the_env(kwargs: dict, message: str) -> None:
    for make in (UnmannedBicycleEnv.build, UnmannedBicycleEnv):
        with pytest.raises(ValueError, match=message):
            make(**kwargs)
