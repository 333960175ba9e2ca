"""The unmanned bicycle balanced in motion by steer and tilt torque together: a three-input
policy (pedal, steer, tilt) whose steer and tilt come from one discrete LQR designed on the
analytic reference linearized with the tilt torque as an input
(:func:`bikesim.reference.unmanned_linear.linearize_unmanned`)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bikesim.control.bicycle import OBS_SPEED_ERROR, SpeedController
from bikesim.control.discrete import discrete_lqr_gain, zero_order_hold
from bikesim.control.unmanned import bind_unmanned_env
from bikesim.reference.unmanned_linear import TiltRealization, linearize_unmanned

#: Default state weights on (φ, δ, u, B, φ̇, δ̇, u̇, Ḃ), Bryson's rule on the positions: 0.02 rad
#: of lean, 0.2 rad of steer (those of :data:`bikesim.control.DEFAULT_Q`), 5 cm of platform
#: shift, 0.7 rad of platform rotation; rates unweighted.  Units 1/rad², 1/m².
TILT_LQR_Q = (1.0 / 0.02**2, 1.0 / 0.2**2, 1.0 / 0.05**2, 1.0 / 0.7**2, 0.0, 0.0, 0.0, 0.0)
#: Default input weights on (T_δ, T): 1 / (1 N m)² each (the steer's as in
#: :data:`bikesim.control.DEFAULT_R`), units 1/(N m)².
TILT_LQR_R = (1.0, 1.0)


class TiltLQRPolicy:
    """Pedal, steer and tilt torque for ``UnmannedBicycle-v0`` (``balance``): (T_δ, T) = −G x
    on x = (φ, δ, u, B, φ̇, δ̇, u̇, Ḃ) from the observation, the pedal by the speed PI of
    :class:`~bikesim.control.bicycle.SpeedController`; clipped to the action range.

    G (2×8; N m per rad, m, rad/s, m/s) is the discrete-time LQR gain of the reference model
    linearized at the env's target speed with the env's own tilt realization (its
    ``TiltTorqueController`` gains), sampled with a zero-order hold at ``env.dt``; one gain
    (no schedule), as the balance task holds the speed.  With ``tilt=False`` the tilt column
    is dropped from the design (a two-input LQR on the same model: steer only, platform
    modes included) and the tilt action is zero.

    Parameters: ``env`` (wrapped or not), ``q`` (:data:`TILT_LQR_Q`, or an 8×8 matrix),
    ``r`` (:data:`TILT_LQR_R`), ``speed`` — design speed [m/s] (default: the env's target).
    """

    STATE = (
        "lean φ",
        "steer δ",
        "platform shift u (right > 0)",
        "platform rotation B (right end down > 0)",
        "lean rate φ̇",
        "steer rate δ̇",
        "platform shift rate u̇",
        "platform rotation rate Ḃ",
    )

    def __init__(
        self,
        env: Any,
        q: Sequence[float] | ArrayLike = TILT_LQR_Q,
        r: Sequence[float] = TILT_LQR_R,
        *,
        tilt: bool = True,
        speed: float | None = None,
    ) -> None:
        base, self.index, self.low, self.high = bind_unmanned_env(env, self.STATE)
        t = base.tilt
        gains = TiltRealization(t.kp, t.kd, t.kp_rotation, t.kd_rotation)
        self.speed = float(base.target_speed if speed is None else speed)
        self.model = linearize_unmanned(base.params, base.mechanism, self.speed, gains)
        Q = np.asarray(q, dtype=float)
        Q = np.diag(Q) if Q.ndim == 1 else Q
        inputs = [0, 1] if tilt else [0]
        Ad, Bd = zero_order_hold(self.model.A, self.model.B[:, inputs], float(base.dt))
        gain = discrete_lqr_gain(Ad, Bd, Q, np.diag(np.asarray(r, dtype=float)[inputs]))
        self.gain = np.zeros((2, 8))
        self.gain[inputs] = gain
        self.closed_loop = Ad - Bd @ gain
        self.tilt = tilt
        self.speed_loop = SpeedController(float(self.high[0]), float(base.dt))

    def reset(self) -> None:
        self.speed_loop.reset()

    def __call__(self, obs: ArrayLike) -> NDArray[np.float32]:
        o = np.asarray(obs, dtype=float)
        steer, tilt = -(self.gain @ o[self.index])
        action = np.array([self.speed_loop(float(o[OBS_SPEED_ERROR])), steer, tilt])
        return np.clip(action, self.low, self.high).astype(np.float32)
