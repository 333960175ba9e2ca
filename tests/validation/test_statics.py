"""Statics of the unmanned bicycle, MuJoCo vs the reference (issue #4 item 5, static balance)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from bikesim.mechanism import MechanismParameters, Pose, inverse_kinematics
from bikesim.parameters import CRESCENDO
from bikesim.reference.standstill import StandstillLeanModel, standstill_lean_model
from bikesim.reference.unmanned import (
    bicycle_masses,
    frozen_parameters,
    mechanism_masses,
    static_balance_lean,
)
from bikesim.sim.unmanned import MechanismJoints, UnmannedSimulation
from bikesim.validation.unmanned import lateral_com_offset, placed_unmanned, static_balance_residual

MECH = MechanismParameters()
POSE = Pose(0.06, 0.01, -0.1)


def test_mechanism_masses_are_where_mujoco_puts_them() -> None:
    sim = placed_unmanned(CRESCENDO, MECH, 0.0, POSE)
    rear = sim.contact_points()[0]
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
    sim = UnmannedSimulation(CRESCENDO, MECH, mode="exact")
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


def test_frozen_parameters_lump_the_mechanism_as_mujoco_does() -> None:
    """Mass, centre of mass and inertia tensor of rear frame + mechanism (nominal pose),
    lumped by the reference, against MuJoCo's bodies (paper axes, about the lumped centre)."""
    frozen = frozen_parameters(CRESCENDO, MECH)
    sim = placed_unmanned(CRESCENDO, MECH, 0.0, Pose(0.0, 0.0, 0.0))
    m, d = sim.model, sim.data
    rear = sim.contact_points()[0]
    flip = np.diag([1.0, -1.0, -1.0])  # MuJoCo world axes → paper axes (upright, yaw zero)
    parts = ["rear_frame"] + [b.name for b in mechanism_masses(MECH, Pose(0.0, 0.0, 0.0))]
    ids = [m.body(name).id for name in parts]
    masses = m.body_mass[ids]
    coms = np.array([flip @ (d.xipos[i] - rear) for i in ids])
    com = masses @ coms / masses.sum()
    tensor = np.zeros((3, 3))
    for i, mass, c in zip(ids, masses, coms, strict=True):
        rot = flip @ d.ximat[i].reshape(3, 3)
        r = c - com
        tensor += rot @ np.diag(m.body_inertia[i]) @ rot.T + mass * (r @ r * np.eye(3) - np.outer(r, r))
    assert frozen.mB == pytest.approx(masses.sum(), rel=1e-14)
    np.testing.assert_allclose([frozen.xB, 0.0, frozen.zB], com, atol=1e-12)
    expected = np.array([[frozen.IBxx, 0, frozen.IBxz], [0, frozen.IByy, 0], [frozen.IBxz, 0, frozen.IBzz]])
    np.testing.assert_allclose(tensor, expected, atol=1e-10)


def test_standstill_inertia_is_the_frozen_bicycles_roll_inertia() -> None:
    from bikesim.reference.linear import canonical_matrices

    frozen = canonical_matrices(frozen_parameters(CRESCENDO, MECH))
    model = standstill_lean_model(CRESCENDO, MECH)
    assert model.inertia == pytest.approx(frozen.M[0, 0], rel=1e-12)
    assert model.mass_height == pytest.approx(-frozen.K0[0, 0], rel=1e-12)
