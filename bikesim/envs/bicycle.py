"""Gymnasium environment of the Whipple–Carvallo bicycle (``bikesim/Bicycle-v0``).

Physics from :mod:`bikesim.sim`, task (targets, rewards) from :mod:`bikesim.envs.tasks`,
observation table from :mod:`bikesim.envs.observations`."""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from bikesim.envs.observations import OBSERVATION
from bikesim.envs.tasks import TASKS, Observation, RewardWeights, make_task
from bikesim.model import ModelOptions, names
from bikesim.parameters import WhippleParameters, resolve_parameters
from bikesim.sim.modes import DEFAULT_MODE, check_mode
from bikesim.sim.physics import SimulationDiverged
from bikesim.sim.simulation import Simulation
from bikesim.states import UprightState

FloatArray = NDArray[np.float64]


class BicycleEnv(gym.Env[FloatArray, NDArray[np.float32]]):
    """The benchmark bicycle of Meijaard et al. (2007) in MuJoCo, driven by pedal and steer torques.

    ## Description

    The Whipple–Carvallo bicycle (rigid rider, knife-edge wheels rolling without slip)
    built from a parameter set (default: the Meijaard 2007 benchmark), simulated by
    :class:`bikesim.sim.Simulation` in the ``fast`` contact mode (MuJoCo contacts) or the
    ``exact`` one (knife-edge constraints).  Angles and rates follow Meijaard's signs:
    lean and steer positive to the right, heading ψ positive turning right.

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
    | 1   | steer δ                                        | rad   | ±π         |
    | 2   | lean rate φ̇                                    | rad/s | ±100       |
    | 3   | steer rate δ̇                                   | rad/s | ±100       |
    | 4   | forward speed v (rear wheel spin × r_R)        | m/s   | ±100       |
    | 5   | speed error v − target speed                   | m/s   | ±200       |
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

    ## Starting State

    Upright running at ``initial_speed`` (default: the target speed) plus uniform noise of
    ``reset_noise_scale`` × (0.1 m/s, 0.02 rad, 0.02 rad, 0.1 rad/s, 0.1 rad/s) on speed,
    lean, steer, lean rate and steer rate — always on the rolling constraints (pitch,
    height and dependent velocities solved).

    ## Episode End

    * Termination: |lean| > ``fall_lean``, any frame, fork or rider geom touching the
      ground, or a diverged simulation (``info["diverged"] = True``; the observation then
      is the last finite one).
    * Truncation: ``max_episode_steps`` (1000 control steps = 10 s by default, through
      gymnasium's ``TimeLimit``).

    ## Info

    ``lean``, ``steer``, ``speed``, ``heading_error``, ``slip`` (max tyre slip speed,
    m/s), ``energy`` (J), ``diverged``, ``time`` and the ``reward_<term>`` entries.

    ## Arguments

    | Argument            | Default     | Meaning                                                 |
    |---------------------|-------------|---------------------------------------------------------|
    | ``params``          | "benchmark" | preset name, .toml/.json path, or WhippleParameters     |
    | ``mode``            | "fast"      | contact mode: "fast" or "exact"                          |
    | ``timestep``        | 0.00025     | physics timestep [s]                                    |
    | ``frame_skip``      | 40          | physics steps per control step (100 Hz by default)      |
    | ``task``            | "balance"   | "balance", "heading" or "path"                          |
    | ``target_speed``    | 5.0         | [m/s]                                                   |
    | ``initial_speed``   | None        | [m/s]; None = target speed                              |
    | ``reset_noise_scale`` | 1.0       | scale of the initial-state noise                        |
    | ``reward_weights``  | defaults    | dict or RewardWeights                                   |
    | ``fall_lean``       | π/4         | termination lean [rad]                                  |
    | ``render_mode``     | None        | "rgb_array" or "human"                                  |
    | ``width``, ``height`` | 640, 480  | render size [px]                                        |
    | ``camera_name``     | "track"     | "track" (follows the bicycle) or "side"                 |

    ## Version History

    * v0: initial version (pedal and steer torques; balance, heading and path tasks).
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 100}  # noqa: RUF012 (gymnasium's convention)
    #: (name, unit, low, high) of each observation, in order.
    observation_spec: tuple[tuple[str, str, float, float], ...] = OBSERVATION
    #: Whether open-loop episodes may run through ``mujoco.rollout`` (no per-step Python).
    supports_batched_rollout = True

    def __init__(
        self,
        params: WhippleParameters | str = "benchmark",
        mode: str = DEFAULT_MODE,
        timestep: float | None = None,
        frame_skip: int = 40,
        task: str = "balance",
        target_speed: float = 5.0,
        initial_speed: float | None = None,
        reset_noise_scale: float = 1.0,
        reward_weights: RewardWeights | dict[str, float] | None = None,
        fall_lean: float = math.pi / 4,
        render_mode: str | None = None,
        width: int = 640,
        height: int = 480,
        camera_name: str = names.TRACKING_CAMERA,
    ) -> None:
        self._init_kwargs: dict[str, Any] = dict(
            params=params,
            mode=mode,
            timestep=timestep,
            frame_skip=frame_skip,
            task=task,
            target_speed=target_speed,
            initial_speed=initial_speed,
            reset_noise_scale=reset_noise_scale,
            reward_weights=reward_weights,
            fall_lean=fall_lean,
            render_mode=render_mode,
            width=width,
            height=height,
            camera_name=camera_name,
        )
        check_mode(mode)
        if task not in TASKS:
            raise ValueError(f"task: must be one of {', '.join(TASKS)}, got {task!r}")
        if not (isinstance(frame_skip, int) and frame_skip >= 1):
            raise ValueError(f"frame_skip: must be an integer >= 1, got {frame_skip!r}")
        for key, value in (
            ("target_speed", target_speed),
            ("reset_noise_scale", reset_noise_scale),
            ("fall_lean", fall_lean),
        ):
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
                raise ValueError(f"{key}: must be a finite number >= 0, got {value!r}")
        if not 0 < fall_lean < math.pi / 2:
            raise ValueError(f"fall_lean: must be in (0, pi/2), got {fall_lean!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode: must be one of {self.metadata['render_modes']}, got {render_mode!r}"
            )
        self.params = resolve_parameters(params)
        options = ModelOptions() if timestep is None else ModelOptions(timestep=timestep)
        self.sim = self._make_simulation(mode, options)
        m = self.sim.model
        self.frame_skip = frame_skip
        self.dt = self.sim.timestep * frame_skip
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.dt)}
        self.weights = RewardWeights.from_any(reward_weights)
        self.task = make_task(task, float(target_speed), self.weights)
        self.target_speed = float(target_speed)
        self.initial_speed = self.target_speed if initial_speed is None else float(initial_speed)
        self.reset_noise_scale = float(reset_noise_scale)
        self.fall_lean = float(fall_lean)
        low, high = self._action_bounds()
        self._action_box = spaces.Box(
            low=low.astype(np.float32), high=high.astype(np.float32), dtype=np.float32
        )
        self.action_space = self._action_box
        obs_low = np.array([o[2] for o in self.observation_spec])
        obs_high = np.array([o[3] for o in self.observation_spec])
        self.observation_space = spaces.Box(low=obs_low, high=obs_high, dtype=np.float64)
        self._floor = m.geom(names.FLOOR).id
        self._body_geoms = [i for i in range(m.ngeom) if m.geom_group[i] == 2]  # frame, fork, rider
        self._last_obs = np.zeros(len(self.observation_spec))
        self.render_mode = render_mode
        self._renderer: Any = None
        self._render_size = (width, height)
        self._camera = camera_name
        if camera_name not in (names.TRACKING_CAMERA, names.SIDE_CAMERA):
            raise ValueError(f"camera_name: must be {names.TRACKING_CAMERA!r} or {names.SIDE_CAMERA!r}")

    # -- gymnasium API -----------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[FloatArray, dict]:
        super().reset(seed=seed)
        rng = self.np_random
        noise = self.reset_noise_scale * rng.uniform(-1.0, 1.0, 5) * np.array([0.1, 0.02, 0.02, 0.1, 0.1])
        speed = self.initial_speed + noise[0]
        if options and "initial_state" in options:
            state = options["initial_state"]
        else:
            state = UprightState(
                speed=speed, lean=noise[1], steer=noise[2], lean_rate=noise[3], steer_rate=noise[4]
            )
        self.sim.set_upright(state)
        obs_state = self._task_observation()
        self.task.reset(rng, obs_state)
        obs = self._observation(obs_state)
        self._last_obs = obs
        return obs, self._info(obs_state, diverged=False)

    def step(self, action: Any) -> tuple[FloatArray, float, bool, bool, dict]:
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        box = self._action_box
        if a.shape != box.shape:
            raise ValueError(f"action: expected shape {box.shape}, got {np.shape(action)}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action: must be finite, got {a.tolist()}")
        low, high = box.low, box.high
        a = np.clip(a, low, high)
        diverged = False
        try:
            self._actuate(a)
        except SimulationDiverged:
            diverged = True
        if diverged:
            info = {
                "diverged": True,
                "time": self.sim.time,
                "lean": math.nan,
                "steer": math.nan,
                "speed": math.nan,
                "heading_error": math.nan,
                "slip": math.nan,
                "energy": math.nan,
            }
            info.update(
                {f"reward_{k}": 0.0 for k in ("alive", "lean", "speed", "heading", "progress", "effort")}
            )
            return self._last_obs.copy(), 0.0, True, False, info
        state = self._task_observation()
        self.task.update(state, self.sim.time)
        effort = float(np.sum((a / high) ** 2))
        terms = self.task.reward_terms(state, effort)
        obs = self._observation(state)
        self._last_obs = obs
        fallen = abs(state.lean) > self.fall_lean or self._touches_ground()
        info = self._info(state, diverged=False)
        info.update({f"reward_{k}": v for k, v in terms.items()})
        if self.render_mode == "human":
            self.render()
        return obs, float(sum(terms.values())), bool(fallen), False, info

    def render(self) -> Any:
        """``rgb_array``: an (height, width, 3) uint8 image from the tracking camera
        (headless with ``MUJOCO_GL=egl`` or ``osmesa``); ``human``: MuJoCo's passive
        viewer window, synced at each step (needs a display)."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        m, d = self.sim.model, self.sim.data
        self.sim.forward()
        if self.render_mode == "human":
            if self._renderer is None:
                from mujoco import viewer

                self._renderer = viewer.launch_passive(m, d)
            self._renderer.sync()
            return None
        if self._renderer is None:
            width, height = self._render_size
            m.vis.global_.offwidth = max(m.vis.global_.offwidth, width)
            m.vis.global_.offheight = max(m.vis.global_.offheight, height)
            self._renderer = mujoco.Renderer(m, height=height, width=width)
        self._renderer.update_scene(d, camera=self._camera)
        return self._renderer.render()

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    # -- pickling (subprocess vector envs) -----------------------------------------------

    def __getstate__(self) -> dict[str, Any]:
        return {
            "kwargs": self._init_kwargs,
            "sim": self.sim.get_state(),
            "np_random": self._np_random,
            "task": self.task.state(),
            "last_obs": self._last_obs,
        }

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__init__(**state["kwargs"])  # type: ignore[misc]
        self.sim.set_state(state["sim"])
        self._np_random = state["np_random"]
        self.task.set_state(state["task"])
        self._last_obs = state["last_obs"]

    # -- hooks for variants (the unmanned bicycle) -----------------------------------------

    def _make_simulation(self, mode: str, options: ModelOptions) -> Simulation:
        return Simulation(self.params, mode=mode, options=options)

    def _action_bounds(self) -> tuple[FloatArray, FloatArray]:
        """The action box: the actuators' ``ctrlrange``."""
        m = self.sim.model
        return m.actuator_ctrlrange[:, 0], m.actuator_ctrlrange[:, 1]

    def _actuate(self, action: FloatArray) -> None:
        """Apply a (clipped) action for one control step (``frame_skip`` physics steps)."""
        self.sim.data.ctrl[:] = action
        self.sim.step(self.frame_skip)

    def _extra_observation(self) -> list[float]:
        return []

    # -- helpers -------------------------------------------------------------------------

    def _task_observation(self) -> Observation:
        sim = self.sim
        yaw, lean, _ = sim.yaw_roll_pitch()
        yaw_rate, lean_rate, _ = sim.yaw_roll_pitch_rates()
        x, y = sim.ground_position()
        return Observation(
            lean=lean,
            steer=sim.steer(),
            lean_rate=lean_rate,
            steer_rate=sim.steer_rate(),
            speed=sim.forward_speed(),
            yaw=yaw,
            yaw_rate=yaw_rate,
            x=x,
            y=y,
        )

    def _observation(self, s: Observation) -> FloatArray:
        return np.array(
            [
                s.lean,
                s.steer,
                s.lean_rate,
                s.steer_rate,
                s.speed,
                s.speed - self.target_speed,
                s.yaw_rate,
                self.task.heading_error(s),
                self.task.target_distance(s),
                *self._extra_observation(),
            ]
        )

    def _touches_ground(self) -> bool:
        m, d = self.sim.model, self.sim.data
        return any(mujoco.mj_geomDistance(m, d, g, self._floor, 0.01, None) <= 0.0 for g in self._body_geoms)

    def _info(self, s: Observation, diverged: bool) -> dict[str, Any]:
        return {
            "lean": s.lean,
            "steer": s.steer,
            "speed": s.speed,
            "heading_error": self.task.heading_error(s),
            "slip": float(np.max(self.sim.slip_speeds())),
            "energy": self.sim.energy(),
            "diverged": diverged,
            "time": self.sim.time,
        }
