"""Where the simulation meets the reference: error measures of the comparison.

No I/O here; scripts and tests call these with MuJoCo results (:mod:`bikesim.identify`)
and reference results (:mod:`bikesim.reference`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

#: Eigenvalues smaller than this [1/s] are compared in absolute terms against it.
#: Only the capsize root gets this small, within about 0.1 m/s of the capsize
#: speed, where it crosses zero and a relative error is unbounded; its accuracy
#: there is measured by the capsize speed itself.
EIGENVALUE_SCALE_FLOOR = 0.01


def eigenvalue_relative_errors(
    identified: ArrayLike, reference: ArrayLike, floor: float = EIGENVALUE_SCALE_FLOOR
) -> NDArray[np.float64]:
    """|λ_sim − λ_ref| / max(|λ_ref|, floor), elementwise (both arrays sorted alike)."""
    sim = np.asarray(identified, dtype=complex)
    ref = np.asarray(reference, dtype=complex)
    if sim.shape != ref.shape:
        raise ValueError(
            f"identified {sim.shape} and reference {ref.shape} eigenvalue arrays differ in shape"
        )
    return np.abs(sim - ref) / np.maximum(np.abs(ref), floor)


def max_eigenvalue_error(
    identified: ArrayLike, reference: ArrayLike, floor: float = EIGENVALUE_SCALE_FLOOR
) -> float:
    """The largest of :func:`eigenvalue_relative_errors`."""
    return float(np.max(eigenvalue_relative_errors(identified, reference, floor)))


def relative_difference(value: float | None, reference: float | None) -> float:
    """|value − reference| / |reference|; ``nan`` when either is missing."""
    if value is None or reference is None:
        return float("nan")
    return abs(value - reference) / abs(reference)
