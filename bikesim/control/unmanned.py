"""Controllers of the unmanned bicycle: riding with steer and tilt, and balancing at standstill.

* :class:`UnmannedRideController` balances and steers it in motion: the steer-torque LQR,
  heading and speed loops of :mod:`bikesim.control.bicycle`, designed on the Whipple model
  with the mechanism frozen at its nominal pose
  (:func:`bikesim.reference.unmanned.frozen_parameters`), plus a tilt assist that shifts the
  load against the lean error (u = −k_tilt (φ − φ_ref), held by the platform-pose servo).
* :class:`StandstillTiltController` balances it at rest with the steer locked by the tilt
  torque alone (a discrete LQR on :func:`bikesim.reference.standstill.standstill_tilt_model`),
  on ``UnmannedBicycle-v0``'s observations.
* :class:`StandstillShiftController` balances it at rest with the steer locked by shifting
  the load (an LQR on :func:`bikesim.reference.standstill.standstill_lean_model`).

The mechanism's actuation they drive (joints, pose servo, steer lock) is
:mod:`bikesim.sim.unmanned`; the environments' servo is :mod:`bikesim.mechanism.servo`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from bikesim.control.bicycle import HeadingController, LQRController, SpeedController
from bikesim.control.discrete import discrete_lqr_gain, zero_order_hold
from bikesim.envs.observations import UNMANNED_OBSERVATION, observation_index
from bikesim.mechanism import MechanismParameters, Pose, platform_state, workspace_travel
from bikesim.model import names
from bikesim.parameters import WhippleParameters
from bikesim.reference.standstill import standstill_lean_model, standstill_tilt_model
from bikesim.reference.unmanned import frozen_parameters
from bikesim.sim.unmanned import MechanismJoints, PlatformPoseController, UnmannedSimulation

FloatArray = NDArray[np.float64]


class UnmannedRideController:
    """Pedal, steer and tilt for the unmanned bicycle at a target speed and heading.

    ``__call__(sim)`` sets all six controls of the simulation: pedal torque (PI on speed),
    steer torque (LQR on (φ, δ, φ̇, δ̇) with the heading loop's lean reference) and the
    four mechanism efforts (:class:`~bikesim.sim.unmanned.PlatformPoseController` towards the platform pose
    (−k_tilt (φ − φ_ref), 0, 0), clipped to ``max_shift``).  ``tilt=False`` holds the
    platform centred.  Heading ψ and lean φ are the paper's (positive to the right).

    Parameters: ``speed`` [m/s], ``heading`` [rad], ``k_tilt`` [m/rad], ``max_shift`` [m],
    ``period`` — control period [s] (controls are held in between; a multiple of the
    simulation's timestep).
    """

    def __init__(
        self,
        sim: UnmannedSimulation,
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

    def __call__(self, sim: UnmannedSimulation) -> None:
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


def bind_unmanned_env(env: Any, names: Sequence[str]) -> tuple[Any, list[int], FloatArray, FloatArray]:
    """(the unwrapped env, the observation indices of ``names``, action low, action high) of an
    ``UnmannedBicycle-v0`` (wrapped or not), read through the task specification."""
    base = getattr(env, "unwrapped", env)
    index = [observation_index(name, UNMANNED_OBSERVATION) for name in names]
    low = np.asarray(base.action_space.low, dtype=float)
    return base, index, low, np.asarray(base.action_space.high, dtype=float)


#: Default state weights of :class:`StandstillTiltController` on (φ, u, B, φ̇, u̇, Ḃ), Bryson's
#: rule on the positions (10 mrad of lean, 5 cm of shift, 0.7 rad of platform rotation), rates
#: unweighted; units 1/rad², 1/m², 1/rad².
STANDSTILL_Q = (1.0 / 0.01**2, 1.0 / 0.05**2, 1.0 / 0.7**2, 0.0, 0.0, 0.0)
#: Default tilt-torque weight, 1 / (1 N m)² [1/(N m)²].  The tilt torque moves the lean so weakly
#: that the gain is then already near the minimum-energy stabilizing one (a larger r barely
#: lowers it); a much smaller r (e.g. 1 / (34 N m)²) saturates the torque from a few mrad and
#: ends in a limit cycle of ±0.01 rad instead of settling.
STANDSTILL_R = 1.0


class StandstillTiltController:
    """Balance at standstill by the tilt torque alone, for ``UnmannedBicycle-v0`` with
    ``target_speed=0`` and ``lock_steer=True``: pedal and steer torque zero, tilt torque
    T = −G x on x = (φ, u, B, φ̇, u̇, Ḃ) from the observation, clipped to the action range.

    G is the discrete-time LQR gain (cost Σ xᵀQx + r T²) of :func:`standstill_tilt_model`
    closed with the environment's own realization of the tilt torque (its rotation
    :class:`~bikesim.mechanism.servo.PlatformServo`: u held by the task-space PD, B
    centred), sampled with a zero-order hold at the control period ``env.dt``: the platform's
    own modes (time constants down to ≈ 5 ms) are not slow against the 10 ms period.  Units:
    G in N m per (rad, m, rad, rad/s, m/s, rad/s).  From rest the bicycle is recoverable only
    below :meth:`~bikesim.reference.standstill.StandstillTiltModel.recoverable_lean` (≈ 4.0 mrad
    for the default mechanism).

    Parameters
    ----------
    env
        The environment (wrapped or not): parameters, mechanism, tilt realization, control
        period and action range come from it; the observation layout from the task
        specification.
    q
        Diagonal state weights (:data:`STANDSTILL_Q`) or a 6×6 matrix.
    r
        Tilt-torque weight [1/(N m)²] (:data:`STANDSTILL_R`).
    """

    #: Observation names of x = (φ, u, B, φ̇, u̇, Ḃ) in the task specification's
    #: :data:`~bikesim.envs.observations.UNMANNED_OBSERVATION`.
    STATE = (
        "lean",
        "platform_shift",
        "platform_rotation",
        "lean_rate",
        "platform_shift_rate",
        "platform_rotation_rate",
    )

    def __init__(
        self, env: Any, q: Sequence[float] | ArrayLike = STANDSTILL_Q, r: float = STANDSTILL_R
    ) -> None:
        base, self.index, self.low, self.high = bind_unmanned_env(env, self.STATE)
        self.model = standstill_tilt_model(base.params, base.mechanism)
        A, b = self.model.system(base.servo)
        Q = np.asarray(q, dtype=float)
        Q = np.diag(Q) if Q.ndim == 1 else Q
        weight = float(r)
        Ad, bd = zero_order_hold(A, b, float(base.dt))
        self.Q, self.r = Q, weight
        self.gain = discrete_lqr_gain(Ad, bd, Q, [[weight]]).ravel()
        self.closed_loop = Ad - bd @ self.gain[None, :]

    def reset(self) -> None:
        pass

    def __call__(self, obs: ArrayLike) -> NDArray[np.float32]:
        x = np.asarray(obs, dtype=float)[self.index]
        action = np.zeros(len(self.low))
        action[2] = -float(self.gain @ x)
        return np.clip(action, self.low, self.high).astype(np.float32)


@dataclass
class StandstillShiftController:
    """Balance at rest with the steer locked by shifting the load sideways: an LQR designed on
    the linearized standstill lean model (:func:`~bikesim.reference.unmanned.standstill_lean_model`)
    with the platform shift u as a kinematic input.

    With u imposed, the model's first row reads φ̈ = (g Σmh φ + g m_y u − k ü) / M, a linear
    system in x = (φ, φ̇, u, u̇) driven by a = ü.  The gain K (continuous LQR, weights
    ``q`` on x and ``r`` on a) gives a = −K x from the measured lean, platform shift and
    their rates; a is integrated into the commanded shift (clipped to ± ``travel`` [m]),
    which :class:`~bikesim.sim.unmanned.PlatformPoseController` holds through the four
    actuators.  Called every ``period`` [s]; units of K: m/s² per (rad, rad/s, m, m/s).
    ``travel`` defaults to 95 % of the mechanism's :func:`~bikesim.mechanism.workspace_travel`
    along u.
    """

    mechanism: MechanismParameters
    params: WhippleParameters
    q: tuple[float, float, float, float] = (1000.0, 0.0, 1.0, 0.0)
    r: float = 0.01
    period: float = 0.001
    travel: float | None = None

    def __post_init__(self) -> None:
        self.limit = (
            0.95 * workspace_travel(self.mechanism, "u") if self.travel is None else float(self.travel)
        )
        """The shift command's bound [m]."""
        model = standstill_lean_model(self.params, self.mechanism)
        M, k, g = model.inertia, model.coupling, model.g
        A = np.array(
            [
                [0.0, 1.0, 0.0, 0.0],
                [g * model.mass_height / M, 0.0, g * model.shift_moment / M, 0.0],
                [0.0, 0.0, 0.0, 1.0],
                [0.0, 0.0, 0.0, 0.0],
            ]
        )
        b = np.array([[0.0], [-k / M], [0.0], [1.0]])
        P = scipy.linalg.solve_continuous_are(A, b, np.diag(self.q), np.array([[self.r]]))
        self.gain = (b.T @ P).ravel() / self.r
        self.closed_loop = A - b @ self.gain[None, :]
        self.servo = PlatformPoseController(self.mechanism, g=self.params.g)
        self.reset()

    def reset(self) -> None:
        self.shift, self.shift_rate = 0.0, 0.0

    def efforts(self, lean: float, lean_rate: float, positions: FloatArray, rates: FloatArray) -> FloatArray:
        """The actuator efforts for one control period, from the measured lean [rad], lean rate
        [rad/s] and joint state (ψ₁, ψ₂, δ₁, δ₂ and rates)."""
        pose, pose_rates, _ = platform_state(self.mechanism, positions, rates)
        a = -float(self.gain @ np.array([lean, lean_rate, pose.u, pose_rates[0]]))
        self.shift_rate += a * self.period
        self.shift = min(self.limit, max(-self.limit, self.shift + self.shift_rate * self.period))
        return self.servo.efforts(Pose(self.shift, 0.0, 0.0), positions, rates)
