"""The 2-RHR parallel tilt mechanism of the unmanned bicycle (Liu, Jia & Han 2009), no mujoco.

* :mod:`~bikesim.mechanism.parameters` — :class:`MechanismParameters` and the unmanned
  bicycle's parameter set :class:`UnmannedParameters` (bicycle + mechanism), its files and
  presets;
* :mod:`~bikesim.mechanism.kinematics` — closed-form inverse and forward kinematics, the
  velocity Jacobian, the force map and the minimum-norm efforts, the workspace.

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
    UNMANNED_PRESETS,
    MechanismParameters,
    UnmannedParameters,
    resolve_any_parameters,
    save_unmanned_parameters,
)

__all__ = [
    "UNMANNED_PRESETS",
    "Joints",
    "MechanismParameters",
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
    "save_unmanned_parameters",
    "velocity_jacobian",
    "workspace_travel",
    "wrench_from_efforts",
]
