"""The unmanned bicycle linearized with the mechanism command (tilt torque, load position) as
an input, against two independent results: the closed-form standstill model (Lagrange, steer
locked) and the frozen-mechanism Whipple model.  Both agree only in the limit of a rigidly
held platform (the realization's finite stiffness lets the bars' weight sag the platform by
w*), so the tests show the error shrinking as 1/k with the hold stiffness k."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bikesim.mechanism import MechanismParameters, PlatformServo, rotation_servo, shift_servo
from bikesim.parameters import CRESCENDO
from bikesim.reference.linear import state_space
from bikesim.reference.standstill import platform_inertias, standstill_tilt_model
from bikesim.reference.unmanned import frozen_parameters
from bikesim.reference.unmanned_linear import linearize_unmanned

MECH = MechanismParameters()
ROTATION = (30.0, 3.0)  # UnmannedBicycle-v0's centring of B [N m/rad], [N m s/rad]


def _rotation(k: float, c: float, kB: float = ROTATION[0], cB: float = ROTATION[1]) -> PlatformServo:
    return rotation_servo(MECH, CRESCENDO.g, kp=k, kd=c, kp_rotation=kB, kd_rotation=cB)


def _shift(frequency: float) -> PlatformServo:
    inertia, tipping = platform_inertias(MECH)
    return shift_servo(MECH, CRESCENDO.g, inertia, CRESCENDO.g * tipping, frequency=frequency)


def _steer_locked(A: np.ndarray, B: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(φ, u, B) dynamics with δ held at zero by the steer torque that cancels δ̈."""
    A_held = A - np.outer(B[:, 0], A[5] / B[5, 0])
    b_held = B[:, 1] - B[:, 0] * B[5, 1] / B[5, 0]
    keep = [0, 2, 3, 4, 6, 7]
    return A_held[np.ix_(keep, keep)], b_held[keep]


@pytest.mark.parametrize("speed", [0.0, 1.5, 5.0])
def test_lateral_states_decouple_from_the_symmetric_ones(speed: float) -> None:
    model = linearize_unmanned(CRESCENDO, MECH, speed, _rotation(2000.0, 80.0))
    assert model.coupling < 1e-9
    assert model.A.shape == (8, 8) and model.B.shape == (8, 2)
    assert model.platform_height < 0.0  # the bars' weight, not compensated, sags the platform


def test_equals_the_closed_form_standstill_model_as_the_hold_stiffens() -> None:
    errors, sag_forces = [], []
    for k in (2e3, 2e5, 2e7):
        c = 80.0 * math.sqrt(k / 2e3)
        linear = linearize_unmanned(CRESCENDO, MECH, 0.0, _rotation(k, c))
        A, b = _steer_locked(linear.A, linear.B)
        A_ref, b_ref = standstill_tilt_model(CRESCENDO, MECH).system(_rotation(k, c))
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
        gains = _rotation(k, 2 * math.sqrt(5 * k), k / 10, 2 * math.sqrt(k / 200))
        lam = linearize_unmanned(CRESCENDO, MECH, speed, gains).eigenvalues()
        slow = lam[np.argsort(np.abs(lam))][:4]  # the platform's own modes are fast
        errors.append(
            max(float(np.min(np.abs(slow - r))) for r in reference) / float(np.max(np.abs(reference)))
        )
    assert errors[0] < 1e-4
    assert errors[1] < errors[0] / 50


def test_tilt_torque_turns_the_platform_and_leans_the_frame_the_other_way() -> None:
    model = linearize_unmanned(CRESCENDO, MECH, 1.5, _rotation(2000.0, 80.0))
    b_tilt = model.B[:, 1]
    assert b_tilt[7] > 0  # B̈ in the torque's sense
    assert b_tilt[4] < 0  # the reaction on the frame: φ̈ opposite
    assert np.all(b_tilt[:4] == 0)  # a torque changes accelerations, not positions


def test_load_position_command_equals_the_standstill_model_as_the_servo_stiffens() -> None:
    """The load-position servo (command = target shift u) at rest, steer locked: the linearized
    18-coordinate reference and the closed-form standstill model closed with the same servo
    agree, to an error that falls with the servo's stiffness (the sag w* again)."""
    errors = []
    for frequency in (25.0, 250.0):
        servo = _shift(frequency)
        linear = linearize_unmanned(CRESCENDO, MECH, 0.0, servo)
        A, b = _steer_locked(linear.A, linear.B)
        A_ref, b_ref = standstill_tilt_model(CRESCENDO, MECH).system(servo)
        errors.append(
            max(
                np.max(np.abs(A - A_ref)) / np.max(np.abs(A_ref)),
                np.max(np.abs(b - b_ref)) / np.max(np.abs(b_ref)),
            )
        )
    assert errors[0] < 5e-3
    assert errors[1] < errors[0] / 20


def test_load_shift_pushes_the_frame_away_then_its_weight_pulls_it_over() -> None:
    """A load-position step to the right: the servo's reaction first accelerates the lean to
    the left (φ̈ < 0), the shift accelerates to the right; held there, the displaced weight
    leans the frame right (the static gain of lean per shift is positive at rest)."""
    servo = _shift(25.0)
    model = linearize_unmanned(CRESCENDO, MECH, 0.0, servo)
    b = model.B[:, 1]
    assert b[6] > 0  # ü towards the command
    assert b[4] < 0  # the reaction on the frame
    assert np.all(b[:4] == 0)
    standstill = standstill_tilt_model(CRESCENDO, MECH)
    assert standstill.stiffness[0, 1] > 0  # g ∂(Σ m y)/∂u: the shifted weight leans it right
