"""The Whipple–Carvallo bicycle parameter set: the single source of truth.

Every model in bikesim — the linear reference, the MuJoCo model — is generated
from one :class:`WhippleParameters` object.  Its fields are exactly the 25
geometric and mass symbols of Meijaard et al. (2007), Table 1, plus gravity
``g`` (26 in all), with the names used by the ``bicycleparameters`` package.

Units are SI.  Positions and inertia components are expressed in the paper's
axes: origin at the rear-wheel contact point in the upright, zero-steer
configuration, x forward, y to the right, z down (so points above the ground
have negative z).  Inertia tensors are about each body's centre of mass, and the
products of inertia are tensor components (``I_xz = -∫ x z dm``) in those axes.

References
----------
J. P. Meijaard, J. M. Papadopoulos, A. Ruina, A. L. Schwab, "Linearized dynamics
equations for the balance and steer of a bicycle: a benchmark and review",
Proc. R. Soc. A 463 (2007) 1955–1982, doi:10.1098/rspa.2007.1857.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from bikesim.parameters.inertia import TriangleInequalityWarning, body_moments, triangle_excesses

__all__ = ["ParameterError", "WhippleParameters", "fork_offset", "real_number"]


class ParameterError(ValueError):
    """A parameter set that breaks a rule; the message names the field and the rule."""


#: Physical ranges of the symbols, beyond the model's own rules: a set outside them is no
#: bicycle (and would overflow or lose the dynamics to round-off).  Lengths [m] by absolute
#: value, masses [kg], inertia components [kg m²] by absolute value, g [m/s²].
LENGTH_MAX = 100.0
RADIUS_MIN = 1e-3
MASS_RANGE = (1e-3, 1e5)
INERTIA_MAX = 1e6
#: The smallest principal moment of inertia [kg m²] (a milligram at a micrometre: below it a
#: tensor is zero to round-off, and MuJoCo refuses its eigen decomposition).
INERTIA_MIN = 1e-12
G_MAX = 100.0
#: The fastest forward speed [m/s] any command or environment accepts.
SPEED_MAX = 100.0


def real_number(name: str, value: object) -> float:
    """``value`` as a finite float, or a :class:`ParameterError` naming ``name``: bools,
    non-numbers and numbers that overflow a float (e.g. a 400-digit integer) are refused."""
    # numbers.Real admits int, float and numpy scalars; bool is excluded on purpose.
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(f"{name}: must be a real number, got {type(value).__name__} {value!r:.60}")
    try:
        number = float(value)
    except OverflowError:
        digits = int(value.bit_length() * math.log10(2)) + 1 if isinstance(value, int) else "many"
        raise ParameterError(f"{name}: must be finite, got an integer of about {digits} digits") from None
    if not math.isfinite(number):
        raise ParameterError(f"{name}: must be finite, got {value!r}")
    return number


@dataclass(frozen=True, kw_only=True)
class WhippleParameters:
    """Parameters of the Whipple–Carvallo bicycle in Meijaard et al. (2007) symbols.

    Axes: x forward, y right, z down, origin at the rear contact point; SI units.
    Construction validates every rule (see :meth:`validate`) and raises
    :class:`ParameterError`; nothing is clamped.  Principal moments that break the triangle
    inequality (measurement error in measured sets) give a
    :class:`~bikesim.parameters.inertia.TriangleInequalityWarning` instead: the reference models are
    defined for them, the MuJoCo model is not (:mod:`bikesim.parameters.inertia`).  Make variants with
    :func:`dataclasses.replace`.
    """

    w: float
    """Wheel base: distance between the two wheel contact points [m]; > 0."""
    c: float
    """Trail: ground point of the steer axis minus the front contact point, along x [m];
    positive when the steer axis meets the ground ahead of the front contact."""
    lam: float
    """Steer axis tilt λ = π/2 − head angle [rad]; positive leaning the axis backwards;
    |λ| < π/2."""
    g: float
    """Gravitational acceleration, acting along +z (down) [m/s²]; > 0."""
    rR: float
    """Rear wheel radius [m]; > 0."""
    mR: float
    """Rear wheel mass [kg]; > 0."""
    IRxx: float
    """Rear wheel moment of inertia about a diameter (I_Rzz = I_Rxx) [kg m²]; > 0."""
    IRyy: float
    """Rear wheel moment of inertia about its axle [kg m²]; > 0, ≤ 2 I_Rxx."""
    xB: float
    """Rear body and frame assembly B: centre of mass x [m]."""
    zB: float
    """Rear body B: centre of mass z [m]; negative above the ground."""
    mB: float
    """Rear body B mass, including the rigid rider [kg]; > 0."""
    IBxx: float
    """Rear body B inertia about its centre of mass, xx component [kg m²]."""
    IByy: float
    """Rear body B inertia, yy component [kg m²]."""
    IBzz: float
    """Rear body B inertia, zz component [kg m²]."""
    IBxz: float
    """Rear body B inertia, xz tensor component in the x-forward, z-down axes [kg m²]."""
    xH: float
    """Front handlebar and fork assembly H: centre of mass x [m]."""
    zH: float
    """Front assembly H: centre of mass z [m]; negative above the ground."""
    mH: float
    """Front assembly H mass [kg]; > 0."""
    IHxx: float
    """Front assembly H inertia about its centre of mass, xx component [kg m²]."""
    IHyy: float
    """Front assembly H inertia, yy component [kg m²]."""
    IHzz: float
    """Front assembly H inertia, zz component [kg m²]."""
    IHxz: float
    """Front assembly H inertia, xz tensor component in the x-forward, z-down axes [kg m²]."""
    rF: float
    """Front wheel radius [m]; > 0."""
    mF: float
    """Front wheel mass [kg]; > 0."""
    IFxx: float
    """Front wheel moment of inertia about a diameter (I_Fzz = I_Fxx) [kg m²]; > 0."""
    IFyy: float
    """Front wheel moment of inertia about its axle [kg m²]; > 0, ≤ 2 I_Fxx."""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            object.__setattr__(self, f.name, real_number(f.name, getattr(self, f.name)))
        self.validate()

    # -- validation ---------------------------------------------------------------

    def validate(self) -> None:
        """Check every rule; raise :class:`ParameterError` naming the field and the rule."""
        for name in ("w", "g", "rR", "rF", "mR", "mB", "mH", "mF"):
            if getattr(self, name) <= 0.0:
                raise ParameterError(f"{name}: must be > 0, got {getattr(self, name)!r}")
        self._validate_ranges()
        if not abs(self.lam) < math.pi / 2:
            raise ParameterError(f"lam: steer axis tilt must satisfy |lam| < pi/2, got {self.lam!r}")
        for _, names, principal in body_moments(self):
            if principal[0] < INERTIA_MIN:
                raise ParameterError(
                    f"{', '.join(names)}: inertia tensor must be positive definite with every principal "
                    f"moment >= {INERTIA_MIN:g} kg m²; principal moments "
                    f"{', '.join(f'{m:.6g}' for m in principal)} kg m²"
                )
        for excess in triangle_excesses(self):
            warnings.warn(
                TriangleInequalityWarning(
                    f"{excess.describe()}; the reference models accept it, the MuJoCo model needs it balanced"
                ),
                stacklevel=4,
            )
        self._validate_geometry()

    def _validate_ranges(self) -> None:
        """The physical ranges (:data:`LENGTH_MAX`, :data:`MASS_RANGE`, ...) and centres of mass
        above the ground."""
        for name in ("w", "c", "rR", "rF", "xB", "zB", "xH", "zH"):
            if abs(getattr(self, name)) > LENGTH_MAX:
                raise ParameterError(
                    f"{name}: must satisfy |{name}| <= {LENGTH_MAX:g} m, got {getattr(self, name)!r}"
                )
        for name in ("rR", "rF"):
            if getattr(self, name) < RADIUS_MIN:
                raise ParameterError(f"{name}: must be >= {RADIUS_MIN:g} m, got {getattr(self, name)!r}")
        for name in ("mR", "mB", "mH", "mF"):
            low, high = MASS_RANGE
            if not low <= getattr(self, name) <= high:
                raise ParameterError(
                    f"{name}: must be in [{low:g}, {high:g}] kg, got {getattr(self, name)!r}"
                )
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.name.startswith("I") and abs(value) > INERTIA_MAX:
                raise ParameterError(
                    f"{f.name}: must satisfy |{f.name}| <= {INERTIA_MAX:g} kg m², got {value!r}"
                )
        if self.g > G_MAX:
            raise ParameterError(f"g: must be <= {G_MAX:g} m/s², got {self.g!r}")
        for name in ("zB", "zH"):
            if getattr(self, name) >= 0.0:
                raise ParameterError(
                    f"{name}: the centre of mass must be above the ground (z down: {name} < 0), "
                    f"got {getattr(self, name)!r}"
                )

    def _validate_geometry(self) -> None:
        # Both wheels carry weight at rest: the whole bicycle's centre of mass lies between the
        # contact points (its x strictly inside (0, w)), or a wheel lifts and the holonomic
        # model of two wheels on the ground describes nothing real.
        mass = self.mR + self.mB + self.mH + self.mF
        x_total = (self.mB * self.xB + self.mH * self.xH + self.mF * self.w) / mass
        if not 0.0 < x_total < self.w:
            front = mass * self.g * x_total / self.w
            raise ParameterError(
                f"xB, xH: the centre of mass of the whole bicycle (x = {x_total:.6g} m) must lie "
                f"between the rear and front contacts (0 < x < w = {self.w:.6g} m); at rest the normal "
                f"forces would be rear {mass * self.g - front:.6g} N, front {front:.6g} N"
            )
        # Wheels overlap when their centres are closer than the sum of the radii.
        centre_distance = math.hypot(self.w, self.rF - self.rR)
        if centre_distance <= self.rR + self.rF:
            raise ParameterError(
                "w: the wheels overlap: the distance between the wheel centres "
                f"({centre_distance:.6g} m) must exceed rR + rF ({self.rR + self.rF:.6g} m)"
            )
        # The steer axis must pass through the front wheel: its perpendicular
        # distance to the front wheel centre (the fork offset) must be < rF.
        offset = fork_offset(self)
        if abs(offset) >= self.rF:
            raise ParameterError(
                "c: the steer axis misses the front wheel: the fork offset "
                f"|cos(lam) (rF tan(lam) - c)| = {abs(offset):.6g} m must be < rF = {self.rF:.6g} m"
            )
        # The head tube (the steer axis at the rear axle's height) must lie ahead of
        # the rear axle, or the front frame would hang behind the rear wheel.
        head_x = self.w + self.c - self.rR * math.tan(self.lam)
        if head_x <= 0.0:
            raise ParameterError(
                "lam: the steer axis passes behind the rear axle at the rear wheel's centre "
                f"height (x = w + c - rR tan(lam) = {head_x:.6g} m must be > 0)"
            )

    # -- conversion -------------------------------------------------------------------

    def to_dict(self) -> dict[str, float]:
        """The parameters as a ``{symbol: value}`` dictionary (bicycleparameters keys)."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    @classmethod
    def from_dict(cls, values: Mapping[str, Any], *, source: str = "parameters") -> WhippleParameters:
        """Build from a ``{symbol: value}`` mapping with exactly the 26 keys."""
        if not isinstance(values, Mapping):
            raise ParameterError(f"{source}: must be a table of symbol = value, got {type(values).__name__}")
        expected = [f.name for f in dataclasses.fields(cls)]
        missing = [k for k in expected if k not in values]
        if missing:
            raise ParameterError(f"{missing[0]}: missing key in {source} (missing: {', '.join(missing)})")
        unknown = sorted(k for k in values if k not in expected)
        if unknown:
            raise ParameterError(
                f"{unknown[0]}: unknown key in {source} (unknown: {', '.join(unknown)}); the keys are the "
                "Meijaard 2007 symbols "
                f"{', '.join(expected)}"
            )
        return cls(**{k: values[k] for k in expected})


def fork_offset(p: WhippleParameters) -> float:
    """Perpendicular distance from the front wheel centre to the steer axis [m].

    Positive when the wheel centre lies ahead of the axis (Moore's ``d3``):
    ``d3 = cos(lam) (rF tan(lam) - c)``.
    """
    return math.cos(p.lam) * (p.rF * math.tan(p.lam) - p.c)
