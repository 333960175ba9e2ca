"""Paths of points of the rear frame in a steady turn: the radius and height of any point
(Chen, Dao & Yang 2005, eqs. 32–38 give the radius of their reference point c; here it is
found kinematically, for any point, from the turn's common centre).

A point is given in the paper's axes (x forward, y right, z down) relative to the rear
contact in the upright, zero-steer reference configuration, and moves with the rear frame.
In a steady turn every point of the rear frame runs on a horizontal circle about the vertical
axis through the turn's centre (the centre of the rear contact's circle); its radius is the
horizontal distance to that axis and its height (−z) is constant.  No mujoco here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from bikesim.reference.nonlinear import PSI
from bikesim.reference.steady_turn import SteadyTurn, SteadyTurnSolver, path_centre


@dataclass(frozen=True)
class PointPath:
    """A rear-frame point in a steady turn."""

    radius: float
    """Radius of its circle [m] (inf in straight running)."""
    height: float
    """Its height above the ground [m]."""
    speed: float
    """Its speed along the circle, radius × |ψ̇| [m/s]."""
    velocity_frame: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """Its velocity in the rear frame's axes (x forward, y right, z down, leaned and pitched
    with the frame) [m/s]: Chen et al.'s (v_x, v_y, v_z) of point c (Table 2)."""


def point_path(solver: SteadyTurnSolver, turn: SteadyTurn, point: ArrayLike) -> PointPath:
    """The circle of ``point`` (3 numbers [m], see the module docstring) in ``turn``."""
    q, qd = solver.state(turn.lean, turn.steer, turn.speed)
    pose = solver.model.pose(q)
    rear_frame, _ = solver.model.rotations(q)
    offset = np.asarray(point, dtype=float) + np.array([0.0, 0.0, solver.p.rR])  # from the rear wheel centre
    position = pose.com[1] + rear_frame @ offset
    height = -float(position[2])
    yaw_rate = float(qd[PSI])
    if yaw_rate == 0.0:
        return PointPath(radius=float("inf"), height=height, speed=turn.speed)
    centre = path_centre(*solver.contact_point(q, qd), yaw_rate)
    radius = float(np.linalg.norm(position[:2] - centre))
    # Horizontal, about the vertical axis through the centre: ω × (p − centre), ω = (0, 0, ψ̇).
    velocity = yaw_rate * np.array([-(position[1] - centre[1]), position[0] - centre[0], 0.0])
    vx, vy, vz = (rear_frame.T @ velocity).tolist()
    return PointPath(radius=radius, height=height, speed=radius * abs(yaw_rate), velocity_frame=(vx, vy, vz))
