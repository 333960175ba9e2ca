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
