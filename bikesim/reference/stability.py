"""Weave and capsize speeds from any eigenvalue function — one rule for every model.

The reference model and the MuJoCo identification both call
:func:`critical_speeds_of`, so the two speeds are defined identically:

* the **weave speed** is where the largest real part of the oscillatory
  (complex) eigenvalues falls through zero;
* the **capsize speed** is the first speed above the weave speed where the
  largest real non-oscillatory eigenvalue rises through zero.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def critical_speeds_of(
    eig: Callable[[float], NDArray[np.complex128]], v_max: float = 20.0, dv: float = 0.05
) -> tuple[float | None, float | None]:
    """Weave and capsize speeds [m/s] from ``eig(v) -> eigenvalues``, by root finding.

    A coarse scan with step ``dv`` up to ``v_max`` brackets each crossing and
    :func:`scipy.optimize.brentq` refines it; a speed that does not exist in the
    scanned range is ``None``.
    """

    def weave_re(v: float) -> float:
        ev = eig(v)
        osc = ev[np.abs(ev.imag) > 1e-9 * np.maximum(1.0, np.abs(ev))]
        return float(np.max(osc.real)) if osc.size else math.nan

    def capsize_re(v: float) -> float:
        ev = eig(v)
        real = ev[np.abs(ev.imag) <= 1e-9 * np.maximum(1.0, np.abs(ev))]
        return float(np.max(real.real)) if real.size else math.nan

    grid = np.arange(dv, v_max + 0.5 * dv, dv)
    weave = _first_crossing(weave_re, grid, falling=True)
    capsize = _first_crossing(capsize_re, grid, falling=False, after=weave)
    return weave, capsize


def _first_crossing(
    f: Callable[[float], float], grid: FloatArray, *, falling: bool, after: float | None = None
) -> float | None:
    values = [f(float(v)) for v in grid]
    for i in range(len(grid) - 1):
        a, b = values[i], values[i + 1]
        if after is not None and grid[i + 1] <= after:
            continue
        if math.isnan(a) or math.isnan(b):
            continue
        if (falling and a > 0.0 >= b) or (not falling and a < 0.0 <= b):
            from scipy.optimize import brentq  # imported when a crossing is refined: it is slow to import

            return float(brentq(f, grid[i], grid[i + 1], xtol=1e-15, rtol=4 * np.finfo(float).eps))
    return None
