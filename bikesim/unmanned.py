"""The unmanned bicycle's mechanism in a simulation: joint access, platform-pose control and
a riding controller.

:class:`PlatformPoseController` realizes a commanded platform pose (u, w, B) with
actuator-level feedback: the joint targets come from the closed-form inverse kinematics
(:mod:`bikesim.mechanism`), each of the four actuators runs a PD loop on its own joint,
plus a feed-forward of the efforts that hold the platform and load against gravity
(minimum-norm through the force map).  Targets from the inverse kinematics are
consistent, so the redundant loops do not fight at the target.

:class:`UnmannedRideController` balances and steers the unmanned bicycle in motion: the
steer-torque LQR, heading and speed loops of :mod:`bikesim.control`, designed on the
Whipple model with the mechanism frozen at its nominal pose
(:func:`bikesim.reference.unmanned.frozen_parameters`), plus a tilt assist that shifts
the load against the lean error (u = −k_tilt (φ − φ_ref), held by the pose controller).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from bikesim import names
from bikesim.control import HeadingController, LQRController, SpeedController
from bikesim.mechanism import Joints as JointValues
from bikesim.mechanism import (
    MechanismParameters,
    Pose,
    effort_limits,
    efforts_for_wrench,
    forward_kinematics,
    inverse_kinematics,
    min_norm_efforts,
    platform_state,
)
from bikesim.model_unmanned import DELTA_JOINTS, MECHANISM_ACTUATORS, PSI_JOINTS, joint_positions
from bikesim.reference.unmanned import frozen_parameters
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
        # The hinges measure ψᵢ − ψ₀ (zero at the nominal pose).
        self._offset = np.array([self.mechanism.nominal_angle] * 2 + [0.0, 0.0])

    def positions(self) -> FloatArray:
        return self.sim.data.qpos[self._q] + self._offset

    def rates(self) -> FloatArray:
        return self.sim.data.qvel[self._v].copy()

    def set_positions(self, values: FloatArray) -> None:
        """Place the mechanism at consistent (ψ₁, ψ₂, δ₁, δ₂) (at rest) and recompute the
        kinematics; the platform hinge follows from the forward kinematics' B."""
        joints = JointValues(*np.asarray(values, dtype=float))
        pose, closure = forward_kinematics(self.mechanism, joints)
        if abs(closure) > 1e-9:
            raise ValueError(f"values: the loop does not close ({closure:.3g} m); use inverse_kinematics")
        m = self.sim.model
        for name, value in joint_positions(self.mechanism, joints, pose.B).items():
            self.sim.data.qpos[m.joint(name).qposadr[0]] = value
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
        limits = effort_limits(m)
        return np.clip(feedforward + kp * (target - positions) - kd * rates, -limits, limits)


@dataclass
class TiltTorqueController:
    """Realizes a commanded tilt torque through the four mechanism actuators.

    The tilt torque T [N m] is the moment about the crossbar (forward) axis that the mechanism
    exerts on the platform, positive in the sense of B and of the lean (right side down);
    its reaction acts on the rear frame through the base joints, and nothing else pushes on
    the frame.  The efforts are the minimum-norm (limit-weighted) solution of
    Jᵀ efforts = (F_u, F_w + (m_platform + m_load) g, T) (:func:`efforts_for_wrench`),
    where F_u, F_w hold the platform's position at (u, w) = ``hold`` with a task-space PD
    (``kp`` [N/m], ``kd`` [N s/m]).  The rotation B is left to the torque, except for an
    optional centring spring and damper (``kp_rotation`` [N m/rad], ``kd_rotation``
    [N m s/rad], default 0) added to the moment, which keeps a zero command from letting
    the platform tip over; with it a constant torque turns the platform to B = T/kp_rotation
    and the frame feels the torque only while the platform turns.  Efforts beyond a limit
    are scaled down together (direction kept).
    """

    mechanism: MechanismParameters
    g: float = 9.81
    kp: float = 2000.0
    kd: float = 80.0
    hold: tuple[float, float] = (0.0, 0.0)
    kp_rotation: float = 0.0
    kd_rotation: float = 0.0

    def efforts(self, torque: float, positions: FloatArray, rates: FloatArray) -> FloatArray:
        m = self.mechanism
        pose, pose_rates, J = platform_state(m, positions, rates)
        weight = (m.m_platform + m.m_load) * self.g
        force_u = self.kp * (self.hold[0] - pose.u) - self.kd * pose_rates[0]
        force_w = self.kp * (self.hold[1] - pose.w) - self.kd * pose_rates[1] + weight
        moment = float(torque) - self.kp_rotation * pose.B - self.kd_rotation * pose_rates[2]
        efforts = min_norm_efforts(m, pose, np.array([force_u, force_w, moment]), jacobian=J)
        return np.asarray(efforts / max(1.0, float(np.max(np.abs(efforts) / effort_limits(m)))))


class UnmannedRideController:
    """Pedal, steer and tilt for the unmanned bicycle at a target speed and heading.

    ``__call__(sim)`` sets all six controls of the simulation: pedal torque (PI on speed),
    steer torque (LQR on (φ, δ, φ̇, δ̇) with the heading loop's lean reference) and the
    four mechanism efforts (:class:`PlatformPoseController` towards the platform pose
    (−k_tilt (φ − φ_ref), 0, 0), clipped to ``max_shift``).  ``tilt=False`` holds the
    platform centred.  Heading ψ and lean φ are the paper's (positive to the right).

    Parameters: ``speed`` [m/s], ``heading`` [rad], ``k_tilt`` [m/rad], ``max_shift`` [m],
    ``period`` — control period [s] (controls are held in between; a multiple of the
    simulation's timestep).
    """

    def __init__(
        self,
        sim: Simulation,
        speed: float,
        heading: float = 0.0,
        *,
        tilt: bool = True,
        k_tilt: float = 0.5,
        max_shift: float = 0.08,
        period: float = 1e-3,
    ) -> None:
        self.joints = MechanismJoints(sim)
        m = self.joints.mechanism
        self.speed, self.heading = float(speed), float(heading)
        self.tilt, self.k_tilt, self.max_shift = tilt, float(k_tilt), float(max_shift)
        self.every = max(1, round(period / sim.timestep))
        self.lqr = LQRController(frozen_parameters(sim.params, m))
        self.heading_loop = HeadingController(g=sim.params.g)
        pedal_limit = float(sim.model.actuator(names.PEDAL).ctrlrange[1])
        self.speed_loop = SpeedController(pedal_limit, self.every * sim.timestep)
        self.pose_control = PlatformPoseController(m, g=sim.params.g)
        self._steer_limit = float(sim.model.actuator(names.STEER_MOTOR).ctrlrange[1])
        self._pedal, self._steer = (
            sim.model.actuator(names.PEDAL).id,
            sim.model.actuator(names.STEER_MOTOR).id,
        )
        self._calls = 0

    def __call__(self, sim: Simulation) -> None:
        """Update the controls (every ``period``); call once before each ``sim.step()``."""
        self._calls += 1
        if (self._calls - 1) % self.every:
            return
        v = sim.forward_speed()
        yaw = sim.yaw_roll_pitch()[0]
        error = math.remainder(self.heading - yaw, math.tau)
        lean_ref = self.heading_loop.lean_reference(v, error)
        x = np.array([sim.lean(), sim.steer(), sim.lean_rate(), sim.steer_rate()])
        steer = self.lqr.steer_torque(v, x, lean_ref)
        sim.data.ctrl[self._steer] = min(max(steer, -self._steer_limit), self._steer_limit)
        sim.data.ctrl[self._pedal] = self.speed_loop(v - self.speed)
        shift = -self.k_tilt * (x[0] - lean_ref) if self.tilt else 0.0
        shift = min(max(shift, -self.max_shift), self.max_shift)
        self.joints.apply(
            self.pose_control.efforts(Pose(shift, 0.0, 0.0), self.joints.positions(), self.joints.rates())
        )
