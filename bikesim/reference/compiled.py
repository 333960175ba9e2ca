"""The reference models' compiled dynamics: the state derivatives of the Whipple model and of the
unmanned bicycle, the Whipple model's completion and trajectory samples, in C (``native/whipple.c``
beside this module, the numpy formulas step for step), built on first use and cached like the
package's other native code (:mod:`bikesim.native`: keyed by the source, verified by its digest
before loading).

Without a C compiler the reference runs its numpy formulas, which give the same numbers to
round-off (``tests/reference/test_compiled.py``: 1e-12 over random states); the compiled
path is the speed (``scripts/bench/bench.py``), not the definition.
"""

from __future__ import annotations

import ctypes
from collections.abc import Mapping
from functools import cache
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from bikesim.native import NativeBuildError, compile_library, library_target, load_fresh, verified
from bikesim.parameters import WhippleParameters


class Torques(Protocol):
    """The applied torques [N m] (:class:`bikesim.reference.nonlinear.Torques`)."""

    @property
    def lean(self) -> float: ...
    @property
    def steer(self) -> float: ...
    @property
    def pedal(self) -> float: ...


FloatArray = NDArray[np.float64]

SOURCE = Path(__file__).resolve().parent / "native" / "whipple.c"
_WHAT = "the reference's compiled dynamics"

_double3 = ctypes.c_double * 3
_VECTORS = ("axis", "b_B", "s", "h_H", "d_F")


class WhippleConstants(ctypes.Structure):
    """The C side's ``whipple_constants``: the same fields in the same order (checked at load
    against the library's ``sizeof``), filled from a :class:`~bikesim.reference.nonlinear.WhippleModel`."""

    _fields_ = (
        ("rR", ctypes.c_double),
        ("rF", ctypes.c_double),
        ("g", ctypes.c_double),
        ("axis", _double3),
        ("b_B", _double3),
        ("s", _double3),
        ("h_H", _double3),
        ("d_F", _double3),
        ("mass", ctypes.c_double * 4),
        ("inertia", ctypes.c_double * 36),
    )

    @classmethod
    def of(cls, p: WhippleParameters, vectors: Mapping[str, FloatArray], mass: FloatArray,
           inertia: FloatArray) -> WhippleConstants:  # fmt: skip
        """From the parameters, the model's constant vectors (``axis``, ``b_B``, ``s``, ``h_H``,
        ``d_F``, 3 each), the four bodies' masses [kg] and inertia tensors (4 × 3 × 3) [kg m²]."""
        three = {name: _double3(*np.asarray(vectors[name], dtype=float).tolist()) for name in _VECTORS}
        return cls(
            rR=p.rR, rF=p.rF, g=p.g, **three,
            mass=(ctypes.c_double * 4)(*np.asarray(mass, dtype=float).tolist()),
            inertia=(ctypes.c_double * 36)(*np.asarray(inertia, dtype=float).reshape(36).tolist()),
        )  # fmt: skip


_double6 = ctypes.c_double * 6


class MechanismConstants(ctypes.Structure):
    """The C side's ``mechanism_constants`` (same fields, same order; checked at load): the
    mechanism's lengths [m] (base b, branch L, platform a, nominal height h0, load height),
    its mount on the rear frame [m] (paper axes, from the rear wheel centre), and its six
    bodies' masses [kg] and inertia coefficients α, β [kg m²] (``MechanismKinematics``)."""

    _fields_ = (
        ("b", ctypes.c_double),
        ("L", ctypes.c_double),
        ("a", ctypes.c_double),
        ("h0", ctypes.c_double),
        ("load_height", ctypes.c_double),
        ("mount", _double3),
        ("mass", _double6),
        ("alpha", _double6),
        ("beta", _double6),
    )

    @classmethod
    def of(cls, lengths: Mapping[str, float], mount: FloatArray, mass: FloatArray, alpha: FloatArray,
           beta: FloatArray) -> MechanismConstants:  # fmt: skip
        def six(x: FloatArray) -> ctypes.Array[ctypes.c_double]:
            return _double6(*np.asarray(x, dtype=float).tolist())

        return cls(
            **{k: float(lengths[k]) for k in ("b", "L", "a", "h0", "load_height")},
            mount=_double3(*np.asarray(mount, dtype=float).tolist()), mass=six(mass), alpha=six(alpha),
            beta=six(beta),
        )  # fmt: skip


def _size_matches(library: ctypes.CDLL) -> bool:
    try:
        sizes = (library.bikesim_whipple_constants_size, library.bikesim_mechanism_constants_size)
    except AttributeError:
        return False
    for size in sizes:
        size.argtypes, size.restype = [], ctypes.c_int
    whipple, mechanism = (int(size()) for size in sizes)
    return whipple == ctypes.sizeof(WhippleConstants) and mechanism == ctypes.sizeof(MechanismConstants)


def library_path() -> Path:
    """The cached library, built first if it is not there or not the one built (its digest)."""
    target = library_target("reference", SOURCE.read_bytes())
    if not verified(target):
        compile_library(target, [SOURCE], what=_WHAT, needs="the compiled reference model needs")
    return target


@cache
def library() -> ctypes.CDLL | None:
    """The compiled library (once per process), or None where it cannot be built (no C
    compiler, no writable cache): the reference then runs its numpy formulas."""
    try:
        target = library_path()
        try:
            lib = ctypes.CDLL(str(target))
        except OSError:  # verified, yet it does not load: rebuilt, and loaded from a fresh copy
            target.unlink(missing_ok=True)
            lib = load_fresh(library_path(), _WHAT)
    except (NativeBuildError, OSError):
        return None
    if not _size_matches(lib):
        return None
    functions = (
        ("bikesim_whipple_state_derivative", 6),
        ("bikesim_unmanned_state_derivative", 8),
        ("bikesim_whipple_sample", 5),
    )
    for name, count in functions:
        function = getattr(lib, name)
        function.argtypes = [ctypes.c_void_p] * count
        function.restype = ctypes.c_int
    complete = lib.bikesim_whipple_complete
    complete.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_double, ctypes.c_void_p]
    complete.restype = ctypes.c_int
    return lib


class CompiledDerivative:
    """A compiled ``state_derivative`` — (q, u, torques[, efforts]) → (q̇, q̈) — for one
    model's constants: the Whipple model's (11 coordinates, 3 speeds) or the unmanned
    bicycle's (18, 6, and the mechanism's 4 efforts); :func:`compiled_whipple` and
    :func:`compiled_unmanned` make them.  Its buffers are its own: one model is not to be
    evaluated from several threads at once (a model per thread is)."""

    def __init__(
        self, function: Any, constants: tuple[ctypes.Structure, ...], nq: int, nu: int, efforts: int
    ) -> None:
        self._constants, self._function, self._sizes = constants, function, (nq, nu, efforts)
        # Fixed buffers, their addresses taken once: a call costs a few copies of the numbers.
        self._q, self._u, self._tau, self._efforts = (
            np.zeros(nq),
            np.zeros(nu),
            np.zeros(3),
            np.zeros(efforts),
        )
        self._qd, self._qdd = np.zeros(nq), np.zeros(nq)
        buffers = (
            (self._q, self._u, self._tau) + ((self._efforts,) if efforts else ()) + (self._qd, self._qdd)
        )
        addresses = (a.__array_interface__["data"][0] for a in buffers)
        self._arguments = (*(ctypes.addressof(c) for c in constants), *addresses)

    def __call__(
        self, q: FloatArray, u: FloatArray, torques: Torques | None = None, efforts: FloatArray | None = None
    ) -> tuple[FloatArray, FloatArray]:
        try:
            self._q[:] = q
            self._u[:] = u
            if self._sizes[2]:
                self._efforts[:] = 0.0 if efforts is None else efforts
        except ValueError:
            nq, nu, ne = self._sizes
            given = "" if efforts is None else f", efforts {np.shape(efforts)}"
            raise ValueError(
                f"state: {nq} coordinates and {nu} speeds{f' and {ne} efforts' if ne else ''}, got "
                f"{np.shape(q)} and {np.shape(u)}{given}"
            ) from None
        tau = self._tau
        if torques is None:
            tau[:] = 0.0
        else:
            tau[0], tau[1], tau[2] = torques.lean, torques.steer, torques.pedal
        if self._function(*self._arguments) != 0:
            raise np.linalg.LinAlgError("Singular matrix (the constraint matrix at this state)")
        return self._qd.copy(), self._qdd.copy()


def compiled_unmanned(bicycle: WhippleConstants, mechanism: MechanismConstants) -> CompiledDerivative | None:
    """The compiled unmanned ``state_derivative`` for these constants, or None without the library."""
    lib = library()
    function = None if lib is None else lib.bikesim_unmanned_state_derivative
    return None if function is None else CompiledDerivative(function, (bicycle, mechanism), 18, 6, 4)


class CompiledWhipple:
    """The Whipple model's compiled functions, for one model's constants (:func:`compiled_whipple`
    makes one): :attr:`state_derivative` (``WhippleModel.state_derivative``), :meth:`complete`
    (``WhippleModel.complete``) and :meth:`sample` (``WhippleModel.sample_state``)."""

    def __init__(self, constants: WhippleConstants, lib: ctypes.CDLL) -> None:
        self._constants = constants
        self.state_derivative = CompiledDerivative(
            lib.bikesim_whipple_state_derivative, (constants,), 11, 3, 0
        )
        self._complete, self._sample = lib.bikesim_whipple_complete, lib.bikesim_whipple_sample
        self._q, self._u, self._qd, self._out = np.zeros(11), np.zeros(3), np.zeros(11), np.zeros(4)
        self._qin = np.zeros(11)
        q, u, qd, out, qin = (
            a.__array_interface__["data"][0] for a in (self._q, self._u, self._qd, self._out, self._qin)
        )
        c = ctypes.addressof(constants)
        self._sample_arguments, self._complete_arguments = (c, q, u, qd, out), (c, qin, q)

    def complete(self, q: FloatArray, theta: float) -> FloatArray | None:
        """The completed coordinates from ``q`` and the pitch guess ``theta``, or None when no
        pitch puts both wheels on the ground."""
        self._qin[:] = q
        c, qin, out = self._complete_arguments
        return None if self._complete(c, qin, theta, out) != 0 else self._q.copy()

    def sample(self, q: FloatArray, u: FloatArray) -> tuple[FloatArray, float, float, float, float]:
        """(q̇, kinetic [J], potential [J], largest holonomic residual [m], largest |B q̇| [m/s])."""
        self._q[:], self._u[:] = q, u
        if self._sample(*self._sample_arguments) != 0:
            raise np.linalg.LinAlgError("Singular matrix (the constraint matrix at this state)")
        kinetic, potential, holonomic, nonholonomic = self._out.tolist()
        return self._qd.copy(), kinetic, potential, holonomic, nonholonomic


def compiled_whipple(constants: WhippleConstants) -> CompiledWhipple | None:
    """The compiled :class:`CompiledWhipple` for these constants, or None without the library."""
    lib = library()
    return None if lib is None else CompiledWhipple(constants, lib)
