"""Issue #4 item 6b: at 2 m/s (below the self-stable range) steer plus tilt keep the unmanned
bicycle upright and on a heading; without control it falls."""

from __future__ import annotations

import math

import pytest

from bikesim.mechanism import MechanismParameters, Pose
from bikesim.parameters import CRESCENDO
from bikesim.reference.linear import eigenvalues
from bikesim.reference.unmanned import frozen_parameters
from bikesim.sim import Simulation, UprightState
from bikesim.unmanned import MechanismJoints, PlatformPoseController, UnmannedRideController

MECH = MechanismParameters()
SPEED, HEADING = 2.0, 0.5


def _ride(mode: str, seconds: float, control: bool, tilt: bool = True) -> tuple[Simulation, float, float]:
    """(sim, time it stayed within 45°, largest |lean| over the last second)."""
    sim = Simulation(CRESCENDO, mode=mode, mechanism=MECH)
    sim.set_upright(UprightState(speed=SPEED, lean=0.05))
    joints, hold = MechanismJoints(sim), PlatformPoseController(MECH)
    controller = UnmannedRideController(sim, SPEED, HEADING, tilt=tilt) if control else None
    late = 0.0
    for _ in range(round(seconds / sim.timestep)):
        if controller is not None:
            controller(sim)
        else:
            joints.apply(hold.efforts(Pose(0.0, 0.0, 0.0), joints.positions(), joints.rates()))
        sim.step()
        if abs(sim.lean()) > math.radians(45.0):
            return sim, sim.time, late
        if sim.time > seconds - 1.0:
            late = max(late, abs(sim.lean()))
    return sim, sim.time, late


def test_two_metres_per_second_is_unstable_for_the_design_model() -> None:
    assert max(e.real for e in eigenvalues(frozen_parameters(CRESCENDO, MECH), [SPEED])[0]) > 1.0


@pytest.mark.parametrize("tilt", [True, False])
def test_controller_keeps_it_upright_and_turns_to_the_heading(tilt: bool) -> None:
    sim, upright, late = _ride("fast", 8.0, control=True, tilt=tilt)
    assert upright == pytest.approx(8.0)
    assert late < 1e-3
    assert abs(math.remainder(HEADING - sim.yaw_roll_pitch()[0], math.tau)) < 0.05
    assert sim.forward_speed() == pytest.approx(SPEED, abs=0.05)


def test_without_control_it_falls() -> None:
    _, upright, _ = _ride("exact", 5.0, control=False)
    assert upright < 3.0


@pytest.mark.slow
def test_sixty_seconds_in_exact_mode() -> None:
    sim, upright, late = _ride("exact", 60.0, control=True)
    assert upright == pytest.approx(60.0)
    assert late < 1e-5
    assert abs(math.remainder(HEADING - sim.yaw_roll_pitch()[0], math.tau)) < 1e-6
