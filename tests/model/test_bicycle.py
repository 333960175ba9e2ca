"""The compiled MuJoCo model reflects the parameter set it was built from."""

from __future__ import annotations

import dataclasses
import math
import re

import mujoco
import numpy as np
import pytest

from bikesim.conventions import inertia_to_mujoco, point_to_mujoco
from bikesim.model import ModelOptions, build_scene_spec, names, write_assets
from bikesim.parameters import BENCHMARK, ParameterError, WhippleParameters
from bikesim.reference import total_mass_center

PARAMS = [BENCHMARK, dataclasses.replace(BENCHMARK, mH=8.0, c=0.12, lam=0.4, rF=0.32, w=1.1)]


def _compiled(p: WhippleParameters) -> tuple[mujoco.MjModel, mujoco.MjData]:
    m = build_scene_spec(p).compile()
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    return m, d


def _world_inertia(m: mujoco.MjModel, d: mujoco.MjData, body: int) -> np.ndarray:
    R = d.ximat[body].reshape(3, 3)
    return R @ np.diag(m.body_inertia[body]) @ R.T


@pytest.mark.parametrize("p", PARAMS, ids=["benchmark", "variant"])
def test_masses_inertias_and_centres(p: WhippleParameters) -> None:
    m, d = _compiled(p)
    bodies = {
        names.REAR_FRAME: (p.mB, (p.xB, p.zB), (p.IBxx, p.IByy, p.IBzz, p.IBxz)),
        names.FRONT_FRAME: (p.mH, (p.xH, p.zH), (p.IHxx, p.IHyy, p.IHzz, p.IHxz)),
        names.REAR_WHEEL: (p.mR, (0.0, -p.rR), (p.IRxx, p.IRyy, p.IRxx, 0.0)),
        names.FRONT_WHEEL: (p.mF, (p.w, -p.rF), (p.IFxx, p.IFyy, p.IFxx, 0.0)),
    }
    for name, (mass, (x, z), inertia) in bodies.items():
        b = m.body(name).id
        assert m.body_mass[b] == pytest.approx(mass, rel=1e-15)
        np.testing.assert_allclose(d.xipos[b], point_to_mujoco(x, 0.0, z), atol=1e-14)
        full = inertia_to_mujoco(*inertia)
        expected = np.array(
            [[full[0], full[3], full[4]], [full[3], full[1], full[5]], [full[4], full[5], full[2]]]
        )
        np.testing.assert_allclose(_world_inertia(m, d, b), expected, atol=1e-13)


@pytest.mark.parametrize("p", PARAMS, ids=["benchmark", "variant"])
def test_geometry(p: WhippleParameters) -> None:
    m, d = _compiled(p)
    steer = m.joint(names.STEER).id
    axis = d.xaxis[steer]
    # Steer axis tilt: angle between the axis and the vertical.
    assert math.acos(-axis[2]) == pytest.approx(p.lam, abs=1e-14)
    # The axis meets the ground at the trail ahead of the front contact.
    anchor = d.xanchor[steer]
    ground = anchor - anchor[2] / axis[2] * axis
    np.testing.assert_allclose(ground, [p.w + p.c, 0.0, 0.0], atol=1e-14)
    assert m.geom(names.REAR_TYRE).size[0] == p.rR
    assert m.geom(names.FRONT_TYRE).size[0] == p.rF
    # Wheel centres at their radii above the contact points, a wheel base apart.
    np.testing.assert_allclose(d.xpos[m.body(names.REAR_WHEEL).id], [0.0, 0.0, p.rR], atol=1e-15)
    np.testing.assert_allclose(d.xpos[m.body(names.FRONT_WHEEL).id], [p.w, 0.0, p.rF], atol=1e-14)


@pytest.mark.parametrize("p", PARAMS, ids=["benchmark", "variant"])
def test_total_mass_and_centre_of_mass(p: WhippleParameters) -> None:
    m, d = _compiled(p)
    mT, xT, zT = total_mass_center(p)
    assert m.body_subtreemass[0] == pytest.approx(mT, rel=1e-15)
    np.testing.assert_allclose(d.subtree_com[0], point_to_mujoco(xT, 0.0, zT), atol=1e-14)


def test_structure_and_names() -> None:
    m, _ = _compiled(BENCHMARK)
    assert (m.nq, m.nv, m.nu, m.nbody, m.npair) == (10, 9, 2, 5, 2)
    assert [m.actuator(i).name for i in range(m.nu)] == [names.PEDAL, names.STEER_MOTOR]
    for kind, count in (("body", m.nbody), ("joint", m.njnt), ("geom", m.ngeom), ("camera", m.ncam)):
        for i in range(1, count) if kind == "body" else range(count):
            assert getattr(m, kind)(i).name, f"unnamed {kind} {i}"
    np.testing.assert_array_equal(m.actuator_ctrlrange, [[-50.0, 50.0], [-20.0, 20.0]])


def test_committed_assets_are_current(tmp_path) -> None:
    fresh = write_assets(BENCHMARK, tmp_path)
    for path in fresh:
        committed = names.ASSETS_DIR / path.name
        assert committed.read_text() == path.read_text(), (
            f"{committed} is stale: run scripts/regen/build_model.py"
        )


def test_scene_file_compiles_to_the_built_model() -> None:
    from_file = mujoco.MjModel.from_xml_path(str(names.SCENE_XML))
    built = build_scene_spec(BENCHMARK).compile()
    for field in (
        "body_mass",
        "body_inertia",
        "body_ipos",
        "body_iquat",
        "body_pos",
        "jnt_axis",
        "jnt_pos",
        "pair_friction",
        "pair_solref",
        "pair_solreffriction",
        "actuator_ctrlrange",
    ):
        np.testing.assert_array_equal(getattr(from_file, field), getattr(built, field), err_msg=field)
    tyres = [from_file.geom(g).id for g in (names.REAR_TYRE, names.FRONT_TYRE)]
    np.testing.assert_array_equal(from_file.geom_size[tyres], built.geom_size[tyres])
    assert from_file.opt.timestep == built.opt.timestep
    assert from_file.opt.integrator == built.opt.integrator


def test_scene_steps_without_warnings() -> None:
    """Menagerie-style health check: 1 s under smooth pseudo-random torques."""
    m = mujoco.MjModel.from_xml_path(str(names.SCENE_XML))
    d = mujoco.MjData(m)
    d.qvel[m.jnt_dofadr[m.joint(names.REAR_WHEEL_JOINT).id]] = 5.0 / BENCHMARK.rR
    d.qvel[m.jnt_dofadr[m.joint(names.FRONT_WHEEL_JOINT).id]] = 5.0 / BENCHMARK.rF
    d.qvel[0] = 5.0
    rng = np.random.default_rng(0)
    for _ in range(int(1.0 / m.opt.timestep)):
        d.ctrl[:] = 0.95 * d.ctrl + 0.05 * rng.uniform(-1.0, 1.0, m.nu) * [5.0, 1.0]
        mujoco.mj_step(m, d)
    assert all(w.number == 0 for w in d.warning)
    assert np.all(np.isfinite(d.qpos))


@pytest.mark.parametrize(
    ("field", "value", "rule"),
    [
        ("timestep", 0.0, "> 0"),
        ("timestep", math.nan, "> 0"),
        ("integrator", "verlet", "one of"),
        ("solref_friction", 1e-5, "2 * timestep"),
        ("solref_normal", 1e-5, "2 * timestep"),
        ("solver_iterations", 0, "integer > 0"),
        ("friction", -1.0, "> 0"),
    ],
)
def test_model_options_are_validated(field: str, value: object, rule: str) -> None:
    with pytest.raises(ParameterError, match=rf"^{field}: .*{re.escape(rule)}"):
        ModelOptions(**{field: value})


def test_tyre_width_must_fit_the_wheel() -> None:
    with pytest.raises(ParameterError, match="tyre_half_width"):
        build_scene_spec(BENCHMARK, ModelOptions(tyre_half_width=0.2))


def test_the_options_name_each_of_mujocos_integrators() -> None:
    """``ModelOptions`` (no mujoco) accepts the names ``INTEGRATORS`` maps to MuJoCo's."""
    from bikesim.model.common import INTEGRATORS
    from bikesim.model.options import INTEGRATOR_NAMES

    assert tuple(INTEGRATORS) == INTEGRATOR_NAMES
    for name in INTEGRATOR_NAMES:
        assert ModelOptions(integrator=name).integrator == name
