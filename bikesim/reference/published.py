"""Published validation numbers of the Whipple–Carvallo benchmark bicycle, as citable data.

Every constant below is copied, digit for digit, from a public transcription of one of
the two benchmark papers, and each carries a comment naming the table (and the section
of ``shared/reference/benchmark_numbers.md`` that records its sources) and the number of
decimals (or significant digits) printed.  Tests compare the models against these
numbers with tolerances derived from the printed digits (see :func:`tolerance`); no
model code lives here.  This module imports numpy only, never mujoco.

The papers themselves could not be read when this file was compiled; the cited
transcriptions are the sources, and several independent ones agree:

* [M2007] Table 1 parameters, §2 matrices and Table 2 eigenvalues:
  ``moorepants/DynamicistToolKit`` ``dtk/bicycle.py`` (``benchmark_matrices()``, "printed
  in [Meijaard2007]"), ``hazelnusse/OBD`` ``whipple/tests/whipple-eigs-unittest.cpp``
  (commit 0e6fa416, "hand coded as written in that paper"), ``hazelnusse/libbicycle``
  ``src/tests/benchmark_eigenvalues.h`` (commit 096d99f8); the v = 5 m/s row is confirmed
  by J. K. Moore's dissertation (``moorepants/dissertation``
  ``tables/eom/linear-compare.html``, commit 2d45db64).
* State-space A(v): ``sympy/sympy`` ``sympy/physics/mechanics/tests/test_kane3.py``
  (commit 07941f60), matrix ``Res``.
* [BM2007] Table 1: ``moorepants/DynamicistToolKit`` ``dtk/bicycle.py``
  (``basu_table_one_input()``, ``basu_table_one_output()``, ``basu_sig_figs()``),
  ``hazelnusse/libbicycle`` ``src/tests/benchmark_steady_turns.h`` (commit c818c3c5) and
  ``moorepants/dissertation`` ``tables/eom/nonlin.html`` (commit 674a9edb).

Constants marked "recomputed, not published" were not found in print; they come from the
50-digit recomputation of ``scripts/regen/recompute_benchmark_numbers.py`` (mpmath, the exact
Table 1 parameters; → ``docs/results/benchmark_numbers.md``), which
``tests/reference/test_linear.py`` reruns, and are kept here so that the tests type in no
numbers of their own.

References
----------
[M2007] J. P. Meijaard, J. M. Papadopoulos, A. Ruina, A. L. Schwab, "Linearized dynamics
    equations for the balance and steer of a bicycle: a benchmark and review",
    Proc. R. Soc. A 463 (2007) 1955–1982, doi:10.1098/rspa.2007.1857.
[BM2007] P. Basu-Mandal, A. Chatterjee, J. M. Papadopoulos, "Hands-free circular motions
    of a benchmark bicycle", Proc. R. Soc. A 463 (2007) 1983–2003,
    doi:10.1098/rspa.2007.1849.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "BASU_MANDAL_COORDINATES",
    "BASU_MANDAL_Q",
    "BASU_MANDAL_QDDOT",
    "BASU_MANDAL_QDOT",
    "BASU_MANDAL_SIGNIFICANT_DIGITS",
    "C1",
    "CAPSIZE_SPEED",
    "CRITICAL_SPEED_DECIMALS",
    "CRITICAL_SPEED_MAX_DEVIATION",
    "HANDS_FREE_TURN_RATIO",
    "HANDS_FREE_TURN_RATIO_DECIMALS",
    "K0",
    "K2",
    "LINEAR_STEADY_TURN",
    "LINEAR_STEADY_TURN_DECIMALS",
    "MATRIX_DECIMALS",
    "M_INV_DTK",
    "M_INV_DTK_DECIMALS",
    "PRINCIPAL_INERTIA_B",
    "PRINCIPAL_INERTIA_H",
    "SYMPY_A0",
    "SYMPY_A1",
    "SYMPY_A2",
    "SYMPY_A_SIGNIFICANT_DIGITS",
    "TABLE2_DECIMALS",
    "TABLE2_EIGENVALUES",
    "TABLE2_MAX_DEVIATION",
    "WEAVE_BIFURCATION_ROOT",
    "WEAVE_BIFURCATION_SPEED",
    "WEAVE_FREQUENCY",
    "WEAVE_SPEED",
    "M",
    "significant_tolerance",
    "tolerance",
]


def tolerance(decimals: int) -> float:
    """Half a unit in the last printed decimal: the rounding error of a correctly rounded value.

    >>> tolerance(14)
    5e-15
    """
    return 0.5 * 10.0**-decimals


def significant_tolerance(value: float, digits: int) -> float:
    """Half a unit in the last of ``digits`` significant digits of ``value``.

    A value printed as exactly zero (``digits == 0``, as in [BM2007] Table 1) is exact,
    and so is any zero value: the tolerance is 0.

    >>> significant_tolerance(9.48977444677355, 15)
    5e-15
    """
    if digits == 0 or value == 0.0:
        return 0.0
    return tolerance(digits - 1 - math.floor(math.log10(abs(value))))


# --------------------------------------------------------------------------------------
# [M2007] §1.3 of benchmark_numbers.md: principal moments of inertia of the Table 1 bodies.
# The Table 1 caption says they are "exactly described with only a few digits"; the values
# themselves are recomputed, not published (x–z block eigenvalues, then the y moment).
# --------------------------------------------------------------------------------------

#: Principal moments of I_B [kg m²], ascending: x–z block 2 and 10, y 11 (exact).
PRINCIPAL_INERTIA_B = (2.0, 10.0, 11.0)
#: Principal moments of I_H [kg m²], ascending: x–z block 0.006 and 0.06, y 0.06 (exact).
PRINCIPAL_INERTIA_H = (0.006, 0.06, 0.06)

# --------------------------------------------------------------------------------------
# [M2007] §2 (benchmark_numbers.md §2.1): M q̈ + v C1 q̇ + (g K0 + v² K2) q = f, q = [φ, δ].
# Printed with 14 decimals (dtk benchmark_matrices()).  Entries printed as 80.81722,
# -80.95 and 0. are exact.
# --------------------------------------------------------------------------------------

#: Decimals printed for M, C1, K0 and K2.
MATRIX_DECIMALS = 14

#: Mass matrix [kg m²]; 14 decimals.
M = np.array([[80.81722, 2.31941332208709],
              [2.31941332208709, 0.29784188199686]])  # fmt: skip
#: Velocity matrix (times v) [kg m]; 14 decimals.
C1 = np.array([[0.0, 33.86641391492494],
               [-0.85035641456978, 1.68540397397560]])  # fmt: skip
#: Gravity stiffness matrix (times g) [kg m]; 14 decimals.
K0 = np.array([[-80.95, -2.59951685249872],
               [-2.59951685249872, -0.80329488458618]])  # fmt: skip
#: Velocity-squared stiffness matrix (times v²) [kg]; 14 decimals.
K2 = np.array([[0.0, 76.59734589573222],
               [0.0, 2.65431523794604]])  # fmt: skip

# --------------------------------------------------------------------------------------
# State space x = [φ, δ, φ̇, δ̇] (benchmark_numbers.md §2.3).
# A(v) = SYMPY_A0 + v SYMPY_A1 + v² SYMPY_A2, transcribed from sympy's test_kane3.py
# ``Res`` (commit 07941f60), which sympy printed with evalf()'s 15 significant digits.
# The 0 and 1 entries are exact.
# --------------------------------------------------------------------------------------

#: Significant digits printed for every non-zero entry of SYMPY_A0, SYMPY_A1, SYMPY_A2.
SYMPY_A_SIGNIFICANT_DIGITS = 15

#: Speed-independent part of A [1/s²; 1/s for the identity block]; 15 significant digits.
SYMPY_A0 = np.array([
    [0.0, 0.0, 1.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
    [9.48977444677355, -0.571523173729245, 0.0, 0.0],
    [11.7194768719633, 30.9087533932407, 0.0, 0.0],
])  # fmt: skip
#: Coefficient of v in A [1/m]; 15 significant digits.
SYMPY_A1 = np.array([
    [0.0, 0.0, 0.0, 0.0],
    [0.0, 0.0, 0.0, 0.0],
    [0.0, 0.0, -0.105522449805691, -0.330515398992311],
    [0.0, 0.0, 3.67680523332152, -3.08486552743311],
])  # fmt: skip
#: Coefficient of v² in A [1/m²]; 15 significant digits.
SYMPY_A2 = np.array([
    [0.0, 0.0, 0.0, 0.0],
    [0.0, 0.0, 0.0, 0.0],
    [0.0, -0.891197738059089, 0.0, 0.0],
    [0.0, -1.97171508499972, 0.0, 0.0],
])  # fmt: skip

#: Inverse mass matrix, the lower block of B [1/(kg m²)], as printed by the dtk doctest
#: (benchmark_numbers.md §2.3); 8 decimals.
M_INV_DTK = np.array([[0.01593498, -0.12409203],
                      [-0.12409203, 4.32384018]])  # fmt: skip
#: Decimals printed for M_INV_DTK.
M_INV_DTK_DECIMALS = 8

# --------------------------------------------------------------------------------------
# [M2007] Table 2 part (a) (benchmark_numbers.md §3.1; OBD whipple-eigs-unittest.cpp).
# --------------------------------------------------------------------------------------

#: Decimals printed for the Table 2(a) speeds, roots and frequency.
CRITICAL_SPEED_DECIMALS = 14

#: Weave speed v_w [m/s]: the weave pair crosses the imaginary axis; 14 decimals.
WEAVE_SPEED = 4.29238253634111
#: Weave frequency ω at v_w [rad/s], the eigenvalues being ±iω there; 14 decimals.
WEAVE_FREQUENCY = 3.43503384866144
#: Capsize speed v_c [m/s]: the capsize root crosses zero; 14 decimals.
CAPSIZE_SPEED = 6.02426201538837
#: Weave bifurcation speed v_d [m/s]: two positive real roots merge into the weave pair;
#: 14 decimals.
WEAVE_BIFURCATION_SPEED = 0.68428307889246
#: The double real root at v_d [1/s]; 14 decimals.
WEAVE_BIFURCATION_ROOT = 3.78290405129320

#: Verification finding, not published: the largest deviation of the five Table 2(a) values
#: above from their 50-digit recomputation (``scripts/regen/recompute_benchmark_numbers.py``) from
#: the exact Table 1 parameters (v_c: 1.1e-14; v_w: 6e-15; v_d: 4e-15; root and frequency: < 1e-14).  The
#: printed values are float64 results, not correctly rounded: v_w and v_c are off by one
#: unit in the 14th decimal, more than tolerance(14).
CRITICAL_SPEED_MAX_DEVIATION = 1.1e-14

# --------------------------------------------------------------------------------------
# [M2007] Table 2 parts (b) and (c) (benchmark_numbers.md §3.2): eigenvalues [1/s] for
# v = 0, 1, ..., 10 m/s, each row (castering, capsize, weave Re + i Im, weave Re - i Im).
# At v = 0 the modes are unnamed; the row holds -5.53..., -3.13..., +3.13..., +5.53...
# (±3.13164324790656, ±5.53094371765393).  Printed with 14 decimals except where
# TABLE2_DECIMALS says fewer.
# --------------------------------------------------------------------------------------

#: Table 2 eigenvalues by speed [m/s] -> (castering, capsize, weave, conjugate weave) [1/s].
TABLE2_EIGENVALUES: dict[int, tuple[complex, complex, complex, complex]] = {
    0: (-5.53094371765393, -3.13164324790656, 3.13164324790656, 5.53094371765393),
    1: (-7.11008014637442, -3.13423125066578,
        3.52696170990070 + 0.8077402751993j, 3.52696170990070 - 0.8077402751993j),
    2: (-8.67387984831735, -3.07158645641514,
        2.68234517512745 + 1.68066296590675j, 2.68234517512745 - 1.68066296590675j),
    3: (-10.3510146724592, -2.63366137253667,
        1.70675605663975 + 2.31582447384325j, 1.70675605663975 - 2.31582447384325j),
    4: (-12.15861426576447, -1.42944427361326,
        0.41325331521125 + 3.07910818603206j, 0.41325331521125 - 3.07910818603206j),
    5: (-14.07838969279822, -0.32286642900409,
        -0.77534188219585 + 4.46486771378823j, -0.77534188219585 - 4.46486771378823j),
    6: (-16.0853712309803, -0.00406690076970,
        -1.52644486584142 + 5.87673060598709j, -1.52644486584142 - 5.87673060598709j),
    7: (-18.15788466125262, 0.10268170574766,
        -2.13875644258362 + 7.19525913329805j, -2.13875644258362 - 7.19525913329805j),
    8: (-20.27940894394569, 0.14327879765713,
        -2.69348683581097 + 8.46037971396931j, -2.69348683581097 - 8.46037971396931j),
    9: (-22.43788559040858, 0.15790184030917,
        -3.21675402252485 + 9.69377351531791j, -3.21675402252485 - 9.69377351531791j),
    10: (-24.62459635017404, 0.16105338653172,
         -3.72016840437287 + 10.90681139476287j, -3.72016840437287 - 10.90681139476287j),
}  # fmt: skip

#: Trusted decimals of the Table 2 entries, as (real part, imaginary part), where fewer
#: than 14: keyed by (speed, index in the TABLE2_EIGENVALUES row).
_TABLE2_FEWER_DECIMALS = {
    # Note *: the weave imaginary part at v = 1 is transcribed as 0.8077402751993.
    (1, 2): (14, 13),
    (1, 3): (14, 13),
    # Note †: the transcriptions print -10.35101467245920 and -16.08537123098030; the
    # trailing zero is a transcription artefact, so only 13 decimals are known.
    (3, 0): (13, 14),
    (6, 0): (13, 14),
    # Note ‡: the printed -18.15788466125262 is 6.0e-13 from the 50-digit recomputation
    # -18.157884661252021: its last two digits are uncertain.  Digits "...252" agree, but
    # an uncertain "62" can be off by up to a full unit of the 12th decimal, which a
    # half-unit bound about the printed value does not cover (6.0e-13 > 5e-13), so only
    # 11 decimals are trusted as a rounding bound.
    (7, 0): (11, 14),
}
#: Trusted decimals (real part, imaginary part) of every TABLE2_EIGENVALUES entry; real
#: eigenvalues have an exactly zero imaginary part, counted with 14 decimals.
TABLE2_DECIMALS: dict[int, tuple[tuple[int, int], ...]] = {
    v: tuple(_TABLE2_FEWER_DECIMALS.get((v, i), (14, 14)) for i in range(4)) for v in TABLE2_EIGENVALUES
}

#: Verification finding, not published: the largest deviation of any real or imaginary part
#: in TABLE2_EIGENVALUES from their 50-digit recomputation (``scripts/
#: recompute_benchmark_numbers.py``), the
#: castering entry at v = 7 (note ‡, 6.0e-13) excepted; the worst is the v = 9 weave
#: frequency (8.8e-14).  Like Table 2(a), the entries are float64 results: 14 printed
#: decimals are not 14 correct ones.
TABLE2_MAX_DEVIATION = 9e-14

# --------------------------------------------------------------------------------------
# [BM2007] Table 1 (benchmark_numbers.md §4.1, §4.2): the nonlinear benchmark, one
# non-equilibrium state of the Table 1 bicycle of [M2007], in Basu-Mandal coordinates:
# x, y, z rear-wheel centre (z its height), theta heading, psi lean (upright = pi/2),
# phi pitch (Moore pitch = pi + lam - phi; not the lean φ of [M2007]), psi_f steer,
# beta_r and beta_f wheel rotations.  Significant digits per entry in
# BASU_MANDAL_SIGNIFICANT_DIGITS (0 means printed as exactly 0).
# --------------------------------------------------------------------------------------

#: Coordinate names, in [BM2007] Table 1 order.
BASU_MANDAL_COORDINATES = ("x", "y", "z", "theta", "psi", "phi", "psi_f", "beta_r", "beta_f")

#: Input coordinates q [m, rad]; 13 or 14 significant digits (see below).
BASU_MANDAL_Q = {
    "x": 0.0,
    "y": 0.0,
    "z": 0.2440472102925,
    "theta": 0.0,
    "psi": 0.9501292851472,
    "phi": 3.1257073014894,
    "psi_f": 0.2311385135743,
    "beta_r": 0.0,
    "beta_f": 0.0,
}
#: Input rates q̇ [m/s, rad/s]; 12 to 14 significant digits (see below).
BASU_MANDAL_QDOT = {
    "x": -2.8069345714545,
    "y": -0.1480982396001,
    "z": 0.1058778746261,
    "theta": 0.7830033527065,
    "psi": 0.6068425835418,
    "phi": -0.0119185528069,
    "psi_f": 0.4859824687093,
    "beta_r": 8.9129896614890,
    "beta_f": 8.0133620584155,
}
#: Output accelerations q̈ [m/s², rad/s²]; 13 or 14 significant digits (see below).
BASU_MANDAL_QDDOT = {
    "x": -0.5041626315047,
    "y": -0.3449706619454,
    "z": -1.4604528332980,
    "theta": 0.8353281706379,
    "psi": -7.8555281128244,
    "phi": 0.1205543897884,
    "psi_f": -4.6198904039403,
    "beta_r": 1.8472554144217,
    "beta_f": 2.4548072904550,
}
#: Significant digits of (q, q̇, q̈) per coordinate, from dtk basu_sig_figs().  Where a
#: printed value has one more digit than counted here (beta_r rate, z and beta_f
#: accelerations) the extra digit is a trailing zero.
BASU_MANDAL_SIGNIFICANT_DIGITS = {
    "x": (0, 14, 13),
    "y": (0, 13, 13),
    "z": (13, 13, 13),
    "theta": (0, 13, 13),
    "psi": (13, 13, 14),
    "phi": (14, 12, 13),
    "psi_f": (13, 13, 14),
    "beta_r": (0, 13, 14),
    "beta_f": (0, 14, 13),
}

# --------------------------------------------------------------------------------------
# Linear steady-turn checks: recomputed, not published (``scripts/regen/recompute_benchmark_numbers.py``,
# 50 digits; the closed forms below).
# Hands-free (T_δ = 0) turns bifurcate from straight running at v = v_c along the null
# vector of g K0 + v_c² K2.  With steer torque, the roll row (g K0 + v² K2)[0]·[φ, δ] = 0
# fixes δ/φ and then T_δ/φ = (g K0 + v² K2)[1]·[1, δ/φ].
# --------------------------------------------------------------------------------------

#: δ/φ of the incipient hands-free turn at the capsize speed [-]; 15 decimals.
HANDS_FREE_TURN_RATIO = 0.288314754613974
#: Decimals printed for HANDS_FREE_TURN_RATIO.
HANDS_FREE_TURN_RATIO_DECIMALS = 15

#: Linear steady turns: speed [m/s] -> (δ/φ [-], T_δ/φ [N m/rad]).
LINEAR_STEADY_TURN = {
    3.0: (1.19618855379767, -6.35205872566776),
    5.0: (0.420295272503157, -0.92341909308312),
}
#: Decimals printed for LINEAR_STEADY_TURN, same layout.
LINEAR_STEADY_TURN_DECIMALS = {
    3.0: (14, 14),
    5.0: (15, 14),
}

# --------------------------------------------------------------------------------------
# [C2005] C.-K. Chen, T.-S. Dao, C.-K. Yang, "Turning dynamics and equilibrium of two-wheeled
# vehicles", J. Mech. Sci. Technol. 19 (2005) 377–387, Table 2 (selected equilibria of their
# vehicle, bikesim.parameters.chen2005), read from the seed's garbled text: each entry with the
# decimals printed; v_x's last two entries show only two legible decimals.  Units: deg,
# rad/s, km/h (Chen's velocity components of point c in his body frame), m, N m.
# --------------------------------------------------------------------------------------

#: lean [deg] -> printed values (see the comment above).
CHEN2005_TABLE2: dict[int, dict[str, float]] = {
    10: {"steer_deg": 14.739, "yaw_rate": 0.581, "v_x": 10.283, "v_y": 0.750, "v_z": -0.167,
         "height_c": 0.813, "pitch_deg": -0.175, "steer_torque": -0.0931, "radius_c": 4.9418},
    15: {"steer_deg": 22.542, "yaw_rate": 0.906, "v_x": 9.552, "v_y": 1.168, "v_z": 0.373,
         "height_c": 0.796, "pitch_deg": -0.329, "steer_torque": 0.0745, "radius_c": 2.9514},
    20: {"steer_deg": 31.157, "yaw_rate": 1.291, "v_x": 8.37, "v_y": 1.568, "v_z": -0.657,
         "height_c": 0.774, "pitch_deg": -0.424, "steer_torque": -0.0201, "radius_c": 1.8459},
    25: {"steer_deg": 41.731, "yaw_rate": 1.798, "v_x": 6.61, "v_y": 2.065, "v_z": -1.065,
         "height_c": 0.747, "pitch_deg": -0.562, "steer_torque": -0.0010, "radius_c": 1.0745},
}  # fmt: skip
#: Table 2's wheel rates [rad/s] (rear ψ̇_r, front ψ̇_f, each relative to its carrier) and the
#: rear contact angle α_r [deg], as the seed shows them: ``9 051 --8 772 8 289 --7 608``,
#: ``9 390 --9 574 10148 --11085`` — one wheel turning one way at every lean, so the
#: alternating "--" are read as the extraction's, and the magnitudes kept — and
#: ``--0 178 --034t --0452 0366``.  The front contact angle's row (``I 1 787 7 615 1 450
#: 7 355``) has lost digits and is not read.
CHEN2005_TABLE2_WHEELS: dict[int, dict[str, float]] = {
    10: {"rear_wheel_rate": 9.051, "front_wheel_rate": 9.390, "alpha_r_deg": -0.178},
    15: {"rear_wheel_rate": 8.772, "front_wheel_rate": 9.574, "alpha_r_deg": -0.341},
    20: {"rear_wheel_rate": 8.289, "front_wheel_rate": 10.148, "alpha_r_deg": -0.452},
    25: {"rear_wheel_rate": 7.608, "front_wheel_rate": 11.085, "alpha_r_deg": 0.366},
}
#: The front contact angle's row as the seed shows it (not read: see above).
CHEN2005_TABLE2_ALPHA_S_TEXT = "I 1 787 7 615 1 450 7 355"
#: Decimals printed per column of CHEN2005_TABLE2 (v_x: 3, except 2 at 20° and 25°).
CHEN2005_TABLE2_DECIMALS = {
    "steer_deg": 3, "yaw_rate": 3, "v_x": 3, "v_y": 3, "v_z": 3, "height_c": 3, "pitch_deg": 3,
    "steer_torque": 4, "radius_c": 4, "rear_wheel_rate": 3, "front_wheel_rate": 3, "alpha_r_deg": 3,
}  # fmt: skip
