"""The unmanned bicycle's lean–steer–platform dynamics linearized about straight running, with
the steer torque and the mechanism command as inputs: the model the LQRs of
:mod:`bikesim.control.mechanism_lqr` are designed on.

It is the Jacobian, by central differences, of the nonlinear constrained model
:class:`bikesim.reference.unmanned_dynamics.UnmannedBicycleModel` (no fit to any simulation)
about upright straight running at speed v with the platform at rest, closed with the servo
that realizes the environments' mechanism command c (:class:`bikesim.mechanism.servo.PlatformServo`:
the load position or the tilt torque): the platform's generalized forces are the servo law

    wrenchᵢ = fᵢ c + kᵢ (hᵢ + tᵢ c − pᵢ) − dᵢ ṗᵢ + (0, (m_platform + m_load) g, 0)ᵢ

on p = (u, w, B), realized by the minimum-norm efforts of :func:`bikesim.mechanism.min_norm_efforts`.
The bars' own weight is not compensated, so the equilibrium has the platform a little below
its nominal height (w* < 0, solved for); u* = B* = 0 by symmetry.

By the bicycle's left–right symmetry the lateral states x = (φ, δ, u, B, φ̇, δ̇, u̇, Ḃ) decouple
at first order from the symmetric ones (w, ẇ, the forward speed) and from the yaw and the
position, so the model is ẋ = A x + B (T_δ, c) on these eight (:attr:`UnmannedLinearModel.coupling`
records the largest cross term that the reduction drops).  Paper axes (x forward, y right,
z down); φ, δ, B positive to the right (B: right end down); T_δ the steer torque [N m], c in
the servo's unit (m or N m).  No mujoco here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import brentq

from bikesim.mechanism import MechanismParameters, Pose, min_norm_efforts
from bikesim.mechanism.servo import PlatformServo
from bikesim.parameters import WhippleParameters
from bikesim.reference.nonlinear import Torques
from bikesim.reference.unmanned_dynamics import (
    DELTA,
    INDEPENDENT_COORDINATES,
    INDEPENDENT_SPEEDS,
    MECHANISM,
    PHI,
    UnmannedBicycleModel,
)

FloatArray = NDArray[np.float64]

#: The lateral state, in order.
LATERAL_STATE = ("phi", "delta", "u", "B", "phi_rate", "delta_rate", "u_rate", "B_rate")
#: The inputs, in order: steer torque T_δ [N m] and the mechanism command c (servo units).
INPUTS = ("steer_torque", "mechanism_command")

# Where the lateral and the symmetric states sit in the reference integrator's state
# [X, Y, ψ, φ, δ, θ_R, θ_F, u, w, B, φ̇, δ̇, θ̇_R, u̇, ẇ, Ḃ].
_X = list(INDEPENDENT_COORDINATES)
_LATERAL = [_X.index(PHI), _X.index(DELTA), 7, 9, 10, 11, 13, 15]
_SYMMETRIC = [8, 12, 14]  # w, θ̇_R, ẇ


@dataclass(frozen=True)
class UnmannedLinearModel:
    """ẋ = A x + B v on the lateral state :data:`LATERAL_STATE` and inputs :data:`INPUTS`."""

    speed: float
    """v [m/s]."""
    A: FloatArray
    B: FloatArray
    platform_height: float
    """w* [m]: the equilibrium platform height (relative to the nominal pose)."""
    coupling: float
    """Largest |∂(lateral rates)/∂(symmetric state)| and |∂(symmetric rates)/∂(lateral
    state)| of the full Jacobian, relative to the largest lateral entry: what the
    reduction to the lateral states neglects (round-off for a symmetric model)."""

    def eigenvalues(self) -> FloatArray:
        """Eigenvalues of A [1/s], sorted by real part (largest first)."""
        lam = np.linalg.eigvals(self.A)
        return np.asarray(lam[np.argsort(-lam.real, kind="stable")])


class _Dynamics:
    """ẋ of the reference integrator's 16-vector under the servo's command."""

    def __init__(self, p: WhippleParameters, m: MechanismParameters, servo: PlatformServo) -> None:
        self.model = UnmannedBicycleModel(p, m)
        self.m, self.servo = m, servo
        self.weight = servo.weight

    def __call__(self, x: FloatArray, steer: float = 0.0, command: float = 0.0) -> FloatArray:
        q = np.zeros(18)
        q[_X] = x[:10]
        q = self.model.complete(q)
        B, _ = self.model.constraint_jacobian(q)
        Tt = self.model.speed_map(B)
        qd = Tt @ x[10:]
        u, w, b = q[13:16]
        pose = Pose(float(u), float(w), float(b))
        wrench = self.servo.wrench(pose, qd[13:16], command)
        efforts = min_norm_efforts(self.m, pose, wrench)
        assert np.allclose(q[MECHANISM][4:], (u, w, b))
        _, qdd = self.model.state_derivative(q, x[10:], Torques(steer=steer), efforts)
        return np.concatenate([qd[_X], qdd[list(INDEPENDENT_SPEEDS)]])


def linearize_unmanned(
    p: WhippleParameters,
    m: MechanismParameters,
    speed: float,
    servo: PlatformServo,
    step: float = 1e-6,
) -> UnmannedLinearModel:
    """:class:`UnmannedLinearModel` at ``speed`` [m/s] with the mechanism command realized by
    ``servo`` (central differences of step ``step`` in every state [rad, m, rad/s, m/s] and
    input [N m, and the command's unit])."""
    f = _Dynamics(p, m, servo)
    x0 = np.zeros(16)
    x0[12] = -speed / p.rR  # θ̇_R (v = −r_R θ̇_R)

    def vertical_acceleration(w: float) -> float:
        x = x0.copy()
        x[8] = w
        return float(f(x)[14])

    reach = 10.0 * f.weight / servo.stiffness[1]
    x0[8] = brentq(vertical_acceleration, -reach, reach, xtol=1e-15)

    states = _LATERAL + _SYMMETRIC
    J = np.zeros((16, len(states)))
    for k, i in enumerate(states):
        dx = np.zeros(16)
        dx[i] = step
        J[:, k] = (f(x0 + dx) - f(x0 - dx)) / (2 * step)
    inputs = np.column_stack(
        [
            (f(x0, steer=step) - f(x0, steer=-step)) / (2 * step),
            (f(x0, command=step) - f(x0, command=-step)) / (2 * step),
        ]
    )
    n = len(_LATERAL)
    A = J[_LATERAL, :n]
    scale = float(np.max(np.abs(A)))
    coupling = max(float(np.max(np.abs(J[_LATERAL, n:]))), float(np.max(np.abs(J[_SYMMETRIC, :n])))) / scale
    return UnmannedLinearModel(
        speed=float(speed), A=A, B=inputs[_LATERAL], platform_height=float(x0[8]), coupling=coupling
    )
