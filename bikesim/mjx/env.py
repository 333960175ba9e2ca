"""``Bicycle-v0`` as a functional, batched environment on MJX (Brax / MuJoCo Playground style).

:class:`BatchedBicycleEnv` has pure ``reset(key) -> State`` and ``step(state, action) ->
State``, to be ``jax.jit``-ed and ``jax.vmap``-ed over thousands of bicycles.  It is made
from the same build as the gymnasium environment of the same arguments (``BicycleEnv.build``:
no gymnasium env, no simulation, nothing native compiled) — the validated options, the MuJoCo
model in its contact mode and timestep, the frame skip, the action box (the actuators'
``ctrlrange``), the task and its reward weights — and evaluates
the same task formulas (:mod:`bikesim.envs.tasks`, :func:`bikesim.envs.observations.bicycle_observation`)
on JAX arrays: one definition, two backends.  ``tests/mjx`` checks that observations,
rewards and terminations equal the gymnasium env's to 1e-9 in float64.

Random draws come from the JAX key, not from numpy's generator: a reset draws from the
same distributions as ``BicycleEnv.reset`` (initial-state noise, the heading task's
steps, the path task's waypoints) but not the same numbers; :meth:`BatchedBicycleEnv.from_gymnasium`
starts from a gymnasium env's state instead.
"""

from __future__ import annotations

from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
from mujoco import mjx

from bikesim.envs.bicycle import BicycleEnv
from bikesim.envs.config import UnmannedEnvConfig
from bikesim.envs.defaults import RESET_NOISE
from bikesim.envs.observations import bicycle_observation
from bikesim.envs.tasks import (
    HEADING_STEPS,
    ArrayOps,
    HeadingTask,
    PathTask,
    bearing_error,
    fell,
    heading_change,
    reward_terms,
    waypoint_distance,
    waypoints,
    wrap_angle,
)
from bikesim.envs.unmanned import UnmannedBicycleEnv, UnmannedBicycleEnvV0
from bikesim.mjx.physics import BatchedPhysics
from bikesim.mjx.state import PipelineState, State

#: The task formulas' operations on JAX arrays.
JAX_OPS = ArrayOps(jnp.atan2, jnp.hypot, jnp.where)
_REWARD_TERMS = ("alive", "lean", "speed", "heading", "progress", "effort")


class BatchedBicycleEnv:
    """The gymnasium ``Bicycle-v0`` of the same arguments, functional and batched on MJX.

    Parameters
    ----------
    dtype:
        ``"float64"`` (the equivalence; needs ``jax_enable_x64``) or ``"float32"`` (the speed
        on accelerators; ``docs/mjx.md`` has its drift and solver settings); ``None``: JAX's
        default (:class:`~bikesim.mjx.physics.BatchedPhysics`).
    solver_tolerance, solver_iterations:
        MuJoCo's Newton solver settings for MJX (:class:`~bikesim.mjx.physics.BatchedPhysics`).
    **kwargs:
        The arguments of :class:`bikesim.envs.BicycleEnv` (``params``, ``mode``, ``timestep``,
        ``frame_skip``, ``task``, ``target_speed``, ``initial_speed``, ``reset_noise_scale``,
        ``reward_weights``, ``fall_lean``), checked by it with its messages.

    Observation, action, reward, termination: as ``Bicycle-v0``'s docstring tables, per
    bicycle.  ``State.metrics`` holds each reward term (``reward_<term>``); ``State.info``
    the simulation time and ``diverged`` (a non-finite state: the episode ends, the
    observation is the last finite one, as the gymnasium env does; stepped on past a fall, an
    observation outside its bounds is clipped to them and ends the episode, as there too).
    Episodes do not end by time here: a time limit is the trainer's wrapper (Brax's ``EpisodeWrapper``).  A
    chosen initial state (the gymnasium env's ``reset(options={"initial_state": ...})``) is
    :meth:`~bikesim.mjx.physics.BatchedPhysics.upright` and :meth:`from_gymnasium`.
    """

    #: The gymnasium environment whose build (``gym_class.build``) and definitions this one evaluates.
    gym_class: type[BicycleEnv] = BicycleEnv

    def __init__(
        self,
        dtype: str | None = None,
        solver_tolerance: float | None = None,
        solver_iterations: int | None = None,
        **kwargs: Any,
    ) -> None:
        for key in ("render_mode", "width", "height", "camera_name"):
            if key in kwargs:
                raise ValueError(f"{key}: the batched environment does not render")
        self.build = build = self.gym_class.build(**kwargs)
        """What the gymnasium env of these arguments is made of (``BicycleEnv.build``: no
        simulation, nothing native compiled): the model MJX steps, the task and the definition."""
        self.definition = spec = build.definition
        """The gymnasium env as data (:class:`~bikesim.envs.definition.EnvDefinition`): all
        this env reads of it besides the task's formulas and the model."""
        if "pushes" in spec.between_steps:
            raise ValueError("pushes: the batched environment does not apply lateral pushes")
        if "speed_hold" in spec.between_steps:
            raise ValueError("speed_hold: the batched environment takes the pedal from the action")
        self.physics = BatchedPhysics(build.scene.model, dtype, solver_tolerance, solver_iterations)
        self.dtype = self.physics.dtype
        self.frame_skip = spec.frame_skip
        self.dt = spec.dt
        self.task = build.task
        self.target_speed = spec.target_speed
        self.initial_speed = spec.initial_speed
        self.reset_noise_scale = spec.reset_noise_scale
        self.fall_lean = spec.fall_lean
        self.speed_tolerance = spec.speed_tolerance
        self.action_low = np.array(spec.actions.low)
        self.action_high = np.array(spec.actions.high)
        self.observation_spec = spec.observations
        self.obs_low, self.obs_high = spec.observation_low, spec.observation_high

    @classmethod
    def like(cls, env: BicycleEnv, dtype: str | None = None, **solver: Any) -> BatchedBicycleEnv:
        """The batched twin of a gymnasium ``env`` (built from its constructor arguments)."""
        kwargs = {
            k: v
            for k, v in env.definition.arguments.items()
            if k not in ("render_mode", "width", "height", "camera_name")
        }
        return cls(dtype=dtype, **solver, **kwargs)

    @property
    def observation_size(self) -> int:
        return len(self.observation_spec)

    @property
    def action_size(self) -> int:
        return len(self.action_low)

    # -- the functional API ------------------------------------------------------------

    def reset(self, key: jax.Array) -> State:
        """A new episode, its randomness drawn from ``key`` (as ``BicycleEnv.reset`` draws)."""
        k_start, k_task = jax.random.split(key)
        data = self.physics.upright(*self._draw_start(k_start))
        return self._first_state(data, self._draw_task(k_task, data))

    def _draw_start(self, key: jax.Array) -> tuple[jax.Array, ...]:
        """(speed, lean, steer, lean rate, steer rate) of a new episode."""
        noise = (
            self.reset_noise_scale
            * jax.random.uniform(key, (5,), self.dtype, -1.0, 1.0)
            * jnp.asarray(RESET_NOISE, self.dtype)
        )
        return self.initial_speed + noise[0], noise[1], noise[2], noise[3], noise[4]

    def control(self, action: jax.Array) -> jax.Array:
        """``data.ctrl`` for a clipped action (``BicycleEnv.control_vector``)."""
        actions = self.definition.actions
        if actions.is_ctrl:
            return action
        ctrl = jnp.zeros(actions.nu, self.dtype).at[jnp.asarray(actions.actuators)].set(action)
        return ctrl.at[jnp.asarray(actions.zeroed, int)].set(0.0) if actions.zeroed else ctrl

    def _extra_observation(self, data: mjx.Data) -> tuple[jax.Array, ...]:
        del data
        return ()

    def from_gymnasium(self, env: BicycleEnv) -> State:
        """The state of a gymnasium ``env`` (just reset or stepped) as a :class:`State`:
        its MuJoCo state and its task's state."""
        data = mjx.fwd_position(self.physics.model, self.physics.put(env.sim.data))
        task = {
            k: jnp.asarray(v, int if k in ("count", "index") else self.dtype)
            for k, v in env.task.state().items()
        }
        return self._first_state(data, task)

    def step(self, state: State, action: jax.Array) -> State:
        """One control step (``frame_skip`` physics steps) with ``action`` [N m], clipped to
        the action box as the gymnasium env clips it.  An action of another shape than
        ``(action_size,)`` is a ``ValueError`` (when traced); a NaN or infinite one, which the
        gymnasium env refuses, ends the episode here with ``info["invalid_action"]`` = 1 and
        no control applied (nothing can be raised inside a jitted step)."""
        action = jnp.asarray(action, self.dtype)
        if action.shape != (self.action_size,):
            raise ValueError(f"action: expected shape ({self.action_size},) per env, got {action.shape}")
        invalid = ~jnp.all(jnp.isfinite(action))
        action = jnp.where(invalid, 0.0, jnp.clip(action, self.action_low, self.action_high))
        data = self.physics.control_step(state.pipeline_state.data, self.control(action), self.frame_skip)
        out = self.outcome(state, data, action)
        info = {**out.info, "invalid_action": invalid.astype(self.dtype)}
        return out.replace(done=jnp.maximum(out.done, info["invalid_action"]), info=info)

    def outcome(self, state: State, data: mjx.Data, action: jax.Array) -> State:
        """The :class:`State` after the physics steps that led to ``data`` with the (clipped)
        ``action``: the task advanced, observation, reward, termination (``BicycleEnv.outcome``)."""
        motion = self.physics.motion(data)
        task = self._update_task(state.pipeline_state.task, motion, data.time)
        effort = jnp.sum((action / self.action_high) ** 2)
        heading_error = self._heading_error(task, motion)
        distance = self._target_distance(task, motion)
        progress = jnp.zeros((), self.dtype)
        if isinstance(self.task, PathTask):
            progress = task["distance"] - distance
            task = {**task, "distance": distance}
        terms = reward_terms(
            self.task.name,
            self.task.weights,
            motion.lean,
            motion.speed,
            self.target_speed,
            heading_error,
            progress,
            effort,
        )
        entries = bicycle_observation(motion, self.target_speed, heading_error, distance)
        obs = jnp.stack([*entries, *self._extra_observation(data)])
        outside = jnp.any((obs < self.obs_low) | (obs > self.obs_high))  # past a fall: as the gym env
        obs = jnp.clip(obs, self.obs_low, self.obs_high)
        diverged = ~self.physics.finite(data)
        done = (
            fell(
                motion.lean,
                self.fall_lean,
                self.physics.touches_ground(data),
                motion.speed - self.target_speed,
                self.speed_tolerance,
            )
            | diverged
            | outside
        )
        reward = jnp.where(diverged, 0.0, sum(terms.values()))
        metrics = {f"reward_{k}": jnp.where(diverged, 0.0, v) for k, v in terms.items()}
        return State(
            pipeline_state=PipelineState(data, task),
            obs=jnp.where(diverged, state.obs, obs),
            reward=reward.astype(self.dtype),
            done=done.astype(self.dtype),
            metrics=metrics,
            info={
                "time": data.time,
                "diverged": diverged.astype(self.dtype),
                "invalid_action": jnp.zeros((), self.dtype),
            },
        )

    # -- the task on arrays ------------------------------------------------------------

    def _first_state(self, data: mjx.Data, task: dict[str, jax.Array]) -> State:
        motion = self.physics.motion(data)
        heading_error = self._heading_error(task, motion)
        distance = self._target_distance(task, motion)
        entries = bicycle_observation(motion, self.target_speed, heading_error, distance)
        obs = jnp.stack([*entries, *self._extra_observation(data)])
        zero = jnp.zeros((), self.dtype)
        return State(
            pipeline_state=PipelineState(data, task),
            obs=obs.astype(self.dtype),
            reward=zero,
            done=zero,
            metrics={f"reward_{k}": zero for k in _REWARD_TERMS},
            info={"time": data.time, "diverged": zero, "invalid_action": zero},
        )

    def _draw_task(self, key: jax.Array, data: mjx.Data) -> dict[str, jax.Array]:
        task, motion = self.task, self.physics.motion(data)
        if isinstance(task, HeadingTask):
            changes = jax.random.uniform(key, (HEADING_STEPS,), self.dtype, -task.max_change, task.max_change)
            return {
                "target": jnp.asarray(motion.yaw),
                "next_change": jnp.asarray(task.period, self.dtype),
                "count": jnp.zeros((), int),
                "changes": changes,
            }
        if isinstance(task, PathTask):
            turns = jax.random.uniform(key, (task.count - 1,), self.dtype, -task.max_turn, task.max_turn)
            xs, ys = waypoints(motion.x, motion.y, motion.yaw, turns, task.spacing, jnp)
            first = {"waypoints": jnp.stack([xs, ys], axis=1), "index": jnp.zeros((), int)}
            return {**first, "distance": self._target_distance(first, motion)}
        return {}

    def _update_task(self, task: dict[str, jax.Array], motion: Any, time: jax.Array) -> dict[str, jax.Array]:
        spec = self.task
        if isinstance(spec, HeadingTask):

            def change(carry: tuple[Any, ...]) -> tuple[Any, ...]:
                _, target, next_change, count = carry
                return heading_change(target, next_change, count, task["changes"], time, spec.period, JAX_OPS)

            first = (jnp.bool_(True), task["target"], task["next_change"], task["count"])
            _, target, next_change, count = jax.lax.while_loop(lambda c: c[0], change, first)
            return {**task, "target": target, "next_change": next_change, "count": count}
        if isinstance(spec, PathTask):
            close = self._target_distance(task, motion) < spec.reach
            advance = close & (task["index"] < spec.count - 1)
            moved = {**task, "index": task["index"] + advance.astype(task["index"].dtype)}
            return {
                **moved,
                "distance": jnp.where(advance, self._target_distance(moved, motion), task["distance"]),
            }
        return task

    def _heading_error(self, task: dict[str, jax.Array], motion: Any) -> jax.Array:
        if isinstance(self.task, HeadingTask):
            return wrap_angle(task["target"] - motion.yaw)
        if isinstance(self.task, PathTask):
            x, y = task["waypoints"][task["index"]]
            return bearing_error(x, y, motion.x, motion.y, motion.yaw, JAX_OPS)
        return jnp.zeros((), self.dtype)

    def _target_distance(self, task: dict[str, jax.Array], motion: Any) -> jax.Array:
        if isinstance(self.task, PathTask):
            x, y = task["waypoints"][task["index"]]
            return waypoint_distance(x, y, motion.x, motion.y, JAX_OPS)
        return jnp.zeros((), self.dtype)


class BatchedUnmannedBicycleEnv(BatchedBicycleEnv):
    """The gymnasium ``UnmannedBicycle-v1`` of the same arguments (``mechanism``,
    ``mechanism_action``, ``lock_steer``, ``hands_free``, ``zero_mechanism``,
    ``initial_lean_range`` included), functional and batched on MJX: pedal, steer and the
    mechanism action (three, or six with raw efforts), 13 observations (the bicycle's, then
    the platform's u, B and their rates); the servo of :mod:`bikesim.mjx.servo`."""

    gym_class: type[BicycleEnv] = UnmannedBicycleEnv

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        c = self.build.config
        assert isinstance(c, UnmannedEnvConfig)
        if c.cargo is not None:
            raise ValueError("cargo: the batched environment does not place the cargo at reset")
        if self.physics.servo is None:
            raise ValueError(
                "mechanism_action: the batched environment needs a servo ('shift' or 'rotation')"
            )

    def _draw_start(self, key: jax.Array) -> tuple[jax.Array, ...]:
        c = self.build.config
        assert isinstance(c, UnmannedEnvConfig)
        if c.initial_lean_range is None:
            return super()._draw_start(key)
        zero = jnp.zeros((), self.dtype)
        a = float(c.initial_lean_range)
        lean = jax.random.uniform(key, (), self.dtype, -a, a)
        return jnp.asarray(self.initial_speed, self.dtype), lean, zero, zero, zero

    def _extra_observation(self, data: mjx.Data) -> tuple[jax.Array, ...]:
        assert self.physics.servo is not None
        pose, rates, _ = self.physics.servo.platform(data)
        return pose[0], pose[2], rates[0], rates[2]


class BatchedUnmannedBicycleEnvV0(BatchedUnmannedBicycleEnv):
    """The gymnasium ``UnmannedBicycle-v0`` (tilt torque, 4 kg mechanism, ``zero_tilt``) on MJX."""

    gym_class = UnmannedBicycleEnvV0
