"""Analytic reference models of the Whipple–Carvallo bicycle.

This package never imports mujoco: it is the independent side of every
MuJoCo-versus-reference comparison.
"""

from bikesim.reference.linear import (
    INPUTS,
    STATES,
    CanonicalMatrices,
    canonical_matrices,
    critical_speeds,
    eigenvalues,
    sort_eigenvalues,
    state_space,
    total_mass_center,
)

__all__ = [
    "INPUTS",
    "STATES",
    "CanonicalMatrices",
    "canonical_matrices",
    "critical_speeds",
    "eigenvalues",
    "sort_eigenvalues",
    "state_space",
    "total_mass_center",
]
