"""Parameter sets of the 2-RHR tilt mechanism (Liu, Jia & Han 2009) and of the unmanned bicycle.

:class:`MechanismParameters` are the mechanism's dimensions, masses, joint ranges and
actuator limits; :class:`UnmannedParameters` pair it with the riderless Whipple bicycle
that carries it.  An unmanned-bicycle file holds two tables: ``bicycle`` with exactly the
26 Meijaard symbols and ``mechanism`` with any of the :class:`MechanismParameters` fields
(the others keep their documented defaults), e.g. in TOML::

    [bicycle]
    w = 1.101
    ...
    [mechanism]
    m_load = 6.0
    stroke = 0.08

The preset ``unmanned`` is the riderless ``crescendo`` bicycle with the design study's
:data:`PROTOTYPE` mechanism, ``unmanned-4kg`` the same bicycle with the light 4 kg set.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bikesim.parameters import (
    CRESCENDO,
    LENGTH_MAX,
    MASS_RANGE,
    PRESETS,
    ParameterError,
    WhippleParameters,
    is_benchmark_spec,
    read_benchmark_file,
    read_parameter_file,
    real_number,
    write_parameter_file,
)

#: Upper bounds of the mechanism's fields beyond lengths (≤ ``LENGTH_MAX`` m): masses [kg],
#: the actuator limits [N m], [N], the joint range [rad].
MECHANISM_MAX = {
    "m_lower": MASS_RANGE[1], "m_upper": MASS_RANGE[1], "m_platform": MASS_RANGE[1], "m_load": MASS_RANGE[1],
    "torque_limit": 1e6, "force_limit": 1e7, "psi_range": math.pi,  # its own rule: < pi/2
}  # fmt: skip


@dataclass(frozen=True, kw_only=True)
class MechanismParameters:
    """Dimensions, joint ranges and actuator limits of the 2-RHR mechanism (SI units).

    The defaults are the first, light set (preset ``light-4kg``): a 0.30 m base, a 0.16 m
    platform, 0.25 m branches, ±35° of branch rotation about the nominal and ±60 mm of
    stroke, small geared motors (±15 N m) and screw actuators (±400 N), mounted on the top
    tube 0.55 m ahead of the rear axle and 0.80 m up, carrying a 4 kg load.  The design
    study's prototype, which carries 15 kg, is :data:`PROTOTYPE`.
    Inertias are derived from the masses and sizes: slender bars (m ℓ²/12 across,
    m r²/2 along) and a uniform cube load (m (2s)²/6).
    """

    b: float = 0.30
    """Base support length: distance between the two base joints [m]; > 0."""
    a: float = 0.16
    """Platform length: distance between the two platform joints [m]; > 0."""
    L: float = 0.25
    """Initial branch length (δ = 0) [m]; > |b − a| / 2 so that the mechanism assembles."""
    psi_range: float = math.radians(35.0)
    """Branch rotation range about the nominal angle, ± [rad]; in (0, π/2)."""
    stroke: float = 0.06
    """Branch length change range, ± [m]; < L."""
    torque_limit: float = 15.0
    """Base joint torque limit τ_ψ, ± [N m]; > 0."""
    force_limit: float = 400.0
    """Branch force limit F_δ, ± [N]; > 0."""
    mount_x: float = 0.55
    """Mounting point on the crossbar: distance ahead of the rear wheel centre [m]; > 0."""
    mount_height: float = 0.80
    """Mounting point (middle of the base support) height above the ground, upright [m]; > 0."""
    m_lower: float = 0.35
    """Mass of each lower branch bar (turns with ψ, fixed length L/2) [kg]; > 0."""
    m_upper: float = 0.30
    """Mass of each upper branch bar (slides by δ; length L/2) [kg]; > 0."""
    m_platform: float = 0.60
    """Mass of the motion platform [kg]; > 0."""
    m_load: float = 4.0
    """Mass of the load carried by the platform [kg]; > 0."""
    load_height: float = 0.05
    """Height of the load's centre of mass above the platform line [m]; > 0."""
    r_bar: float = 0.012
    """Radius of the branch bars (for their inertia) [m]; > 0."""
    load_size: float = 0.06
    """Half-edge of the cube-shaped load (for its inertia) [m]; > 0."""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = real_number(f.name, getattr(self, f.name))
            if value <= 0:
                raise ParameterError(f"{f.name}: must be > 0, got {value!r}")
            limit = MECHANISM_MAX.get(f.name, LENGTH_MAX)
            if value > limit:
                raise ParameterError(f"{f.name}: must be <= {limit:g}, got {value!r}")
            object.__setattr__(self, f.name, value)
        if not self.L > abs(self.b - self.a) / 2:
            raise ParameterError(
                f"L: the mechanism cannot be assembled: the branch length {self.L:g} m must exceed "
                f"|b - a|/2 = {abs(self.b - self.a) / 2:g} m"
            )
        if not self.psi_range < math.pi / 2:
            raise ParameterError(f"psi_range: must be < pi/2, got {self.psi_range!r}")
        if not self.stroke < self.L:
            raise ParameterError(f"stroke: must be < L = {self.L:g} m, got {self.stroke!r}")
        psi0 = self.nominal_angle
        if not (0 < psi0 - self.psi_range and psi0 + self.psi_range < math.pi):
            raise ParameterError(
                "psi_range: the branches would cross the base line within the range "
                f"(nominal angle {math.degrees(psi0):.3g} deg ± {math.degrees(self.psi_range):.3g} deg)"
            )

    def bar_inertia(self, mass: float) -> tuple[float, float, float]:
        """Principal inertias of a bar of length L/2: (across, across, along) [kg m²]."""
        length = self.L / 2
        across = mass * (3 * self.r_bar**2 + length**2) / 12
        return across, across, mass * self.r_bar**2 / 2

    @property
    def platform_inertia(self) -> tuple[float, float]:
        """Principal inertias of the platform about its centre: (across, along) [kg m²]: a
        bar of length a across, a (2 r_bar)-square section along (+ 1e-6 so that it is
        never degenerate)."""
        return self.m_platform * self.a**2 / 12, 1e-6 + self.m_platform * (2 * self.r_bar) ** 2 / 6

    @property
    def load_inertia(self) -> float:
        """Principal inertia of the cube load about its centre [kg m²]."""
        return self.m_load * (2 * self.load_size) ** 2 / 6

    @property
    def nominal_height(self) -> float:
        """h₀, the platform centre's height above the base at the nominal pose [m]."""
        return math.sqrt(self.L**2 - ((self.b - self.a) / 2) ** 2)

    @property
    def nominal_angle(self) -> float:
        """ψ₀, both branches' angle at the nominal pose [rad]."""
        return math.atan2(self.nominal_height, (self.b - self.a) / 2)


@dataclass(frozen=True)
class UnmannedParameters:
    """The riderless bicycle under the mechanism, and the mechanism."""

    bicycle: WhippleParameters
    mechanism: MechanismParameters

    def to_dict(self) -> dict[str, dict[str, float]]:
        return {"bicycle": self.bicycle.to_dict(), "mechanism": dataclasses.asdict(self.mechanism)}

    @classmethod
    def from_dict(cls, values: Mapping[str, Any], *, source: str = "parameters") -> UnmannedParameters:
        """Build from ``{"bicycle": {...}, "mechanism": {...}}``."""
        unknown = sorted(k for k in values if k not in ("bicycle", "mechanism"))
        if unknown:
            raise ParameterError(
                f"{unknown[0]}: unknown key in {source} (unknown: {', '.join(unknown)}); an unmanned bicycle "
                "file has the tables "
                "bicycle (the 26 symbols) and mechanism"
            )
        for table in ("bicycle", "mechanism"):
            if not isinstance(values.get(table), Mapping):
                raise ParameterError(f"{table}: missing table in {source} (a table of name = value)")
        bicycle = WhippleParameters.from_dict(values["bicycle"], source=f"{source} [bicycle]")
        fields = [f.name for f in dataclasses.fields(MechanismParameters)]
        extra = sorted(k for k in values["mechanism"] if k not in fields)
        if extra:
            raise ParameterError(
                f"mechanism.{extra[0]}: unknown key in {source} (unknown: {', '.join(extra)}); the "
                f"mechanism's keys are {', '.join(fields)}"
            )
        try:
            mechanism = MechanismParameters(**values["mechanism"])
        except ParameterError as exc:
            raise ParameterError(f"mechanism.{exc}") from None
        return cls(bicycle, mechanism)


#: The design study's prototype (``scripts/studies/mechanism_design.py`` → ``docs/unmanned_design.md``):
#: a 15 kg payload (a 24 cm box of groceries or parcels, 70 % of the riderless bicycle's mass)
#: on the crossbar at the default mount, ±100 mm of stroke and ±45° of branch rotation (±185 mm
#: of lateral travel), 40 N m geared motors and 1.5 kN ball screws.  The default mechanism of
#: ``UnmannedBicycle-v1`` and of the ``unmanned`` preset.
PROTOTYPE = MechanismParameters(
    m_load=15.0,
    load_size=0.12,
    load_height=0.12,
    stroke=0.10,
    psi_range=math.radians(45.0),
    torque_limit=40.0,
    force_limit=1500.0,
)

#: Named mechanisms: ``prototype`` (:data:`PROTOTYPE`) and ``light-4kg``, the first set (issue
#: #4, the dataclass's defaults): a 4 kg load, ±60 mm and ±35°, 15 N m and 400 N —
#: ``UnmannedBicycle-v0``'s mechanism.
MECHANISM_PRESETS: dict[str, MechanismParameters] = {
    "prototype": PROTOTYPE,
    "light-4kg": MechanismParameters(),
}

#: Named unmanned parameter sets that the CLI accepts in place of a file path: the riderless
#: Crescendo with each named mechanism.
UNMANNED_PRESETS: dict[str, UnmannedParameters] = {
    "unmanned": UnmannedParameters(CRESCENDO, PROTOTYPE),
    "unmanned-4kg": UnmannedParameters(CRESCENDO, MechanismParameters()),
}


def save_unmanned_parameters(params: UnmannedParameters, path: str | Path) -> None:
    """Write a ``.toml`` or ``.json`` file (round-trips exactly)."""
    write_parameter_file(params.to_dict(), path)


def resolve_any_parameters(spec: str | Path) -> WhippleParameters | UnmannedParameters:
    """A preset name (``benchmark``, ``crescendo``, ``unmanned``) or a ``.toml``/``.json``
    file: a plain bicycle (the 26 symbols) or, with a ``mechanism`` table, an unmanned one; or
    a BicycleParameters benchmark file or bicycle folder (:mod:`bikesim.parameters.measured`)."""
    if isinstance(spec, str) and spec in PRESETS:
        return PRESETS[spec]
    if isinstance(spec, str) and spec in UNMANNED_PRESETS:
        return UNMANNED_PRESETS[spec]
    path = Path(spec)
    if is_benchmark_spec(path):
        return read_benchmark_file(path).nominal
    if path.suffix.lower() not in (".toml", ".json"):
        names = ", ".join([*PRESETS, *UNMANNED_PRESETS])
        raise ParameterError(
            f"params: {str(spec)!r} is neither a preset ({names}) nor a .toml/.json file, a "
            "BicycleParameters <Name>Benchmark.txt or a bicycle folder"
        )
    values = read_parameter_file(path)
    if "mechanism" in values or "bicycle" in values:
        return UnmannedParameters.from_dict(values, source=path.name)
    return WhippleParameters.from_dict(values, source=path.name)
