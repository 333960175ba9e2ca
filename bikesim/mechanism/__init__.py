"""The 2-RHR parallel tilt mechanism of the unmanned bicycle (Liu, Jia & Han 2009), no mujoco.

* :mod:`~bikesim.mechanism.parameters` — :class:`MechanismParameters` and the unmanned
  bicycle's parameter set :class:`UnmannedParameters` (bicycle + mechanism), its files and
  presets;
* :mod:`~bikesim.mechanism.kinematics` — closed-form inverse and forward kinematics, the
  velocity Jacobian, the force map and the minimum-norm efforts, the workspace;
* :mod:`~bikesim.mechanism.servo` — :class:`PlatformServo`: how one command (a load position
  or a tilt torque) becomes the four efforts.

Both sides of every comparison use these: the MJCF model (:mod:`bikesim.model.unmanned`)
and the analytic references (:mod:`bikesim.reference.mechanism_dynamics`).
"""

from bikesim.mechanism.kinematics import (
    Joints,
    Pose,
    available_tilt_torque,
    effort_limits,
    efforts_for_wrench,
    forward_kinematics,
    in_workspace,
    inverse_kinematics,
    min_norm_efforts,
    platform_joints,
    platform_state,
    velocity_jacobian,
    workspace_travel,
    wrench_from_efforts,
)
from bikesim.mechanism.parameters import (
    MECHANISM_PRESETS,
    UNMANNED_PRESETS,
    MechanismParameters,
    UnmannedParameters,
    resolve_any_parameters,
    save_unmanned_parameters,
)
from bikesim.mechanism.servo import KINDS as SERVO_KINDS
from bikesim.mechanism.servo import PlatformServo, rotation_servo, shift_servo

__all__ = [
    "MECHANISM_PRESETS",
    "SERVO_KINDS",
    "UNMANNED_PRESETS",
    "Joints",
    "MechanismParameters",
    "PlatformServo",
    "Pose",
    "UnmannedParameters",
    "available_tilt_torque",
    "effort_limits",
    "efforts_for_wrench",
    "forward_kinematics",
    "in_workspace",
    "inverse_kinematics",
    "min_norm_efforts",
    "platform_joints",
    "platform_state",
    "resolve_any_parameters",
    "rotation_servo",
    "save_unmanned_parameters",
    "shift_servo",
    "velocity_jacobian",
    "workspace_travel",
    "wrench_from_efforts",
]
