"""Initial conditions shared by the simulation and the reference models (no mujoco)."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import NamedTuple

from bikesim.parameters import ParameterError


@dataclass(frozen=True)
class UprightState:
    """An initial condition of the rear frame upright in pitch, in the Meijaard conventions.

    The bicycle starts at the origin; pitch, height, contact angles and the dependent
    velocities follow from the rolling constraints (``Simulation.set_upright``,
    ``ReferenceSimulator.run``).
    """

    speed: float
    """Forward speed v = r_R × rear wheel spin rate relative to the frame [m/s]
    (Meijaard's v = −r_R θ̇_R)."""
    lean: float = 0.0
    """Lean φ [rad], positive to the right."""
    steer: float = 0.0
    """Steer δ [rad], positive to the right."""
    lean_rate: float = 0.0
    """φ̇ [rad/s]."""
    steer_rate: float = 0.0
    """δ̇ [rad/s]."""
    yaw: float = 0.0
    """Heading ψ [rad], positive turning right."""

    def __post_init__(self) -> None:
        for name in ("speed", "lean", "steer", "lean_rate", "steer_rate", "yaw"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
                raise ParameterError(f"{name}: must be a finite number, got {value!r}")
        for name in ("lean", "steer"):
            if not abs(getattr(self, name)) < math.pi / 2:
                raise ParameterError(f"{name}: must satisfy |{name}| < pi/2, got {getattr(self, name)!r}")


class BicycleMotion(NamedTuple):
    """The rear frame's motion at one instant, in the Meijaard conventions
    (``Simulation.motion``; what an environment's task sees)."""

    lean: float
    """φ [rad], positive to the right."""
    steer: float
    """δ [rad], positive to the right."""
    lean_rate: float
    """φ̇ [rad/s]."""
    steer_rate: float
    """δ̇ [rad/s]."""
    speed: float
    """v = r_R × rear wheel spin rate [m/s]."""
    yaw: float
    """Heading ψ [rad], positive turning right."""
    yaw_rate: float
    """ψ̇ [rad/s]."""
    x: float
    """Rear wheel centre in the Meijaard ground frame (x forward at the start) [m]."""
    y: float
    """y to the right [m]."""
