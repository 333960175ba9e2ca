"""The unmanned bicycle linearized with the tilt torque as an input, against two independent
results: the closed-form standstill model (Lagrange, steer locked) and the frozen-mechanism
Whipple model.  Both agree only in the limit of a rigidly held platform (the realization's
finite stiffness lets the bars' weight sag the platform by w*), so the tests show the error
shrinking as 1/k with the hold stiffness k."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bikesim.mechanism import MechanismParameters
from bikesim.parameters import CRESCENDO
from bikesim.reference.linear import state_space
from bikesim.reference.standstill import standstill_tilt_model
from bikesim.reference.unmanned import frozen_parameters
from bikesim.reference.unmanned_linear import TiltRealization, linearize_unmanned

MECH = MechanismParameters()
ROTATION = (30.0, 3.0)  # UnmannedBicycle-v0's centring of B [N m/rad], [N m s/rad]


def _steer_locked(A: np.ndarray, B: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(φ, u, B) dynamics with δ held at zero by the steer torque that cancels δ̈."""
    A_held = A - np.outer(B[:, 0], A[5] / B[5, 0])
    b_held = B[:, 1] - B[:, 0] * B[5, 1] / B[5, 0]
    keep = [0, 2, 3, 4, 6, 7]
    return A_held[np.ix_(keep, keep)], b_held[keep]


@pytest.mark.parametrize("speed", [0.0, 1.5, 5.0])
def test_lateral_states_decouple_from_the_symmetric_ones(speed: float) -> None:
    model = linearize_unmanned(CRESCENDO, MECH, speed, TiltRealization(2000.0, 80.0, *ROTATION))
    assert model.coupling < 1e-9
    assert model.A.shape == (8, 8) and model.B.shape == (8, 2)
    assert model.platform_height < 0.0  # the bars' weight, not compensated, sags the platform


def test_equals_the_closed_form_standstill_model_as_the_hold_stiffens() -> None:
    errors, sag_forces = [], []
    for k in (2e3, 2e5, 2e7):
        c = 80.0 * math.sqrt(k / 2e3)
        linear = linearize_unmanned(CRESCENDO, MECH, 0.0, TiltRealization(k, c, *ROTATION))
        A, b = _steer_locked(linear.A, linear.B)
        A_ref, b_ref = standstill_tilt_model(CRESCENDO, MECH).system(k, c, *ROTATION)
        errors.append(
            max(
                np.max(np.abs(A - A_ref)) / np.max(np.abs(A_ref)),
                np.max(np.abs(b - b_ref)) / np.max(np.abs(b_ref)),
            )
        )
        sag_forces.append(-linear.platform_height * k)
    assert errors[0] < 2e-3
    # Error ∝ sag ∝ 1/k: a hundredfold stiffer hold, a hundredfold smaller error.
    assert errors[1] < errors[0] / 50 and errors[2] < errors[1] / 50
    assert errors[2] < 1e-6
    # The sag is a fixed force (the bars' weight along w) over the stiffness.
    assert max(sag_forces) / min(sag_forces) < 1.01


@pytest.mark.parametrize("speed", [1.5, 5.0])
def test_rigid_platform_limit_is_the_frozen_whipple_model(speed: float) -> None:
    reference = np.linalg.eigvals(state_space(frozen_parameters(CRESCENDO, MECH), speed)[0])
    errors = []
    for k in (1e5, 1e7):
        gains = TiltRealization(k, 2 * math.sqrt(5 * k), k / 10, 2 * math.sqrt(k / 200))
        lam = linearize_unmanned(CRESCENDO, MECH, speed, gains).eigenvalues()
        slow = lam[np.argsort(np.abs(lam))][:4]  # the platform's own modes are fast
        errors.append(
            max(float(np.min(np.abs(slow - r))) for r in reference) / float(np.max(np.abs(reference)))
        )
    assert errors[0] < 1e-4
    assert errors[1] < errors[0] / 50


def test_tilt_torque_turns_the_platform_and_leans_the_frame_the_other_way() -> None:
    model = linearize_unmanned(CRESCENDO, MECH, 1.5, TiltRealization(2000.0, 80.0, *ROTATION))
    b_tilt = model.B[:, 1]
    assert b_tilt[7] > 0  # B̈ in the torque's sense
    assert b_tilt[4] < 0  # the reaction on the frame: φ̈ opposite
    assert np.all(b_tilt[:4] == 0)  # a torque changes accelerations, not positions
