"""The unmanned bicycle's reference motion: :class:`UnmannedReferenceSimulator` integrates the
constrained multibody of :mod:`bikesim.reference.unmanned_dynamics` (the bicycle's seven
independent coordinates and the platform pose, their rates), as :mod:`bikesim.reference.simulate`
does for the Whipple model; no mujoco here."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from bikesim.mechanism import MechanismParameters, Pose
from bikesim.parameters import WhippleParameters
from bikesim.reference.nonlinear import Torques
from bikesim.reference.unmanned_dynamics import (
    DELTA,
    INDEPENDENT_COORDINATES,
    INDEPENDENT_SPEEDS,
    MECHANISM,
    PHI,
    PSI,
    THETA,
    UnmannedBicycleModel,
)
from bikesim.states import UprightState

FloatArray = NDArray[np.float64]
#: A sampled controller: (t, q (18), q̇ (18)) → (bicycle torques, mechanism efforts (4,)).
Control = Callable[[float, FloatArray, FloatArray], tuple[Torques, FloatArray]]


@dataclass(frozen=True)
class UnmannedTrajectory:
    """A reference trajectory of the unmanned bicycle sampled at ``t``."""

    t: FloatArray
    q: FloatArray
    """(n, 18) coordinates (COORDINATES)."""
    qd: FloatArray
    energy: FloatArray
    """Kinetic + potential [J]."""
    constraint_residual: FloatArray
    """max |B q̇| [m/s] and loop closure |Φ| [m] at each sample (the larger)."""

    @property
    def lean(self) -> FloatArray:
        return self.q[:, PHI]

    @property
    def steer(self) -> FloatArray:
        return self.q[:, DELTA]

    @property
    def platform(self) -> FloatArray:
        """(n, 3) platform pose (u, w, B)."""
        return self.q[:, 13:16]


class UnmannedReferenceSimulator:
    """Integrates the unmanned bicycle under a controller sampled every ``period`` s (a
    zero-order hold, as a digital controller acting on the MuJoCo model does)."""

    def __init__(
        self, p: WhippleParameters, m: MechanismParameters, rtol: float = 1e-10, atol: float = 1e-12
    ) -> None:
        self.model = UnmannedBicycleModel(p, m)
        self.rtol, self.atol = rtol, atol
        self._theta = 0.0

    def configuration(self, x: FloatArray) -> FloatArray:
        q = np.zeros(18)
        q[list(INDEPENDENT_COORDINATES)] = x[:10]
        q = self.model.complete(q, theta_guess=self._theta)
        self._theta = float(q[THETA])
        return q

    def initial(self, s: UprightState, pose: Pose) -> FloatArray:
        """Integrator state of an upright state with the platform at rest (relative to the
        frame) at ``pose``."""
        x = np.zeros(16)
        idx = list(INDEPENDENT_COORDINATES)
        x[idx.index(PSI)], x[idx.index(PHI)], x[idx.index(DELTA)] = s.yaw, s.lean, s.steer
        x[7:10] = pose.u, pose.w, pose.B
        x[10:13] = s.lean_rate, s.steer_rate, -s.speed / self.model.p.rR
        return x

    def state(self, x: FloatArray) -> tuple[FloatArray, FloatArray]:
        q = self.configuration(x)
        B, _ = self.model.constraint_jacobian(q)
        return q, self.model.speed_map(B) @ x[10:]

    def run(
        self,
        initial: UprightState,
        pose: Pose,
        control: Control,
        duration: float,
        period: float,
        sample: float = 0.01,
    ) -> UnmannedTrajectory:
        """Integrate for ``duration`` s; ``control`` is evaluated at t = 0, period, 2 period, …
        and held in between; samples every ``sample`` s (a multiple of ``period``)."""
        every = round(sample / period)
        if every < 1 or not math.isclose(every * period, sample, rel_tol=1e-9):
            raise ValueError(f"sample: must be a multiple of period = {period!r} s, got {sample!r}")
        model, idx = self.model, list(INDEPENDENT_COORDINATES)
        x = self.initial(initial, pose)
        self._theta = 0.0
        xs = [x]
        steps = round(duration / period)
        for n in range(steps):
            q, qd = self.state(x)
            torques, efforts = control(n * period, q, qd)

            def f(
                _t: float, y: FloatArray, torques: Torques = torques, efforts: FloatArray = efforts
            ) -> FloatArray:
                qy = self.configuration(y)
                qdy, qdd = model.state_derivative(qy, y[10:], torques, efforts)
                return np.concatenate([qdy[idx], qdd[list(INDEPENDENT_SPEEDS)]])

            # One step over the hold tried first (one is what the error control takes here;
            # scipy's own first guess costs two more evaluations at every hold).
            sol = solve_ivp(
                f, (0.0, period), x, method="DOP853", rtol=self.rtol, atol=self.atol, first_step=period
            )
            if sol.status < 0:
                raise RuntimeError(f"reference integration failed: {sol.message}")
            x = sol.y[:, -1]
            if (n + 1) % every == 0:
                xs.append(x)
        states = [self.state(xi) for xi in xs]
        q_arr = np.array([s[0] for s in states])
        qd_arr = np.array([s[1] for s in states])
        energy = np.array([sum(model.energy(q, qd)) for q, qd in states])
        residual = []
        for q, qd in states:
            B, _ = model.constraint_jacobian(q)
            residual.append(
                max(
                    float(np.max(np.abs(B @ qd))),
                    float(np.max(np.abs(model.mechanism.closure(q[MECHANISM])))),
                )
            )
        return UnmannedTrajectory(
            t=np.arange(len(xs), dtype=float) * sample,
            q=q_arr,
            qd=qd_arr,
            energy=energy,
            constraint_residual=np.array(residual),
        )
