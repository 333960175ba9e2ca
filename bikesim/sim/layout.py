"""The native code's data layouts, stated once: what the Python writers fill, what the C
sources and the JAX twins read, by name.

* :data:`USERDATA` — the slots of ``mjData.userdata`` the callback keeps its bookkeeping in;
* :data:`SERVO` — the ``bikesim_servo`` numeric of the unmanned bicycle's mechanism servo
  (written by :class:`bikesim.sim.UnmannedSimulation`, read by ``callback.c`` and
  :mod:`bikesim.mjx.servo`);
* :data:`UPRIGHT` — the parameters of the upright start (``upright.c``, written by
  :mod:`bikesim.sim.upright`);
* :data:`MOTION_SPEC` and :data:`MOTION` — the parameters and the row of the motion a step
  returns (``motion.c``; the row's Python twin :meth:`bikesim.sim.Simulation.motion_row`);
* :class:`RowKind` — the kinds of the exact mode's constraint rows (numpy
  :mod:`bikesim.sim.rolling`, C ``callback.c``, JAX :mod:`bikesim.mjx.rolling`);
* :class:`Status` — the failures the callback records in ``userdata``;
* :data:`EMPTY_ROW` — the pivot below which a constraint row carries no constraint.

:func:`c_header` writes them as the C header ``bikesim_layout.h`` that both C sources
include; the build (:mod:`bikesim.sim.native.build`) generates it beside the sources it
compiles and keys its cache on its text, and the library reports the header's
:func:`layout_hash` back (``bikesim_layout_hash``), which the loader checks.  This module
imports nothing of MuJoCo, so every layer above may read it.
"""

from __future__ import annotations

import hashlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from enum import IntEnum


@dataclass(frozen=True)
class Layout:
    """A flat array of numbers laid out as named fields: (name, size) pairs, in order.  In C
    each field is ``<PREFIX>_<NAME>``, its offset, and ``<PREFIX>_SIZE`` the length."""

    prefix: str
    fields: tuple[tuple[str, int], ...]
    what: str

    @property
    def offsets(self) -> dict[str, int]:
        """Where each field starts."""
        offsets, start = {}, 0
        for name, size in self.fields:
            offsets[name] = start
            start += size
        return offsets

    @property
    def size(self) -> int:
        return sum(size for _, size in self.fields)

    def slice(self, name: str) -> slice:
        """The field ``name`` as a slice of the array."""
        start = self.offsets[name]
        return slice(start, start + dict(self.fields)[name])

    def read(self, numbers: Sequence[float], name: str) -> list[float]:
        """The field ``name`` of ``numbers``."""
        return [float(x) for x in numbers[self.slice(name)]]

    def pack(self, values: Mapping[str, Sequence[float]]) -> list[float]:
        """The array of ``values`` (every field, each of its size), in order."""
        missing = [name for name, _ in self.fields if name not in values]
        wrong = [name for name, size in self.fields if name in values and len(values[name]) != size]
        extra = sorted(set(values) - {name for name, _ in self.fields})
        if missing or wrong or extra:
            raise ValueError(f"{self.prefix} layout: missing {missing}, wrong size {wrong}, unknown {extra}")
        return [float(x) for name, _ in self.fields for x in values[name]]

    def c_enum(self) -> str:
        lines = [f"/* {self.what} */", "enum {"]
        lines += [f"  {self.prefix}_{name.upper()} = {offset}," for name, offset in self.offsets.items()]
        lines += [f"  {self.prefix}_SIZE = {self.size}", "};"]
        return "\n".join(lines)


USERDATA = Layout(
    "UD",
    (
        ("status", 1),  # 0, or the first failure (Status)
        ("status_time", 1),  # its simulation time [s]
        ("servo_time", 1),  # the step start at which the servo's efforts were computed [s]
        ("servo_stage4", 1),  # 1 once RK4's last stage of that step has been seen
        ("engaged", 2),  # per wheel: 1 while its rolling constraints act (exact mode)
        ("slip", 2),  # per wheel: horizontal speed of its material contact point [m/s]
        ("platform", 6),  # the servo's platform pose (u [m], w [m], B [rad]) and its rates
        ("spare", 2),
    ),
    "d->userdata slots (a model needs UD_SIZE of them)",
)

SERVO = Layout(
    "SV",
    (
        ("command_actuator", 1),
        ("actuators", 4),
        ("qposadr", 4),
        ("dofadr", 4),
        ("psi0", 1),
        ("b", 1),
        ("a", 1),
        ("L", 1),
        ("h0", 1),
        ("limits", 4),
        ("stiffness", 3),
        ("damping", 3),
        ("hold", 3),
        ("command_target", 3),
        ("command_force", 3),
        ("weight", 1),
    ),
    'offsets in the "bikesim_servo" numeric',
)

UPRIGHT = Layout(
    "UP",
    (
        ("free", 1),  # the free joint's qpos address
        ("steer", 1),  # the steer hinge's qpos address
        ("rear", 1),  # the rear wheel body
        ("front", 1),  # the front wheel body
        ("radii", 2),  # rear, front [m]
        ("z0", 1),  # the starting height [m]
        ("steer_angle", 1),  # [rad]
        ("q0", 4),  # heading and lean: the frame's quaternion at zero pitch
        ("converged", 1),
        ("on_ground", 1),
        ("flat", 1),
    ),
    "offsets in the upright start's parameters",
)


MOTION_SPEC = Layout(
    "MS",
    (
        ("free_q", 1),  # the free joint's qpos address
        ("free_v", 1),  # its dof address (linear, then body-frame angular velocity)
        ("steer_q", 1),  # the steer hinge's qpos address
        ("steer_v", 1),  # its dof address
        ("rear_v", 1),  # the rear wheel hinge's dof address
        ("rear_frame", 1),  # the rear frame body
        ("rR", 1),  # the rear wheel radius [m]
        ("frame_contype", 1),  # the contype bit of the frame, fork and rider geoms
        ("wheels", 1),  # the wheels of the "bikesim_knife_edge" numeric (0 without one), at most 2
        ("wheel_body", 2),  # their bodies
        ("wheel_radius", 2),  # their radii [m]
        ("flat", 1),  # the flatness below which a wheel lies flat (no slip)
        ("servo", 1),  # where the "bikesim_servo" numeric starts: the platform's (-1: no platform)
    ),
    "offsets in the motion's parameters",
)

MOTION = Layout(
    "MO",
    (
        # the rear frame's motion in the Meijaard conventions (bikesim.states.BicycleMotion)
        ("lean", 1),
        ("steer", 1),
        ("lean_rate", 1),
        ("steer_rate", 1),
        ("speed", 1),
        ("yaw", 1),
        ("yaw_rate", 1),
        ("x", 1),
        ("y", 1),
        ("time", 1),  # [s]
        ("slip", 2),  # per tyre: horizontal slip speed at its contact [m/s]
        ("energy", 1),  # kinetic + potential [J]
        ("on_ground", 1),  # 1.0 while a frame, fork, rider or mechanism geom touches the floor
        ("platform", 6),  # the platform pose (u, w, B) and its rates (unmanned bicycle; else 0)
    ),
    "offsets in the motion row a step returns",
)


class RowKind(IntEnum):
    """A constraint row of the exact mode: a wheel's two tangent (nonholonomic) rows and its
    normal row, a loop closure's three rows, a joint at its lower or upper limit."""

    WHEEL_TANGENT = 0
    WHEEL_NORMAL = 1
    CONNECT = 2
    LOWER = 3
    UPPER = 4


class Status(IntEnum):
    """``userdata[UD_STATUS]``: the first failure the callback met (0: none)."""

    SINGULAR_CONSTRAINTS = 1
    SINGULAR_MECHANISM = 2
    TOO_LARGE = 3


#: What each :class:`Status` means, as the simulation reports it.
STATUS_MESSAGES = {
    Status.SINGULAR_CONSTRAINTS: "the constraint matrix of the exact mode is singular",
    Status.SINGULAR_MECHANISM: "the tilt mechanism reached a singular pose",
    Status.TOO_LARGE: "the model is too large for the native callback",
}

#: A constraint row whose pivot (diagonal of J M⁻¹ Jᵀ) is below this fraction of the largest
#: carries no constraint: the out-of-plane row of a planar loop closure, zero on the
#: constraint manifold and of the order of the squared residual off it (a real row's pivot,
#: an inverse effective mass, is at least 2e-2 of the largest here).
EMPTY_ROW = 1e-4

HEADER_NAME = "bikesim_layout.h"


def _body() -> str:
    parts = [layout.c_enum() for layout in (USERDATA, SERVO, UPRIGHT, MOTION_SPEC, MOTION)]
    parts.append(
        "/* constraint row kinds */\nenum { "
        + ", ".join(f"ROW_{kind.name} = {kind.value}" for kind in RowKind)
        + " };"
    )
    parts.append(
        "/* d->userdata[UD_STATUS] */\nenum { "
        + ", ".join(f"STATUS_{s.name} = {s.value}" for s in Status)
        + " };"
    )
    parts.append(f"#define EMPTY_ROW {EMPTY_ROW!r}")
    return "\n\n".join(parts)


def layout_hash() -> int:
    """A 31-bit digest of the layouts (the header's body), which the compiled library returns."""
    return int.from_bytes(hashlib.sha256(_body().encode()).digest()[:4], "little") & 0x7FFFFFFF


def c_header() -> str:
    """The text of ``bikesim_layout.h`` (generated; never edited by hand)."""
    return (
        f"/* {HEADER_NAME}: generated by bikesim.sim.layout at build time; do not edit. */\n"
        "#ifndef BIKESIM_LAYOUT_H\n#define BIKESIM_LAYOUT_H\n\n"
        f"{_body()}\n\n#define BIKESIM_LAYOUT_HASH {layout_hash()}\n\n#endif\n"
    )
