"""The 2-RHR mechanism's closed-form kinematics (issue #4 groundwork)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bikesim.mechanism import (
    MechanismParameters,
    Pose,
    efforts_for_wrench,
    forward_kinematics,
    in_workspace,
    inverse_kinematics,
    velocity_jacobian,
    wrench_from_efforts,
)
from bikesim.parameters import ParameterError

M = MechanismParameters()
POSES = [Pose(0.0, 0.0, 0.0), Pose(0.03, -0.01, 0.12), Pose(-0.02, 0.015, -0.2), Pose(0.01, 0.02, 0.05)]


def test_nominal_pose_is_symmetric() -> None:
    j = inverse_kinematics(M, Pose(0.0, 0.0, 0.0))
    assert j.psi1 == pytest.approx(j.psi2, abs=1e-15) == pytest.approx(M.nominal_angle, abs=1e-15)
    assert j.delta1 == pytest.approx(0.0, abs=1e-15) and j.delta2 == pytest.approx(0.0, abs=1e-15)


@pytest.mark.parametrize("pose", POSES)
def test_forward_inverts_inverse(pose: Pose) -> None:
    got, closure = forward_kinematics(M, inverse_kinematics(M, pose))
    assert abs(closure) < 1e-15
    assert (got.u, got.w, got.B) == pytest.approx((pose.u, pose.w, pose.B), abs=1e-14)


def test_inconsistent_joints_show_a_closure_residual() -> None:
    j = inverse_kinematics(M, Pose(0.0, 0.0, 0.0))
    _, closure = forward_kinematics(M, type(j)(j.psi1, j.psi2, j.delta1 + 0.01, j.delta2))
    assert abs(closure) > 1e-3


@pytest.mark.parametrize("pose", POSES)
def test_velocity_jacobian_against_finite_differences(pose: Pose) -> None:
    x0 = np.array([pose.u, pose.w, pose.B])
    h = 1e-6
    numeric = np.column_stack(
        [
            (
                inverse_kinematics(M, Pose(*(x0 + h * e))).as_array()
                - inverse_kinematics(M, Pose(*(x0 - h * e))).as_array()
            )
            / (2 * h)
            for e in np.eye(3)
        ]
    )
    np.testing.assert_allclose(velocity_jacobian(M, pose), numeric, atol=1e-8)


@pytest.mark.parametrize("pose", POSES)
def test_force_map_is_the_transpose_by_virtual_work(pose: Pose) -> None:
    """Efforts · joint rates = wrench · platform rates for every motion."""
    rng = np.random.default_rng(0)
    efforts = rng.normal(size=4) * [5.0, 5.0, 100.0, 100.0]
    rates = rng.normal(size=3)
    J = velocity_jacobian(M, pose)
    assert efforts @ (J @ rates) == pytest.approx(wrench_from_efforts(M, pose, efforts) @ rates, rel=1e-12)


def test_commanded_wrench_is_realized_within_limits() -> None:
    pose = POSES[1]
    for wrench in ([0.0, 0.0, 3.0], [20.0, -50.0, 0.0], [5.0, 10.0, -1.0]):
        efforts = efforts_for_wrench(M, pose, np.array(wrench))
        np.testing.assert_allclose(wrench_from_efforts(M, pose, efforts), wrench, atol=1e-10)
    with pytest.raises(ValueError, match="beyond the limits"):
        efforts_for_wrench(M, pose, np.array([0.0, 0.0, 1e4]))


def test_workspace() -> None:
    assert in_workspace(M, Pose(0.0, 0.0, 0.0))
    assert not in_workspace(M, Pose(0.25, 0.0, 0.0))  # beyond the stroke
    assert not in_workspace(M, Pose(0.0, 0.0, math.radians(80.0)))


@pytest.mark.parametrize(
    ("field", "value", "rule"),
    [
        ("L", 0.05, "cannot be assembled"),
        ("a", -0.1, "> 0"),
        ("stroke", 0.3, "< L"),
        ("psi_range", 1.6, "< pi/2"),
        ("psi_range", 1.4, "cross the base line"),
        ("b", math.nan, "finite"),
    ],
)
def test_parameters_are_validated(field: str, value: float, rule: str) -> None:
    with pytest.raises(ParameterError, match=rf"^{field}: .*{rule}"):
        MechanismParameters(**{field: value})
