"""The unmanned bicycle in a simulation: its :class:`UnmannedSimulation`, the mechanism's joints
and their actuation.

* :class:`MechanismJoints` — positions and rates of (ψ₁, ψ₂, δ₁, δ₂), the four actuators;
* :class:`PlatformPoseController` — a commanded platform pose (u, w, B) realized with
  actuator-level feedback: the joint targets come from the closed-form inverse kinematics
  (:mod:`bikesim.mechanism`), each of the four actuators runs a PD loop on its own joint,
  plus a feed-forward of the efforts that hold the platform and load against gravity
  (minimum-norm through the force map).  Targets from the inverse kinematics are
  consistent, so the redundant loops do not fight at the target;
* :class:`UnmannedSimulation` with ``servo=`` — a mechanism command (load position or tilt
  torque, :mod:`bikesim.mechanism.servo`) realized through the four actuators by the native
  callback (what the unmanned environments' mechanism action drives);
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

from bikesim.conventions import point_to_mujoco
from bikesim.mechanism import Joints as JointValues
from bikesim.mechanism import (
    MechanismParameters,
    Pose,
    effort_limits,
    efforts_for_wrench,
    forward_kinematics,
    inverse_kinematics,
    platform_state,
)
from bikesim.mechanism.servo import PlatformServo
from bikesim.model import ModelOptions, names
from bikesim.model.unmanned import (
    CARGO,
    DELTA_JOINTS,
    MECHANISM_ACTUATORS,
    PSI_JOINTS,
    add_cargo,
    build_unmanned_scene_spec,
    joint_positions,
)
from bikesim.parameters import CRESCENDO, WhippleParameters
from bikesim.sim.exact import SERVO_NUMERIC, CompiledScene, ExactSetup, compile_scene
from bikesim.sim.layout import MOTION, SERVO
from bikesim.sim.modes import DEFAULT_MODE
from bikesim.sim.native import PLATFORM
from bikesim.sim.simulation import Simulation

FloatArray = NDArray[np.float64]

#: The force-free actuator whose control is the mechanism command (``servo=`` models).
COMMAND_ACTUATOR = "mechanism_command"


def unmanned_scene(
    params: WhippleParameters,
    mechanism: MechanismParameters,
    mode: str,
    options: ModelOptions,
    setup: ExactSetup | None = None,
    *,
    servo: PlatformServo | None = None,
    cargo: tuple[float, float, tuple[float, float, float]] | None = None,
) -> CompiledScene:
    """The unmanned bicycle's scene compiled for ``mode`` (:func:`~bikesim.sim.exact.compile_scene`),
    with ``servo``'s command actuator and filled ``bikesim_servo`` numeric and ``cargo``'s box
    (arguments as :class:`UnmannedSimulation`'s): the model alone, nothing native built or loaded."""
    spec = build_unmanned_scene_spec(params, mechanism, options)
    if cargo is not None:
        mass, half_size, position = cargo
        add_cargo(spec, params, mass, half_size, np.asarray(position, dtype=float))
    if servo is not None:
        spec.add_actuator(
            name=COMMAND_ACTUATOR,
            target=PSI_JOINTS[0],
            trntype=mujoco.mjtTrn.mjTRN_JOINT,
            gear=[0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            ctrlrange=[-servo.command_range, servo.command_range],
            ctrllimited=mujoco.mjtLimited.mjLIMITED_TRUE,
        )
        spec.add_numeric(name=SERVO_NUMERIC, size=SERVO.size)  # filled once compiled
    scene = compile_scene(spec, mode, setup)
    if servo is not None:
        scene.model.numeric(SERVO_NUMERIC).data[:] = servo_numbers(scene.model, mechanism, servo)
    return scene


def servo_numbers(model: mujoco.MjModel, mechanism: MechanismParameters, servo: PlatformServo) -> list[float]:
    """The ``bikesim_servo`` numeric (:data:`bikesim.sim.layout.SERVO`) of ``servo`` on ``model``."""
    joints = PSI_JOINTS + DELTA_JOINTS
    fields: dict[str, list[float]] = {
        "command_actuator": [float(model.actuator(COMMAND_ACTUATOR).id)],
        "actuators": [float(model.actuator(a).id) for a in MECHANISM_ACTUATORS],
        "qposadr": [float(model.joint(j).qposadr[0]) for j in joints],
        "dofadr": [float(model.joint(j).dofadr[0]) for j in joints],
        "psi0": [mechanism.nominal_angle],
        "b": [mechanism.b],
        "a": [mechanism.a],
        "L": [mechanism.L],
        "h0": [mechanism.nominal_height],
        "limits": [float(x) for x in effort_limits(mechanism)],
    }
    numbers = servo.as_numbers()
    for name in ("stiffness", "damping", "hold", "command_target", "command_force"):
        fields[name], numbers = numbers[:3], numbers[3:]
    fields["weight"] = numbers
    return SERVO.pack(fields)


class UnmannedSimulation(Simulation):
    """The unmanned bicycle (:mod:`bikesim.model.unmanned`): the riderless ``params`` (default
    the ``crescendo`` preset) carrying the tilt mechanism ``mechanism`` (default
    :class:`~bikesim.mechanism.MechanismParameters`), in either contact mode.  In the exact mode
    the mechanism's loop closure and joint limits are enforced by the same callback as the
    rolling constraints.  Other arguments as :class:`~bikesim.sim.Simulation`;
    :attr:`joints` reaches the mechanism.

    With ``servo`` (a :class:`~bikesim.mechanism.servo.PlatformServo`: what the command is,
    its gains and range), the model gets a force-free actuator ``mechanism_command`` whose
    control is the command (a load position [m] or a tilt torque [N m], within the servo's
    range), and the native callback realizes it through the four mechanism actuators at every
    physics step, inside ``mj_step`` — :meth:`PlatformServo.efforts` in C, the efforts held
    over each step as the Python realization holds them (:meth:`command` sets it).

    With ``cargo`` = (mass [kg], half-edge [m], centre (x, y, z) [m], Meijaard axes of the
    upright bicycle), a cargo box rides fixed on the rear frame
    (:func:`bikesim.model.unmanned.add_cargo`); :meth:`place_cargo` moves it sideways.

    With ``scene`` (:func:`unmanned_scene` of the same ``params``, ``mechanism``, ``mode``,
    ``options``, ``servo`` and ``cargo``), that compiled scene is simulated instead of a new one.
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
        servo: PlatformServo | None = None,
        cargo: tuple[float, float, tuple[float, float, float]] | None = None,
        scene: CompiledScene | None = None,
    ) -> None:
        self.mechanism = mechanism if mechanism is not None else MechanismParameters()
        self.servo = servo
        o = options or ModelOptions()
        if scene is None:
            setup = ExactSetup(baumgarte_timeconst, exact_integrator)
            scene = unmanned_scene(params, self.mechanism, mode, o, setup, servo=servo, cargo=cargo)
        super().__init__(params, mode, o, scene=scene)
        self.joints = MechanismJoints(self)
        self._cargo = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, CARGO)
        if servo is not None:
            self._command_actuator = self.model.actuator(COMMAND_ACTUATOR).id

    def platform(self) -> FloatArray:
        """The platform pose (u [m], w [m], B [rad]) and its rates (u̇, ẇ, Ḃ) from the joint state
        (:func:`bikesim.mechanism.platform_state`): with ``servo=``, as the native realization
        computed them for the current state; otherwise in Python."""
        if self.servo is not None:
            self._sync()
            return self.data.userdata[PLATFORM].copy()
        pose, rates, _ = platform_state(self.mechanism, self.joints.positions(), self.joints.rates())
        return np.array([pose.u, pose.w, pose.B, *rates])

    def _platform_row(self) -> list[float]:
        return [float(x) for x in self.platform().tolist()]

    @property
    def native_rows(self) -> bool:
        """The motion rows are computed in C only with the servo, whose realization holds the
        platform's pose (raw efforts: the platform from :meth:`platform` in Python)."""
        return self.servo is not None and super().native_rows

    def _native_row(self) -> list[float]:
        row = super()._native_row()
        if self.servo is None:  # the C row has no platform without the servo's realization
            row[MOTION.slice("platform")] = self._platform_row()
        return row

    def place_cargo(self, offset: float) -> None:
        """Move the cargo (built with ``cargo=``) to ``offset`` [m] to the right of the frame's
        mid-plane (Meijaard's y), its height and place along the frame kept; for a new
        episode (call before :meth:`set_upright`)."""
        if self._cargo < 0:
            raise ValueError("place_cargo: this simulation was built without cargo=")
        self.model.body_pos[self._cargo, 1] = point_to_mujoco(0.0, offset, 0.0)[1]
        self._stale = True

    def command(self, value: float) -> None:
        """Set the mechanism command (a load position [m] or a tilt torque [N m], as the servo
        says) that the native realization applies from the next step on (needs ``servo=``; the
        actuator range clips it, as MuJoCo clips controls)."""
        if self.servo is None:
            raise ValueError("command: this simulation was built without servo=")
        self.data.ctrl[self._command_actuator] = value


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

    def efforts(self) -> FloatArray:
        """The four actuators' controls now (τ_ψ₁, τ_ψ₂ [N m], F_δ₁, F_δ₂ [N]): what a servo
        wrote at the last forward or step."""
        return self.data.ctrl[self._actuators].copy()

    def set_rates(self, rates: FloatArray) -> None:
        """Set the joint rates (ψ̇₁, ψ̇₂, δ̇₁, δ̇₂) [rad/s, m/s], as given (consistency is the
        caller's; the loop closure then pulls them together)."""
        self.data.qvel[self._v] = rates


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


#: The steer lock of :func:`lock_steer` [N m/rad], [N m s/rad]: ≈ 45 Hz and overdamped on the
#: front assembly's ≈ 0.25 kg m² about the steer axis.
STEER_LOCK_STIFFNESS = 2.0e4
STEER_LOCK_DAMPING = 200.0


def lock_steer(
    sim: Simulation | mujoco.MjModel,
    stiffness: float = STEER_LOCK_STIFFNESS,
    damping: float = STEER_LOCK_DAMPING,
) -> None:
    """Lock the steer at δ = 0 with a stiff spring and damper on its joint (MuJoCo joint
    stiffness and damping: passive forces, the damper integrated implicitly), as a
    mechanical steering lock would; the steer motor is left to the caller (zero torque).
    Given a simulation, its model is changed; given a model, that model."""
    m = sim if isinstance(sim, mujoco.MjModel) else sim.model
    steer = m.joint(names.STEER)
    m.jnt_stiffness[steer.id] = stiffness
    m.qpos_spring[steer.qposadr[0]] = 0.0
    m.dof_damping[steer.dofadr[0]] = damping
