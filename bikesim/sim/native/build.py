"""Build and load bikesim's native control callback (``callback.c`` beside this module).

The exact contact mode needs the rolling constraint forces inside MuJoCo's own
pipeline (every RK4 stage, every finite-difference evaluation), and the unmanned
bicycle's mechanism command is realized at every physics step: at C speed, without the GIL
and inside multithreaded ``mujoco.rollout``, a ctypes function pointer installed as
``mjcb_control`` does both.  The C file is compiled on first use against the headers and
the library of the installed ``mujoco`` wheel, and cached under ``$BIKESIM_CACHE_DIR``
(default ``~/.cache/bikesim``) keyed by the source and the MuJoCo version, so an upgrade
of MuJoCo rebuilds it.  A C compiler (``cc``) is required for the exact mode and the
unmanned bicycle's mechanism servo; the plain bicycle's fast mode never uses it.

The callback keeps its bookkeeping in ``mjData.userdata`` (:data:`USERDATA` slots): a
status word that :class:`~bikesim.sim.Simulation` reads after each step (:data:`STATUS`),
the step-start time of the held servo efforts, and whether each wheel is engaged.
"""

from __future__ import annotations

import ctypes
from collections.abc import Sequence
from functools import cache
from pathlib import Path
from typing import Any, NamedTuple

import mujoco

from bikesim.native import (
    NativeBuildError,
    compile_library,
    library_target,
    load_fresh,
    verified,
)
from bikesim.sim.layout import HEADER_NAME, STATUS_MESSAGES, c_header, layout_hash
from bikesim.sim.layout import USERDATA as USERDATA_LAYOUT
from bikesim.sim.rolling import ENGAGE_HEIGHT, FLAT, KnifeEdgeConstraints

SOURCE = Path(__file__).resolve().parent / "callback.c"
#: The sources compiled into the one library: the callback, the upright start of every
#: reset (``upright.c``; :mod:`bikesim.sim.upright`) and the motion row of every step
#: (``motion.c``; :meth:`bikesim.sim.Simulation.motion_row`).
SOURCES = (SOURCE, SOURCE.with_name("upright.c"), SOURCE.with_name("motion.c"))
CALLBACK = "bikesim_control"
#: Slots of ``mjData.userdata`` the callback needs (:data:`~bikesim.sim.layout.USERDATA`).
USERDATA = USERDATA_LAYOUT.size
#: ``userdata[0]``: 0, or the first failure the callback met; ``userdata[1]``: its time [s].
STATUS = {int(status): message for status, message in STATUS_MESSAGES.items()}
#: ``userdata[4:6]``: 1.0 while the rear / front wheel's rolling constraints act (exact mode).
ENGAGED = USERDATA_LAYOUT.slice("engaged")
#: ``userdata[6:8]``: the rear / front tyre's slip speed at its knife-edge contact [m/s]
#: (exact mode; 0 for a wheel lying flat), as of the callback's last evaluation.
SLIP = USERDATA_LAYOUT.slice("slip")
#: ``userdata[8:14]``: the platform pose (u [m], w [m], B [rad]) and its rates of the tilt
#: realization, as of its last evaluation at a step start.
PLATFORM = USERDATA_LAYOUT.slice("platform")


def limited_joints(spec: mujoco.MjSpec) -> list[Any]:
    """The hinge and slide joints of ``spec`` with a range (``limited``, or ``auto`` with the
    compiler's autolimits and a range given): the exact mode enforces their limits."""
    auto = mujoco.mjtLimited.mjLIMITED_AUTO
    return [
        j
        for j in spec.joints
        if j.type in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE)
        and (
            j.limited == mujoco.mjtLimited.mjLIMITED_TRUE
            or (j.limited == auto and spec.compiler.autolimits and j.range[0] < j.range[1])
        )
    ]


def knife_edge_size(nconnect: int, nlimit: int) -> int:
    """Length of the ``bikesim_knife_edge`` numeric (the layout at the top of callback.c)."""
    return 7 + 8 * nconnect + 1 + 4 * nlimit + 3


def knife_edge_layout(constraints: KnifeEdgeConstraints) -> list[float]:
    """The ``bikesim_knife_edge`` numeric that makes the callback enforce ``constraints``."""
    c = constraints
    layout = [2.0, c.tau, c.bodies[0], c.radii[0], c.bodies[1], c.radii[1], len(c.connects)]
    for body_a, anchor_a, body_b, anchor_b in c.connects:
        layout += [body_a, body_b, *anchor_a, *anchor_b]
    layout.append(len(c.limits))
    for limit in c.limits:
        layout += list(limit)
    layout += [FLAT, ENGAGE_HEIGHT, float(c.unilateral)]
    assert len(layout) == knife_edge_size(len(c.connects), len(c.limits))
    return [float(x) for x in layout]


class KnifeEdgeFields(NamedTuple):
    """A ``bikesim_knife_edge`` numeric read back (:func:`read_knife_edge_layout`)."""

    tau: float
    wheels: tuple[tuple[int, float], ...]
    """(body id, radius [m]) of each wheel."""
    connects: tuple[tuple[int, tuple[float, ...], int, tuple[float, ...]], ...]
    """(body a, anchor in a, body b, anchor in b) of each loop closure."""
    limits: tuple[tuple[int, int, float, float], ...]
    """(qpos address, dof address, lower, upper) of each limited joint."""
    flat: float
    engage_height: float
    unilateral: bool


def read_knife_edge_layout(numbers: Sequence[float]) -> KnifeEdgeFields:
    """The fields of a ``bikesim_knife_edge`` numeric, read as the callback reads them (the
    inverse of :func:`knife_edge_layout`): what a model carries is all an engine needs."""
    x = [float(v) for v in numbers]
    nwheel = int(x[0])
    wheels = tuple((int(x[2 + 2 * i]), x[3 + 2 * i]) for i in range(nwheel))
    at = 2 + 2 * nwheel
    connects = []
    for _ in range(int(x[at])):
        a, b, anchors = int(x[at + 1]), int(x[at + 2]), tuple(x[at + 3 : at + 9])
        connects.append((a, anchors[:3], b, anchors[3:]))
        at += 8
    at += 1
    limits = []
    for _ in range(int(x[at])):
        q, v, lo, hi = x[at + 1 : at + 5]
        limits.append((int(q), int(v), lo, hi))
        at += 4
    flat, engage, unilateral = x[at + 1 : at + 4]
    if at + 4 != len(x):
        raise ValueError(f"bikesim_knife_edge: {len(x)} numbers, the layout reads {at + 4}")
    return KnifeEdgeFields(x[1], wheels, tuple(connects), tuple(limits), flat, engage, unilateral != 0.0)


def _mujoco_library() -> Path:
    folder = Path(mujoco.__file__).resolve().parent
    libs = sorted(folder.glob("libmujoco.so*")) + sorted(folder.glob("libmujoco*.dylib"))
    if not libs:
        raise NativeBuildError(f"no libmujoco shared library in the mujoco package ({folder})")
    return libs[0]


def _target() -> Path:
    lib = _mujoco_library()
    sources = b"".join(source.read_bytes() for source in SOURCES) + c_header().encode()
    return library_target("callback", sources + mujoco.__version__.encode() + str(lib).encode())


def _compile(target: Path) -> None:
    """Compile the sources into ``target`` against the installed MuJoCo
    (:func:`bikesim.native.compile_library`)."""
    lib = _mujoco_library()
    compile_library(
        target,
        SOURCES,
        what="the native callback",
        needs="the exact contact mode and the unmanned bicycle's mechanism servo need",
        headers={HEADER_NAME: c_header()},
        include=[str(lib.parent / "include")],
        link=[str(lib), f"-Wl,-rpath,{lib.parent}"],
    )


def library_path() -> Path:
    """Path of the compiled callback library, building it if it is not cached or if the cached
    file is not the one built (its SHA-256 against the digest written with it)."""
    target = _target()
    if not verified(target):
        _compile(target)
    return target


def _layout_matches(library: ctypes.CDLL) -> bool:
    """Whether ``library`` was compiled against this package's layouts (the generated
    header's :func:`~bikesim.sim.layout.layout_hash`, which the library returns)."""
    try:
        function = library.bikesim_layout_hash
    except AttributeError:
        return False
    function.argtypes, function.restype = [], ctypes.c_int
    return int(function()) == layout_hash()


def _load(path: Path) -> ctypes.CDLL | None:
    """The library at ``path`` if it loads and has this package's layouts, else ``None``."""
    try:
        library = ctypes.CDLL(str(path))
    except OSError:  # verified, yet it does not load (e.g. built for another platform)
        return None
    return library if _layout_matches(library) else None


@cache
def native_library() -> ctypes.CDLL:
    """The compiled library (loaded once per process).  A cached library that is not the one
    built (truncated, zeroed, replaced: :func:`library_path` checks its digest), does not load
    or was compiled against other layouts (:mod:`bikesim.sim.layout`) is rebuilt once;
    failures name their stage (cache, compile or load)."""
    path = library_path()
    library = _load(path)
    if library is not None:
        return library
    try:
        path.unlink()
    except OSError as exc:
        raise NativeBuildError(
            f"cache: the cached native callback {str(path)!r} does not load and cannot be removed "
            f"({exc.strerror or exc}); set BIKESIM_CACHE_DIR to a writable folder"
        ) from None
    _compile(path)
    library = load_fresh(path, "native callback")
    if not _layout_matches(library):
        raise NativeBuildError(
            f"load: the freshly built native callback {str(path)!r} does not report the layouts of "
            "bikesim.sim.layout (bikesim_layout_hash)"
        )
    return library


def _function(name: str) -> Any:
    try:
        return getattr(native_library(), name)
    except AttributeError:
        raise NativeBuildError(
            f"load: the native callback {str(library_path())!r} has no function {name}"
        ) from None


@cache
def native_callback() -> Any:
    """The C ``mjcb_control`` function (:func:`native_library`)."""
    return _function(CALLBACK)


@cache
def native_upright() -> tuple[Any, Any]:
    """The C functions of the upright start, ``bikesim_upright_pose`` and
    ``bikesim_upright_velocity`` (``upright.c``), typed for pointer arguments."""
    pose, velocity = _function("bikesim_upright_pose"), _function("bikesim_upright_velocity")
    pointer = ctypes.c_void_p
    pose.argtypes, pose.restype = [pointer] * 4, ctypes.c_int
    velocity.argtypes, velocity.restype = [pointer] * 6, ctypes.c_int
    return pose, velocity


@cache
def native_motion() -> tuple[Any, Any]:
    """The C functions of the motion row, ``bikesim_motion`` and ``bikesim_roll``
    (``motion.c``), typed for pointer arguments."""
    one, roll = _function("bikesim_motion"), _function("bikesim_roll")
    pointer, number = ctypes.c_void_p, ctypes.c_int
    one.argtypes, one.restype = [pointer] * 4 + [number, number], number
    roll.argtypes = [pointer] * 4 + [number, number, number, pointer, pointer, pointer]
    roll.restype = number
    return one, roll


def install_native_callback() -> None:
    """Install the callback as ``mjcb_control`` (idempotent).

    The callback acts only on models carrying its ``bikesim_knife_edge`` or ``bikesim_servo``
    numeric, so other models in the process are unaffected.  Refuses to replace a control
    callback installed by someone else.
    """
    callback = native_callback()
    current = mujoco.get_mjcb_control()
    if (
        current is not None
        and ctypes.cast(current, ctypes.c_void_p).value != ctypes.cast(callback, ctypes.c_void_p).value
    ):
        raise NativeBuildError(
            "mjcb_control is already set by another component; the exact mode and the mechanism servo need it"
        )
    mujoco.set_mjcb_control(callback)
