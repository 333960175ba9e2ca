"""The vehicle MJCF (:mod:`bikesim.vehicles.model`): the compiled models reflect the parameters,
the committed files are current, and bad parameters are clear errors naming the field."""

from __future__ import annotations

import dataclasses
import math
import re

import mujoco
import numpy as np
import pytest

from bikesim.conventions import point_to_mujoco
from bikesim.parameters import ParameterError
from bikesim.vehicles import kinematics
from bikesim.vehicles.model import (
    VehicleOptions,
    build_vehicle_scene_spec,
    build_vehicle_spec,
    build_wheel_rig_spec,
    steer_inertia,
    write_vehicle_assets,
)
from bikesim.vehicles.names import (
    CHASSIS,
    FRONT_UNIT,
    VEHICLE_ASSETS_DIR,
    scene_file,
    spin_joint,
    steer_joint,
    tyre_geom,
    wheel_body,
)
from bikesim.vehicles.parameters import KINDS, VEHICLE_PRESETS, VehicleParameters, cylinder_inertia
from bikesim.vehicles.sim import VehicleSimulation

CAR = VEHICLE_PRESETS["car"]


def _compiled(p: VehicleParameters) -> tuple[mujoco.MjModel, mujoco.MjData]:
    m = build_vehicle_scene_spec(p).compile()
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    return m, d


@pytest.mark.parametrize("kind", KINDS)
def test_masses_and_inertias(kind: str) -> None:
    p = VEHICLE_PRESETS[kind]
    m, _ = _compiled(p)
    chassis = m.body(CHASSIS)
    assert chassis.mass[0] == p.chassis_mass
    np.testing.assert_array_equal(chassis.inertia, [p.chassis_ixx, p.chassis_iyy, p.chassis_izz])
    # Chassis origin at wheel-centre height above the rear axle centre.
    np.testing.assert_array_equal(chassis.ipos, [p.com_x, 0.0, p.com_height - p.wheel_radius])
    for w in p.wheel_names:
        body = m.body(wheel_body(w))
        assert body.mass[0] == p.wheel_mass
        diameter = p.wheel_inertia_diameter
        np.testing.assert_array_equal(body.inertia, [diameter, p.wheel_inertia_axle, diameter])
    assert math.isclose(float(np.sum(m.body_mass)), p.total_mass, rel_tol=1e-15)
    if kind == "articulated":
        unit = m.body(FRONT_UNIT)
        assert unit.mass[0] == p.front_mass
        np.testing.assert_array_equal(unit.inertia, [p.front_ixx, p.front_iyy, p.front_izz])


@pytest.mark.parametrize("kind", KINDS)
def test_centre_of_mass(kind: str) -> None:
    p = VEHICLE_PRESETS[kind]
    m, d = _compiled(p)
    r = p.wheel_radius
    parts = [(p.chassis_mass, np.array([p.com_x, 0.0, p.com_height]))]
    if kind == "articulated":
        parts.append((p.front_mass, np.array([p.front_com_x, 0.0, p.com_height])))
    parts += [(p.wheel_mass, np.array([w.x, -w.y, r])) for w in p.wheels()]
    expected = sum(mass * x for mass, x in parts) / sum(mass for mass, _ in parts)
    np.testing.assert_allclose(d.subtree_com[m.body(CHASSIS).id], expected, rtol=0, atol=1e-14)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("steer", [0.0, 0.3])
def test_wheel_centres_and_headings_follow_the_layout(kind: str, steer: float) -> None:
    """Wheel centres lie r above the contact points of ``VehicleParameters.wheels`` and each
    wheel's rolling direction is its heading: the steer signs agree with the paper axes."""
    p = VEHICLE_PRESETS[kind]
    m = build_vehicle_scene_spec(p).compile()
    d = mujoco.MjData(m)
    angles = p.steer_angles(steer)
    sim = VehicleSimulation(p)
    sim.set_state(0.0, angles)
    d.qpos[:] = sim.data.qpos
    mujoco.mj_kinematics(m, d)
    for w in p.wheels(angles):
        body = m.body(wheel_body(w.name)).id
        expected = point_to_mujoco(w.x, w.y, -p.wheel_radius)
        np.testing.assert_allclose(d.xpos[body], expected, rtol=0, atol=1e-14)
        # MuJoCo x axis of the wheel body = rolling direction; in paper axes (x, -y).
        rolling = d.xmat[body].reshape(3, 3)[:, 0]
        np.testing.assert_allclose([rolling[0], -rolling[1]], w.heading, rtol=0, atol=1e-14)
        tyre = m.geom(tyre_geom(w.name))
        assert tyre.size[0] == p.wheel_radius and tyre.size[2] == p.wheel_radius


@pytest.mark.parametrize("kind", KINDS)
def test_layout_matches_the_closed_form_helpers(kind: str) -> None:
    """``VehicleParameters.wheels`` and helper A's vehicle constructors describe the same wheels."""
    p = VEHICLE_PRESETS[kind]
    steer = math.radians(12.0)
    L, t = p.wheelbase, p.track
    if kind == "three-wheeler":
        expected = kinematics.three_wheeler(L, t, steer)
    elif kind == "articulated":
        expected = kinematics.articulated(L, t, steer, p.hitch_x)
    elif kind == "car":
        expected = kinematics.front_steered_car(L, t, steer, "ackermann")
    else:
        expected = kinematics.four_wheel_steered_car(L, t, steer, "counter-phase")
    ours = {w.name: w for w in p.wheels(p.steer_angles(steer))}
    for w in expected:
        np.testing.assert_allclose([ours[w.name].x, ours[w.name].y, ours[w.name].steer], [w.x, w.y, w.steer],
                                   rtol=0, atol=1e-15)  # fmt: skip


def test_steer_joints_turn_about_the_vertical_through_the_contact() -> None:
    m, _ = _compiled(CAR)
    for steer in CAR.steer_names:
        joint = m.joint(steer_joint(steer))
        np.testing.assert_array_equal(joint.axis, [0.0, 0.0, -1.0])
        np.testing.assert_array_equal(joint.pos, [0.0, 0.0, 0.0])  # the wheel centre, above the contact


def test_steer_servo_gain_from_the_steered_inertia() -> None:
    o = VehicleOptions()
    for kind in ("car", "articulated"):
        p = VEHICLE_PRESETS[kind]
        m, _ = _compiled(p)
        for steer in p.steer_names:
            act = m.actuator(steer_joint(steer))
            inertia = steer_inertia(p, steer)
            assert act.gainprm[0] == pytest.approx(inertia * o.steer_bandwidth**2, rel=1e-15)
            assert act.biasprm[2] == pytest.approx(-2.0 * inertia * o.steer_bandwidth, rel=1e-15)


@pytest.mark.parametrize(
    ("kind", "counts"),
    [
        # (nq, nv, nu, nbody, npair): free joint 7/6, spins, steers (articulation).
        ("three-wheeler", (11, 10, 3, 5, 3)),
        ("articulated", (12, 11, 3, 7, 4)),
        ("car", (13, 12, 4, 6, 4)),
        ("car-4ws", (15, 14, 6, 6, 4)),
    ],
)
def test_structure_and_names(kind: str, counts: tuple[int, ...]) -> None:
    m, _ = _compiled(VEHICLE_PRESETS[kind])
    assert (m.nq, m.nv, m.nu, m.nbody, m.npair) == counts
    for what, n in (("body", m.nbody), ("joint", m.njnt), ("geom", m.ngeom), ("actuator", m.nu)):
        for i in range(1, n) if what == "body" else range(n):
            assert getattr(m, what)(i).name, f"unnamed {what} {i}"


def test_committed_assets_are_current(tmp_path) -> None:
    for fresh in write_vehicle_assets(VEHICLE_PRESETS, tmp_path):
        committed = VEHICLE_ASSETS_DIR / fresh.name
        assert committed.read_text(encoding="utf-8") == fresh.read_text(encoding="utf-8"), (
            f"{committed.name} is stale: run python scripts/regen/build_vehicles.py"
        )
    assert (VEHICLE_ASSETS_DIR / "README.md").exists()


@pytest.mark.parametrize("kind", KINDS)
def test_scene_file_compiles_to_the_built_model(kind: str) -> None:
    from_file = mujoco.MjModel.from_xml_path(str(scene_file(kind)))
    built = build_vehicle_scene_spec(VEHICLE_PRESETS[kind]).compile()
    for field in (
        "body_mass", "body_inertia", "body_ipos", "body_pos", "jnt_axis", "jnt_pos", "geom_size",
        "geom_pos", "geom_quat", "pair_friction", "pair_solref", "pair_solreffriction",
        "actuator_gainprm", "actuator_biasprm", "actuator_ctrlrange",
    ):  # fmt: skip
        np.testing.assert_array_equal(getattr(from_file, field), getattr(built, field), err_msg=field)
    for option in ("timestep", "integrator", "cone", "impratio", "tolerance", "iterations"):
        assert getattr(from_file.opt, option) == getattr(built.opt, option), option


def test_scene_file_steps_without_warnings() -> None:
    """Menagerie-style health check: the committed car scene, 1 s rolling under varying steer targets."""
    m = mujoco.MjModel.from_xml_path(str(scene_file("car")))
    d = mujoco.MjData(m)
    d.qpos[2] = CAR.wheel_radius
    d.qvel[0] = 2.0
    for w in CAR.wheel_names:
        d.qvel[m.jnt_dofadr[m.joint(spin_joint(w)).id]] = 2.0 / CAR.wheel_radius
    steer = [m.actuator(steer_joint(s)).id for s in CAR.steer_names]
    for k in range(int(1.0 / m.opt.timestep)):
        d.ctrl[steer] = 0.3 * math.sin(2.0 * math.pi * k * m.opt.timestep)
        mujoco.mj_step(m, d)
    assert all(w.number == 0 for w in d.warning)
    assert np.all(np.isfinite(d.qpos))


def test_wheel_rig_is_one_upright_wheel() -> None:
    m = build_wheel_rig_spec(CAR).compile()
    assert (m.nq, m.nv, m.nu, m.npair) == (5, 5, 0, 1)
    assert float(np.sum(m.body_mass)) == CAR.wheel_mass
    kinds = [m.jnt_type[i] for i in range(m.njnt)]
    assert kinds == [mujoco.mjtJoint.mjJNT_SLIDE] * 3 + [mujoco.mjtJoint.mjJNT_HINGE] * 2


def test_presets_use_the_seed_wheel_and_solid_shapes() -> None:
    for p in VEHICLE_PRESETS.values():
        assert (p.wheel_radius, p.friction) == (0.2, 1.0)  # seed §VI.C: radius 0.2 m, friction 1
        assert (p.wheel_inertia_axle, p.wheel_inertia_diameter) == cylinder_inertia(
            p.wheel_mass, p.wheel_radius, p.wheel_width
        )
    assert [p.kind for p in VEHICLE_PRESETS.values()] == list(KINDS)


# -- validation --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kind", "changes", "field", "rule"),
    [
        ("car", {"kind": "bus"}, "kind", "one of"),
        ("car", {"wheelbase": 0.0}, "wheelbase", "> 0"),
        ("car", {"wheel_radius": -0.2}, "wheel_radius", "> 0"),
        ("car", {"track": math.nan}, "track", "finite"),
        ("car", {"friction": 0.0}, "friction", "> 0"),
        ("car", {"chassis_mass": True}, "chassis_mass", "real number"),
        ("car", {"track": 0.05}, "track", "must be > wheel_width"),
        ("car", {"wheelbase": 0.3}, "wheelbase", "2 wheel_radius"),
        ("car", {"com_x": 1.7}, "com_x", "between the axles"),
        ("car", {"chassis_izz": 100.0}, "chassis_ixx, chassis_iyy, chassis_izz", "triangle"),
        ("car", {"wheel_inertia_axle": 1.0}, "wheel_inertia_diameter, wheel_inertia_axle", "triangle"),
        ("car", {"hitch_x": 0.8}, "hitch_x", "only to kind 'articulated'"),
        ("articulated", {"hitch_x": 1.9}, "hitch_x", "clear both axles"),
        ("articulated", {"front_mass": 0.0}, "front_mass", "> 0"),
        ("articulated", {"com_x": 1.2}, "com_x", "between its axle and the articulation"),
        ("articulated", {"front_com_x": 0.9}, "front_com_x", "between the articulation"),
    ],
)
def test_bad_parameters_name_the_field(kind: str, changes: dict[str, object], field: str, rule: str) -> None:
    with pytest.raises(ParameterError, match=rf"^{re.escape(field)}: .*{re.escape(rule)}"):
        dataclasses.replace(VEHICLE_PRESETS[kind], **changes)  # type: ignore[arg-type]


def test_steer_inputs_are_checked() -> None:
    with pytest.raises(ParameterError, match="^steer_angles: 'car' takes 2"):
        CAR.wheels([0.1])
    with pytest.raises(ParameterError, match="^steer_angles: front_left must be finite"):
        CAR.wheels([2.0, 0.0])
    with pytest.raises(ParameterError, match="^steering: 'parallel' applies only to kinds car and car-4ws"):
        VEHICLE_PRESETS["three-wheeler"].steer_angles(0.1, "parallel")
    with pytest.raises(ParameterError, match="^steering: must be one of"):
        CAR.steer_angles(0.1, "crab")


@pytest.mark.parametrize(
    ("field", "value", "rule"),
    [
        ("timestep", 0.0, "> 0"),
        ("solref_friction", 1e-5, "2 * timestep"),
        ("steer_bandwidth", 5000.0, "resolved by the timestep"),
        ("drive_torque_limit", -1.0, "> 0"),
    ],
)
def test_options_are_validated(field: str, value: float, rule: str) -> None:
    with pytest.raises(ParameterError, match=rf"^{field}: .*{re.escape(rule)}"):
        VehicleOptions(**{field: value})  # type: ignore[arg-type]


def test_tyre_must_fit_the_wheel() -> None:
    with pytest.raises(ParameterError, match="^tyre_half_width"):
        build_vehicle_spec(CAR, VehicleOptions(tyre_half_width=0.15))
