"""What the commands print: JSON values and aligned text tables.

In JSON, numbers are plain floats (``-0.0`` written as ``0.0``), NaN and infinities are
``null`` and complex numbers ``[re, im]`` pairs; text tables align their columns (and the
decimal points of numbers).
"""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]
Payload = dict[str, Any]

#: Decimals of eigenvalues and critical speeds in the text tables.
EIG_DECIMALS = 9
SPEED_DECIMALS = 10


@dataclass(frozen=True)
class CommandResult:
    """What a command prints on stdout, its exit status, and a one-line complaint for stderr."""

    output: str
    status: int = 0
    error: str | None = None


def json_float(x: float) -> float:
    return float(x) + 0.0  # a plain Python float, -0.0 -> 0.0


def json_matrix(a: FloatArray) -> list[list[float]]:
    return [[json_float(x) for x in row] for row in np.asarray(a, dtype=float)]


def json_complex_rows(values: ComplexArray) -> list[list[list[float]]]:
    return [
        [[json_float(z.real), json_float(z.imag)] for z in row] for row in np.asarray(values, dtype=complex)
    ]


def json_optional(x: float | None) -> float | None:
    return None if x is None else json_float(x)


def finite_or_null(x: float) -> float | None:
    """A plain float, or None (JSON null) for NaN and infinities."""
    value = float(x)
    return json_float(value) if math.isfinite(value) else None


def json_value(value: object) -> object:
    """A JSON-ready copy: bools, strings and None kept, other numbers plain floats or null."""
    if value is None or isinstance(value, bool | str):
        return value
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, int | float | np.integer | np.floating):
        return finite_or_null(float(value))
    raise TypeError(f"not a JSON value: {value!r}")


def dumps(payload: object) -> str:
    return json.dumps(payload, allow_nan=False) + "\n"


def align_decimal(cells: list[str]) -> list[str]:
    """Pad numbers so that their decimal points (or ends) line up, all to one width."""

    def point(s: str) -> int:
        for mark in (".", "e", "E"):
            if mark in s:
                return s.index(mark)
        return len(s)

    left = max(point(s) for s in cells)
    shifted = [" " * (left - point(s)) + s for s in cells]
    width = max(len(s) for s in shifted)
    return [s.ljust(width) for s in shifted]


def render_table(rows: list[list[str]], right: Sequence[bool] | None = None, gap: str = "  ") -> str:
    """Columns padded to their widest cell; left-aligned unless ``right[i]``."""
    ncol = max(len(r) for r in rows)
    rows = [r + [""] * (ncol - len(r)) for r in rows]
    widths = [max(len(r[i]) for r in rows) for i in range(ncol)]
    align = list(right) if right is not None else [False] * ncol
    lines = []
    for r in rows:
        cells = [c.rjust(w) if a else c.ljust(w) for c, w, a in zip(r, widths, align, strict=True)]
        lines.append(gap.join(cells).rstrip())
    return "\n".join(lines)


def complex_cells(values: Sequence[complex]) -> list[str]:
    """``-0.775341882 - 4.464867714i`` / ``-5.530943718``, real and imaginary parts aligned."""
    re_parts = [f"{z.real:.{EIG_DECIMALS}f}" for z in values]
    im_abs = [f"{abs(z.imag):.{EIG_DECIMALS}f}i" for z in values]
    im_width = max(len(s) for s in im_abs)
    im_parts = [
        f" {'-' if z.imag < 0 else '+'} {a.rjust(im_width)}" if z.imag != 0.0 else ""
        for z, a in zip(values, im_abs, strict=True)
    ]
    re_width = max(len(s) for s in re_parts)
    im_width = max(len(s) for s in im_parts)
    return [r.rjust(re_width) + i.ljust(im_width) for r, i in zip(re_parts, im_parts, strict=True)]


def speed_label(v: float) -> str:
    return repr(float(v))


def crit_label(v: float | None) -> str:
    return "none" if v is None else f"{v:.{SPEED_DECIMALS}f}"


def source_label(source: str, mode: str, method: str) -> str:
    if source == "reference":
        return "reference (Meijaard et al. 2007, eq. 5.1)"
    return f"MuJoCo, {mode} mode, {method} linearization"


def value_label(x: object) -> str:
    return "-" if x is None else f"{x:.10g}"


class Progress:
    """A progress bar on stderr that appears only once a run has taken 5 s (tqdm's ``delay``), so
    short runs and JSON output stay clean; a no-op without tqdm.  ``to(x)`` moves it to ``x`` of
    ``total`` (e.g. simulated seconds), ``update(n)`` by ``n`` (e.g. speeds done)."""

    def __init__(self, total: float, label: str, unit: str = "s") -> None:
        self._done = 0.0
        try:
            from tqdm import tqdm
        except ImportError:
            self._bar = None
            return
        fmt = "{desc}: {percentage:3.0f}% {n:.4g}/{total:.4g} " + unit + " [{elapsed}<{remaining}]"
        self._bar = tqdm(total=round(total, 6), file=sys.stderr, desc=label, delay=5.0, dynamic_ncols=True,
                         bar_format=fmt)  # fmt: skip

    def to(self, x: float) -> None:
        if self._bar is not None and x > self._done:
            self._bar.update(x - self._done)
            self._done = x

    def update(self, n: float = 1.0) -> None:
        self.to(self._done + n)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
