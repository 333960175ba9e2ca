"""The model's settings that are not bicycle parameters (:class:`ModelOptions`): plain data,
checked by its rules, importable without MuJoCo (the reference's command line reads the motor
ranges from it)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from bikesim.parameters import ParameterError

#: The MuJoCo integrators a model may use, by name (``bikesim.model.common.INTEGRATORS``).
INTEGRATOR_NAMES = ("euler", "implicitfast", "implicit", "rk4")
#: The timesteps a model may have [s]: below 1 µs a second of simulated time takes hours; above
#: 0.1 s no contact or servo of these models is resolved.
TIMESTEP_RANGE = (1e-6, 0.1)


@dataclass(frozen=True, kw_only=True)
class ModelOptions:
    """Settings of the MJCF model that are not bicycle parameters.

    The defaults are the fast mode's tuned values; ``docs/rolling_contact.md``
    gives the measurements behind each one.
    """

    timestep: float = 0.00025
    """Physics timestep [s].  The fast mode's error against the knife edge is
    proportional to it (the friction rows lag by 2 × timestep / 2)."""
    integrator: str = "implicitfast"
    """MuJoCo integrator: euler, implicitfast, implicit or rk4."""
    tyre_half_width: float = 0.001
    """Thin semi-axis of the ellipsoid tyres [m]; the knife edge is the limit 0."""
    friction: float = 1.5
    """Tyre–ground Coulomb friction coefficient (sliding, both tangent directions)."""
    solref_normal: float = 0.002
    """Time constant of the normal contact row [s] (critically damped)."""
    solref_friction: float | None = None
    """Time constant of the friction rows [s]; ``None`` = 2 × timestep (the smallest
    that MuJoCo's refsafe allows)."""
    impratio: float = 100.0
    """Ratio of friction-to-normal constraint impedance (elliptic cones)."""
    solver_tolerance: float = 1e-10
    """Newton solver tolerance."""
    solver_iterations: int = 50
    """Newton solver iteration limit."""
    pedal_torque_limit: float = 50.0
    """Control range of the pedal (rear wheel) motor, ± [N m]."""
    steer_torque_limit: float = 20.0
    """Control range of the steer motor, ± [N m]."""
    textures: bool = True
    """Build the skybox and the floor's checker texture (5.5 MB of the compiled model at
    their 512² size); False gives a plain floor and sky for models that never render
    (the environments without a render mode)."""

    def __post_init__(self) -> None:
        positive = (
            "timestep",
            "tyre_half_width",
            "friction",
            "solref_normal",
            "impratio",
            "solver_tolerance",
            "pedal_torque_limit",
            "steer_torque_limit",
        )
        low, high = TIMESTEP_RANGE
        if isinstance(self.timestep, int | float) and math.isfinite(self.timestep) and self.timestep > 0:
            if not low <= self.timestep <= high:  # before the time constants derived from it
                raise ParameterError(f"timestep: must be in [{low:g}, {high:g}] s, got {self.timestep!r}")
        for name in positive:
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ParameterError(f"{name}: must be a finite number > 0, got {value!r}")
        if not isinstance(self.textures, bool):
            raise ParameterError(f"textures: must be True or False, got {self.textures!r}")
        if self.integrator not in INTEGRATOR_NAMES:
            raise ParameterError(
                f"integrator: must be one of {', '.join(INTEGRATOR_NAMES)}, got {self.integrator!r}"
            )
        if self.solref_friction is not None and not (
            math.isfinite(self.solref_friction) and self.solref_friction >= 2 * self.timestep
        ):
            raise ParameterError(
                "solref_friction: must be >= 2 * timestep (MuJoCo's refsafe limit), "
                f"got {self.solref_friction!r} with timestep {self.timestep!r}"
            )
        if self.solref_normal < 2 * self.timestep:
            raise ParameterError(
                "solref_normal: must be >= 2 * timestep (MuJoCo's refsafe limit), "
                f"got {self.solref_normal!r} with timestep {self.timestep!r}"
            )
        if not (isinstance(self.solver_iterations, int) and self.solver_iterations > 0):
            raise ParameterError(f"solver_iterations: must be an integer > 0, got {self.solver_iterations!r}")

    @classmethod
    def for_timestep(cls, timestep: float, **changes: Any) -> ModelOptions:
        """The defaults at ``timestep`` [s], the normal contact time constant raised to
        MuJoCo's refsafe limit 2 × timestep where the default 2 ms is below it (big steps)."""
        if isinstance(timestep, int | float) and math.isfinite(timestep) and timestep > 0:
            changes.setdefault("solref_normal", max(cls.solref_normal, 2.0 * timestep))
        return cls(timestep=timestep, **changes)

    @property
    def friction_timeconst(self) -> float:
        return self.solref_friction if self.solref_friction is not None else 2.0 * self.timestep
