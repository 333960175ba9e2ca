"""Statics of the unmanned bicycle, MuJoCo vs the reference (issue #4 item 5, static balance)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from bikesim import names
from bikesim.compare import lateral_com_offset, placed_unmanned, static_balance_residual, wheel_contact
from bikesim.mechanism import MechanismParameters, Pose, inverse_kinematics
from bikesim.parameters import CRESCENDO
from bikesim.reference.unmanned import (
    StandstillLeanModel,
    bicycle_masses,
    mechanism_masses,
    standstill_lean_model,
    static_balance_lean,
)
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


def _prescribed_shift_final_lean(model: StandstillLeanModel, lean0: float, shift: float) -> float:
    """Linear lean after 4 s from rest at ``lean0`` when the load jumps to ``shift`` at t = 0."""
    mass, stiffness, _ = model.matrices()
    inertia, k = mass[0, 0], mass[0, 1]
    # Through the jump the angular momentum M φ̇ + k u̇ stays zero, so the lean steps by
    # −k Δu / M and the bicycle is at rest again when u is held.
    lean_after = lean0 - k * shift / inertia

    def rhs(_t: float, x: np.ndarray) -> list[float]:
        return [x[1], (stiffness[0, 0] * x[0] + stiffness[0, 1] * shift) / inertia]

    return float(solve_ivp(rhs, (0.0, 4.0), [lean_after, 0.0], rtol=1e-11, atol=1e-13).y[0, -1])


def test_recoverable_lean_is_the_edge_of_recovery() -> None:
    """At the bound the full shift puts the bicycle on its stable manifold (it settles at
    the static balance lean of that shift); 1 % beyond it, it falls; below it a
    proportionally smaller shift does the same."""
    model = standstill_lean_model(CRESCENDO, MECH)
    travel = 0.12
    edge = model.recoverable_lean(travel)
    shift = -travel if model.beta > 0 else travel  # the side that turns the unstable mode
    settled = static_balance_lean(CRESCENDO, MECH, Pose(shift, 0.0, 0.0))
    assert _prescribed_shift_final_lean(model, edge, shift) == pytest.approx(settled, rel=1e-3)
    assert abs(_prescribed_shift_final_lean(model, 1.01 * edge, shift)) > 5 * abs(settled)
    smaller = static_balance_lean(CRESCENDO, MECH, Pose(0.5 * shift, 0.0, 0.0))
    assert _prescribed_shift_final_lean(model, 0.5 * edge, 0.5 * shift) == pytest.approx(smaller, rel=1e-3)


def test_standstill_model_heights_match_the_statics() -> None:
    model = standstill_lean_model(CRESCENDO, MECH)
    # A small shift u balances at φ* ≈ −m_s u / Σmh (the linear statics).
    u = 1e-6
    assert static_balance_lean(CRESCENDO, MECH, Pose(u, 0.0, 0.0)) == pytest.approx(
        -model.shift_moment * u / model.mass_height, rel=1e-5
    )
    assert model.growth_rate > 0
