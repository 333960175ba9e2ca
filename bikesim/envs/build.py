"""How an environment is built from its arguments, with no simulation (:meth:`BicycleEnv.build
<bikesim.envs.bicycle.BicycleEnv.build>`): the arguments checked in order, each by its rule, the
model compiled in its contact mode, the action map from the actuators' ``ctrlrange``, the task,
and the :class:`~bikesim.envs.definition.EnvDefinition` — one procedure for every env class,
which supplies its name, defaults, render modes, observation table and three hooks
(:class:`EnvClass`)."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from bikesim.envs.config import BicycleEnvConfig
from bikesim.envs.defaults import EnvDefaults
from bikesim.envs.definition import ActionMap, EnvBuild, EnvDefinition
from bikesim.envs.disturbances import LateralPushes
from bikesim.envs.observations import Entry
from bikesim.envs.options import check_episode_options, check_frame_skip, check_render_options, speed_option
from bikesim.envs.tasks import TASKS, RewardWeights, make_task
from bikesim.mechanism.servo import PlatformServo
from bikesim.model import ModelOptions
from bikesim.parameters import WhippleParameters, resolve_parameters
from bikesim.sim.exact import CompiledScene
from bikesim.sim.modes import check_mode
from bikesim.sim.sampling import steps_per

#: An env class's model hook: (arguments, parameters, mode, options) → (compiled scene, servo).
SceneHook = Callable[
    [BicycleEnvConfig, WhippleParameters, str, ModelOptions], tuple[CompiledScene, PlatformServo | None]
]
#: An env class's actuator hook: (arguments, model) → actuator indices.
ActuatorHook = Callable[[BicycleEnvConfig, mujoco.MjModel], list[int]]


@dataclass(frozen=True)
class EnvClass:
    """What :func:`build_env` takes of an environment's class (``BicycleEnv`` and its variants)."""

    name: str
    defaults: EnvDefaults
    render_modes: Sequence[str]
    observations: tuple[Entry, ...]
    scene: SceneHook
    """The compiled model of the arguments and its mechanism servo (None without one)."""
    action_actuators: ActuatorHook
    """The actuator of each action entry, in order."""
    zeroed_actuators: ActuatorHook
    """The actuators held at zero whatever the action."""


def build_env(env: EnvClass, c: BicycleEnvConfig) -> EnvBuild:
    """The build of ``env``'s class with the arguments ``c`` (module docstring)."""
    mode = check_mode(env.defaults.mode if c.mode is None else c.mode)
    options = ModelOptions.for_timestep(  # textures only for a render mode: 5.5 MB an env
        env.defaults.timestep(mode) if c.timestep is None else c.timestep,
        textures=c.render_mode is not None,
    )
    frame_skip = c.frame_skip
    if frame_skip is None:  # the default control period, in whole steps
        frame_skip = steps_per(env.defaults.control_period, options.timestep, "frame_skip")
    if c.task not in TASKS:
        raise ValueError(f"task: must be one of {', '.join(TASKS)}, got {c.task!r}")
    pushes = LateralPushes.from_any(c.pushes)
    frame_skip = check_frame_skip(frame_skip, options.timestep)
    check_episode_options(c.target_speed, c.reset_noise_scale, c.fall_lean, c.speed_hold)
    speed_tolerance = (
        math.inf if c.speed_tolerance is None else speed_option("speed_tolerance", c.speed_tolerance)
    )
    check_render_options(c.render_mode, env.render_modes, c.camera_name)
    params = resolve_parameters(c.params)
    scene, servo = env.scene(c, params, mode, options)
    m = scene.model
    task = make_task(c.task, float(c.target_speed), RewardWeights.from_any(c.reward_weights), c.task_options)
    target_speed = float(c.target_speed)
    initial_speed = (
        target_speed if c.initial_speed is None else speed_option("initial_speed", c.initial_speed)
    )
    index = env.action_actuators(c, m)
    low, high = (  # rounded to float32: the bounds of the (float32) action space
        tuple(float(x) for x in m.actuator_ctrlrange[index, side].astype(np.float32)) for side in (0, 1)
    )
    actions = ActionMap(tuple(index), low, high, int(m.nu), tuple(env.zeroed_actuators(c, m)))
    between = tuple(name for name, on in (("pushes", pushes is not None), ("speed_hold", c.speed_hold)) if on)
    definition = EnvDefinition(
        env.name, c.arguments(), actions, env.observations, float(m.opt.timestep),
        frame_skip, target_speed, initial_speed, float(c.reset_noise_scale), float(c.fall_lean),
        speed_tolerance, between,
    )  # fmt: skip
    return EnvBuild(c, definition, scene, params, mode, options, task, pushes, servo)
