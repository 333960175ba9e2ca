"""Where a steady turn of the nonlinear reference is physical: the rules
:class:`~bikesim.reference.steady_turn.SteadyTurnSolver` checks before it returns a root.

The equations of a steady turn have roots that no bicycle can ride — a steer past 90°, a
wheel whose centre lies below the ground (the contact on its upper half), a wheel pulled
onto the ground (negative normal force), a frame lying on the ground.  A root is physical
when

* |δ| < π/2 (steer wrapped to (−π, π]) — or, for the handlebar turned round
  (``handlebar="reversed"``, Basu-Mandal et al. 2007's second family), |δ| > π/2, or either
  (``handlebar="any"``, their third family, which crosses from one to the other);
* each wheel's centre is above the ground (the contact direction e points down, e_z > 0);
* each normal force is positive;
* every body's centre of mass is above the ground (z < 0: the frame does not touch it).

The normal forces are the multipliers of the contact-height constraints (rows 0 and 4 of
:meth:`~bikesim.reference.nonlinear.WhippleModel.constraint_jacobian`, z down, so N = −λ):
the equations of motion with multipliers, J q̈ + h − G − Q = Bᵀ λ (the contact angles carry
no inertia: 0 = B_αᵀ λ), solved for λ by least squares at the known q̈.  No mujoco here.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from bikesim.reference.nonlinear import DELTA, PHI, THETA_R, Torques, WhippleModel

FloatArray = NDArray[np.float64]


def normal_forces(
    model: WhippleModel, q: FloatArray, qd: FloatArray, torques: Torques | None = None
) -> tuple[float, float]:
    """(N_rear, N_front) [N], the ground's push on each wheel along −z (up), at (q, q̇)."""
    t = torques or Torques()
    pose = model.pose(q)
    motion = model.motion(pose, qd)
    B = model.constraint_jacobian(pose)
    M9, h9, G9 = model.mass_and_bias(pose, motion)
    qdd = model.accelerations(q, qd, t)
    applied = G9.copy()
    applied[PHI] += t.lean
    applied[DELTA] += t.steer
    applied[THETA_R] += t.pedal
    residual = np.concatenate([M9 @ qdd[:9] + h9 - applied, np.zeros(2)])
    lam, *_ = np.linalg.lstsq(B.T, residual, rcond=None)
    return -float(lam[0]), -float(lam[2])


#: The halves of the steer circle a steady turn may lie in (or "any": both).
HANDLEBARS = ("forward", "reversed", "any")


def domain_violation(
    model: WhippleModel,
    q: FloatArray,
    qd: FloatArray,
    steer_torque: float,
    handlebar: str = "forward",
    bilateral: bool = False,
) -> str | None:
    """Why the state (q, q̇) under ``steer_torque`` is not a physical steady turn with the
    handlebar ``forward`` (|δ| < 90°), ``reversed`` (|δ| > 90°) or ``any``, or None.
    ``bilateral``: a ground that may pull a wheel down (the Whipple model's equations, without
    the normal-force rule)."""
    steer = math.remainder(float(q[DELTA]), math.tau)
    if handlebar == "forward" and abs(steer) >= math.pi / 2:
        return f"the steer angle {math.degrees(steer):.4g} deg is beyond ±90 deg"
    if handlebar == "reversed" and abs(steer) <= math.pi / 2:
        return (
            f"the steer angle {math.degrees(steer):.4g} deg is within ±90 deg (the handlebar is not reversed)"
        )
    pose = model.pose(q)
    for name, (e, _) in zip(("rear", "front"), pose.contact_dirs, strict=True):
        if e[2] <= 0.0:
            return f"the {name} wheel's centre is below the ground (contact on its upper half)"
    for name, z in zip(
        ("rear frame", "rear wheel", "front frame", "front wheel"), pose.com[:, 2], strict=True
    ):
        if z >= 0.0:
            return f"the {name}'s centre of mass is below the ground (z = {z:.4g} m): the bicycle lies on it"
    if bilateral:
        return None
    forces = normal_forces(model, q, qd, Torques(steer=steer_torque))
    for name, force in zip(("rear", "front"), forces, strict=True):
        if force <= 0.0:
            return f"the {name} wheel's normal force is {force:.4g} N (it would be pulled onto the ground)"
    return None
