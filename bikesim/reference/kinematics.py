"""The linear model's kinematic relations: yaw rate and path curvature from lean and steer.

Meijaard et al. (2007), §5 (the linearized nonholonomic constraints, with no dependence on
the lean at first order; reconstructed here from the paper's linearized yaw equation)::

    ψ̇ = (v δ + c δ̇) cos λ / w,        κ = ψ̇ / v = (δ + c δ̇ / v) cos λ / w,

ψ the rear frame's yaw, κ the curvature of the rear contact's path [1/m] (positive turning
right), w the wheelbase, c the trail, λ the steer axis tilt.  In a steady turn (δ̇ = 0) the
radius is w / (δ cos λ).  Exact to first order in (φ, δ, φ̇, δ̇); the nonlinear reference
(:mod:`bikesim.reference.nonlinear`) differs by terms of third order, the second-order ones
vanishing by the left–right symmetry (``tests/reference/test_kinematics.py`` shows the order).
"""

from __future__ import annotations

import math

from bikesim.parameters import WhippleParameters


def yaw_rate(p: WhippleParameters, speed: float, steer: float, steer_rate: float = 0.0) -> float:
    """ψ̇ [rad/s] at forward speed [m/s], steer δ [rad] and steer rate δ̇ [rad/s]."""
    return (speed * steer + p.c * steer_rate) * math.cos(p.lam) / p.w


def path_curvature(p: WhippleParameters, speed: float, steer: float, steer_rate: float = 0.0) -> float:
    """κ [1/m] of the rear contact's path (ψ̇ / v; at v = 0 the steady value δ cos λ / w)."""
    if speed == 0.0:
        return steer * math.cos(p.lam) / p.w
    return yaw_rate(p, speed, steer, steer_rate) / speed
