"""Issue #4 item 5: the unmanned bicycle in MuJoCo against its reference models — the
mechanism on a welded frame (eq. 47) and the whole bicycle (18 coordinates)."""

from __future__ import annotations

import numpy as np
import pytest

from bikesim.mechanism import MechanismParameters
from bikesim.parameters import CRESCENDO
from bikesim.states import UprightState
from bikesim.validation.unmanned import RIDING_MOTION, PlatformMotion, compare_ride, compare_welded

MECH = MechanismParameters()
RIDE = UprightState(speed=5.5, lean_rate=0.3)
#: Issue #4 item 5 floors: platform trajectory on a welded frame (relative), lean and steer
#: of the whole bicycle (rad) per mode, loop closure in motion (m).
WELDED_RELATIVE = 1e-4
RIDE_ANGLE = {"exact": 1e-4, "fast": 5e-3}
LOOP_IN_MOTION = 1e-6


@pytest.mark.parametrize("duration", [0.5, pytest.param(2.0, marks=pytest.mark.slow)])
def test_welded_mechanism_follows_the_constrained_lagrange_equations(duration: float) -> None:
    c = compare_welded(CRESCENDO, MECH, duration=duration, integrator="rk4")
    assert np.all(np.ptp(c.reference, axis=0) > [0.01, 0.002, 0.05])  # it really moves
    assert np.all(c.relative_error < WELDED_RELATIVE)
    assert c.loop_residual < LOOP_IN_MOTION


@pytest.mark.parametrize(
    ("mode", "motion", "duration"),
    [
        ("exact", RIDING_MOTION, 0.5),
        ("fast", RIDING_MOTION, 0.5),
        pytest.param("exact", PlatformMotion(), 3.0, marks=pytest.mark.slow),
        pytest.param("exact", RIDING_MOTION, 3.0, marks=pytest.mark.slow),
        pytest.param("fast", PlatformMotion(), 3.0, marks=pytest.mark.slow),
        pytest.param("fast", RIDING_MOTION, 3.0, marks=pytest.mark.slow),
    ],
)
def test_unmanned_bicycle_lean_and_steer_match_the_reference(
    mode: str, motion: PlatformMotion, duration: float
) -> None:
    c = compare_ride(CRESCENDO, MECH, RIDE, motion, duration=duration, mode=mode)
    assert np.ptp(c.reference.lean) > 0.02  # the lean really changes
    assert c.lean_error < RIDE_ANGLE[mode]
    assert c.steer_error < RIDE_ANGLE[mode]
    assert c.loop_residual < LOOP_IN_MOTION


@pytest.mark.parametrize("case", range(3))
def test_the_mechanisms_wrench_on_the_frame_is_the_references(case: int) -> None:
    """The load-position servo's efforts at rest and riding: the force and moment the
    mechanism exerts on the frame in MuJoCo's exact mode (Newton–Euler over its bodies) equal the
    18-coordinate reference's for the same efforts to 1e-10 of the largest component (1e-13
    measured); the command saturates the motors, so the efforts are far from holding."""
    from bikesim.mechanism.parameters import PROTOTYPE
    from bikesim.validation.unmanned_wrench import FRAME_WRENCH_CASES, compare_frame_wrench

    _, state, pose, command = FRAME_WRENCH_CASES[case]
    wrench = compare_frame_wrench(CRESCENDO, PROTOTYPE, state, pose, command, mode="exact")
    assert wrench.error <= 1e-10
    simulated, predicted = wrench.lean_moment
    assert abs(predicted) > 10.0  # a real moment: tens of N m about the crossbar
    assert simulated == pytest.approx(predicted, rel=1e-10)
    assert np.max(np.abs(wrench.efforts[:2])) == pytest.approx(PROTOTYPE.torque_limit)
