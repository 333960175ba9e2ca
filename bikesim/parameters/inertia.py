"""Principal moments of the bicycle's four bodies and the triangle inequality, read by field
name from a :class:`~bikesim.parameters.WhippleParameters` (this module imports none).

A rigid body's principal moments obey I₁ + I₂ ≥ I₃.  Sets measured by the pendulum method
(the BicycleParameters data set) sometimes break it by a few percent of I₃ — measurement
error.  The linear and nonlinear reference models are well defined all the same (they use
the tensor as given), so such a set is accepted with a :class:`TriangleInequalityWarning`;
MuJoCo refuses a body whose moments break it, so the MuJoCo model is built only from a set
that obeys it, by default refused with a one-line error
(:func:`~bikesim.parameters.require_triangle_inequality`) and, on request, from
:func:`~bikesim.parameters.balance_inertia`'s adjustment.

The adjustment is the nearest tensor (Frobenius norm) that obeys the inequality with the
principal axes kept: with excess e = I₃ − I₁ − I₂ > 0 the moments become I₁ + e/3, I₂ + e/3,
I₃ − e/3 (the orthogonal projection of (I₁, I₂, I₃) onto I₁ + I₂ = I₃; e is increased by
:data:`BALANCE_MARGIN` · I₃ so that the result lies just inside).  For a wheel (Iₓₓ = I_zz,
axle I_yy) that is Iₓₓ + e/3 and I_yy − e/3, which keeps Iₓₓ = I_zz.  Refusing by default is the
choice because the adjusted set is a different bicycle (its weave and capsize speeds move by
a fraction of the excess): a comparison then has to be made against the reference of the
adjusted set, which the caller must ask for knowingly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

#: Relative tolerance of the inequality: the benchmark wheels lie within 0.5 % of the
#: thin-disk limit I_yy = 2 I_xx, so equality is allowed up to floating-point round-off.
TRIANGLE_RTOL = 1e-12

#: Margin of the balanced set: I₁ + I₂ − I₃ = BALANCE_MARGIN · I₃ after the adjustment, so that
#: MuJoCo's own check (on principal moments it recomputes, with round-off) passes.
BALANCE_MARGIN = 1e-9

#: The bodies and their inertia fields (xx, yy, zz, xz; a wheel has I_zz = I_xx and no xz).
BODIES = {
    "rear wheel": ("IRxx", "IRyy", None, None),
    "rear frame": ("IBxx", "IByy", "IBzz", "IBxz"),
    "front frame": ("IHxx", "IHyy", "IHzz", "IHxz"),
    "front wheel": ("IFxx", "IFyy", None, None),
}


class TriangleInequalityWarning(UserWarning):
    """A parameter set whose principal moments break I₁ + I₂ ≥ I₃ (accepted by the reference)."""


@dataclass(frozen=True)
class TriangleExcess:
    """One body's breach of the triangle inequality."""

    body: str
    fields: tuple[str, ...]
    principal: tuple[float, float, float]
    """Principal moments, ascending [kg m²]."""
    excess: float
    """e = I₃ − I₁ − I₂ > 0 [kg m²]."""

    @property
    def relative(self) -> float:
        """e / I₃."""
        return self.excess / self.principal[2]

    def describe(self) -> str:
        moments = ", ".join(f"{x:.6g}" for x in self.principal)
        return (
            f"{', '.join(self.fields)} ({self.body}): principal moments {moments} kg m² break the triangle "
            f"inequality by {self.excess:.4g} kg m² ({100 * self.relative:.2f} % of the largest)"
        )


def principal_moments(xx: float, yy: float, zz: float, xz: float) -> tuple[float, float, float]:
    """Ascending principal moments of a tensor with the bicycle's symmetry (x–z block and y)."""
    mean, half = 0.5 * (xx + zz), math.hypot(0.5 * (xx - zz), xz)
    a, b, c = sorted((yy, mean - half, mean + half))
    return a, b, c


def body_tensor(p: object, fields: tuple[str | None, ...]) -> tuple[float, float, float, float]:
    """(I_xx, I_yy, I_zz, I_xz) of one body of ``p`` from its :data:`BODIES` fields [kg m²]."""
    xx_name, yy_name, zz_name, xz_name = fields
    assert xx_name is not None and yy_name is not None
    xx, yy = getattr(p, xx_name), getattr(p, yy_name)
    zz = xx if zz_name is None else getattr(p, zz_name)
    xz = 0.0 if xz_name is None else getattr(p, xz_name)
    return xx, yy, zz, xz


def body_moments(p: object) -> list[tuple[str, tuple[str, ...], tuple[float, float, float]]]:
    """(body, its inertia fields, its ascending principal moments) for the four bodies of ``p``."""
    return [
        (body, tuple(f for f in fields if f is not None), principal_moments(*body_tensor(p, fields)))
        for body, fields in BODIES.items()
    ]


def triangle_excesses(p: object) -> list[TriangleExcess]:
    """The bodies of ``p`` that break the triangle inequality (empty when none does)."""
    out = []
    for body, names, principal in body_moments(p):
        excess = principal[2] - principal[0] - principal[1]
        if excess > TRIANGLE_RTOL * principal[2]:
            out.append(TriangleExcess(body, names, principal, excess))
    return out
