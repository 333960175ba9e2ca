"""Gymnasium environment of the unmanned bicycle (``bikesim/UnmannedBicycle-v0``)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from bikesim import names
from bikesim.env import OBSERVATION, BicycleEnv, FloatArray
from bikesim.mechanism import MechanismParameters, Pose, available_tilt_torque, platform_state
from bikesim.model import ModelOptions
from bikesim.parameters import WhippleParameters
from bikesim.reference.unmanned import frozen_parameters
from bikesim.sim import Simulation
from bikesim.unmanned import MechanismJoints, TiltTorqueController

#: The bicycle's observations, then the platform's.
UNMANNED_OBSERVATION = (
    *OBSERVATION,
    ("platform shift u (right > 0)", "m", -1.0, 1.0),
    ("platform rotation B (right end down > 0)", "rad", -math.pi, math.pi),
    ("platform shift rate u̇", "m/s", -100.0, 100.0),
    ("platform rotation rate Ḃ", "rad/s", -1000.0, 1000.0),
)


class UnmannedBicycleEnv(BicycleEnv):
    """The riderless bicycle with the 2-RHR tilt mechanism, driven by pedal, steer and tilt torques.

    Everything of :class:`bikesim.env.BicycleEnv` (tasks, rewards, termination, info,
    rendering, arguments), with the unmanned bicycle (default parameters: the riderless
    ``crescendo`` preset; mechanism: :class:`bikesim.mechanism.MechanismParameters`).

    ## Action Space

    ``Box(low, high, (3,), float32)``; torques in N m.  Pedal and steer come from their
    actuators' ``ctrlrange``.  The tilt torque is the moment about the crossbar axis that
    the mechanism exerts on the platform (positive: right end down, the lean's sense); it is
    realized at every physics step through the four mechanism actuators (τ_ψ₁, τ_ψ₂, F_δ₁,
    F_δ₂) by :class:`bikesim.unmanned.TiltTorqueController` (minimum-norm efforts; the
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

    Those of ``Bicycle-v0`` (``params`` defaults to ``"crescendo"``), plus ``mechanism``
    (:class:`MechanismParameters`, default the documented prototype).

    ## Version History

    * v0: initial version.
    """

    #: Centring of the platform rotation under the tilt torque [N m/rad], [N m s/rad]: a zero
    #: command keeps the platform level; a constant one turns it to B = T / stiffness.
    ROTATION_STIFFNESS = 30.0
    ROTATION_DAMPING = 3.0

    observation_spec = UNMANNED_OBSERVATION
    supports_batched_rollout = False  # the tilt torque is realized in Python at every step

    def __init__(
        self,
        params: WhippleParameters | str = "crescendo",
        mechanism: MechanismParameters | None = None,
        **kwargs: Any,
    ) -> None:
        self.mechanism = mechanism if mechanism is not None else MechanismParameters()
        super().__init__(params=params, **kwargs)
        self._init_kwargs["mechanism"] = self.mechanism
        self.joints = MechanismJoints(self.sim)
        self.tilt = TiltTorqueController(
            self.mechanism,
            g=self.params.g,
            kp_rotation=self.ROTATION_STIFFNESS,
            kd_rotation=self.ROTATION_DAMPING,
        )
        self.design_params = frozen_parameters(self.params, self.mechanism)
        m = self.sim.model
        self._pedal, self._steer = m.actuator(names.PEDAL).id, m.actuator(names.STEER_MOTOR).id

    def _make_simulation(self, mode: str, options: ModelOptions) -> Simulation:
        return Simulation(self.params, mode=mode, options=options, mechanism=self.mechanism)

    def _action_bounds(self) -> tuple[FloatArray, FloatArray]:
        m = self.sim.model
        mech = self.mechanism
        weight = (mech.m_platform + mech.m_load) * self.params.g
        tilt = available_tilt_torque(mech, Pose(0.0, 0.0, 0.0), weight)
        ranges = [m.actuator_ctrlrange[m.actuator(a).id] for a in (names.PEDAL, names.STEER_MOTOR)]
        low = np.array([ranges[0][0], ranges[1][0], -tilt])
        high = np.array([ranges[0][1], ranges[1][1], tilt])
        return low, high

    def _actuate(self, action: FloatArray) -> None:
        d = self.sim.data
        d.ctrl[self._pedal], d.ctrl[self._steer] = action[0], action[1]
        for _ in range(self.frame_skip):
            self.joints.apply(
                self.tilt.efforts(float(action[2]), self.joints.positions(), self.joints.rates())
            )
            self.sim.step()

    def _extra_observation(self) -> list[float]:
        pose, rates, _ = platform_state(self.mechanism, self.joints.positions(), self.joints.rates())
        return [pose.u, pose.B, float(rates[0]), float(rates[2])]
