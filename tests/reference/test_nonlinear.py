"""The nonlinear reference model against the published benchmarks and the linear model."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from bikesim.parameters import BENCHMARK, WhippleParameters
from bikesim.reference import canonical_matrices, published
from bikesim.reference.benchmarks import basu_mandal_accelerations, basu_mandal_rates, linearized_matrices
from bikesim.reference.nonlinear import DELTA, PHI, THETA, Torques, WhippleModel
from bikesim.reference.simulate import ReferenceSimulator
from bikesim.states import UprightState

OTHERS = {
    "heavy_front": dataclasses.replace(BENCHMARK, mH=8.0, c=0.12),
    "long_raked": dataclasses.replace(BENCHMARK, lam=0.35, w=1.1, rF=0.33, xB=0.4, zB=-1.0, IBxz=1.5),
}


@pytest.mark.parametrize("name", ["benchmark", *OTHERS])
def test_linearization_equals_the_linear_model(name: str) -> None:
    """Issue #3: M, C1, K0, K2 from the nonlinear model within 1e-8 relative."""
    p = BENCHMARK if name == "benchmark" else OTHERS[name]
    nonlinear, linear = linearized_matrices(p), canonical_matrices(p)
    for key in ("M", "C1", "K0", "K2"):
        got, want = getattr(nonlinear, key), getattr(linear, key)
        assert np.max(np.abs(got - want)) / np.max(np.abs(want)) < 1e-8, key


def test_basu_mandal_accelerations() -> None:
    """[BM2007] Table 1: every acceleration within 1e-10 absolute (floor; the goal 1e-12
    is below the 13 printed digits of the larger entries, and ~5e-13 is reached)."""
    for name, (ours, theirs) in basu_mandal_accelerations(BENCHMARK).items():
        assert ours == pytest.approx(theirs, abs=1e-10), name


def test_basu_mandal_dependent_rates_follow_from_the_constraints() -> None:
    """The table's rates of x, y, z, heading, pitch and front wheel are the ones the
    constraints give for its lean, steer and rear wheel rates (to its ~13 digits)."""
    for name, (ours, theirs) in basu_mandal_rates(BENCHMARK).items():
        assert ours == pytest.approx(theirs, abs=1e-12), name


def test_holonomic_solution_and_residuals() -> None:
    model = WhippleModel(BENCHMARK)
    q = np.zeros(11)
    q[PHI], q[DELTA] = 0.6, -0.4
    q = model.complete(q)
    assert np.max(np.abs(model.holonomic_residuals(q))) < 1e-15
    # Upright: pitch zero, rear centre at the wheel radius.
    q0 = model.complete(np.zeros(11))
    assert q0[THETA] == pytest.approx(0.0, abs=1e-16)
    assert q0[2] == -BENCHMARK.rR


def test_constraint_jacobian_annihilates_the_velocities() -> None:
    model = WhippleModel(BENCHMARK)
    q = np.zeros(11)
    q[PHI], q[DELTA] = 0.3, 0.2
    q = model.complete(q)
    qd = model.velocities(q, np.array([0.4, -0.3, -12.0]))
    B = model.constraint_jacobian(model.pose(q))
    assert np.max(np.abs(B @ qd)) < 1e-14
    # The holonomic rows are the time derivatives of the holonomic residuals.
    h = 1e-7
    q_next = q + h * qd
    numeric = (model.holonomic_residuals(q_next) - model.holonomic_residuals(q - h * qd)) / (2 * h)
    np.testing.assert_allclose(numeric, (B @ qd)[:4], atol=1e-9)


def test_steer_torque_is_the_generalized_force_of_steer() -> None:
    """Inverse dynamics returns the torque that forward dynamics was given."""
    model = WhippleModel(BENCHMARK)
    q = np.zeros(11)
    q[PHI], q[DELTA] = 0.2, 0.1
    q = model.complete(q)
    qd = model.velocities(q, np.array([0.1, 0.2, -15.0]))
    torques = Torques(lean=1.5, steer=-0.7, pedal=0.3)
    qdd = model.accelerations(q, qd, torques)
    got = model.inverse_dynamics(q, qd, qdd[[PHI, DELTA, 7]])
    np.testing.assert_allclose(got, [1.5, -0.7, 0.3], atol=1e-10)


@pytest.mark.parametrize(
    ("initial", "falls"),
    [(UprightState(speed=5.0, lean_rate=0.5), False), (UprightState(speed=3.0, lean_rate=0.5), True)],
    ids=["5 m/s kick", "3 m/s falls"],
)
def test_energy_and_constraints_over_ten_seconds(initial: UprightState, falls: bool) -> None:
    """Issue #3: energy drift ≤ 1e-9 relative, constraint residuals ≤ 1e-10."""
    traj = ReferenceSimulator(BENCHMARK).run(initial, 10.0)
    assert traj.energy_drift < 1e-9
    assert np.max(traj.holonomic_residual) < 1e-10
    assert np.max(traj.nonholonomic_residual) < 1e-10
    assert (traj.stopped is not None) == falls
    if falls:
        assert abs(traj.lean[-1]) == pytest.approx(math.radians(45.0), abs=1e-9)
    else:
        assert abs(traj.lean[-1]) < 0.01  # self-stable at 5 m/s: the kick dies out


def test_fig4_speed_rises_slightly() -> None:
    """Meijaard 2007 Fig. 4: at 4.6 m/s after the kick the speed settles slightly higher
    (4.55–4.70 m/s on the plot), the lean having given up its energy."""
    traj = ReferenceSimulator(BENCHMARK).run(UprightState(speed=4.6, lean_rate=0.5), 5.0)
    assert 4.6 < traj.speed[-1] < 4.7


def test_published_inputs_are_the_basu_mandal_state() -> None:
    """Guard the conversion: z of the table equals r_R sin ψ_BM (upright ψ = π/2)."""
    assert published.BASU_MANDAL_Q["z"] == pytest.approx(
        BENCHMARK.rR * math.sin(published.BASU_MANDAL_Q["psi"]), abs=1e-13
    )


@pytest.mark.parametrize("p", [BENCHMARK, *OTHERS.values()], ids=["benchmark", *OTHERS])
def test_other_bicycles_conserve_energy(p: WhippleParameters) -> None:
    traj = ReferenceSimulator(p).run(UprightState(speed=5.0, lean=0.05, steer_rate=0.3), 3.0)
    assert traj.energy_drift < 1e-9
