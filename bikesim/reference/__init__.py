"""Analytic reference models of the Whipple–Carvallo bicycle.

This package never imports mujoco: it is the independent side of every
MuJoCo-versus-reference comparison.  Modules: ``linear`` (Meijaard 2007 eq. 5.1),
``kinematics`` (the linear yaw rate and path curvature), ``stability``, ``uncertainty`` (the
critical speeds' from a measured set's), ``nonlinear`` and ``simulate`` (the constrained
model), ``steady_turn`` and ``turn_domain`` (its steady turns, physical ones only),
``unmanned``, ``unmanned_dynamics``, ``unmanned_linear``, ``mechanism_dynamics`` and
``standstill`` (the unmanned bicycle), ``benchmarks`` and ``published`` (published numbers).
"""

from bikesim.reference.kinematics import path_curvature, yaw_rate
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
    "path_curvature",
    "sort_eigenvalues",
    "state_space",
    "total_mass_center",
    "yaw_rate",
]
