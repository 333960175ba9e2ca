"""What disturbs the bicycles' tasks (no mujoco): lateral pushes, and a load carried off-centre.

A push is a horizontal force across the rear frame at its centre of mass (positive to the
right, perpendicular to the heading; :meth:`bikesim.sim.Simulation.push`), held for one
control step, so its impulse is force × control period [N s].  :class:`LateralPushes`
schedules them: the gaps between pushes uniform in [½, 3⁄2] × ``interval``, the first one
such a gap after the start, each impulse uniform in ±``impulse``; drawn at reset from the
env's generator, so a seed fixes them.  :class:`Cargo` is a pannier on one side of the rear
frame, the side drawn at reset.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any, TypeVar

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

#: Most pushes one episode may schedule (an interval far below the episode's length is refused).
MAX_PUSHES = 10_000


@dataclass(frozen=True)
class LateralPushes:
    """Random lateral pushes: impulses uniform in ±``impulse`` [N s], ``interval`` [s] apart
    on average (gaps uniform in [½, 3⁄2] × interval)."""

    impulse: float
    interval: float

    def __post_init__(self) -> None:
        for name, top in (("impulse", 1e4), ("interval", 1e4)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float) or not 0 < value <= top:
                raise ValueError(f"pushes.{name}: must be a number in (0, {top:g}], got {value!r}")

    @classmethod
    def from_any(cls, value: LateralPushes | Mapping[str, Any] | None) -> LateralPushes | None:
        """None, a :class:`LateralPushes` or a dict of both its fields (checked, keys named)."""
        return _from_any(cls, value, "pushes", every_key=True)

    def draw(self, rng: np.random.Generator, duration: float) -> PushSchedule:
        """The pushes within ``duration`` [s]."""
        count = math.ceil(2.0 * duration / self.interval) + 1
        if count > MAX_PUSHES:
            raise ValueError(
                f"pushes.interval: {self.interval:g} s schedules more than {MAX_PUSHES} pushes "
                f"in {duration:g} s"
            )
        times = np.cumsum(rng.uniform(0.5, 1.5, count) * self.interval)
        impulses = rng.uniform(-self.impulse, self.impulse, count)
        keep = times < duration
        return PushSchedule(times[keep], impulses[keep])


@dataclass(frozen=True)
class PushSchedule:
    """Drawn pushes: their times [s] and impulses [N s] (none: empty arrays)."""

    times: FloatArray = field(default_factory=lambda: np.zeros(0))
    impulses: FloatArray = field(default_factory=lambda: np.zeros(0))

    def due(self, t: float, dt: float) -> float:
        """The sum of the impulses [N s] in the control step [t, t + dt)."""
        if not len(self.times):
            return 0.0
        due = (self.times >= t - 1e-9 * dt) & (self.times < t + dt * (1 - 1e-9))
        return float(np.sum(self.impulses[due]))


@dataclass(frozen=True)
class Cargo:
    """A load carried off-centre on the rear frame (a pannier): a cube of ``mass`` [kg] and
    half-edge ``half_size`` [m] centred ``height`` [m] above the ground and ``x`` [m] ahead of
    the rear contact, ``offset`` [m] to one side of the frame's mid-plane — the side drawn at
    each reset (left or right, even odds), so that a policy has to find it."""

    mass: float = 8.0
    offset: float = 0.2
    height: float = 0.55
    x: float = 0.0
    half_size: float = 0.12

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            low = -10.0 if f.name == "x" else 0.0
            top = 1e3 if f.name == "mass" else 10.0
            if isinstance(value, bool) or not isinstance(value, int | float) or not low <= value <= top:
                raise ValueError(f"cargo.{f.name}: must be a number in [{low:g}, {top:g}], got {value!r}")
        if not self.mass > 0 or not self.half_size > 0:
            raise ValueError("cargo.mass, cargo.half_size: must be > 0")

    @classmethod
    def from_any(cls, value: Cargo | Mapping[str, Any] | None) -> Cargo | None:
        """None, a :class:`Cargo` or a dict of some of its fields (checked, unknown keys named)."""
        return _from_any(cls, value, "cargo", every_key=False)

    def draw_side(self, rng: np.random.Generator) -> float:
        """+1 (right) or −1 (left)."""
        return 1.0 if rng.uniform() < 0.5 else -1.0


_T = TypeVar("_T", LateralPushes, Cargo)


def _from_any(cls: type[_T], value: _T | Mapping[str, Any] | None, option: str, every_key: bool) -> _T | None:
    """None, an instance of ``cls`` or a dict of its fields (all of them with ``every_key``),
    checked with messages that name ``option`` and the key."""
    if value is None or isinstance(value, cls):
        return value
    if not isinstance(value, Mapping):
        raise ValueError(f"{option}: must be None, a {cls.__name__} or a dict, got {type(value).__name__}")
    known = [f.name for f in fields(cls)]
    unknown = sorted(str(k) for k in value if k not in known)
    if unknown:
        listed = ", ".join(map(repr, unknown))
        raise ValueError(f"{option}: unknown key {listed}; the keys are {', '.join(known)}")
    missing = [k for k in known if k not in value] if every_key else []
    if missing:
        raise ValueError(f"{option}: missing key {missing[0]!r}; the keys are {', '.join(known)}")
    return cls(**value)
