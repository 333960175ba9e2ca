"""Integration of the nonlinear reference model (seed eqs. 28–30) with scipy.

The integrated state is the seven independent coordinates
``(X, Y, ψ, φ, δ, θ_R, θ_F)`` and the three independent speeds ``u = (φ̇, δ̇, θ̇_R)``.
At every evaluation the dependent coordinates (Z, θ, α_R, α_F) are solved from the
holonomic constraints and the dependent speeds from the constraint Jacobian, so the
motion never leaves the constraint manifold; the residuals of both constraint sets are
reported along the trajectory, with the energy.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from bikesim.parameters import WhippleParameters
from bikesim.reference.nonlinear import (
    DELTA,
    INDEPENDENT_COORDINATES,
    INDEPENDENT_SPEEDS,
    PHI,
    PSI,
    THETA,
    THETA_R,
    Torques,
    WhippleModel,
)
from bikesim.states import UprightState

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Trajectory:
    """A reference trajectory sampled at ``t``."""

    t: FloatArray
    q: FloatArray
    """(n, 11) coordinates (bikesim.reference.nonlinear.COORDINATES)."""
    qd: FloatArray
    """(n, 11) coordinate rates."""
    kinetic: FloatArray
    potential: FloatArray
    holonomic_residual: FloatArray
    """max |residual| of the four holonomic constraints at each sample [m]."""
    nonholonomic_residual: FloatArray
    """max |B q̇| at each sample [m/s]."""
    speed: FloatArray
    """v = −r_R θ̇_R [m/s]."""
    stopped: str | None
    """Why the run ended early (the fall limit was reached), or None."""
    evaluations: int

    @property
    def energy(self) -> FloatArray:
        return self.kinetic + self.potential

    @property
    def energy_drift(self) -> float:
        """max |E(t) − E(0)| / E(0)."""
        e = self.energy
        return float(np.max(np.abs(e - e[0])) / abs(e[0]))

    @property
    def lean(self) -> FloatArray:
        return self.q[:, PHI]

    @property
    def steer(self) -> FloatArray:
        return self.q[:, DELTA]

    @property
    def yaw(self) -> FloatArray:
        return self.q[:, PSI]


#: The integrated coordinates and speeds as index arrays (a list is converted at every use).
_COORDINATES, _SPEEDS = np.array(INDEPENDENT_COORDINATES), np.array(INDEPENDENT_SPEEDS)


class ReferenceSimulator:
    """Integrates the constrained equations of one bicycle."""

    def __init__(self, p: WhippleParameters, rtol: float = 1e-12, atol: float = 1e-12) -> None:
        self.model = WhippleModel(p)
        self.rtol, self.atol = rtol, atol
        self._theta = 0.0  # Newton warm start for the pitch (the solution is always exact)
        self.evaluations = 0

    def configuration(self, x: FloatArray) -> FloatArray:
        """The 11 coordinates from the integrator state (dependent ones solved)."""
        q = np.zeros(11)
        q[_COORDINATES] = x[:7]
        q = self.model.complete(q, theta_guess=self._theta)
        self._theta = q[THETA]
        return q

    def initial(self, s: UprightState) -> FloatArray:
        x = np.zeros(10)
        x[list(INDEPENDENT_COORDINATES).index(PSI)] = s.yaw
        x[list(INDEPENDENT_COORDINATES).index(PHI)] = s.lean
        x[list(INDEPENDENT_COORDINATES).index(DELTA)] = s.steer
        x[7:] = [s.lean_rate, s.steer_rate, -s.speed / self.model.p.rR]
        return x

    def rhs(self, torques: Torques) -> Callable[[float, FloatArray], FloatArray]:
        """The integrator's right-hand side f(t, x) under constant ``torques``."""
        coords, speeds = _COORDINATES, _SPEEDS

        def f(_t: float, x: FloatArray) -> FloatArray:
            self.evaluations += 1
            q = self.configuration(x)
            qd, qdd = self.model.state_derivative(q, x[7:], torques)
            return np.concatenate([qd[coords], qdd[speeds]])

        return f

    def run(
        self,
        initial: UprightState,
        duration: float,
        sample: float = 0.01,
        torques: Torques | None = None,
        fall_lean: float = math.radians(45.0),
        progress: Callable[[float], None] | None = None,
    ) -> Trajectory:
        """Integrate from ``initial`` for ``duration`` s; stop when |φ| reaches ``fall_lean``.
        ``progress(t)``, if given, is called with the integrator's time as it advances."""
        t = torques or Torques()
        x0 = self.initial(initial)
        self._theta = 0.0
        self.evaluations = 0
        rhs = self.rhs(t)
        if progress is None:
            f = rhs
        else:

            def f(time: float, x: FloatArray) -> FloatArray:
                progress(time)
                return rhs(time, x)

        def fallen(_t: float, x: FloatArray) -> float:
            return fall_lean - abs(x[list(INDEPENDENT_COORDINATES).index(PHI)])

        fallen.terminal = True  # type: ignore[attr-defined]
        n = round(duration / sample)
        t_eval = np.linspace(0.0, n * sample, n + 1)
        sol = solve_ivp(
            f,
            (0.0, t_eval[-1]),
            x0,
            method="DOP853",
            t_eval=t_eval,
            rtol=self.rtol,
            atol=self.atol,
            events=fallen,
        )
        if sol.status < 0:
            raise RuntimeError(f"reference integration failed: {sol.message}")
        ts, xs = sol.t, sol.y.T
        stopped = None
        if sol.status == 1 and len(sol.t_events[0]):
            ts = np.append(ts, sol.t_events[0][0])
            xs = np.vstack([xs, sol.y_events[0][0]])
            stopped = f"lean reached {math.degrees(fall_lean):g} deg at t = {ts[-1]:.6g} s"
        return self._sample(ts, xs, stopped)

    def _sample(self, ts: FloatArray, xs: FloatArray, stopped: str | None) -> Trajectory:
        m = self.model
        qs, qds = np.zeros((len(ts), 11)), np.zeros((len(ts), 11))
        kin, pot, hol, non = (np.zeros(len(ts)) for _ in range(4))
        for i, x in enumerate(xs):
            q = self.configuration(x)
            qs[i] = q
            qds[i], kin[i], pot[i], hol[i], non[i] = m.sample_state(q, x[7:])
        return Trajectory(
            ts, qs, qds, kin, pot, hol, non, -m.p.rR * qds[:, THETA_R], stopped, self.evaluations
        )
