"""Steady turns of the unmanned bicycle with its platform held shifted and/or tilted.

A steady turn of :class:`~bikesim.reference.unmanned_dynamics.UnmannedBicycleModel` with the
platform at rest at a pose (u, w, B) in the rear frame: φ̇ = δ̇ = 0, the platform's rates
zero, the rear wheel spinning steadily, and the six independent accelerations zero.  θ̈_R = 0
holds by itself (nothing does work), so five equations — φ̈ = δ̈ = ü = ẅ = B̈ = 0 — fix five
unknowns: the steer torque T_δ, the platform wrench (F_u, F_w, M_B) that the mechanism must
exert (realized by the minimum-norm efforts of :func:`bikesim.mechanism.min_norm_efforts`, the
same realization as the simulation's), and one of lean and steer given the other and the
speed.  A load shifted sideways makes the bicycle asymmetric: with the steer at zero it
runs straight leaning against the load (the static balance lean of
:func:`bikesim.reference.unmanned.static_balance_lean`, with a steer torque that holds the
leaning front frame), and its turns to the two sides differ.

Speed is the rear contact's path speed, as in :mod:`bikesim.reference.steady_turn`, whose
solver supplies the bicycle's contact kinematics.  No mujoco here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import root

from bikesim.mechanism import MechanismParameters, Pose, min_norm_efforts
from bikesim.parameters import WhippleParameters
from bikesim.reference.nonlinear import Torques
from bikesim.reference.steady_turn import SteadyTurnSolver
from bikesim.reference.unmanned import frozen_parameters
from bikesim.reference.unmanned_dynamics import (
    BICYCLE,
    DELTA,
    INDEPENDENT_COORDINATES,
    INDEPENDENT_SPEEDS,
    PHI,
    PSI,
    THETA,
    UnmannedBicycleModel,
)

FloatArray = NDArray[np.float64]
_X = list(INDEPENDENT_COORDINATES)


@dataclass(frozen=True)
class UnmannedSteadyTurn:
    """A steady turn of the unmanned bicycle, platform at rest at ``pose`` (SI, rad)."""

    lean: float
    steer: float
    speed: float
    """Rear contact path speed [m/s]."""
    steer_torque: float
    """T_δ [N m]."""
    pose: Pose
    wrench: tuple[float, float, float]
    """(F_u [N], F_w [N], M_B [N m]) the mechanism exerts on the platform."""
    efforts: tuple[float, float, float, float]
    """The minimum-norm actuator efforts (τ_ψ₁, τ_ψ₂ [N m], F_δ₁, F_δ₂ [N]) that give it."""
    pitch: float
    yaw_rate: float
    """ψ̇ [rad/s], positive turning right (0 in straight running)."""
    radius_rear: float
    """Radius of the rear contact's path [m] (inf in straight running)."""
    residual: float
    """max |acceleration| of (φ, δ, u, w, B) at the solution [rad/s², m/s²]."""
    q: FloatArray
    """The 18 coordinates of the turn (``unmanned_dynamics.COORDINATES``)."""
    qd: FloatArray

    def as_dict(self) -> dict[str, object]:
        return {
            "lean_deg": math.degrees(self.lean),
            "steer_deg": math.degrees(self.steer),
            "speed": self.speed,
            "steer_torque": self.steer_torque,
            "platform_u": self.pose.u,
            "platform_w": self.pose.w,
            "platform_B_deg": math.degrees(self.pose.B),
            "force_u": self.wrench[0],
            "force_w": self.wrench[1],
            "moment_B": self.wrench[2],
            "yaw_rate": self.yaw_rate,
            "radius_rear": self.radius_rear,
        }


class UnmannedTurnSolver:
    """Steady turns of one unmanned bicycle (bicycle ``p``, mechanism ``m``)."""

    def __init__(self, p: WhippleParameters, m: MechanismParameters) -> None:
        self.p, self.m = p, m
        self.model = UnmannedBicycleModel(p, m)
        self._bicycle = SteadyTurnSolver(p)  # contact kinematics of the bicycle alone
        self._frozen = SteadyTurnSolver(frozen_parameters(p, m))  # starting values

    def state(self, lean: float, steer: float, speed: float, pose: Pose) -> tuple[FloatArray, FloatArray]:
        """(q, q̇) (18 each) of the candidate turn: φ̇ = δ̇ = 0, platform at rest at ``pose``."""
        x = np.zeros(10)
        x[_X.index(PHI)], x[_X.index(DELTA)] = lean, steer
        x[7:10] = pose.u, pose.w, pose.B
        q = np.zeros(18)
        q[_X] = x
        q = self.model.complete(q)
        B, _ = self.model.constraint_jacobian(q)
        qd_unit = self.model.speed_map(B) @ np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0])
        _, velocity = self._bicycle.contact_point(q[list(BICYCLE)], qd_unit[list(BICYCLE)])
        return q, qd_unit * (speed / math.hypot(velocity[0], velocity[1]))

    def accelerations(
        self, lean: float, steer: float, speed: float, pose: Pose, steer_torque: float, wrench: FloatArray
    ) -> FloatArray:
        """(φ̈, δ̈, ü, ẅ, B̈) of the candidate."""
        q, qd = self.state(lean, steer, speed, pose)
        efforts = min_norm_efforts(self.m, pose, wrench)
        _, qdd = self.model.state_derivative(
            q, qd[list(INDEPENDENT_SPEEDS)], Torques(steer=steer_torque), efforts
        )
        return np.asarray(qdd[[PHI, DELTA, 13, 14, 15]])

    def solve(
        self, pose: Pose, speed: float, *, lean: float | None = None, steer: float | None = None
    ) -> UnmannedSteadyTurn:
        """The turn at ``speed`` [m/s] with the platform at ``pose`` and the given ``lean`` or
        ``steer`` [rad] (exactly one).  Raises ``RuntimeError`` when no physical turn is found."""
        if (lean is None) == (steer is None):
            raise ValueError("unmanned steady turn: give exactly one of lean and steer")
        weight = (self.m.m_platform + self.m.m_load) * self.p.g
        if steer is not None and steer == 0.0:
            start = self._frozen.solve(lean=0.0, speed=speed)
        elif lean is not None:
            start = self._frozen.solve(lean=lean, speed=speed)
        else:
            assert steer is not None
            start = self._frozen.solve(steer=steer, speed=speed)
        angle = start.steer if lean is not None else start.lean

        def residual(z: FloatArray) -> FloatArray:
            a, torque, wrench = z[0], z[1], z[2:]
            phi, delta = (lean, a) if lean is not None else (a, steer)
            assert phi is not None and delta is not None
            return self.accelerations(phi, delta, speed, pose, torque, wrench)

        sol = root(residual, np.array([angle, start.steer_torque, 0.0, weight, 0.0]), method="hybr",
                   options={"xtol": 1e-13})  # fmt: skip
        res = float(np.max(np.abs(residual(sol.x)))) if np.all(np.isfinite(sol.x)) else math.inf
        phi, delta = (lean, float(sol.x[0])) if lean is not None else (float(sol.x[0]), steer)
        assert phi is not None and delta is not None
        if res > 1e-9 or abs(math.remainder(delta, math.tau)) >= math.pi / 2:
            given = f"lean {lean!r}" if lean is not None else f"steer {steer!r}"
            raise RuntimeError(
                f"no unmanned steady turn at {given} rad, {speed!r} m/s, {pose}: residual {res:.2e}"
            )
        q, qd = self.state(phi, delta, speed, pose)
        wrench = sol.x[2:]
        _, velocity = self._bicycle.contact_point(q[list(BICYCLE)], qd[list(BICYCLE)])
        yaw_rate = float(qd[PSI])
        radius = math.inf if abs(yaw_rate) < 1e-12 else math.hypot(velocity[0], velocity[1]) / abs(yaw_rate)
        return UnmannedSteadyTurn(
            lean=phi, steer=delta, speed=speed, steer_torque=float(sol.x[1]), pose=pose,
            wrench=(float(wrench[0]), float(wrench[1]), float(wrench[2])),
            efforts=tuple(float(e) for e in min_norm_efforts(self.m, pose, wrench)),  # type: ignore[arg-type]
            pitch=float(q[THETA]), yaw_rate=yaw_rate, radius_rear=radius, residual=res, q=q, qd=qd,
        )  # fmt: skip
