"""Linearized lean–steer equations of the Whipple–Carvallo bicycle.

The equations of Meijaard et al. (2007), eq. (5.1)::

    M q̈ + v C1 q̇ + (g K0 + v² K2) q = f,    q = [φ, δ],  f = [T_φ, T_δ]

with lean φ (positive to the right), steer δ (positive to the right), forward
speed v and the applied lean and steer torques.  The matrices are computed from
any :class:`~bikesim.parameters.WhippleParameters` by the formulas of the paper's
Appendix A (eqs. A1–A27), not typed in.

References
----------
Meijaard, Papadopoulos, Ruina & Schwab, Proc. R. Soc. A 463 (2007) 1955–1982,
doi:10.1098/rspa.2007.1857, Appendix A.

Examples
--------
>>> from bikesim.parameters import BENCHMARK
>>> mats = canonical_matrices(BENCHMARK)
>>> print(mats.M.round(8))
[[80.81722     2.31941332]
 [ 2.31941332  0.29784188]]
>>> weave, capsize = critical_speeds(BENCHMARK)
>>> print(f"{weave:.10f} {capsize:.10f}")
4.2923825363 6.0242620154
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bikesim.parameters import WhippleParameters
from bikesim.reference.stability import critical_speeds_of

#: State vector of :func:`state_space`, and units.
STATES = (("phi", "rad"), ("delta", "rad"), ("phidot", "rad/s"), ("deltadot", "rad/s"))
#: Input vector of :func:`state_space`, and units.
INPUTS = (("T_phi", "N m"), ("T_delta", "N m"))

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class CanonicalMatrices:
    """M, C1, K0, K2 of Meijaard et al. (2007) eq. (5.1); each 2×2, rows (φ, δ)."""

    M: FloatArray
    """Mass matrix [kg m², kg m²/rad]."""
    C1: FloatArray
    """Velocity-proportional "damping" matrix (multiplied by v) [kg m]."""
    K0: FloatArray
    """Gravity stiffness matrix (multiplied by g) [kg m]."""
    K2: FloatArray
    """Velocity-squared stiffness matrix (multiplied by v²) [kg]."""

    def as_dict(self) -> dict[str, list[list[float]]]:
        return {k: getattr(self, k).tolist() for k in ("M", "C1", "K0", "K2")}


def total_mass_center(p: Any) -> tuple[Any, Any, Any]:
    """Total mass m_T [kg] and centre of mass (x_T, z_T) [m] of the bicycle (A1–A3)."""
    mT = p.mR + p.mB + p.mH + p.mF
    xT = (p.xB * p.mB + p.xH * p.mH + p.w * p.mF) / mT
    zT = (-p.rR * p.mR + p.zB * p.mB + p.zH * p.mH - p.rF * p.mF) / mT
    return mT, xT, zT


def canonical_matrices(p: WhippleParameters) -> CanonicalMatrices:
    """M, C1, K0, K2 from the parameter set by Meijaard et al. (2007) Appendix A."""
    entries = canonical_entries(p, math.sin, math.cos)
    return CanonicalMatrices(**{k: np.array(v, dtype=float) for k, v in entries.items()})


def canonical_entries(
    p: Any, sin: Callable[[Any], Any], cos: Callable[[Any], Any]
) -> dict[str, list[list[Any]]]:
    """The Appendix A formulas in any number type: ``p`` has the 26 symbols as attributes (floats,
    or e.g. ``mpmath.mpf`` with ``mpmath.sin``/``cos`` for the 50-digit recomputations of
    ``scripts/regen/recompute_benchmark_numbers.py``); M, C1, K0, K2 as nested lists."""
    sl, cl = sin(p.lam), cos(p.lam)
    IRzz, IFzz = p.IRxx, p.IFxx  # axisymmetric wheels
    # Whole bicycle T (A1–A6): total mass, centre of mass and inertia about the rear contact.
    mT, xT, zT = total_mass_center(p)
    ITxx = (p.IRxx + p.IBxx + p.IHxx + p.IFxx
            + p.mR * p.rR**2 + p.mB * p.zB**2 + p.mH * p.zH**2 + p.mF * p.rF**2)  # fmt: skip
    ITxz = p.IBxz + p.IHxz - p.mB * p.xB * p.zB - p.mH * p.xH * p.zH + p.mF * p.w * p.rF
    ITzz = (IRzz + p.IBzz + p.IHzz + IFzz
            + p.mB * p.xB**2 + p.mH * p.xH**2 + p.mF * p.w**2)  # fmt: skip
    # Front assembly A = H + F (A7–A12).
    mA = p.mH + p.mF
    xA = (p.xH * p.mH + p.w * p.mF) / mA
    zA = (p.zH * p.mH - p.rF * p.mF) / mA
    IAxx = p.IHxx + p.IFxx + p.mH * (p.zH - zA) ** 2 + p.mF * (p.rF + zA) ** 2
    IAxz = p.IHxz - p.mH * (p.xH - xA) * (p.zH - zA) + p.mF * (p.w - xA) * (p.rF + zA)
    IAzz = p.IHzz + IFzz + p.mH * (p.xH - xA) ** 2 + p.mF * (p.w - xA) ** 2
    # Front assembly about the steer axis (A13–A16).
    uA = (xA - p.w - p.c) * cl - zA * sl
    IAll = mA * uA**2 + IAxx * sl**2 + 2 * IAxz * sl * cl + IAzz * cl**2
    IAlx = -mA * uA * zA + IAxx * sl + IAxz * cl
    IAlz = mA * uA * xA + IAxz * sl + IAzz * cl
    mu = p.c / p.w * cl  # (A17)
    # Gyrostatic coefficients (A18–A21).
    SR, SF = p.IRyy / p.rR, p.IFyy / p.rF
    ST = SR + SF
    SA = mA * uA + mu * mT * xT
    M = [[ITxx, IAlx + mu * ITxz],
         [IAlx + mu * ITxz, IAll + 2 * mu * IAlz + mu**2 * ITzz]]  # fmt: skip
    K0 = [[mT * zT, -SA], [-SA, -SA * sl]]
    K2 = [[0 * mT, (ST - mT * zT) * cl / p.w],
          [0 * mT, (SA + SF * sl) * cl / p.w]]  # fmt: skip
    C1 = [[0 * mT, mu * ST + SF * cl + ITxz * cl / p.w - mu * mT * zT],
          [-(mu * ST + SF * cl), IAlz * cl / p.w + mu * (SA + ITzz * cl / p.w)]]  # fmt: skip
    return {"M": M, "C1": C1, "K0": K0, "K2": K2}


def state_space(
    p: WhippleParameters, v: float, matrices: CanonicalMatrices | None = None
) -> tuple[FloatArray, FloatArray]:
    """A (4×4) and B (4×2) of ẋ = A x + B f, x = [φ, δ, φ̇, δ̇], f = [T_φ, T_δ]."""
    m = matrices if matrices is not None else canonical_matrices(p)
    Minv = np.linalg.inv(m.M)
    A = np.zeros((4, 4))
    A[:2, 2:] = np.eye(2)
    A[2:, :2] = -Minv @ (p.g * m.K0 + v**2 * m.K2)
    A[2:, 2:] = -v * Minv @ m.C1
    B = np.zeros((4, 2))
    B[2:, :] = Minv
    return A, B


def sort_eigenvalues(values: Iterable[complex]) -> NDArray[np.complex128]:
    """Sort by real part, then imaginary part (the CLI's and the comparisons' order)."""
    vals = np.asarray(list(values), dtype=complex)
    return vals[np.lexsort((vals.imag, vals.real))]


def eigenvalues(p: WhippleParameters, speeds: Iterable[float]) -> NDArray[np.complex128]:
    """The four lean–steer eigenvalues [1/s] at each speed; shape (len(speeds), 4), sorted."""
    m = canonical_matrices(p)
    rows = [sort_eigenvalues(np.linalg.eigvals(state_space(p, v, m)[0])) for v in speeds]
    return np.array(rows, dtype=complex).reshape(len(rows), 4)


def critical_speeds(
    p: WhippleParameters, v_max: float = 20.0, dv: float = 0.05
) -> tuple[float | None, float | None]:
    """Weave and capsize speeds [m/s] of the reference model, by root finding.

    The weave speed is where the real part of the oscillatory (complex) pair
    crosses zero from positive to negative; the capsize speed is where the
    largest real non-oscillatory root crosses zero from negative to positive.
    Returns ``None`` for a speed that does not exist in (0, v_max].
    """
    m = canonical_matrices(p)

    def eig(v: float) -> NDArray[np.complex128]:
        return np.linalg.eigvals(state_space(p, v, m)[0]).astype(complex)

    return critical_speeds_of(eig, v_max, dv)
