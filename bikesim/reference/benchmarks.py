"""The published nonlinear and linear benchmarks, evaluated on the nonlinear reference.

* :func:`basu_mandal_accelerations` — the state of Basu-Mandal, Chatterjee &
  Papadopoulos (2007) Table 1, converted to this model's coordinates, and the nine
  accelerations converted back, next to the published ones.
* :func:`linearized_matrices` — M, C1, K0, K2 of Meijaard et al. (2007) eq. (5.1) taken
  from the nonlinear model by central differences of its inverse dynamics about
  straight upright running.

Basu-Mandal coordinates (benchmark_numbers.md §4.1, via the dtk conversion): (x, y, z)
the rear wheel centre with z its height, θ heading, ψ lean with upright = π/2, φ the
pitch-type angle with Moore's pitch q5 = π + λ − φ, ψ_f steer, β_r, β_f wheel angles.
From the conversion to Moore's coordinates (q3 = −θ, q4 = π/2 − ψ, q5 = π − φ + λ,
q7 = −ψ_f, u_i = −rates) and Moore's rear frame being this model's turned by λ about y
(so θ_here = q5 − λ), the map to this model is

    X = −x, Y = y, Z = −z, ψ = −θ, φ = π/2 − ψ_BM, θ = π − φ_BM, δ = −ψ_f,
    θ_R = −β_r, θ_F = −β_f

and the same signs for rates and accelerations.  (x_BM = −X was read off the
published expressions for ẍ and ÿ in terms of Moore's speeds.)
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from bikesim.parameters import WhippleParameters
from bikesim.reference import published
from bikesim.reference.linear import CanonicalMatrices
from bikesim.reference.nonlinear import (
    DELTA,
    PHI,
    PSI,
    THETA,
    THETA_F,
    THETA_R,
    WhippleModel,
    X,
    Y,
    Z,
)

FloatArray = NDArray[np.float64]

#: (index in this model's coordinates, sign) for each Basu-Mandal coordinate.
BASU_MANDAL_MAP = {
    "x": (X, -1.0),
    "y": (Y, 1.0),
    "z": (Z, -1.0),
    "theta": (PSI, -1.0),
    "psi": (PHI, -1.0),
    "phi": (THETA, -1.0),
    "psi_f": (DELTA, -1.0),
    "beta_r": (THETA_R, -1.0),
    "beta_f": (THETA_F, -1.0),
}
#: Offsets: this = sign × basu_mandal + offset (angles).
_OFFSETS = {"psi": math.pi / 2, "phi": math.pi}


def basu_mandal_state(model: WhippleModel) -> tuple[FloatArray, FloatArray]:
    """(q, q̇) of the [BM2007] Table 1 state: independent coordinates and speeds from the
    table, the dependent ones solved from the constraints (pitch, height, contact angles,
    and the dependent rates)."""
    q = np.zeros(11)
    for name, (index, sign) in BASU_MANDAL_MAP.items():
        q[index] = sign * published.BASU_MANDAL_Q[name] + _OFFSETS.get(name, 0.0)
    q = model.complete(q)
    rate = {name: sign * published.BASU_MANDAL_QDOT[name] for name, (_, sign) in BASU_MANDAL_MAP.items()}
    u = np.array([rate["psi"], rate["psi_f"], rate["beta_r"]])  # φ̇, δ̇, θ̇_R
    return q, model.velocities(q, u)


def basu_mandal_accelerations(p: WhippleParameters) -> dict[str, tuple[float, float]]:
    """{coordinate: (this model's acceleration, published)} in Basu-Mandal's coordinates."""
    model = WhippleModel(p)
    q, qd = basu_mandal_state(model)
    qdd = model.accelerations(q, qd)
    return {
        name: (sign * float(qdd[index]), published.BASU_MANDAL_QDDOT[name])
        for name, (index, sign) in BASU_MANDAL_MAP.items()
    }


def basu_mandal_rates(p: WhippleParameters) -> dict[str, tuple[float, float]]:
    """The dependent rates solved from the constraints, against the published ones."""
    model = WhippleModel(p)
    _, qd = basu_mandal_state(model)
    return {
        name: (sign * float(qd[index]), published.BASU_MANDAL_QDOT[name])
        for name, (index, sign) in BASU_MANDAL_MAP.items()
    }


def linearized_matrices(p: WhippleParameters, speed: float = 5.0, step: float = 1e-5) -> CanonicalMatrices:
    """M, C1, K0, K2 from the nonlinear model about straight upright running.

    The lean and steer torques that the nonlinear inverse dynamics needs for given
    (φ, δ, φ̇, δ̇, φ̈, δ̈) at rear wheel rate −v/r_R are differentiated centrally: M from
    the accelerations, v C1 from the rates, g K0 + v² K2 from the angles, at v = 0 and at
    ``speed``.
    """
    model = WhippleModel(p)

    def torques(v: float, x: FloatArray, xd: FloatArray, xdd: FloatArray) -> FloatArray:
        q = np.zeros(11)
        q[PHI], q[DELTA] = x
        q = model.complete(q)
        qd = model.velocities(q, np.array([xd[0], xd[1], -v / p.rR]))
        return model.inverse_dynamics(q, qd, np.array([xdd[0], xdd[1], 0.0]))[:2]

    def jacobian(v: float, which: int) -> FloatArray:
        out = np.empty((2, 2))
        for j in range(2):
            args_p, args_m = [np.zeros(2) for _ in range(3)], [np.zeros(2) for _ in range(3)]
            args_p[which][j], args_m[which][j] = step, -step
            out[:, j] = (torques(v, *args_p) - torques(v, *args_m)) / (2 * step)
        return out

    stiffness_0 = jacobian(0.0, 0)
    return CanonicalMatrices(
        M=jacobian(speed, 2),
        C1=jacobian(speed, 1) / speed,
        K0=stiffness_0 / p.g,
        K2=(jacobian(speed, 0) - stiffness_0) / speed**2,
    )
