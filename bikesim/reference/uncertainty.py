"""The critical speeds' uncertainty from a measured set's (:mod:`bikesim.parameters.measured`).

First-order propagation, as BicycleParameters' ``uncertainties`` arithmetic does: the
parameters are taken as independent, σ_v² = Σᵢ (∂v/∂pᵢ σᵢ)².  ∂v/∂pᵢ follows from the
implicit function theorem on the crossing condition g(v, p) = 0 (g: the largest real part of
the weave pair, or of the real capsize root, at v): ∂v/∂pᵢ = −(∂g/∂pᵢ)/(∂g/∂v), both by
central differences of the reference eigenvalues (±σᵢ/100 and ±10⁻⁶ v) at the nominal
critical speed — two eigenvalue problems per parameter instead of two root findings.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from dataclasses import dataclass

import numpy as np

from bikesim.parameters import (
    MeasuredParameters,
    ParameterError,
    TriangleInequalityWarning,
    WhippleParameters,
)
from bikesim.reference.linear import critical_speeds, eigenvalues


@dataclass(frozen=True)
class CriticalSpeedUncertainty:
    """Weave and capsize speeds [m/s] with first-order standard uncertainties [m/s] (None: no such speed)."""

    weave: float | None
    weave_std: float | None
    capsize: float | None
    capsize_std: float | None
    contributions: dict[str, tuple[float, float]]
    """Per symbol: (∂v_weave/∂p · σ, ∂v_capsize/∂p · σ) [m/s]."""


def _growth_rate(p: WhippleParameters, v: float, oscillatory: bool) -> float:
    """The largest real part among the oscillatory (weave) or the real (capsize) eigenvalues at v."""
    ev = eigenvalues(p, [v])[0]
    complex_pair = np.abs(ev.imag) > 1e-9 * np.maximum(1.0, np.abs(ev))
    chosen = ev[complex_pair if oscillatory else ~complex_pair]
    return float(np.max(chosen.real)) if chosen.size else math.nan


def critical_speed_uncertainty(measured: MeasuredParameters) -> CriticalSpeedUncertainty:
    """First-order propagation of ``measured``'s uncertainties to the critical speeds of the
    reference (see the module docstring)."""
    p = measured.nominal
    speeds = critical_speeds(p)
    contributions: dict[str, tuple[float, float]] = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TriangleInequalityWarning)
        slopes = []
        for k, v in enumerate(speeds):
            dv = 1e-6 * max(1.0, v or 0.0)
            slopes.append(
                None
                if v is None
                else (_growth_rate(p, v + dv, k == 0) - _growth_rate(p, v - dv, k == 0)) / (2 * dv)
            )
        for name, sigma in measured.uncertainty.items():
            if sigma == 0.0:
                continue
            h = sigma / 100.0
            base = getattr(p, name)
            try:
                plus = dataclasses.replace(p, **{name: base + h})
                minus = dataclasses.replace(p, **{name: base - h})
            except ParameterError as exc:
                raise ParameterError(
                    f"{name}: its uncertainty {sigma!r} in {measured.source} is too large to propagate to "
                    f"first order: {name} ± {h:.6g} (a hundredth of it) is not a valid set ({exc})"
                ) from None
            terms = []
            for k, v in enumerate(speeds):
                slope = slopes[k]
                if v is None or slope is None:
                    terms.append(math.nan)
                    continue
                # Implicit function theorem on growth(v, p) = 0: dv/dp = −(∂growth/∂p) / (∂growth/∂v).
                d_growth = (_growth_rate(plus, v, k == 0) - _growth_rate(minus, v, k == 0)) / (2 * h)
                terms.append(-d_growth / slope * sigma)
            contributions[name] = (terms[0], terms[1])

    def spread(value: float | None, k: int) -> float | None:
        if value is None:
            return None
        return math.sqrt(sum(c[k] ** 2 for c in contributions.values()))

    weave, capsize = speeds
    return CriticalSpeedUncertainty(weave, spread(weave, 0), capsize, spread(capsize, 1), contributions)
