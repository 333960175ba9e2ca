"""Gymnasium environment of the unmanned bicycle (``bikesim/UnmannedBicycle-v0``)."""

from __future__ import annotations

from typing import Any

import gymnasium as gym

from bikesim.envs.bicycle import BicycleEnv, FloatArray
from bikesim.envs.defaults import UNMANNED, EnvDefaults
from bikesim.envs.observations import UNMANNED_OBSERVATION
from bikesim.mechanism import MechanismParameters
from bikesim.model import ModelOptions, names
from bikesim.parameters import WhippleParameters
from bikesim.reference.unmanned import frozen_parameters
from bikesim.sim.simulation import Simulation
from bikesim.sim.unmanned import TILT_ACTUATOR, MechanismJoints, TiltTorqueController, UnmannedSimulation
from bikesim.sim.unmanned import lock_steer as lock_steer_joint
from bikesim.states import UprightState


class UnmannedBicycleEnv(BicycleEnv):
    """The riderless bicycle with the 2-RHR tilt mechanism, driven by pedal, steer and tilt torques.

    Everything of :class:`bikesim.envs.bicycle.BicycleEnv` (tasks, rewards, termination, info,
    rendering, arguments), with the unmanned bicycle (default parameters: the riderless
    ``crescendo`` preset; mechanism: :class:`bikesim.mechanism.MechanismParameters`).

    ## Action Space

    ``Box(low, high, (3,), float32)``; torques in N m.  Pedal and steer come from their
    actuators' ``ctrlrange``.  The tilt torque is the moment about the crossbar axis that
    the mechanism exerts on the platform (positive: right end down, the lean's sense); it is
    realized at every physics step through the four mechanism actuators (τ_ψ₁, τ_ψ₂, F_δ₁,
    F_δ₂) by :class:`bikesim.sim.unmanned.TiltTorqueController` (minimum-norm efforts; the
    platform's position held by a task-space PD, its rotation centred by a 30 N m/rad spring
    and 3 N m s/rad damper so that a zero command keeps it level), and its range is what
    those actuators can deliver at the nominal pose while holding the load
    (:func:`available_tilt_torque`).  The frame feels the tilt torque's reaction while the
    platform turns; a held torque ends with the platform at rest at B = T / 30 rad.

    | Num | Action                                      | Min | Max | Actuator(s)            | Unit |
    |-----|---------------------------------------------|-----|-----|------------------------|------|
    | 0   | pedal torque on the rear wheel (forward > 0)| -50 | 50  | pedal                  | N m  |
    | 1   | steer torque, frame to fork (right > 0)     | -20 | 20  | steer                  | N m  |
    | 2   | tilt torque on the platform (right end down)| -T  | T   | the four mechanism ones| N m  |

    T = 34.2 N m for the default mechanism (tau_psi1, tau_psi2, force_delta1, force_delta2).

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

    | Argument               | Default   | Meaning                                                  |
    |------------------------|-----------|----------------------------------------------------------|
    | ``mechanism``          | prototype | :class:`MechanismParameters`                             |
    | ``lock_steer``         | False     | hold the steer at zero; the steer action is ignored     |
    | ``zero_tilt``          | False     | the tilt action is ignored: tilt torque zero (ablation)  |
    | ``initial_lean_range`` | None      | [rad]; start from a uniform lean in ± this (see below)   |

    ``lock_steer=True`` stiffens the steer joint into a lock (:func:`bikesim.sim.unmanned.lock_steer`:
    its ``STEER_LOCK_STIFFNESS`` = 2·10⁴ N m/rad and ``STEER_LOCK_DAMPING`` = 200 N m s/rad
    towards δ = 0, MuJoCo joint stiffness and damping, the damper integrated
    implicitly; ≈ 45 Hz on the front assembly's 0.25 kg m² about the steer axis), with the
    steer torque set to zero (the ignored steer action still counts in the ``effort`` reward
    term); in the standstill runs the steer stays within 2e-4 rad of zero.

    ``zero_tilt=True`` keeps the action space (3,) but applies no tilt torque (the platform
    held level by the realization's centring, as under a zero command); the ignored action
    still counts in the ``effort`` term.  It poses the ablation of the tilt study
    (``scripts/tilt_study.py``): the same env and task, without the third input.

    With ``initial_lean_range=a`` the episode starts at exactly ``initial_speed`` (default the
    target speed), steer zero, zero rates and a lean drawn uniformly from [−a, a] (the other
    reset noise off).  Together with ``target_speed=0`` they pose the standstill task of issue #5
    (balance at rest, steer locked, by the tilt torque alone; see
    :class:`bikesim.control.unmanned.StandstillTiltController`).  From rest the tilt torque can
    recover a lean only below :meth:`bikesim.reference.standstill.StandstillTiltModel.recoverable_lean`
    (≈ 4.0 mrad for the default mechanism).

    ## Version History

    * v0: initial version; ``lock_steer`` and ``initial_lean_range`` added; after 0.1.0 the
      tilt torque realized in native code and the defaults exact mode, 5 ms, 20 ms per env step
      (were: fast mode, 0.25 ms × 40); ``zero_tilt`` added.
    """

    #: Centring of the platform rotation under the tilt torque [N m/rad], [N m s/rad]: a zero
    #: command keeps the platform level; a constant one turns it to B = T / stiffness.
    ROTATION_STIFFNESS = 30.0
    ROTATION_DAMPING = 3.0

    observation_spec = UNMANNED_OBSERVATION
    defaults: EnvDefaults = UNMANNED

    def __init__(
        self,
        params: WhippleParameters | str = "crescendo",
        mechanism: MechanismParameters | None = None,
        lock_steer: bool = False,
        initial_lean_range: float | None = None,
        zero_tilt: bool = False,
        **kwargs: Any,
    ) -> None:
        self.mechanism = mechanism if mechanism is not None else MechanismParameters()
        for name, flag in (("lock_steer", lock_steer), ("zero_tilt", zero_tilt)):
            if not isinstance(flag, bool):
                raise ValueError(f"{name}: must be True or False, got {flag!r}")
        super().__init__(params=params, **kwargs)
        if initial_lean_range is not None and not (
            isinstance(initial_lean_range, int | float)
            and not isinstance(initial_lean_range, bool)
            and 0.0 <= initial_lean_range < self.fall_lean
        ):
            raise ValueError(
                f"initial_lean_range: must be None or a number in [0, fall_lean = {self.fall_lean:g}), "
                f"got {initial_lean_range!r}"
            )
        self._init_kwargs.update(
            mechanism=self.mechanism,
            lock_steer=lock_steer,
            initial_lean_range=initial_lean_range,
            zero_tilt=zero_tilt,
        )
        self.lock_steer, self.zero_tilt = lock_steer, zero_tilt
        self.initial_lean_range = None if initial_lean_range is None else float(initial_lean_range)
        assert isinstance(self.sim, UnmannedSimulation)  # made by _make_simulation
        self.joints: MechanismJoints = self.sim.joints
        self.design_params = frozen_parameters(self.params, self.mechanism)
        m = self.sim.model
        self._steer = m.actuator(names.STEER_MOTOR).id
        self._tilt = m.actuator(TILT_ACTUATOR).id
        if lock_steer:
            lock_steer_joint(self.sim)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[FloatArray, dict[str, Any]]:
        if self.initial_lean_range is None or (options and "initial_state" in options):
            return super().reset(seed=seed, options=options)
        gym.Env.reset(self, seed=seed)  # seed self.np_random before drawing the lean
        lean = float(self.np_random.uniform(-self.initial_lean_range, self.initial_lean_range))
        state = UprightState(speed=self.initial_speed, lean=lean)
        return super().reset(options={**(options or {}), "initial_state": state})

    def _make_simulation(self, mode: str, options: ModelOptions) -> Simulation:
        self.tilt = TiltTorqueController(
            self.mechanism,
            g=self.params.g,
            kp_rotation=self.ROTATION_STIFFNESS,
            kd_rotation=self.ROTATION_DAMPING,
        )
        """The tilt torque's realization (its gains); the native callback runs it."""
        return UnmannedSimulation(self.params, self.mechanism, mode=mode, options=options, tilt=self.tilt)

    def _action_actuators(self) -> list[int]:
        m = self.sim.model
        return [m.actuator(a).id for a in (names.PEDAL, names.STEER_MOTOR, TILT_ACTUATOR)]

    def control_vector(self, action: FloatArray) -> FloatArray:
        ctrl = super().control_vector(action)
        if self.lock_steer:
            ctrl[..., self._steer] = 0.0
        if self.zero_tilt:
            ctrl[..., self._tilt] = 0.0
        return ctrl

    def _extra_observation(self) -> list[float]:
        assert isinstance(self.sim, UnmannedSimulation)
        u, _, B, u_rate, _, B_rate = self.sim.platform().tolist()  # the native realization's
        return [u, B, u_rate, B_rate]
