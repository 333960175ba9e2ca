"""The unmanned bicycle's mechanism in MuJoCo against the closed-form kinematics (issue #4 groundwork)."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
import scipy.linalg

from bikesim.mechanism import MechanismParameters, Pose, efforts_for_wrench, inverse_kinematics
from bikesim.model.unmanned import (
    MECHANISM_ACTUATORS,
    PLATFORM,
    build_unmanned_spec,
)
from bikesim.parameters import CRESCENDO
from bikesim.sim.unmanned import MechanismJoints
from bikesim.validation.unmanned import loop_closure_residual, static_pose_check

MECH = MechanismParameters()


def _model(fixed: bool = True) -> tuple[mujoco.MjModel, mujoco.MjData]:
    m = build_unmanned_spec(CRESCENDO, MECH, fixed_frame=fixed).compile()
    return m, mujoco.MjData(m)


def test_structure() -> None:
    m, _ = _model(fixed=False)
    assert (m.nq, m.nv, m.nu, m.neq) == (10 + 5, 9 + 5, 2 + 4, 1)
    assert [m.actuator(i).name for i in range(2, 6)] == list(MECHANISM_ACTUATORS)
    np.testing.assert_array_equal(m.actuator_ctrlrange[2:4], [[-MECH.torque_limit, MECH.torque_limit]] * 2)
    total = m.body_subtreemass[0]
    assert total == pytest.approx(
        CRESCENDO.mR
        + CRESCENDO.mB
        + CRESCENDO.mH
        + CRESCENDO.mF
        + 2 * MECH.m_lower
        + 2 * MECH.m_upper
        + MECH.m_platform
        + MECH.m_load
    )


@pytest.mark.parametrize("pose", [Pose(0.0, 0.0, 0.0), Pose(0.03, -0.01, 0.12), Pose(-0.02, 0.015, -0.2)])
def test_static_poses_close_the_loop_and_match_the_kinematics(pose: Pose) -> None:
    """Issue #4: loop closure ≤ 1e-8 m in static poses; platform pose vs kinematics ≤ 1e-6
    (both are round-off here)."""
    error, loop = static_pose_check(CRESCENDO, MECH, pose)
    assert loop < 1e-12
    assert error < 1e-12


def test_loop_closure_in_motion() -> None:
    """Driven open-loop by smooth but large actuator efforts for 2 s on a fixed frame, the
    platform thrown about: MuJoCo's soft equality (time constant 2 dt) keeps the loop within
    1e-5 m.  Under a servo (the cross-checks) it stays within 1e-6 m
    (tests/test_compare_unmanned.py), and the exact mode closes it in the callback."""
    m, d = _model()
    ids = [m.actuator(n).id for n in MECHANISM_ACTUATORS]
    worst = 0.0
    for _ in range(round(2.0 / m.opt.timestep)):
        t = d.time
        d.ctrl[ids] = [
            math.sin(3 * t),
            -math.sin(3 * t),
            25 + 10 * math.sin(5 * t),
            25 - 10 * math.sin(4 * t),
        ]
        mujoco.mj_step(m, d)
        mujoco.mj_kinematics(m, d)
        worst = max(worst, loop_closure_residual(m, d))
    assert worst < 1e-5
    assert all(w.number == 0 for w in d.warning)


def test_committed_unmanned_assets_are_current_and_exact(tmp_path) -> None:
    from bikesim.mechanism.parameters import PROTOTYPE
    from bikesim.model import ModelOptions, add_scene
    from bikesim.model.names import ASSETS_DIR
    from bikesim.model.unmanned import write_unmanned_assets

    for fresh in write_unmanned_assets(CRESCENDO, PROTOTYPE, tmp_path):
        assert (ASSETS_DIR / fresh.name).read_text() == fresh.read_text(), (
            f"{fresh.name}: run scripts/regen/build_model.py"
        )
    from_file = mujoco.MjModel.from_xml_path(str(ASSETS_DIR / "unmanned_scene.xml"))
    spec = build_unmanned_spec(CRESCENDO, PROTOTYPE)
    add_scene(spec, CRESCENDO, ModelOptions())
    built = spec.compile()
    for field in (
        "body_mass",
        "body_inertia",
        "body_ipos",
        "body_iquat",
        "body_pos",
        "jnt_axis",
        "jnt_pos",
        "jnt_range",
        "eq_data",
        "eq_solref",
        "eq_solimp",
        "actuator_ctrlrange",
    ):
        np.testing.assert_array_equal(getattr(from_file, field), getattr(built, field), err_msg=field)


@pytest.mark.parametrize("pose", [Pose(0.0, 0.0, 0.0), Pose(0.05, -0.01, 0.15), Pose(-0.08, 0.02, -0.2)])
def test_force_map_balances_an_external_wrench_in_mujoco(pose: Pose) -> None:
    """Actuator efforts from ``efforts_for_wrench`` against the opposite wrench applied to the
    platform (at its centre): in MuJoCo the net generalized force (no gravity, at rest) has no
    component along any motion the loop closure allows (the equality is soft, so qacc itself
    is not exactly zero: the check is on the forces)."""
    m, d = _model()
    m.opt.gravity[:] = 0.0
    MechanismJoints.on(m, d, MECH).set_positions(inverse_kinematics(MECH, pose).as_array())
    wrench = np.array([30.0, -20.0, 4.0])  # F_p [N], F_q [N], M [N m] (sense of B)
    efforts = efforts_for_wrench(MECH, pose, wrench)
    d.ctrl[[m.actuator(a).id for a in MECHANISM_ACTUATORS]] = efforts
    # p right = −y, q up = +z; B (right end down) turns about +x.
    force = wrench[0] * np.array([0.0, -1.0, 0.0]) + wrench[1] * np.array([0.0, 0.0, 1.0])
    d.xfrc_applied[m.body(PLATFORM).id] = -np.concatenate([force, [wrench[2], 0.0, 0.0]])
    mujoco.mj_forward(m, d)
    free_motions = scipy.linalg.null_space(d.efc_J.reshape(d.nefc, m.nv))
    assert np.max(np.abs(free_motions.T @ d.qfrc_smooth)) < 1e-10
    # Without the opposing wrench the same efforts do move the mechanism.
    d.xfrc_applied[:] = 0.0
    mujoco.mj_forward(m, d)
    assert np.max(np.abs(free_motions.T @ d.qfrc_smooth)) > 1.0
