"""Error measures of the comparison of the simulation with the reference.

No I/O here; scripts, the command line and tests call these with MuJoCo results
(:mod:`bikesim.validation.identify`) and reference results (:mod:`bikesim.reference`).
"""

from __future__ import annotations

import itertools
import math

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


def max_relative_error(reference: ArrayLike, other: ArrayLike) -> float:
    """max_i |other_i − reference_i| / |reference_i|, under the pairing that makes it least.

    The pairing is searched over all permutations, so that two sets sorted differently
    (e.g. a double root split into a close real pair in one and a complex pair in the
    other) are still compared root by root.  The measure is :func:`max_eigenvalue_error`
    (roots smaller than :data:`EIGENVALUE_SCALE_FLOOR` compared in absolute terms).
    """
    ref = np.asarray(reference, dtype=complex)
    oth = np.asarray(other, dtype=complex)
    best = math.inf
    for perm in itertools.permutations(range(len(oth))):
        best = min(best, max_eigenvalue_error(oth[list(perm)], ref))
    return best
