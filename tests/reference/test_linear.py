"""Tests of :mod:`bikesim.reference.linear` against the published benchmark numbers.

Every expected number comes from :mod:`bikesim.reference.published`.  Each tolerance is
the rounding bound of the printed digits (:func:`~bikesim.reference.published.tolerance`)
plus, where the computation is not exact, an allowance for float64 round-off that is
itself computed (eigenvalue condition numbers, perturbation bounds), never a guess.
"""

from __future__ import annotations

import dataclasses
import doctest
import itertools
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg
from scipy.optimize import brentq

import bikesim.reference.linear as linear
from bikesim.parameters import BENCHMARK
from bikesim.reference import published
from bikesim.reference.published import significant_tolerance, tolerance

EPS = np.finfo(float).eps
REPO = Path(__file__).resolve().parents[2]
SPEEDS = sorted(published.TABLE2_EIGENVALUES)
#: A bicycle that is not the benchmark: heavier front assembly, longer trail.
VARIANT = dataclasses.replace(BENCHMARK, mH=8.0, c=0.12)


@pytest.fixture(scope="module")
def matrices() -> linear.CanonicalMatrices:
    return linear.canonical_matrices(BENCHMARK)


def a_matrix(p, v: float) -> np.ndarray:
    return linear.state_space(p, v)[0]


def eigen_error_bounds(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues of ``a`` (sorted as :func:`linear.sort_eigenvalues`) and their error bounds.

    LAPACK's QR algorithm returns the exact eigenvalues of ``a + E`` with ``||E||`` a small
    multiple of ``eps ||a||`` (taken as 2); to first order eigenvalue i then moves by at
    most ``2 kappa_i eps ||a||_2``, ``kappa_i = 1 / |y_i^H x_i|`` for unit left and right
    eigenvectors.
    """
    w, left, right = scipy.linalg.eig(a, left=True, right=True)
    kappa = 1.0 / np.abs(np.sum(left.conj() * right, axis=0))
    order = np.lexsort((w.imag, w.real))
    return w[order], (2.0 * kappa * EPS * np.linalg.norm(a, 2))[order]


def weave_real(p, v: float) -> float:
    """Largest real part of the oscillatory eigenvalues at speed v."""
    ev = np.linalg.eigvals(a_matrix(p, v))
    return float(ev[ev.imag != 0.0].real.max())


def capsize_real(p, v: float) -> float:
    """Largest real eigenvalue at speed v (the capsize root near the capsize speed)."""
    ev = np.linalg.eigvals(a_matrix(p, v))
    return float(ev[ev.imag == 0.0].real.max())


def speed_error_bound(mode, v: float, oscillatory: bool) -> float:
    """Error of a critical speed caused by an eigenvalue error: bound / |d Re(lambda) / dv|."""
    h = 1e-4 * v
    slope = (mode(BENCHMARK, v + h) - mode(BENCHMARK, v - h)) / (2.0 * h)
    w, bound = eigen_error_bounds(a_matrix(BENCHMARK, v))
    candidates = (w.imag != 0.0) if oscillatory else (w.imag == 0.0)
    index = np.flatnonzero(candidates)[np.argmax(w[candidates].real)]
    return float(bound[index] / abs(slope))


# -- canonical matrices ([M2007] §2) ----------------------------------------------------------


@pytest.mark.parametrize("name", ["M", "C1", "K0", "K2"])
def test_canonical_matrix_matches_published(matrices, name):
    computed, printed = getattr(matrices, name), getattr(published, name)
    # The printed entries are correctly rounded to 14 decimals: off by <= tolerance(14)
    # absolutely.  float64 evaluation of Appendix A adds a relative error of a few eps
    # (allow 8 eps).  Scaled by max(|printed|, 1) both fit in tolerance(14) + 8 eps
    # ~ 7e-15, the stricter of this and the 1e-12 relative that the benchmark asks for.
    scaled = np.abs(computed - printed) / np.maximum(np.abs(printed), 1.0)
    assert scaled.max() <= tolerance(published.MATRIX_DECIMALS) + 8 * EPS
    # Entries printed as 0 are structural zeros: the formulas must give exactly 0.
    assert np.all(computed[printed == 0.0] == 0.0)


def test_state_space_matches_sympy(matrices):
    """A(v) for v = 0..5 m/s against sympy's test_kane3 ``Res`` (the speeds sympy checks)."""
    coefficients = (published.SYMPY_A0, published.SYMPY_A1, published.SYMPY_A2)
    digits = published.SYMPY_A_SIGNIFICANT_DIGITS
    minv = np.linalg.inv(matrices.M)
    for v in range(6):
        computed, _ = linear.state_space(BENCHMARK, v)
        expected = sum(v**k * c for k, c in enumerate(coefficients))
        # sympy evaluated at evalf()'s 15 digits, so its last digit may be off by a full unit
        # (A[2, 0]: the 50-digit value is 9.4897744467735568, printed ...355), not half: the
        # printed-digit bound is 2 * significant_tolerance, scaled by v**k per coefficient.
        printed_bound = sum(
            v**k * 2.0 * np.vectorize(significant_tolerance)(c, digits) for k, c in enumerate(coefficients)
        )
        # Our side solves M X = -K with M and K carrying relative errors of a few eps; the
        # first-order componentwise bound is eps |M^-1| (|M| |X| + |K|), allowed 4 times.
        stiffness = np.hstack([BENCHMARK.g * matrices.K0 + v**2 * matrices.K2, v * matrices.C1])
        float_bound = np.zeros((4, 4))
        scale = np.abs(matrices.M) @ np.abs(computed[2:]) + np.abs(stiffness)
        float_bound[2:] = 4 * EPS * np.abs(minv) @ scale
        assert np.all(np.abs(computed - expected) <= printed_bound + float_bound), f"v = {v}"


def test_input_matrix_is_inverse_mass(matrices):
    _, b = linear.state_space(BENCHMARK, 5.0)
    assert np.all(b[:2] == 0.0)
    minv = b[2:]
    # dtk prints M^-1 to 8 decimals; float64 error (~1e-13) is negligible beside 5e-9.
    assert np.abs(minv - published.M_INV_DTK).max() <= tolerance(published.M_INV_DTK_DECIMALS)
    # Against the inverse of the printed M: d(M^-1) = -M^-1 dM M^-1, where dM is the
    # printing rounding (tolerance(14)) plus our relative error of a few eps (allow 4).
    printed_inv = np.linalg.inv(published.M)
    dm = tolerance(published.MATRIX_DECIMALS) + 4 * EPS * np.abs(published.M)
    bound = np.abs(printed_inv) @ dm @ np.abs(printed_inv) + 4 * EPS * np.abs(printed_inv)
    assert np.all(np.abs(minv - printed_inv) <= bound)


# -- eigenvalues ([M2007] Table 2) ------------------------------------------------------------


@pytest.mark.parametrize("v", SPEEDS)
def test_table2_eigenvalues(v):
    printed = np.array(published.TABLE2_EIGENVALUES[v])
    decimals = np.array(published.TABLE2_DECIMALS[v])
    order = np.lexsort((printed.imag, printed.real))
    printed, decimals = printed[order], decimals[order]
    computed = linear.eigenvalues(BENCHMARK, [v])[0]
    _, bound = eigen_error_bounds(a_matrix(BENCHMARK, v))
    # A printed entry is off from the exact eigenvalue by its rounding (per-entry decimals)
    # or by the verified float64 deviation of Table 2 (the paper's own round-off, up to
    # 9e-14), whichever is larger; ours is off by at most the eigensolver bound.
    printed_error = np.maximum(tolerance(decimals), published.TABLE2_MAX_DEVIATION)
    assert np.all(np.abs(computed.real - printed.real) <= printed_error[:, 0] + bound)
    assert np.all(np.abs(computed.imag - printed.imag) <= printed_error[:, 1] + bound)


def test_eigenvalues_shape_and_order():
    ev = linear.eigenvalues(BENCHMARK, iter(SPEEDS))
    assert ev.shape == (len(SPEEDS), 4)
    assert ev.dtype == np.complex128
    for row in ev:
        for a, b in itertools.pairwise(row):
            assert a.real < b.real or (a.real == b.real and a.imag <= b.imag)


def test_sort_eigenvalues_by_real_then_imaginary():
    values = [1 + 1j, -2.0, 1 - 1j, 0.0, -2.0 + 3j]
    np.testing.assert_array_equal(linear.sort_eigenvalues(values), [-2.0, -2.0 + 3j, 0.0, 1 - 1j, 1 + 1j])


def test_eigenvalues_of_no_speeds_has_four_columns():
    assert linear.eigenvalues(BENCHMARK, []).shape == (0, 4)


# -- critical speeds ([M2007] Table 2 part (a)) -------------------------------------------------


def test_critical_speeds_relative():
    weave, capsize = linear.critical_speeds(BENCHMARK)
    # The benchmark's requirement for a double-precision model.
    assert weave == pytest.approx(published.WEAVE_SPEED, rel=1e-10, abs=0)
    assert capsize == pytest.approx(published.CAPSIZE_SPEED, rel=1e-10, abs=0)


def test_critical_speeds_printed_digits():
    weave, capsize = linear.critical_speeds(BENCHMARK)
    # The printed speed is off by its rounding or by the verified deviation of Table 2(a)
    # (v_c is one unit off in the 14th decimal), whichever is larger; ours by the
    # eigenvalue error bound translated into speed through d Re(lambda)/dv.
    printed = max(tolerance(published.CRITICAL_SPEED_DECIMALS), published.CRITICAL_SPEED_MAX_DEVIATION)
    weave_tol = printed + speed_error_bound(weave_real, weave, oscillatory=True)
    capsize_tol = printed + speed_error_bound(capsize_real, capsize, oscillatory=False)
    assert abs(weave - published.WEAVE_SPEED) <= weave_tol
    assert abs(capsize - published.CAPSIZE_SPEED) <= capsize_tol


def test_weave_frequency_at_weave_speed():
    v = published.WEAVE_SPEED
    w, bound = eigen_error_bounds(a_matrix(BENCHMARK, v))
    omega = w[-1].imag  # the weave eigenvalue with positive imaginary part sorts last
    h = 1e-4 * v
    slope = (np.abs(np.linalg.eigvals(a_matrix(BENCHMARK, v + h)).imag).max()
             - np.abs(np.linalg.eigvals(a_matrix(BENCHMARK, v - h)).imag).max()) / (2 * h)  # fmt: skip
    # The printed ω's own error, plus ω's change over the error of the printed v_w (both as
    # in test_critical_speeds_printed_digits), plus our eigenvalue error bound.
    printed = max(tolerance(published.CRITICAL_SPEED_DECIMALS), published.CRITICAL_SPEED_MAX_DEVIATION)
    tol = printed + abs(slope) * printed + bound[-1]
    assert abs(omega - published.WEAVE_FREQUENCY) <= tol


def test_weave_bifurcation():
    vd = published.WEAVE_BIFURCATION_SPEED
    # Near a double root the two roots split like sqrt(v - v_d): 1e-10 relative away from
    # v_d they are ~1e-5 apart, far above their sqrt(eps)-level round-off (~1e-7).
    below = linear.eigenvalues(BENCHMARK, [vd * (1 - 1e-10)])[0]
    above = linear.eigenvalues(BENCHMARK, [vd * (1 + 1e-10)])[0]
    assert np.all(below.imag == 0.0) and below[2].real < below[3].real
    assert below[2].real > 0.0
    assert np.all(above[2:].imag != 0.0)
    # Unlike either root, the mean of the merging pair is well conditioned (our error
    # ~ 2 eps ||A||).  The printed root and v_d are off by the verified deviation of
    # Table 2(a), the latter moving the mean by d(mean)/dv times as much.
    a = a_matrix(BENCHMARK, vd)
    mean = linear.sort_eigenvalues(np.linalg.eigvals(a))[2:].mean().real
    slope = (above[2:].mean().real - below[2:].mean().real) / (2e-10 * vd)
    printed = max(tolerance(published.CRITICAL_SPEED_DECIMALS), published.CRITICAL_SPEED_MAX_DEVIATION)
    tol = printed + abs(slope) * printed + 2.0 * EPS * np.linalg.norm(a, 2)
    assert abs(mean - published.WEAVE_BIFURCATION_ROOT) <= tol


def capsize_closed_form(p) -> float:
    """v_c from det(g K0 + v² K2) = 0, linear in v² because K2's first column is zero."""
    m = linear.canonical_matrices(p)
    k0, k2 = m.K0, m.K2
    return float(np.sqrt(-p.g * np.linalg.det(k0) / (k0[0, 0] * k2[1, 1] - k0[1, 0] * k2[0, 1])))


def hurwitz(p, v: float) -> float:
    """Hurwitz determinant a3 a2 a1 - a4 a1² - a0 a3² of det(M s² + v C1 s + g K0 + v² K2)."""
    m = linear.canonical_matrices(p)
    poly = [[np.polynomial.Polynomial([p.g * m.K0[i, j] + v**2 * m.K2[i, j], v * m.C1[i, j], m.M[i, j]])
             for j in range(2)] for i in range(2)]  # fmt: skip
    a0, a1, a2, a3, a4 = (poly[0][0] * poly[1][1] - poly[0][1] * poly[1][0]).coef
    return a3 * a2 * a1 - a4 * a1**2 - a0 * a3**2


@pytest.mark.parametrize("p", [BENCHMARK, VARIANT], ids=["benchmark", "mH=8,c=0.12"])
def test_critical_speeds_independent_checks(p):
    weave, capsize = linear.critical_speeds(p)
    assert weave is not None and capsize is not None
    # Closed-form capsize speed and the Hurwitz root of the weave: independent of eigvals
    # and of the root bracketing; both agree to round-off, well inside 1e-10.
    assert capsize == pytest.approx(capsize_closed_form(p), rel=1e-10, abs=0)
    hurwitz_root = brentq(lambda v: hurwitz(p, v), 0.99 * weave, 1.01 * weave, xtol=1e-15)
    assert weave == pytest.approx(hurwitz_root, rel=1e-10, abs=0)


def test_critical_speeds_of_variant_are_consistent():
    weave, capsize = linear.critical_speeds(VARIANT)
    assert weave is not None and capsize is not None
    assert 0.0 < weave < capsize
    assert weave != pytest.approx(published.WEAVE_SPEED, rel=1e-3)  # really a different bicycle
    h = 1e-6
    # Weave: the oscillatory pair goes from unstable to stable; capsize: the real root from
    # stable to unstable; in between every mode is stable.
    assert weave_real(VARIANT, weave * (1 - h)) > 0.0 > weave_real(VARIANT, weave * (1 + h))
    assert capsize_real(VARIANT, capsize * (1 - h)) < 0.0 < capsize_real(VARIANT, capsize * (1 + h))
    assert np.all(linear.eigenvalues(VARIANT, [0.5 * (weave + capsize)]).real < 0.0)


# -- linear steady turns (benchmark_numbers.md §6.2) ----------------------------------------


def test_hands_free_turn_direction_at_capsize(matrices):
    _, capsize = linear.critical_speeds(BENCHMARK)
    k = BENCHMARK.g * matrices.K0 + capsize**2 * matrices.K2
    ratio = -k[0, 0] / k[0, 1]
    # Printed rounding plus float64 round-off of a few operations on ~|k| (allow 8 eps).
    assert abs(ratio - published.HANDS_FREE_TURN_RATIO) <= (
        tolerance(published.HANDS_FREE_TURN_RATIO_DECIMALS) + 8 * EPS * abs(ratio)
    )
    # [1, ratio] is the null vector: the steer row vanishes too (to round-off of its terms).
    assert abs(k[1, 0] + k[1, 1] * ratio) <= 8 * EPS * (abs(k[1, 0]) + abs(k[1, 1] * ratio))


@pytest.mark.parametrize("v", sorted(published.LINEAR_STEADY_TURN))
def test_linear_steady_turn(matrices, v):
    (ratio_ref, torque_ref), (ratio_dec, torque_dec) = (
        published.LINEAR_STEADY_TURN[v], published.LINEAR_STEADY_TURN_DECIMALS[v]
    )  # fmt: skip
    k = BENCHMARK.g * matrices.K0 + v**2 * matrices.K2
    ratio = -k[0, 0] / k[0, 1]
    torque = k[1, 0] + k[1, 1] * ratio
    # Printed rounding plus 8 eps of the magnitudes that cancel in each expression.
    assert abs(ratio - ratio_ref) <= tolerance(ratio_dec) + 8 * EPS * abs(ratio)
    assert abs(torque - torque_ref) <= tolerance(torque_dec) + 8 * EPS * (abs(k[1, 0]) + abs(k[1, 1] * ratio))


# -- parameters, doctests, imports ----------------------------------------------------------------


@pytest.mark.parametrize(
    ("body", "expected"), [("B", published.PRINCIPAL_INERTIA_B), ("H", published.PRINCIPAL_INERTIA_H)]
)
def test_benchmark_principal_inertia(body, expected):
    """[M2007] Table 1 caption: the principal inertias are exact with few digits (§1.3)."""
    ixx, iyy, izz, ixz = (getattr(BENCHMARK, f"I{body}{k}") for k in ("xx", "yy", "zz", "xz"))
    tensor = np.array([[ixx, 0.0, ixz], [0.0, iyy, 0.0], [ixz, 0.0, izz]])
    principal = np.linalg.eigvalsh(tensor)
    # The decimal inputs are not exact binary numbers: allow a few eps of the largest moment.
    np.testing.assert_allclose(principal, expected, rtol=0, atol=8 * EPS * max(expected))


@pytest.mark.parametrize("module", [linear, published], ids=lambda m: m.__name__)
def test_doctests(module):
    result = doctest.testmod(module)
    assert result.attempted > 0
    assert result.failed == 0


# -- the recomputed constants come from the repository's own 50-digit script ------------------


def test_recomputed_constants_are_the_scripts() -> None:
    pytest.importorskip("mpmath")
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "scripts" / "regen" / "recompute_benchmark_numbers.py"
    spec = importlib.util.spec_from_file_location("recompute_benchmark_numbers", path)
    assert spec is not None and spec.loader is not None
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    r = script.recompute()
    assert abs(float(r["hands_free"]) - published.HANDS_FREE_TURN_RATIO) <= tolerance(
        published.HANDS_FREE_TURN_RATIO_DECIMALS
    )
    for v, (ratio, torque) in r["turns"].items():
        ratio_dec, torque_dec = published.LINEAR_STEADY_TURN_DECIMALS[v]
        assert abs(float(ratio) - published.LINEAR_STEADY_TURN[v][0]) <= tolerance(ratio_dec)
        assert abs(float(torque) - published.LINEAR_STEADY_TURN[v][1]) <= tolerance(torque_dec)
    found = script.deviations(r)
    assert found["table2a_max"] == pytest.approx(published.CRITICAL_SPEED_MAX_DEVIATION, rel=0.1)
    assert found["table2bc_max_castering_7_excepted"] == pytest.approx(
        published.TABLE2_MAX_DEVIATION, rel=0.1
    )
    # Note ‡ of published.py: off by more than half a unit of the 12th decimal, less than of the 11th.
    assert tolerance(12) < found["table2_castering_7"] < tolerance(11)
