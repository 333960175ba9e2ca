"""The mechanism's dynamics reference (seed eq. 47) and the 18-coordinate unmanned bicycle,
checked against independent results: finite differences, energy conservation, statics,
and the Whipple model with the mechanism frozen."""

from __future__ import annotations

import numpy as np
import pytest

from bikesim.mechanism import MechanismParameters, Pose, velocity_jacobian
from bikesim.parameters import CRESCENDO
from bikesim.reference.mechanism_dynamics import FixedBaseMechanism, MechanismKinematics
from bikesim.reference.nonlinear import INDEPENDENT_SPEEDS as BICYCLE_SPEEDS
from bikesim.reference.nonlinear import Torques, WhippleModel
from bikesim.reference.unmanned import frozen_parameters
from bikesim.reference.unmanned_dynamics import (
    BICYCLE,
    DELTA,
    PHI,
    PSI,
    THETA_R,
    UnmannedBicycleModel,
)
from bikesim.reference.unmanned_simulate import UnmannedReferenceSimulator
from bikesim.states import UprightState

MECH = MechanismParameters()
POSES = [Pose(0.0, 0.0, 0.0), Pose(0.02, -0.01, 0.1), Pose(-0.03, 0.015, -0.2)]


def _rates(k: MechanismKinematics, pose: Pose) -> np.ndarray:
    return k.speed_map(pose) @ np.array([0.1, -0.2, 0.5])


@pytest.mark.parametrize("pose", POSES)
def test_kinematics_closed_loop_and_finite_differences(pose: Pose) -> None:
    k = MechanismKinematics(MECH)
    q = k.coordinates(pose)
    qd = _rates(k, pose)
    assert np.max(np.abs(k.closure(q))) < 1e-15
    # The speed map spans the null space of the closure Jacobian; its joint rows are the
    # closed-form velocity Jacobian.
    assert np.max(np.abs(k.closure_jacobian(q) @ k.speed_map(pose))) < 1e-15
    np.testing.assert_array_equal(k.speed_map(pose)[:4], velocity_jacobian(MECH, pose))
    eps = 1e-6
    here, ahead, behind = k.bodies(q, qd), k.bodies(q + eps * qd, qd), k.bodies(q - eps * qd, qd)
    velocity = np.einsum("kai,i->ka", here.jacobian, qd)
    np.testing.assert_allclose((ahead.com - behind.com) / (2 * eps), velocity, rtol=0, atol=1e-9)
    jdot = (np.einsum("kai,i->ka", ahead.jacobian, qd) - np.einsum("kai,i->ka", behind.jacobian, qd)) / (
        2 * eps
    )
    np.testing.assert_allclose(jdot, here.bias, rtol=0, atol=1e-9)
    gdot = (k.closure_jacobian(q + eps * qd) @ qd - k.closure_jacobian(q - eps * qd) @ qd) / (2 * eps)
    np.testing.assert_allclose(gdot, k.closure_bias(q, qd), rtol=0, atol=1e-9)


@pytest.mark.parametrize("pose", POSES)
def test_holding_efforts_hold_and_multipliers_carry_the_weight(pose: Pose) -> None:
    fb = FixedBaseMechanism(MECH, 9.81)
    q = fb.kinematics.coordinates(pose)
    efforts = fb.holding_efforts(pose)
    qdd, lam = fb.accelerations(q, np.zeros(7), efforts)
    assert np.max(np.abs(qdd)) < 1e-12
    # The branches push the platform up at P₁ and P₂ (−λ acts on the platform side):
    # together they carry the platform and the load.
    weight = (MECH.m_platform + MECH.m_load) * 9.81
    assert -(lam[1] + lam[3]) == pytest.approx(weight, rel=1e-12)
    assert lam[0] + lam[2] == pytest.approx(0.0, abs=1e-9)
    # Without the efforts it falls.
    qdd0, _ = fb.accelerations(q, np.zeros(7), np.zeros(4))
    assert qdd0[5] < -1.0


def test_free_fall_conserves_energy_and_keeps_the_loop_closed() -> None:
    fb = FixedBaseMechanism(MECH, 9.81)
    run = fb.simulate(Pose(0.0, 0.0, 0.0), lambda t, q, qd: np.zeros(4), duration=0.3)
    assert run.q[-1, 5] < -0.3  # the platform has fallen a long way
    assert np.max(np.abs(run.energy - run.energy[0])) < 1e-8
    assert np.max(run.closure_residual) < 1e-14


def test_sampled_efforts_need_a_sample_that_is_a_multiple_of_the_period() -> None:
    fb = FixedBaseMechanism(MECH, 9.81)
    with pytest.raises(ValueError, match="sample: must be a multiple of period"):
        fb.simulate(Pose(0.0, 0.0, 0.0), lambda t, q, qd: np.zeros(4), 0.1, sample=0.01, period=0.003)


def _state(model: UnmannedBicycleModel) -> tuple[np.ndarray, np.ndarray]:
    q = np.zeros(18)
    q[PSI], q[PHI], q[DELTA] = 0.4, 0.2, 0.3
    q[13:16] = 0.02, -0.01, 0.1
    q = model.complete(q)
    B, _ = model.constraint_jacobian(q)
    return q, model.speed_map(B) @ np.array([0.5, -0.8, -20.0, 0.0, 0.0, 0.0])


def test_locked_mechanism_is_the_frozen_whipple_bicycle() -> None:
    """With the platform's rates and accelerations held at zero the unmanned bicycle is a
    Whipple bicycle whose rear frame carries the mechanism's masses
    (:func:`frozen_parameters`, built independently by the parallel-axis theorem)."""
    model = UnmannedBicycleModel(CRESCENDO, MECH)
    q = np.zeros(18)
    q[PSI], q[PHI], q[DELTA] = 0.4, 0.2, 0.3
    q = model.complete(q)  # the nominal pose, which frozen_parameters lumps
    B, _ = model.constraint_jacobian(q)
    Tt = model.speed_map(B)
    qd = Tt @ np.array([0.5, -0.8, -20.0, 0.0, 0.0, 0.0])
    M, h, G, gamma = model.mass_and_forces(q, qd)
    T3 = Tt[:16, :3].T
    A = np.zeros((18, 18))
    A[:12], A[12:15, :16] = B, T3 @ M
    A[15, 13] = A[16, 14] = A[17, 15] = 1.0
    qdd = np.linalg.solve(A, np.concatenate([-gamma, T3 @ (G - h), np.zeros(3)]))
    frozen = WhippleModel(frozen_parameters(CRESCENDO, MECH))
    expected = frozen.accelerations(q[list(BICYCLE)], qd[list(BICYCLE)])[list(BICYCLE_SPEEDS)]
    np.testing.assert_allclose(qdd[[PHI, DELTA, THETA_R]], expected, rtol=1e-12, atol=1e-12)


def test_unmanned_reference_conserves_energy_with_the_mechanism_moving() -> None:
    sim = UnmannedReferenceSimulator(CRESCENDO, MECH)
    run = sim.run(
        UprightState(speed=5.0, lean_rate=0.3),
        Pose(0.0, 0.0, 0.0),
        lambda t, q, qd: (Torques(), np.zeros(4)),
        duration=0.2,
        period=0.01,
    )
    assert abs(run.platform[-1, 1]) > 0.1  # unheld, the load sinks
    assert np.max(np.abs(run.energy - run.energy[0])) / abs(run.energy[0]) < 1e-11
    assert np.max(run.constraint_residual) < 1e-12


def test_efforts_do_their_work() -> None:
    """Constant efforts on ψ₁, ψ₂, δ₁, δ₂ do the work e · Δq on the whole bicycle (their
    reactions on the frame included): the energy gain equals it."""
    sim = UnmannedReferenceSimulator(CRESCENDO, MECH)
    efforts = np.array([1.0, -2.0, 60.0, -40.0])
    run = sim.run(
        UprightState(speed=4.0, lean_rate=0.2),
        Pose(0.0, 0.0, 0.0),
        lambda t, q, qd: (Torques(), efforts),
        duration=0.1,
        period=0.1,
        sample=0.1,
    )
    work = float(efforts @ (run.q[-1, 9:13] - run.q[0, 9:13]))
    assert abs(work) > 0.1
    assert run.energy[-1] - run.energy[0] == pytest.approx(work, rel=1e-9)
