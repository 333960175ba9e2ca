"""Statics of the unmanned bicycle, MuJoCo vs the reference (issue #4 item 5, static balance)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bikesim import names
from bikesim.compare import lateral_com_offset, placed_unmanned, static_balance_residual, wheel_contact
from bikesim.mechanism import MechanismParameters, Pose, inverse_kinematics
from bikesim.parameters import CRESCENDO
from bikesim.reference.unmanned import bicycle_masses, mechanism_masses, static_balance_lean
from bikesim.sim import Simulation
from bikesim.unmanned import MechanismJoints

MECH = MechanismParameters()
POSE = Pose(0.06, 0.01, -0.1)


def test_mechanism_masses_are_where_mujoco_puts_them() -> None:
    sim = placed_unmanned(CRESCENDO, MECH, 0.0, POSE)
    rear = wheel_contact(sim, names.REAR_WHEEL, CRESCENDO.rR)
    for body in mechanism_masses(MECH, POSE) + bicycle_masses(CRESCENDO):
        world = sim.data.xipos[sim.model.body(body.name).id] - rear
        paper = np.array([world[0], -world[1], -world[2]])
        np.testing.assert_allclose(paper, body.com, atol=1e-12, err_msg=body.name)
        assert sim.model.body_mass[sim.model.body(body.name).id] == pytest.approx(body.mass, rel=1e-15)


@pytest.mark.parametrize("pose", [Pose(0.0, 0.0, 0.0), Pose(0.08, 0.0, 0.0), POSE, Pose(-0.1, -0.02, 0.2)])
def test_static_balance_lean_zeroes_the_gravity_moment_in_mujoco(pose: Pose) -> None:
    lean, offset = static_balance_residual(CRESCENDO, MECH, pose)
    assert offset == pytest.approx(0.0, abs=1e-12)
    # Off the balance lean the moment is there, and topples away from it.
    assert lateral_com_offset(placed_unmanned(CRESCENDO, MECH, lean + 0.01, pose)) > 1e-4
    assert lateral_com_offset(placed_unmanned(CRESCENDO, MECH, lean - 0.01, pose)) < -1e-4


def test_load_to_the_right_rests_leaning_left() -> None:
    assert static_balance_lean(CRESCENDO, MECH, Pose(0.05, 0.0, 0.0)) < 0.0
    assert static_balance_lean(CRESCENDO, MECH, Pose(0.0, 0.0, 0.0)) == pytest.approx(0.0, abs=1e-15)
    assert math.isclose(
        static_balance_lean(CRESCENDO, MECH, Pose(-0.05, 0.0, 0.0)),
        -static_balance_lean(CRESCENDO, MECH, Pose(0.05, 0.0, 0.0)),
        rel_tol=1e-12,
    )


def test_inconsistent_joint_values_are_refused() -> None:
    sim = Simulation(CRESCENDO, mode="exact", mechanism=MECH)
    values = inverse_kinematics(MECH, POSE).as_array() + np.array([0.0, 0.0, 0.01, 0.0])
    with pytest.raises(ValueError, match="loop does not close"):
        MechanismJoints(sim).set_positions(values)
