"""Issue #4 item 6: at 2 m/s (below the self-stable range) steer plus tilt keep the unmanned
bicycle upright and on a heading; at standstill, steer locked, the mechanism alone keeps it
upright from inside its recovery bound; without control it falls in both cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bikesim.control.unmanned import StandstillShiftController
from bikesim.mechanism import MechanismParameters
from bikesim.parameters import CRESCENDO
from bikesim.reference.linear import eigenvalues
from bikesim.reference.unmanned import frozen_parameters
from bikesim.validation.experiments import UnmannedRide, standstill_ride, unmanned_ride

MECH = MechanismParameters()
SPEED, HEADING = 2.0, 0.5


def _ride(mode: str, seconds: float, control: bool, tilt: bool = True) -> tuple[UnmannedRide, float, float]:
    """(ride sampled every step, time it stayed within 45°, largest |lean| over the last second)."""
    kind = ("steer+tilt" if tilt else "steer") if control else "none"
    ride = unmanned_ride(kind, seconds, mode=mode, speed=SPEED, lean=0.05, heading=HEADING)
    upright = ride.fell_at if ride.fell_at is not None else float(ride.t[-1])
    last_second = ride.t > seconds - 1.0
    late = float(np.max(np.abs(ride.lean[last_second]))) if last_second.any() else 0.0
    return ride, upright, late


def test_two_metres_per_second_is_unstable_for_the_design_model() -> None:
    assert max(e.real for e in eigenvalues(frozen_parameters(CRESCENDO, MECH), [SPEED])[0]) > 1.0


@pytest.mark.parametrize("tilt", [True, False])
def test_controller_keeps_it_upright_and_turns_to_the_heading(tilt: bool) -> None:
    ride, upright, late = _ride("fast", 8.0, control=True, tilt=tilt)
    assert upright == pytest.approx(8.0)
    assert late < 1e-3
    assert abs(math.remainder(HEADING - ride.heading[-1], math.tau)) < 0.05
    assert ride.speed[-1] == pytest.approx(SPEED, abs=0.05)


def test_without_control_it_falls() -> None:
    _, upright, _ = _ride("exact", 5.0, control=False)
    assert upright < 3.0


@pytest.mark.slow
def test_sixty_seconds_in_exact_mode() -> None:
    ride, upright, late = _ride("exact", 60.0, control=True)
    assert upright == pytest.approx(60.0)
    assert late < 1e-5
    assert abs(math.remainder(HEADING - ride.heading[-1], math.tau)) < 1e-6


# -- issue #4 item 6a: at standstill, steering locked, the mechanism alone -------------------


def test_standstill_shift_controller_is_stable_on_its_design_model() -> None:
    c = StandstillShiftController(MECH, CRESCENDO)
    assert np.max(np.linalg.eigvals(c.closed_loop).real) < -1.0
    assert 0.1 < c.limit < 0.13  # 95 % of the lateral travel


def test_standstill_mechanism_alone_recovers_and_without_it_falls() -> None:
    held = standstill_ride("shift", 4.0, mode="fast", lean=0.008)
    assert held.fell_at is None
    assert abs(held.lean[-1]) < 0.2 * 0.008  # most of the lean is gone after 4 s
    assert np.max(np.abs(held.shift)) > 0.05  # by moving the load
    unheld = standstill_ride("none", 4.0, mode="fast", lean=0.008)
    assert unheld.fell_at is not None and unheld.fell_at < 2.5


@pytest.mark.slow
def test_standstill_sixty_seconds_exact_and_beyond_the_bound_it_falls() -> None:
    held = standstill_ride("shift", 60.0, mode="exact", lean=0.008)
    assert held.fell_at is None
    assert np.max(np.abs(held.lean[held.t > 30.0])) < 1e-4
    # 0.05 rad is beyond the recovery bound (0.0122 rad): no controller of this mechanism holds it.
    assert standstill_ride("shift", 5.0, mode="exact", lean=0.05).fell_at is not None
