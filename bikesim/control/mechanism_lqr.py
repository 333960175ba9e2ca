"""The unmanned bicycle balanced (and steered) by steer torque and the mechanism together: one
discrete LQR on the analytic reference linearized with both as inputs
(:func:`bikesim.reference.unmanned_linear.linearize_unmanned`, closed with the env's own servo).

:class:`MechanismLQRPolicy` drives any unmanned env (``UnmannedBicycle-v1``'s load position,
``-v0``'s tilt torque): both inputs, the steer alone (the mechanism held at a zero command:
the steer-only baseline) or the mechanism alone (no steer torque: hands-free riding), and
optionally the heading (the state augmented with the heading error, whose rate is the linear
model's yaw rate ψ̇ = (v δ + c δ̇) cos λ / w, :func:`bikesim.reference.yaw_rate`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bikesim.control.bicycle import OBS_HEADING_ERROR, OBS_SPEED_ERROR, SpeedController
from bikesim.control.discrete import discrete_lqr_gain, zero_order_hold
from bikesim.control.unmanned import bind_unmanned_env
from bikesim.reference.unmanned_linear import linearize_unmanned
from bikesim.sim.unmanned import STEER_LOCK_DAMPING, STEER_LOCK_STIFFNESS

#: Default state weights on (φ, δ, u, B, φ̇, δ̇, u̇, Ḃ), Bryson's rule on the positions: 0.02 rad
#: of lean, 0.2 rad of steer (those of :data:`bikesim.control.DEFAULT_Q`), 5 cm of platform
#: shift, 0.7 rad of platform rotation; rates unweighted.  Units 1/rad², 1/m².
MECHANISM_LQR_Q = (1.0 / 0.02**2, 1.0 / 0.2**2, 1.0 / 0.05**2, 1.0 / 0.7**2, 0.0, 0.0, 0.0, 0.0)
#: Default input weights on (T_δ, c), Bryson's rule: 1 N m of steer torque (that of
#: :data:`bikesim.control.DEFAULT_R`), and for the command 1 N m of tilt torque or 2 cm of load
#: position (the servo's unit decides).
MECHANISM_LQR_R = {"rotation": (1.0, 1.0), "shift": (1.0, 1.0 / 0.02**2)}
#: Default weight on the heading error [1/rad²] when the heading is tracked: 0.1 rad.
HEADING_WEIGHT = 1.0 / 0.1**2
#: Default weight on the heading error's integral [1/(rad s)²] with ``integral=True``: 0.1 rad s.
INTEGRAL_WEIGHT = 1.0 / 0.1**2


class MechanismLQRPolicy:
    """Pedal, steer torque and mechanism command for an unmanned env: (T_δ, c) = −G x on
    x = (φ, δ, u, B, φ̇, δ̇, u̇, Ḃ) from the observation (with ``heading=True``, x also holds
    −e_ψ, the heading error's negative: a target heading to the right is a lean state to the
    left; with ``integral=True`` also its integral ∫ −e_ψ dt, kept by the policy from the
    observations and zeroed by :meth:`reset`, so that a constant moment such as an off-centre
    cargo leaves no heading error), the pedal by the speed PI of
    :class:`~bikesim.control.bicycle.SpeedController`; clipped to the action range.

    G (N m and command units per state unit) is the discrete-time LQR gain of the reference
    model linearized at ``speed`` (default the env's target) with the env's own servo
    (``env.servo``), sampled with a zero-order hold at ``env.dt``; one gain, as the tasks hold
    the speed.  ``inputs`` picks the inputs the design uses — ``("steer", "mechanism")``,
    ``("steer",)`` (the mechanism held at a zero command: the platform modes stay in the
    model) or ``("mechanism",)`` (hands-free) — the others' actions are zero.  On an env with
    ``lock_steer=True`` the design model is closed with the lock's own spring and damper on the
    steer (:data:`~bikesim.sim.unmanned.STEER_LOCK_STIFFNESS`, ``STEER_LOCK_DAMPING``: a steer
    torque −k δ − c δ̇) and only the mechanism may be an input.

    Parameters: ``env`` (wrapped or not), ``q`` (:data:`MECHANISM_LQR_Q`, or an 8×8 matrix;
    with ``heading`` a ninth weight is appended, :data:`HEADING_WEIGHT`, and with ``integral``
    a tenth, :data:`INTEGRAL_WEIGHT`), ``r`` (default :data:`MECHANISM_LQR_R` for the servo's
    kind), ``speed`` [m/s], ``heading``, ``integral``.
    """

    STATE = (
        "lean",
        "steer",
        "platform_shift",
        "platform_rotation",
        "lean_rate",
        "steer_rate",
        "platform_shift_rate",
        "platform_rotation_rate",
    )
    INPUTS = ("steer", "mechanism")

    def __init__(
        self,
        env: Any,
        q: Sequence[float] | ArrayLike = MECHANISM_LQR_Q,
        r: Sequence[float] | None = None,
        *,
        inputs: Sequence[str] = INPUTS,
        speed: float | None = None,
        heading: bool = False,
        heading_weight: float = HEADING_WEIGHT,
        integral: bool = False,
        integral_weight: float = INTEGRAL_WEIGHT,
    ) -> None:
        if integral and not heading:
            raise ValueError("integral: the heading error's integral needs heading=True")
        base, self.index, self.low, self.high = bind_unmanned_env(env, self.STATE)
        servo = getattr(base, "servo", None)
        if servo is None:
            raise ValueError(
                "env: an unmanned env with a mechanism servo (mechanism_action 'shift' or 'rotation')"
            )
        unknown = [i for i in inputs if i not in self.INPUTS]
        if unknown or not inputs:
            raise ValueError(f"inputs: a non-empty subset of {self.INPUTS}, got {tuple(inputs)!r}")
        self.inputs = tuple(inputs)
        locked = bool(getattr(base, "lock_steer", False))
        if locked and "steer" in self.inputs:
            raise ValueError("inputs: the steer is locked (lock_steer=True); use ('mechanism',)")
        self.speed = float(base.target_speed if speed is None else speed)
        self.model = linearize_unmanned(base.params, base.mechanism, self.speed, servo)
        A, B = self.model.A, self.model.B
        if locked:  # the lock's torque on the steer, T_δ = −k δ − c δ̇, closed into A
            lock = np.zeros(len(A))
            lock[self.STATE.index("steer")] = STEER_LOCK_STIFFNESS
            lock[self.STATE.index("steer_rate")] = STEER_LOCK_DAMPING
            A = A - np.outer(B[:, 0], lock)
        Q = np.asarray(q, dtype=float)
        Q = np.diag(Q) if Q.ndim == 1 else Q
        self.heading = heading
        if heading:
            # e' = −ψ̇ with ψ̇ = (v δ + c δ̇) cos λ / w; the state holds −e so that ψ̇ drives it.
            p = base.params
            row = np.zeros(9)
            row[1] = self.speed * math.cos(p.lam) / p.w
            row[5] = p.c * math.cos(p.lam) / p.w
            A = np.block([[A, np.zeros((8, 1))], [row[None, :]]])
            B = np.vstack([B, np.zeros((1, 2))])
            Q = np.block([[Q, np.zeros((8, 1))], [np.zeros((1, 8)), np.array([[heading_weight]])]])
        self.integral = integral
        self._integral = 0.0
        if integral:  # z' = −e, the ninth state
            n = len(A)
            A = np.block([[A, np.zeros((n, 1))], [np.eye(1, n, n - 1), np.zeros((1, 1))]])
            B = np.vstack([B, np.zeros((1, 2))])
            Q = np.block([[Q, np.zeros((n, 1))], [np.zeros((1, n)), np.array([[integral_weight]])]])
        weights = MECHANISM_LQR_R[servo.kind] if r is None else tuple(r)
        columns = [self.INPUTS.index(i) for i in self.inputs]
        Ad, Bd = zero_order_hold(A, B[:, columns], float(base.dt))
        gain = discrete_lqr_gain(Ad, Bd, Q, np.diag(np.asarray(weights, dtype=float)[columns]))
        self.gain = np.zeros((2, len(A)))
        self.gain[columns] = gain
        self.closed_loop = Ad - Bd @ gain
        self.dt = float(base.dt)
        self.speed_loop = SpeedController(float(self.high[0]), self.dt)

    def reset(self) -> None:
        self.speed_loop.reset()
        self._integral = 0.0

    def state(self, obs: ArrayLike) -> NDArray[np.float64]:
        """The design state of an observation (with ``integral``, the integral so far)."""
        o = np.asarray(obs, dtype=float)
        x = o[self.index]
        if not self.heading:
            return x
        x = np.append(x, -o[OBS_HEADING_ERROR])
        return np.append(x, self._integral) if self.integral else x

    def __call__(self, obs: ArrayLike) -> NDArray[np.float32]:
        o = np.asarray(obs, dtype=float)
        steer, command = -(self.gain @ self.state(o))
        if self.integral:  # forward Euler, as the zero-order-hold design sees it to O(dt)
            self._integral -= float(o[OBS_HEADING_ERROR]) * self.dt
        action = np.zeros(len(self.low))
        action[:3] = self.speed_loop(float(o[OBS_SPEED_ERROR])), steer, command
        return np.clip(action, self.low, self.high).astype(np.float32)
