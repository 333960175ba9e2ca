"""Gymnasium environment of the Whipple–Carvallo bicycle (``bikesim/Bicycle-v0``).

Physics from :mod:`bikesim.sim`, task (targets, rewards) from :mod:`bikesim.envs.tasks`,
observation table from :mod:`bikesim.envs.observations`."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from bikesim.envs.build import EnvClass, build_env
from bikesim.envs.config import BicycleEnvConfig, with_argument_table
from bikesim.envs.defaults import BICYCLE, PUSH_HORIZON, RESET_NOISE, EnvDefaults
from bikesim.envs.definition import EnvBuild
from bikesim.envs.disturbances import PushSchedule
from bikesim.envs.observations import OBSERVATION, Entry, observation_index
from bikesim.envs.options import (
    SceneView,
    initial_state_option,
    render_modes,
    render_size,
)
from bikesim.envs.outcome import StepOutcome, nan_info
from bikesim.envs.speed_loop import SpeedController
from bikesim.mechanism.servo import PlatformServo
from bikesim.model import ModelOptions, build_scene_spec
from bikesim.parameters import WhippleParameters
from bikesim.sim.exact import CompiledScene, compile_scene
from bikesim.sim.physics import SimulationDiverged
from bikesim.sim.simulation import Simulation
from bikesim.states import UprightState

FloatArray = NDArray[np.float64]
#: The speed error's entry in the observation (``speed_hold`` reads it).
_SPEED_ERROR = observation_index("speed_error")


_RESET_NOISE = np.array(RESET_NOISE)


class BicycleEnv(gym.Env[FloatArray, NDArray[np.float32]]):
    """The benchmark bicycle of Meijaard et al. (2007) in MuJoCo, driven by pedal and steer torques.

    ## Description

    The Whipple–Carvallo bicycle (rigid rider, knife-edge wheels rolling without slip)
    built from a parameter set (default: the Meijaard 2007 benchmark), simulated by
    :class:`bikesim.sim.Simulation` in the ``exact`` contact mode by default (knife-edge
    constraints, RK4 at 5 ms: lean within 1e-9 rad of the reference over the Fig. 4 run)
    or the ``fast`` one (MuJoCo soft contacts at 0.25 ms; ~5e-4 rad); the defaults are
    measured choices (:mod:`bikesim.envs.defaults`).  Angles and rates follow Meijaard's
    signs: lean and steer positive to the right, heading ψ positive turning right.

    ## Action Space

    ``Box(low, high, (2,), float32)`` from the actuators' ``ctrlrange``; torques in N m.
    Out-of-range actions are clipped to the range (as MuJoCo does); NaN or infinite
    actions raise ``ValueError``.

    | Num | Action                                         | Min | Max | Actuator | Unit |
    |-----|------------------------------------------------|-----|-----|----------|------|
    | 0   | pedal torque on the rear wheel (forward > 0)   | -50 | 50  | pedal    | N m  |
    | 1   | steer torque between frame and fork (right > 0)| -20 | 20  | steer    | N m  |

    ## Observation Space

    ``Box((9,), float64)``:

    | Num | Observation                                    | Unit  | Range      |
    |-----|------------------------------------------------|-------|------------|
    | 0   | lean φ                                         | rad   | ±π/2       |
    | 1   | steer δ, wrapped to (−π, π]                    | rad   | ±π         |
    | 2   | lean rate φ̇                                    | rad/s | ±100       |
    | 3   | steer rate δ̇                                   | rad/s | ±1000      |
    | 4   | forward speed v (rear wheel spin × r_R)        | m/s   | ±200       |
    | 5   | speed error v − target speed                   | m/s   | ±400       |
    | 6   | yaw rate ψ̇                                     | rad/s | ±100       |
    | 7   | heading error, target − ψ wrapped (0: balance) | rad   | ±π         |
    | 8   | distance to the next waypoint (path; else 0)   | m     | [0, 1e4]   |

    ## Rewards

    Dense, per control step, the sum of the terms of :mod:`bikesim.envs.tasks`
    (``alive``, ``lean``, ``speed``, ``heading``, ``progress``, ``effort``); each term is in
    ``info`` as ``reward_<term>`` and ``reward == sum`` of them exactly.

    ## Tasks

    * ``balance`` — stay upright at the target speed;
    * ``heading`` — track a commanded heading that steps every 4 s;
    * ``path`` — follow waypoints 15 m apart on the ground.
    ``task_options``: ``heading``'s ``period`` [s], ``max_change`` [rad] (4 s, 45°); ``path``'s
    ``spacing``, ``reach`` [m], ``max_turn`` [rad], ``count`` (15 m, 2 m, 40°, 50).

    ## Disturbances

    ``pushes={"impulse": J, "interval": T}``: sideways pushes on the rear frame at its centre of
    mass, impulses uniform in ±J [N s] held over one control step, T s apart on average, drawn
    at reset (:class:`~bikesim.envs.disturbances.LateralPushes`; such an env is never batched).

    ## Starting State

    Upright running at ``initial_speed`` (default: the target speed) plus uniform noise of
    ``reset_noise_scale`` × (0.1 m/s, 0.02 rad, 0.02 rad, 0.1 rad/s, 0.1 rad/s) on speed,
    lean, steer, lean rate and steer rate — always on the rolling constraints (pitch,
    height and dependent velocities solved).

    ## Episode End

    * Termination: |lean| > ``fall_lean``, any frame, fork or rider geom touching the
      ground, the speed more than ``speed_tolerance`` from the target (when given), or a
      diverged simulation (``info["diverged"] = True``; the observation then
      is the last finite one); stepped on past a fall, an observation outside its bounds
      (clipped to them: observations stay in the space).
    * Truncation: ``max_episode_steps`` (10 s at the default control period: 500 steps of
      20 ms, through gymnasium's ``TimeLimit``).

    ## Info

    ``lean``, ``steer``, ``speed``, ``heading_error``, ``slip`` (max tyre slip speed,
    m/s), ``energy`` (J), ``diverged``, ``time`` and the ``reward_<term>`` entries.

    ## Arguments

    <the argument table>

    ``width`` and ``height`` are in [1, 8192].  The arguments are the fields of
    :class:`~bikesim.envs.config.BicycleEnvConfig` (``env.config``; ``BicycleEnv(config)`` takes one).
    Any other argument, or a value outside its rule, is a ``ValueError`` that starts with the
    argument's name.

    ## Version History

    * v0: pedal, steer torques; 3 tasks.  After 0.1.0: exact, 5 ms, 20 ms (was fast, 0.25 ms × 40);
      ``pushes``, ``task_options``, ``speed_tolerance`` and ``speed_hold`` added (their defaults
      change nothing).
    """

    metadata = {"render_modes": render_modes(), "render_fps": 100}  # noqa: RUF012 (gymnasium's convention)
    #: (name, unit, low, high) of each observation, in order.
    observation_spec: tuple[Entry, ...] = OBSERVATION
    #: The motion row's entries (:data:`bikesim.sim.layout.MOTION`) after the bicycle's observations.
    observation_rows: tuple[int, ...] = ()
    #: Whether open-loop episodes may run batched (:mod:`bikesim.rollout.batched`: no per-step Python).
    supports_batched_rollout = True
    #: Default contact mode, control period and timesteps (:mod:`bikesim.envs.defaults`).
    defaults: EnvDefaults = BICYCLE

    #: The constructor arguments' dataclass (:mod:`bikesim.envs.config`).
    config_class: type[BicycleEnvConfig] = BicycleEnvConfig

    def __init__(self, config: BicycleEnvConfig | None = None, **arguments: Any) -> None:
        config = self._config(config, arguments)
        self.config = config
        """The constructor arguments (:mod:`bikesim.envs.config`): pickling re-makes the env from them."""
        self._setup(self.build(config))

    @classmethod
    def _config(cls, config: BicycleEnvConfig | None, arguments: Mapping[str, Any]) -> BicycleEnvConfig:
        if config is None:
            return cls.config_class.from_arguments(arguments, cls.__name__)
        if arguments or not isinstance(config, BicycleEnvConfig):
            raise ValueError("config: give a config dataclass or keyword arguments, not both")
        return config

    @classmethod
    def build(cls, config: BicycleEnvConfig | None = None, **arguments: Any) -> EnvBuild:
        """This env's arguments (a config or keywords), each checked by its rule, made into
        its compiled model, definition and task (:class:`~bikesim.envs.definition.EnvBuild`)
        with no simulation: nothing native is compiled or loaded.  The env wraps the model in
        a :class:`~bikesim.sim.Simulation`; its batched twin (:mod:`bikesim.mjx.env`) is
        made from the same build."""
        env = EnvClass(
            cls.__name__, cls.defaults, cls.metadata["render_modes"], tuple(cls.observation_spec),
            cls._scene, cls._action_actuators, cls._zeroed_actuators,
        )  # fmt: skip
        return build_env(env, cls._config(config, arguments))

    def _setup(self, b: EnvBuild) -> None:
        """Make the env from its build: the simulation of its model, the spaces, the episode's state."""
        spec, c = b.definition, b.config
        self.definition = spec
        """This env as data (:class:`~bikesim.envs.definition.EnvDefinition`): what its batched
        twin is built from."""
        self.params, self.pushes, self.task = b.params, b.pushes, b.task
        """The bicycle, the lateral pushes (:mod:`bikesim.envs.disturbances`) or None, the task."""
        self.speed_tolerance = spec.speed_tolerance
        """Terminate when the speed is more than this from the target [m/s] (inf: never)."""
        self.speed_hold = c.speed_hold
        self.sim = self._simulation(b)
        self._ctrl = self.sim.data.ctrl  # a view bound once (each attribute access makes one)
        self.frame_skip, self.dt = spec.frame_skip, self.sim.timestep * spec.frame_skip
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.dt)}
        self.weights = self.task.weights
        self.target_speed, self.initial_speed = spec.target_speed, spec.initial_speed
        self.reset_noise_scale, self.fall_lean = spec.reset_noise_scale, spec.fall_lean
        actions = spec.actions
        self._actions = actions
        self._action_is_ctrl = actions.is_ctrl  # a bool: the step's hot path
        self._action_box = spaces.Box(
            low=np.array(actions.low, np.float32), high=np.array(actions.high, np.float32), dtype=np.float32
        )
        self._action_low, self._action_high = self._action_box.low, self._action_box.high
        self._action_bounds = (self._action_low.tolist(), self._action_high.tolist())
        self.action_space = self._action_box
        self.observation_space = spaces.Box(
            low=spec.observation_low, high=spec.observation_high, dtype=np.float64
        )
        self._outcome = StepOutcome(
            self.task, self.target_speed, self.fall_lean, self.speed_tolerance,
            self._action_bounds[1], self.observation_space.low, self.observation_space.high,
            self.observation_rows,
        )  # fmt: skip
        """The step's outcome from the simulation's motion rows (:mod:`bikesim.envs.outcome`)."""
        self._last_obs = np.zeros(len(self.observation_spec))
        self._pushes = PushSchedule()
        self._speed_loop = SpeedController(float(self._action_high[0]), self.dt) if c.speed_hold else None
        if spec.between_steps:
            self.supports_batched_rollout = False  # applied between steps
        self.render_mode = c.render_mode
        self._view = SceneView(c.render_mode, *render_size(c.width, c.height), c.camera_name)

    # -- gymnasium API -----------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[FloatArray, dict]:
        super().reset(seed=seed)
        rng = self.np_random
        noise = (self.reset_noise_scale * rng.uniform(-1.0, 1.0, 5) * _RESET_NOISE).tolist()
        state = initial_state_option(options, self.fall_lean) or UprightState(
            self.initial_speed + noise[0], noise[1], noise[2], noise[3], noise[4]
        )
        self._prepare_episode(rng)
        self.sim.set_upright(state)
        obs, info = self._outcome.first(self.sim.motion_row(), rng)
        self._pushes = self.pushes.draw(rng, PUSH_HORIZON) if self.pushes is not None else PushSchedule()
        if self._speed_loop is not None:
            self._speed_loop.reset()
        self._last_obs = obs
        return obs, info

    def step(self, action: Any) -> tuple[FloatArray, float, bool, bool, dict]:
        box = self._action_box
        if isinstance(action, np.ndarray) and action.shape == box.shape and action.dtype.kind == "f":
            values = action.tolist()  # what a policy gives: the float conversions below, at less cost
        else:
            a = np.asarray(action, dtype=np.float64).reshape(-1)
            if a.shape != box.shape:
                raise ValueError(f"action: expected shape {box.shape}, got {np.shape(action)}")
            values = a.tolist()
        if not all(map(math.isfinite, values)):
            raise ValueError(f"action: must be finite, got {values}")
        # np.clip's rounding, on a few floats (numpy's calls cost more than the arithmetic)
        clipped = [min(max(x, lo), hi) for x, lo, hi in zip(values, *self._action_bounds, strict=True)]
        try:
            row = self._actuate(clipped)
        except SimulationDiverged:
            return self._last_obs.copy(), 0.0, True, False, nan_info(self.sim.time)
        obs, reward, fallen, info = self._outcome.one(row, clipped)
        self._last_obs = obs
        if self.render_mode == "human":
            self.render()
        return obs, reward, fallen, False, info

    def outcome(self, action: FloatArray) -> tuple[FloatArray, float, bool, dict[str, Any]]:
        """What :meth:`step` returns after its physics steps — observation, reward, whether it
        fell, info — for the state now in ``sim.data`` and the clipped ``action``; advances the
        task (:meth:`~bikesim.envs.outcome.StepOutcome.one` of :meth:`Simulation.motion_row`)."""
        obs, reward, fallen, info = self._outcome.one(self.sim.motion_row(), action)
        self._last_obs = obs
        return obs, reward, fallen, info

    def outcomes(
        self, rows: FloatArray, actions: FloatArray
    ) -> tuple[FloatArray, FloatArray, NDArray[np.bool_], dict[str, FloatArray]]:
        """:meth:`outcome` of consecutive steps at once, from their motion rows (the batched
        rollouts; :meth:`~bikesim.envs.outcome.StepOutcome.many`); advances the task."""
        return self._outcome.many(rows, actions)

    def render(self) -> Any:
        """``rgb_array``: an (height, width, 3) uint8 image from the tracking camera
        (headless with ``MUJOCO_GL=egl`` or ``osmesa``); ``human``: MuJoCo's passive
        viewer window, synced at each step (needs a display)."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        self.sim.forward()
        return self._view.render(self.sim.model, self.sim.data)

    def close(self) -> None:
        self._view.close()

    # -- pickling (subprocess vector envs) -----------------------------------------------

    def __getstate__(self) -> dict[str, Any]:
        return {
            "config": self.config,
            "sim": self.sim.get_state(),
            "np_random": self._np_random,
            "task": self.task.state(),
            "last_obs": self._last_obs,
            "pushes": self._pushes,
            "speed_loop": None if self._speed_loop is None else self._speed_loop.integral,
        }

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__init__(state["config"])  # type: ignore[misc]
        self.sim.set_state(state["sim"])
        self._np_random = state["np_random"]
        self.task.set_state(state["task"])
        self._last_obs = state["last_obs"]
        self._pushes = state["pushes"]
        if self._speed_loop is not None:
            self._speed_loop.integral = state["speed_loop"]

    # -- hooks for variants (the unmanned bicycle) -----------------------------------------

    @classmethod
    def _scene(
        cls, c: BicycleEnvConfig, params: WhippleParameters, mode: str, options: ModelOptions
    ) -> tuple[CompiledScene, PlatformServo | None]:
        """The compiled model of the env's arguments, and its mechanism servo (here None)."""
        return compile_scene(build_scene_spec(params, options), mode), None

    def _simulation(self, b: EnvBuild) -> Simulation:
        """The simulation of the build's model."""
        return Simulation(b.params, mode=b.mode, options=b.options, scene=b.scene)

    def _prepare_episode(self, rng: np.random.Generator) -> None:
        """Set up the model for a new episode before the initial state is placed (draws from
        ``rng`` after the initial-state noise; the unmanned bicycle places its cargo here)."""
        del rng

    @classmethod
    def _action_actuators(cls, c: BicycleEnvConfig, model: mujoco.MjModel) -> list[int]:
        """The actuator of each action, in order (here every actuator: pedal, steer)."""
        del c
        return list(range(model.nu))

    @classmethod
    def _zeroed_actuators(cls, c: BicycleEnvConfig, model: mujoco.MjModel) -> list[int]:
        """The actuators held at zero whatever the action (here none)."""
        del c, model
        return []

    def control_vector(self, action: FloatArray) -> FloatArray:
        """``data.ctrl`` for a (clipped) action, shape (..., nu) for actions (..., n_action):
        each action on its actuator, any other control zero (:meth:`ActionMap.ctrl`; the
        unmanned bicycle's mechanism actuators are driven by its native tilt realization, which
        overwrites theirs at every physics step)."""
        return self.definition.actions.ctrl(action)

    def _actuate(self, action: list[float]) -> list[float]:
        """Apply a (clipped) action for one control step (``frame_skip`` physics steps), and
        the pushes that fall due within it; the motion row of the state reached."""
        if self._speed_loop is not None:  # the pedal from the speed error at the step's start
            action = [self._speed_loop(float(self._last_obs[_SPEED_ERROR])), *action[1:]]
        if self._action_is_ctrl:
            self._ctrl[:] = action
        else:
            self._actions.write(self._ctrl, action)
        impulse = self._pushes.due(self.sim.time, self.dt) if self.pushes is not None else 0.0
        if not impulse:
            return self.sim.advance(self.frame_skip)
        self.sim.push(impulse / self.dt)
        self.sim.step(self.frame_skip)
        self.sim.push(0.0)
        return self.sim.motion_row()


BicycleEnv.__doc__ = with_argument_table(BicycleEnv.__doc__, BicycleEnvConfig)
