"""MuJoCo versus the reference: eigenvalues identified from the simulation.

Never MuJoCo against itself: every number here is compared with the linear
reference model computed from the same parameter set (Meijaard 2007 Appendix A),
whose own agreement with the published values is tested in test_reference_linear.
Tolerances are the issue's floors (docs/rolling_contact.md gives the measured values);
the error measure is bikesim.validation.errors.eigenvalue_relative_errors (relative, with
roots below 0.01 1/s — the capsize root at its zero crossing — compared absolutely).
"""

from __future__ import annotations

import numpy as np
import pytest

from bikesim.parameters import BENCHMARK, WhippleParameters
from bikesim.reference import critical_speeds, eigenvalues
from bikesim.validation.errors import max_eigenvalue_error
from bikesim.validation.identify import Identifier, identified_critical_speeds, identified_eigenvalues

# 0.5–10 m/s, away from the weave bifurcation at 0.684 m/s where two real roots
# coalesce and any error is magnified (issue #2).
SPEEDS = np.arange(0.5, 10.01, 0.5)
EXACT_RTOL = 1e-6  # goal; measured ~2e-10 (the worst is the capsize root near 0 at 6 m/s)
FAST_RTOL = 5e-3  # floor at the default timestep; measured 3.9e-3


@pytest.fixture(params=["benchmark", "heavy_front"])
def params(request: pytest.FixtureRequest, heavy_front: WhippleParameters) -> WhippleParameters:
    return BENCHMARK if request.param == "benchmark" else heavy_front


@pytest.mark.parametrize("method", ["continuous", "step", "manifold-step"])
def test_exact_mode_eigenvalues(params: WhippleParameters, method: str) -> None:
    identified = identified_eigenvalues(params, SPEEDS, mode="exact", method=method)
    assert identified.shape == (len(SPEEDS), 4)
    assert max_eigenvalue_error(identified, eigenvalues(params, SPEEDS)) < EXACT_RTOL


def test_manifold_step_map_has_rk4s_error_at_big_steps() -> None:
    """At 5 ms the exact mode's step map, on its constraint manifold, carries RK4's truncation
    error: the castering root at 10 m/s (λ ≈ −24.6 /s) off by ≈ (λ dt)⁴ / 120 relative —
    where the full-state step map cannot even separate it from the drift modes at −1/τ."""
    from bikesim.model import ModelOptions

    ident = Identifier(
        BENCHMARK, mode="exact", options=ModelOptions.for_timestep(0.005), method="manifold-step"
    )
    got = ident.eigenvalues(10.0).eigenvalues
    ref = eigenvalues(BENCHMARK, [10.0])[0]
    castering = float(np.min(ref.real))
    predicted = (castering * 0.005) ** 4 / 120
    error = max_eigenvalue_error([got], [ref])
    assert 0.5 * predicted < error < 2.0 * predicted
    with pytest.raises(ValueError, match="manifold-step"):
        Identifier(BENCHMARK, mode="fast", method="manifold-step").eigenvalues(5.0)


def test_fast_mode_eigenvalues(params: WhippleParameters) -> None:
    identified = identified_eigenvalues(params, SPEEDS, mode="fast", method="step")
    assert max_eigenvalue_error(identified, eigenvalues(params, SPEEDS)) < FAST_RTOL


def test_fast_mode_vector_field_error_is_first_order_in_the_timestep() -> None:
    """The fast mode's error comes from the friction rows' lag (time constant 2 dt):
    halving the timestep halves the error of the castering root at 10 m/s."""
    from bikesim.model import ModelOptions

    ref = eigenvalues(BENCHMARK, [10.0])[0]
    errors = []
    for dt in (0.0005, 0.00025):
        ident = Identifier(BENCHMARK, mode="fast", options=ModelOptions(timestep=dt))
        errors.append(abs(ident.eigenvalues(10.0).eigenvalues[0] - ref[0]))
    assert errors[1] / errors[0] == pytest.approx(0.5, abs=0.05)


def test_identification_separates_the_modes() -> None:
    """Exactly four lean–steer eigenvalues; the speed mode (λ ≈ 0) and the stiff
    contact modes are among the discarded ones."""
    result = Identifier(BENCHMARK, mode="fast").eigenvalues(5.0)
    assert result.eigenvalues.shape == (4,)
    discarded = np.sort(np.abs(result.discarded))
    assert discarded[0] < 1e-6  # forward speed is conserved
    assert discarded[1] > 100.0  # contact modes are stiff


def test_exact_mode_critical_speeds(params: WhippleParameters) -> None:
    weave, capsize = identified_critical_speeds(params, mode="exact")
    ref_weave, ref_capsize = critical_speeds(params)
    assert weave == pytest.approx(ref_weave, rel=1e-6)  # goal 1e-4 %
    assert capsize == pytest.approx(ref_capsize, rel=1e-6)


def test_fast_mode_critical_speeds() -> None:
    weave, capsize = identified_critical_speeds(BENCHMARK, mode="fast", method="step")
    ref_weave, ref_capsize = critical_speeds(BENCHMARK)
    assert weave == pytest.approx(ref_weave, rel=5e-3)  # floor 0.5 %
    assert capsize == pytest.approx(ref_capsize, rel=5e-3)


@pytest.mark.parametrize("mode", ["fast", "exact"])
def test_fine_speed_grid(mode: str) -> None:
    speeds = np.arange(0.5, 10.001, 0.05)
    identified = identified_eigenvalues(BENCHMARK, speeds, mode=mode, method="step")
    tol = EXACT_RTOL if mode == "exact" else FAST_RTOL
    assert max_eigenvalue_error(identified, eigenvalues(BENCHMARK, speeds)) < tol


def test_fine_speed_grid_non_benchmark(heavy_front: WhippleParameters) -> None:
    speeds = np.arange(0.5, 10.001, 0.05)
    identified = identified_eigenvalues(heavy_front, speeds, mode="exact", method="continuous")
    assert max_eigenvalue_error(identified, eigenvalues(heavy_front, speeds)) < EXACT_RTOL
