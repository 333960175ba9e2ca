"""The MuJoCo model's side of the triangle inequality: refuse a set that breaks it
(:func:`require_triangle_inequality`), or build the nearest one that obeys it
(:func:`balance_inertia`); the adjustment is derived in :mod:`bikesim.parameters.inertia`."""

from __future__ import annotations

import dataclasses
import math

from bikesim.parameters.inertia import BALANCE_MARGIN, BODIES, body_tensor, triangle_excesses
from bikesim.parameters.whipple import ParameterError, WhippleParameters


def require_triangle_inequality(p: WhippleParameters, option: str = "balance_inertia=True") -> None:
    """Raise :class:`~bikesim.parameters.ParameterError` (one line, the body named, and the
    ``option`` that builds the adjusted set) if a body of ``p`` breaks the inequality."""
    excesses = triangle_excesses(p)
    if excesses:
        e = excesses[0]
        raise ParameterError(
            f"{e.describe()}; MuJoCo cannot simulate such a body: {option} builds it with each principal "
            f"moment moved by {e.excess / 3:.4g} kg m² (bikesim.parameters.balance_inertia)"
        )


def balance_inertia(p: WhippleParameters) -> tuple[WhippleParameters, dict[str, tuple[float, float]]]:
    """(The nearest set that obeys the inequality, ``{field: (old, new)}`` of what changed);
    ``p`` itself and ``{}`` when it already does (see the module docstring)."""
    changes: dict[str, tuple[float, float]] = {}
    for e in triangle_excesses(p):
        fields = BODIES[e.body]
        xx, yy, zz, xz = body_tensor(p, fields)
        xx_name, yy_name, zz_name, xz_name = fields
        assert xx_name is not None and yy_name is not None
        shift = (e.excess + BALANCE_MARGIN * e.principal[2]) / 3.0
        new: dict[str, float] = {}
        if zz_name is None or xz_name is None:  # a wheel: principal (I_xx, I_xx, I_yy), I_yy the largest
            new = {xx_name: xx + shift, yy_name: yy - shift}
        elif yy == e.principal[2]:
            # I_yy is the largest: the x–z block's two moments both grow, s·identity keeps its axes.
            new = {yy_name: yy - shift, xx_name: xx + shift, zz_name: zz + shift}
        else:
            # I_yy is one of the two smaller moments: it grows; of the x–z block's two, the larger
            # (the largest moment) shrinks and the smaller grows, its eigenvectors kept.
            angle = 0.5 * math.atan2(2.0 * xz, xx - zz)  # axis of the block's larger eigenvalue
            c2, s2, sc = math.cos(angle) ** 2, math.sin(angle) ** 2, math.sin(angle) * math.cos(angle)
            d_high, d_low = -shift, shift
            new = {
                yy_name: yy + shift,
                xx_name: xx + d_high * c2 + d_low * s2,
                zz_name: zz + d_high * s2 + d_low * c2,
                xz_name: xz + (d_high - d_low) * sc,
            }
        for name, value in new.items():
            if value != getattr(p, name):
                changes[name] = (getattr(p, name), value)
    if not changes:
        return p, {}
    return dataclasses.replace(p, **{k: v for k, (_, v) in changes.items()}), changes
