"""The unmanned bicycle's mechanism in a simulation: joint access and platform-pose control.

:class:`PlatformPoseController` realizes a commanded platform pose (u, w, B) with
actuator-level feedback: the joint targets come from the closed-form inverse kinematics
(:mod:`bikesim.mechanism`), each of the four actuators runs a PD loop on its own joint,
plus a feed-forward of the efforts that hold the platform and load against gravity
(minimum-norm through the force map).  Targets from the inverse kinematics are
consistent, so the redundant loops do not fight at the target.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from bikesim.mechanism import Joints as JointValues
from bikesim.mechanism import (
    MechanismParameters,
    Pose,
    efforts_for_wrench,
    forward_kinematics,
    inverse_kinematics,
)
from bikesim.model_unmanned import DELTA_JOINTS, MECHANISM_ACTUATORS, PLATFORM_HINGE, PSI_JOINTS
from bikesim.sim import Simulation

FloatArray = NDArray[np.float64]


class MechanismJoints:
    """Positions and rates of (ψ₁, ψ₂, δ₁, δ₂) in a simulation of the unmanned bicycle."""

    def __init__(self, sim: Simulation) -> None:
        if sim.mechanism is None:
            raise ValueError("sim: not an unmanned bicycle (no mechanism)")
        m = sim.model
        self.sim = sim
        self.mechanism: MechanismParameters = sim.mechanism
        joints = PSI_JOINTS + DELTA_JOINTS
        self._q = np.array([m.joint(j).qposadr[0] for j in joints])
        self._v = np.array([m.joint(j).dofadr[0] for j in joints])
        self._actuators = np.array([m.actuator(a).id for a in MECHANISM_ACTUATORS])
        self._hinge_q = m.joint(PLATFORM_HINGE).qposadr[0]
        # The hinges measure ψᵢ − ψ₀ (zero at the nominal pose).
        self._offset = np.array([self.mechanism.nominal_angle] * 2 + [0.0, 0.0])

    def positions(self) -> FloatArray:
        return self.sim.data.qpos[self._q] + self._offset

    def rates(self) -> FloatArray:
        return self.sim.data.qvel[self._v].copy()

    def set_positions(self, values: FloatArray) -> None:
        """Place the mechanism at consistent (ψ₁, ψ₂, δ₁, δ₂) (at rest) and recompute the kinematics.

        The platform hinge (on branch 1, which turns by −(ψ₁ − ψ₀) in the sense of B) is
        set so that the platform's rotation is the forward kinematics' B.
        """
        values = np.asarray(values, dtype=float)
        pose, closure = forward_kinematics(self.mechanism, JointValues(*values))
        if abs(closure) > 1e-9:
            raise ValueError(f"values: the loop does not close ({closure:.3g} m); use inverse_kinematics")
        self.sim.data.qpos[self._q] = values - self._offset
        self.sim.data.qpos[self._hinge_q] = pose.B + values[0] - self.mechanism.nominal_angle
        self.sim.data.qvel[self._v] = 0.0
        self.sim.forward()

    def apply(self, efforts: FloatArray) -> None:
        """Set the four actuators' controls (τ_ψ₁, τ_ψ₂ [N m], F_δ₁, F_δ₂ [N])."""
        self.sim.data.ctrl[self._actuators] = efforts


@dataclass
class PlatformPoseController:
    """PD on each mechanism joint towards the inverse kinematics of the commanded pose.

    Gains: ``kp_psi`` [N m/rad], ``kd_psi`` [N m s/rad], ``kp_delta`` [N/m],
    ``kd_delta`` [N s/m].  The feed-forward holds the platform and load (mass
    m_platform + m_load) against gravity g along −q.
    """

    mechanism: MechanismParameters
    g: float = 9.81
    kp_psi: float = 300.0
    kd_psi: float = 6.0
    kp_delta: float = 8000.0
    kd_delta: float = 150.0

    def efforts(self, pose: Pose, positions: FloatArray, rates: FloatArray) -> FloatArray:
        m = self.mechanism
        target = inverse_kinematics(m, pose).as_array()
        kp = np.array([self.kp_psi, self.kp_psi, self.kp_delta, self.kp_delta])
        kd = np.array([self.kd_psi, self.kd_psi, self.kd_delta, self.kd_delta])
        weight = (m.m_platform + m.m_load) * self.g
        feedforward = efforts_for_wrench(m, pose, np.array([0.0, weight, 0.0]))
        limits = np.array([m.torque_limit, m.torque_limit, m.force_limit, m.force_limit])
        return np.clip(feedforward + kp * (target - positions) - kd * rates, -limits, limits)
