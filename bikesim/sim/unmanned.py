"""The unmanned bicycle in a simulation: its :class:`UnmannedSimulation`, the mechanism's joints
and their actuation.

* :class:`MechanismJoints` — positions and rates of (ψ₁, ψ₂, δ₁, δ₂), the four actuators;
* :class:`PlatformPoseController` — a commanded platform pose (u, w, B) realized with
  actuator-level feedback: the joint targets come from the closed-form inverse kinematics
  (:mod:`bikesim.mechanism`), each of the four actuators runs a PD loop on its own joint,
  plus a feed-forward of the efforts that hold the platform and load against gravity
  (minimum-norm through the force map).  Targets from the inverse kinematics are
  consistent, so the redundant loops do not fight at the target;
* :class:`TiltTorqueController` — a commanded tilt torque realized through the four
  actuators (what ``UnmannedBicycle-v0``'s third action drives);
* :func:`lock_steer` — the steer held at zero by a stiff spring and damper, as a
  mechanical lock would.

The controllers that balance and steer the unmanned bicycle build on these and live in
:mod:`bikesim.control.unmanned`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from bikesim.mechanism import Joints as JointValues
from bikesim.mechanism import (
    MechanismParameters,
    Pose,
    available_tilt_torque,
    effort_limits,
    efforts_for_wrench,
    forward_kinematics,
    inverse_kinematics,
    min_norm_efforts,
    platform_state,
)
from bikesim.model import ModelOptions, names
from bikesim.model.unmanned import (
    DELTA_JOINTS,
    MECHANISM_ACTUATORS,
    PSI_JOINTS,
    build_unmanned_scene_spec,
    joint_positions,
)
from bikesim.parameters import CRESCENDO, WhippleParameters
from bikesim.sim.modes import DEFAULT_MODE
from bikesim.sim.native import PLATFORM
from bikesim.sim.simulation import TILT_NUMERIC, Simulation

FloatArray = NDArray[np.float64]

#: The force-free actuator whose control is the commanded tilt torque (``tilt=`` models).
TILT_ACTUATOR = "tilt"
#: Length of the ``bikesim_tilt`` numeric (``native/callback.c``).
TILT_NUMERIC_SIZE = 29


class UnmannedSimulation(Simulation):
    """The unmanned bicycle (:mod:`bikesim.model.unmanned`): the riderless ``params`` (default
    the ``crescendo`` preset) carrying the tilt mechanism ``mechanism`` (default
    :class:`~bikesim.mechanism.MechanismParameters`), in either contact mode.  In the exact mode
    the mechanism's loop closure and joint limits are enforced by the same callback as the
    rolling constraints.  Other arguments as :class:`~bikesim.sim.Simulation`;
    :attr:`joints` reaches the mechanism.

    With ``tilt`` (a :class:`TiltTorqueController`: its gains, hold point and centring), the
    model gets a force-free actuator ``tilt`` whose control is the commanded tilt torque
    [N m] (its range what the mechanism delivers while holding the load,
    :func:`~bikesim.mechanism.available_tilt_torque`), and the native callback realizes it
    through the four mechanism actuators at every physics step, inside ``mj_step`` — the
    controller's computation in C, the efforts held over each step as the Python realization
    holds them (:meth:`tilt_command` sets it).
    """

    def __init__(
        self,
        params: WhippleParameters = CRESCENDO,
        mechanism: MechanismParameters | None = None,
        mode: str = DEFAULT_MODE,
        options: ModelOptions | None = None,
        baumgarte_timeconst: float | None = None,
        exact_integrator: str = "rk4",
        *,
        tilt: TiltTorqueController | None = None,
    ) -> None:
        self.mechanism = mechanism if mechanism is not None else MechanismParameters()
        self.tilt = tilt
        o = options or ModelOptions()
        spec = build_unmanned_scene_spec(params, self.mechanism, o)
        if tilt is not None:
            m = self.mechanism
            weight = (m.m_platform + m.m_load) * params.g
            limit = available_tilt_torque(m, Pose(0.0, 0.0, 0.0), weight)
            spec.add_actuator(
                name=TILT_ACTUATOR,
                target=PSI_JOINTS[0],
                trntype=mujoco.mjtTrn.mjTRN_JOINT,
                gear=[0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                ctrlrange=[-limit, limit],
                ctrllimited=mujoco.mjtLimited.mjLIMITED_TRUE,
            )
            spec.add_numeric(name=TILT_NUMERIC, size=TILT_NUMERIC_SIZE)  # filled once compiled
        super().__init__(params, mode, o, baumgarte_timeconst, exact_integrator, spec=spec)
        self.joints = MechanismJoints(self)
        if tilt is not None:
            self._tilt_actuator = self.model.actuator(TILT_ACTUATOR).id
            self.model.numeric(TILT_NUMERIC).data[:] = self._tilt_layout(tilt)
            self.forward()

    def _tilt_layout(self, tilt: TiltTorqueController) -> list[float]:
        """The ``bikesim_tilt`` numeric of ``native/callback.c``."""
        m, mech = self.model, self.mechanism
        joints = PSI_JOINTS + DELTA_JOINTS
        layout = [float(self._tilt_actuator)]
        layout += [float(m.actuator(a).id) for a in MECHANISM_ACTUATORS]
        layout += [float(m.joint(j).qposadr[0]) for j in joints]
        layout += [float(m.joint(j).dofadr[0]) for j in joints]
        layout += [mech.nominal_angle, mech.b, mech.a, mech.L, mech.nominal_height]
        layout += [float(x) for x in effort_limits(mech)]
        weight = (mech.m_platform + mech.m_load) * tilt.g
        layout += [tilt.kp, tilt.kd, tilt.hold[0], tilt.hold[1], tilt.kp_rotation, tilt.kd_rotation, weight]
        assert len(layout) == TILT_NUMERIC_SIZE
        return layout

    def platform(self) -> FloatArray:
        """The platform pose (u [m], w [m], B [rad]) and its rates (u̇, ẇ, Ḃ) from the joint state
        (:func:`bikesim.mechanism.platform_state`): with ``tilt=``, as the native realization
        computed them for the current state; otherwise in Python."""
        if self.tilt is not None:
            self._sync()
            return self.data.userdata[PLATFORM].copy()
        pose, rates, _ = platform_state(self.mechanism, self.joints.positions(), self.joints.rates())
        return np.array([pose.u, pose.w, pose.B, *rates])

    def tilt_command(self, torque: float) -> None:
        """Command the tilt torque [N m] that the native realization applies from the next
        step on (needs ``tilt=``; the actuator range clips it, as MuJoCo clips controls)."""
        if self.tilt is None:
            raise ValueError("tilt_command: this simulation was built without tilt=")
        self.data.ctrl[self._tilt_actuator] = torque


class MechanismJoints:
    """Positions and rates of (ψ₁, ψ₂, δ₁, δ₂) in a simulation of the unmanned bicycle
    (:meth:`on` for a bare model and data, e.g. the welded-frame model)."""

    def __init__(self, sim: UnmannedSimulation) -> None:
        if not isinstance(sim, UnmannedSimulation):
            raise ValueError("sim: not an unmanned bicycle (no mechanism)")
        self._bind(sim.model, sim.data, sim.mechanism, sim.forward)

    @classmethod
    def on(
        cls, model: mujoco.MjModel, data: mujoco.MjData, mechanism: MechanismParameters
    ) -> MechanismJoints:
        """The mechanism's joints in ``model``/``data`` (built by :mod:`bikesim.model.unmanned`)."""
        joints = cls.__new__(cls)
        joints._bind(model, data, mechanism, lambda: mujoco.mj_forward(model, data))
        return joints

    def _bind(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        mechanism: MechanismParameters,
        forward: Callable[[], None],
    ) -> None:
        self.model, self.data, self._forward = model, data, forward
        self.mechanism = mechanism
        joints = PSI_JOINTS + DELTA_JOINTS
        self._q = np.array([model.joint(j).qposadr[0] for j in joints])
        self._v = np.array([model.joint(j).dofadr[0] for j in joints])
        self._actuators = np.array([model.actuator(a).id for a in MECHANISM_ACTUATORS])
        # The hinges measure ψᵢ − ψ₀ (zero at the nominal pose).
        self._offset = np.array([mechanism.nominal_angle] * 2 + [0.0, 0.0])

    def positions(self) -> FloatArray:
        return self.data.qpos[self._q] + self._offset

    def rates(self) -> FloatArray:
        return self.data.qvel[self._v].copy()

    def set_positions(self, values: FloatArray) -> None:
        """Place the mechanism at consistent (ψ₁, ψ₂, δ₁, δ₂) (at rest) and recompute the
        kinematics; the platform hinge follows from the forward kinematics' B."""
        joints = JointValues(*np.asarray(values, dtype=float))
        pose, closure = forward_kinematics(self.mechanism, joints)
        if abs(closure) > 1e-9:
            raise ValueError(f"values: the loop does not close ({closure:.3g} m); use inverse_kinematics")
        for name, value in joint_positions(self.mechanism, joints, pose.B).items():
            self.data.qpos[self.model.joint(name).qposadr[0]] = value
        self.data.qvel[self._v] = 0.0
        self._forward()

    def apply(self, efforts: FloatArray) -> None:
        """Set the four actuators' controls (τ_ψ₁, τ_ψ₂ [N m], F_δ₁, F_δ₂ [N])."""
        self.data.ctrl[self._actuators] = efforts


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


#: The steer lock of :func:`lock_steer` [N m/rad], [N m s/rad]: ≈ 45 Hz and overdamped on the
#: front assembly's ≈ 0.25 kg m² about the steer axis.
STEER_LOCK_STIFFNESS = 2.0e4
STEER_LOCK_DAMPING = 200.0


def lock_steer(
    sim: Simulation, stiffness: float = STEER_LOCK_STIFFNESS, damping: float = STEER_LOCK_DAMPING
) -> None:
    """Lock the steer at δ = 0 with a stiff spring and damper on its joint (MuJoCo joint
    stiffness and damping: passive forces, the damper integrated implicitly), as a
    mechanical steering lock would; the steer motor is left to the caller (zero torque)."""
    m = sim.model
    steer = m.joint(names.STEER)
    m.jnt_stiffness[steer.id] = stiffness
    m.qpos_spring[steer.qposadr[0]] = 0.0
    m.dof_damping[steer.dofadr[0]] = damping
