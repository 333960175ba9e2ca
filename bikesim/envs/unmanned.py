"""Gymnasium environments of the unmanned bicycle (``bikesim/UnmannedBicycle-v1``, and ``-v0``)."""

from __future__ import annotations

import dataclasses
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np

from bikesim.envs.bicycle import BicycleEnv, FloatArray
from bikesim.envs.config import BicycleEnvConfig, UnmannedEnvConfig, UnmannedEnvV0Config, with_argument_table
from bikesim.envs.defaults import UNMANNED, EnvDefaults
from bikesim.envs.definition import EnvBuild
from bikesim.envs.disturbances import Cargo
from bikesim.envs.observations import UNMANNED_OBSERVATION
from bikesim.envs.outcome import PLATFORM_OBSERVATION
from bikesim.envs.scenarios import SCENARIO_ENV_ID, scenario
from bikesim.mechanism import MECHANISM_PRESETS, MechanismParameters, PlatformServo, rotation_servo
from bikesim.mechanism.parameters import PROTOTYPE
from bikesim.model import ModelOptions, names
from bikesim.model.unmanned import MECHANISM_ACTUATORS
from bikesim.parameters import WhippleParameters
from bikesim.reference.standstill import load_shift_servo
from bikesim.reference.unmanned import frozen_parameters
from bikesim.sim.exact import CompiledScene
from bikesim.sim.simulation import Simulation
from bikesim.sim.unmanned import COMMAND_ACTUATOR, MechanismJoints, UnmannedSimulation, unmanned_scene
from bikesim.sim.unmanned import lock_steer as lock_steer_joint
from bikesim.states import UprightState

#: What the mechanism action can be (``mechanism_action``): the load's lateral position
#: (default), the tilt torque on the platform (``UnmannedBicycle-v0``'s), or the four raw efforts.
MECHANISM_ACTIONS = ("shift", "rotation", "efforts")


def make_servo(kind: str, params: WhippleParameters, mechanism: MechanismParameters) -> PlatformServo | None:
    """The servo of a mechanism action (None for ``"efforts"``, driven directly)."""
    if kind == "shift":
        return load_shift_servo(params, mechanism)
    if kind == "rotation":
        return rotation_servo(mechanism, params.g)
    return None


class UnmannedBicycleEnv(BicycleEnv):
    """The riderless bicycle carrying a load on the 2-RHR mechanism, driven by pedal and steer
    torques and the mechanism: by default the load's lateral position.

    Everything of :class:`bikesim.envs.bicycle.BicycleEnv` (tasks, rewards, termination, info,
    rendering, arguments), with the unmanned bicycle (default parameters: the riderless
    ``crescendo`` preset; mechanism: :class:`bikesim.mechanism.MechanismParameters`).

    ## Action Space

    ``Box(low, high, (3,), float32)`` (``(6,)`` with ``mechanism_action="efforts"``).  Pedal
    and steer torques [N m] come from their actuators' ``ctrlrange``.  The mechanism action
    (``mechanism_action``) is realized at every physics step through the four mechanism
    actuators (τ_ψ₁, τ_ψ₂, F_δ₁, F_δ₂) by a :class:`~bikesim.mechanism.servo.PlatformServo`
    (native code inside ``mj_step``; minimum-norm efforts within their limits):

    * ``"shift"`` (default): the commanded **lateral position of the load** — the platform
      shift u [m], positive to the right — within ±U, 95 % of the workspace's travel along u
      (U = 0.176 m for the prototype, 0.120 m for the light 4 kg set).  The platform is
      servoed there, level and at its height (each pose coordinate critically damped at
      ω = 25 rad/s on its own inertia:
      :func:`~bikesim.mechanism.servo.shift_servo`).  The frame feels, at the base joints, the
      servo's reaction while the load accelerates (≈ −(m_platform + m_load) ü sideways at the
      mount, leaning the frame away from the shift) and the load's weight carried at u (a lean
      moment ≈ (m_platform + m_load) g u towards the shift).  At rest the reaction wins: a step
      to the right leans the bicycle left (``docs/results/load_servo_response.md``; a step of
      the whole travel settles in 0.35 s, the motors at their limit).
    * ``"rotation"``: the tilt torque on the platform about the crossbar axis [N m] (positive:
      right end down), ±91.3 N m for the prototype (±34.2 N m for the light set: what the
      actuators deliver at the nominal pose while holding the load), its position held by a task-space
      PD and its rotation centred by 30 N m/rad, 3 N m s/rad (``UnmannedBicycle-v0``'s action:
      :func:`~bikesim.mechanism.servo.rotation_servo`); the frame feels the reaction only
      while the platform turns.
    * ``"efforts"``: the raw actuator efforts (τ_ψ₁, τ_ψ₂ [N m], F_δ₁, F_δ₂ [N]) on their
      actuators' ``ctrlrange`` (±``torque_limit``, ±``force_limit``), for research: nothing
      holds the load but what the policy commands.

    | Num | Action                                       | Min  | Max | Actuator(s)               | Unit   |
    |-----|----------------------------------------------|------|-----|---------------------------|--------|
    | 0   | pedal torque on the rear wheel (forward > 0) | -50  | 50  | pedal                     | N m    |
    | 1   | steer torque, frame to fork (right > 0)      | -20  | 20  | steer                     | N m    |
    | 2   | shift: load position u (right > 0)           | -U   | U   | the four, by the servo    | m      |
    | 2   | rotation: tilt torque (right end down > 0)   | -T   | T   | the four, by the servo    | N m    |
    | 2–5 | efforts: τ_ψ₁, τ_ψ₂, F_δ₁, F_δ₂              | -lim | lim | tau_psi1 … force_delta2   | N m, N |

    ## Observation Space

    ``Box((13,), float64)``: the 9 observations of ``Bicycle-v0``, then

    | Num | Observation                                    | Unit  | Range   |
    |-----|------------------------------------------------|-------|---------|
    | 9   | platform shift u (right > 0)                   | m     | ±1      |
    | 10  | platform rotation B (right end down > 0)       | rad   | ±π      |
    | 11  | platform shift rate u̇                          | m/s   | ±100    |
    | 12  | platform rotation rate Ḃ                       | rad/s | ±1000   |

    ## Arguments

    Those of ``Bicycle-v0`` (``params`` defaults to ``"crescendo"``; the defaults of ``mode``,
    ``timestep`` and ``frame_skip`` are measured choices too: exact mode, 5 ms, 4 steps per
    env step, 20 ms; :mod:`bikesim.envs.defaults`), plus

    <the argument table>

    ``lock_steer=True`` stiffens the steer joint into a lock (:func:`bikesim.sim.unmanned.lock_steer`:
    its ``STEER_LOCK_STIFFNESS`` = 2·10⁴ N m/rad and ``STEER_LOCK_DAMPING`` = 200 N m s/rad
    towards δ = 0, MuJoCo joint stiffness and damping, the damper integrated implicitly;
    ≈ 45 Hz on the front assembly's 0.25 kg m² about the steer axis), with the steer torque
    set to zero.  ``hands_free=True`` sets the steer torque to zero and leaves the steer free
    (riding no-hands: the fork steers itself).  In both, the ignored steer action still counts
    in the ``effort`` reward term.

    ``zero_mechanism=True`` keeps the action space but applies a zero command (the load held
    centred under ``"shift"``, no torque under ``"rotation"``; not defined for ``"efforts"``,
    where zero efforts drop the load): the ablation of the mechanism studies — the same env
    and task without the mechanism input.

    With ``initial_lean_range=a`` the episode starts at exactly ``initial_speed`` (default the
    target speed), steer zero, zero rates and a lean drawn uniformly from [−a, a] (the other
    reset noise off).

    ``cargo={"mass": 8, "offset": 0.2}`` fixes a cargo box (a pannier) to the rear frame that
    far to one side, the side drawn at each reset (``env.cargo_side``); nothing observes it
    directly: its weight leans the bicycle unless the load on the mechanism balances it.

    ## Version History

    * v1: the mechanism action is the load's lateral position (``mechanism_action="shift"``;
      v0's tilt torque is ``"rotation"``, the raw efforts ``"efforts"``); the default mechanism
      is the design study's prototype (``docs/unmanned_design.md``); ``hands_free``, ``cargo``;
      ``zero_tilt`` is ``zero_mechanism``; from ``Bicycle-v0``'s arguments ``pushes``,
      ``task_options`` and ``speed_tolerance`` (new to both); the scenarios
      (:func:`make_scenario`).
    * v0: (:class:`UnmannedBicycleEnvV0`, kept unchanged) the tilt torque on the 4 kg
      mechanism; ``lock_steer`` and ``initial_lean_range`` added; after 0.1.0 the tilt torque
      realized in native code and the defaults exact mode, 5 ms, 20 ms per env step (were:
      fast mode, 0.25 ms × 40); ``zero_tilt`` added.
    """

    observation_spec = UNMANNED_OBSERVATION
    observation_rows = PLATFORM_OBSERVATION  # u, B, u̇, Ḃ of the motion row's platform
    defaults: EnvDefaults = UNMANNED

    config_class: type[BicycleEnvConfig] = UnmannedEnvConfig

    @classmethod
    def build(cls, config: BicycleEnvConfig | None = None, **arguments: Any) -> EnvBuild:
        c = cls._config(config, arguments)
        assert isinstance(c, UnmannedEnvConfig)
        Cargo.from_any(c.cargo)  # checked by its rules
        if c.mechanism is not None and not isinstance(c.mechanism, MechanismParameters):
            raise ValueError(f"mechanism: must be a MechanismParameters, got {type(c.mechanism).__name__}")
        if c.mechanism_action not in MECHANISM_ACTIONS:
            raise ValueError(
                f"mechanism_action: must be one of {', '.join(MECHANISM_ACTIONS)}, got {c.mechanism_action!r}"
            )
        for name in ("lock_steer", "hands_free", "zero_mechanism"):
            if not isinstance(getattr(c, name), bool):
                raise ValueError(f"{name}: must be True or False, got {getattr(c, name)!r}")
        if c.lock_steer and c.hands_free:
            raise ValueError("hands_free: the steer cannot be both locked and free (lock_steer=True)")
        if c.zero_mechanism and c.mechanism_action == "efforts":
            raise ValueError(
                "zero_mechanism: not defined for mechanism_action='efforts' (zero efforts drop the load)"
            )
        b = super().build(c)
        lean_range, fall_lean = c.initial_lean_range, b.definition.fall_lean
        if lean_range is not None and not (
            isinstance(lean_range, int | float)
            and not isinstance(lean_range, bool)
            and 0.0 <= lean_range < fall_lean
        ):
            raise ValueError(
                "initial_lean_range: must be None or a number in "
                f"[0, fall_lean = {fall_lean:g}), got {lean_range!r}"
            )
        if c.lock_steer:
            lock_steer_joint(b.scene.model)
        return b

    def _setup(self, b: EnvBuild) -> None:
        c = b.config
        assert isinstance(c, UnmannedEnvConfig)
        self.mechanism = _mechanism(c)
        self.cargo = Cargo.from_any(c.cargo)
        """The off-centre load (:class:`~bikesim.envs.disturbances.Cargo`), or None."""
        self.cargo_side = 0.0
        """The side of this episode's cargo: +1 right, −1 left (0 without cargo)."""
        self.mechanism_action = c.mechanism_action
        self.servo = b.servo
        """The mechanism action's servo (None for raw efforts); the native callback runs it."""
        super()._setup(b)
        self.lock_steer, self.hands_free, self.zero_mechanism = c.lock_steer, c.hands_free, c.zero_mechanism
        lean_range = c.initial_lean_range
        self.initial_lean_range = None if lean_range is None else float(lean_range)
        assert isinstance(self.sim, UnmannedSimulation)  # made by _simulation
        self.joints: MechanismJoints = self.sim.joints
        self.design_params = frozen_parameters(self.params, self.mechanism)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[FloatArray, dict[str, Any]]:
        if self.initial_lean_range is None or (options and "initial_state" in options):
            return super().reset(seed=seed, options=options)
        gym.Env.reset(self, seed=seed)  # seed self.np_random before drawing the lean
        lean = float(self.np_random.uniform(-self.initial_lean_range, self.initial_lean_range))
        state = UprightState(speed=self.initial_speed, lean=lean)
        return super().reset(options={**(options or {}), "initial_state": state})

    @classmethod
    def _scene(
        cls, c: BicycleEnvConfig, params: WhippleParameters, mode: str, options: ModelOptions
    ) -> tuple[CompiledScene, PlatformServo | None]:
        assert isinstance(c, UnmannedEnvConfig)
        mechanism = _mechanism(c)
        servo = make_servo(c.mechanism_action, params, mechanism)
        scene = unmanned_scene(params, mechanism, mode, options, servo=servo, cargo=_cargo_box(c))
        return scene, servo

    def _simulation(self, b: EnvBuild) -> Simulation:
        return UnmannedSimulation(
            b.params,
            self.mechanism,
            b.mode,
            b.options,
            servo=b.servo,
            scene=b.scene,  # its cargo box, if any, is in the scene
        )

    def _prepare_episode(self, rng: np.random.Generator) -> None:
        if self.cargo is not None:
            self.cargo_side = self.cargo.draw_side(rng)
            assert isinstance(self.sim, UnmannedSimulation)
            self.sim.place_cargo(self.cargo_side * self.cargo.offset)

    @classmethod
    def _action_actuators(cls, c: BicycleEnvConfig, model: mujoco.MjModel) -> list[int]:
        assert isinstance(c, UnmannedEnvConfig)
        mechanism = [COMMAND_ACTUATOR] if c.mechanism_action != "efforts" else list(MECHANISM_ACTUATORS)
        return [model.actuator(a).id for a in (names.PEDAL, names.STEER_MOTOR, *mechanism)]

    @classmethod
    def _zeroed_actuators(cls, c: BicycleEnvConfig, model: mujoco.MjModel) -> list[int]:
        """The steer motor with a locked or free steer, the mechanism command when ablated."""
        assert isinstance(c, UnmannedEnvConfig)
        steer = [model.actuator(names.STEER_MOTOR).id] * (c.lock_steer or c.hands_free)
        return steer + ([model.actuator(COMMAND_ACTUATOR).id] if c.zero_mechanism else [])


class UnmannedBicycleEnvV0(UnmannedBicycleEnv):
    """``bikesim/UnmannedBicycle-v0``, kept as it was: the 4 kg mechanism (preset
    ``light-4kg``) driven by the **tilt torque** on its platform (``mechanism_action="rotation"``
    of :class:`UnmannedBicycleEnv`), with ``zero_tilt`` for the ablation.  Policies trained on v0
    run on it unchanged; new work uses ``UnmannedBicycle-v1``, whose load-position action moves
    the load's centre of gravity (see ``CHANGELOG.md``).

    | Num | Action                                       | Min   | Max  | Actuator(s)                 | Unit |
    |-----|----------------------------------------------|-------|------|-----------------------------|------|
    | 0   | pedal torque on the rear wheel (forward > 0) | -50   | 50   | pedal                       | N m  |
    | 1   | steer torque, frame to fork (right > 0)      | -20   | 20   | steer                       | N m  |
    | 2   | tilt torque on the platform (right end down) | -34.2 | 34.2 | the four, through the servo | N m  |

    Arguments: those of ``Bicycle-v0``, and (:class:`~bikesim.envs.config.UnmannedEnvV0Config`)

    <the argument table>

    as in :class:`UnmannedBicycleEnv`.
    """

    config_class: type[BicycleEnvConfig] = UnmannedEnvV0Config

    @classmethod
    def build(cls, config: BicycleEnvConfig | None = None, **arguments: Any) -> EnvBuild:
        c = cls._config(config, arguments)
        assert isinstance(c, UnmannedEnvV0Config)
        if not isinstance(c.zero_tilt, bool):
            raise ValueError(f"zero_tilt: must be True or False, got {c.zero_tilt!r}")
        base = {name: getattr(c, name) for name in BicycleEnvConfig.argument_names()}
        v1 = UnmannedEnvConfig(
            **base,
            mechanism=MECHANISM_PRESETS["light-4kg"] if c.mechanism is None else c.mechanism,
            mechanism_action="rotation",
            lock_steer=c.lock_steer,
            zero_mechanism=c.zero_tilt,
            initial_lean_range=c.initial_lean_range,
        )
        b = super().build(v1)
        return dataclasses.replace(b, definition=dataclasses.replace(b.definition, arguments=c.arguments()))

    def _setup(self, b: EnvBuild) -> None:
        super()._setup(b)
        assert isinstance(self.config, UnmannedEnvV0Config)
        self.zero_tilt = self.config.zero_tilt


def _mechanism(c: UnmannedEnvConfig) -> MechanismParameters:
    """The mechanism of the arguments (default: the design study's prototype)."""
    return c.mechanism if c.mechanism is not None else PROTOTYPE


def _cargo_box(c: UnmannedEnvConfig) -> tuple[float, float, tuple[float, float, float]] | None:
    """The cargo box (mass, half-edge, centre) of the arguments' cargo, centred, or None."""
    cargo = Cargo.from_any(c.cargo)
    return None if cargo is None else (cargo.mass, cargo.half_size, (cargo.x, 0.0, -cargo.height))


UnmannedBicycleEnv.__doc__ = with_argument_table(
    UnmannedBicycleEnv.__doc__, UnmannedEnvConfig, BicycleEnvConfig
)
UnmannedBicycleEnvV0.__doc__ = with_argument_table(
    UnmannedBicycleEnvV0.__doc__, UnmannedEnvV0Config, BicycleEnvConfig
)


def make_scenario(name: str, **overrides: Any) -> gym.Env:
    """``gymnasium.make`` of ``UnmannedBicycle-v1`` set up as the scenario ``name``
    (:data:`bikesim.envs.scenarios.SCENARIOS`), any argument overridden by ``overrides``
    (e.g. ``zero_mechanism=True`` for the ablation, ``max_episode_steps``)."""
    from bikesim.envs.registration import register_envs

    register_envs()
    return gym.make(SCENARIO_ENV_ID, **{**scenario(name).env_kwargs, **overrides})
