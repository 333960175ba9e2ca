"""Simulation: initial states on the constraint manifold, both contact modes, sign
conventions, the exact-mode callback against its Python statement, divergence."""

from __future__ import annotations

import math
import re

import mujoco
import numpy as np
import pytest

from bikesim.model import build_scene_spec, names
from bikesim.parameters import BENCHMARK, ParameterError
from bikesim.sim import Simulation, SimulationDiverged, UprightState
from bikesim.sim.rolling import KnifeEdgeConstraints

KICKED = UprightState(speed=4.0, lean=0.3, steer=-0.2, lean_rate=0.4, steer_rate=-0.7)


@pytest.fixture(scope="module")
def exact() -> Simulation:
    return Simulation(mode="exact")


@pytest.mark.parametrize("mode", ["fast", "exact"])
def test_upright_state_is_on_the_constraint_manifold(mode: str) -> None:
    sim = Simulation(mode=mode)
    sim.set_upright(KICKED)
    c = KnifeEdgeConstraints(sim.model, 0.005)
    c.evaluate(sim.data)
    assert np.max(np.abs(c.heights)) < 1e-14
    assert np.max(np.abs(c.velocity)) < 1e-13
    assert sim.lean() == pytest.approx(KICKED.lean, abs=1e-15)
    assert sim.steer() == KICKED.steer
    assert sim.lean_rate() == pytest.approx(KICKED.lean_rate, abs=1e-14)
    assert sim.steer_rate() == KICKED.steer_rate
    assert sim.forward_speed() == pytest.approx(KICKED.speed, rel=1e-15)
    assert sim.yaw_roll_pitch()[0] == pytest.approx(0.0, abs=1e-15)


def test_native_callback_equals_the_python_constraint_forces(exact: Simulation) -> None:
    """The C mjcb_control and bikesim.sim.rolling compute the same constrained q̈."""
    exact.set_upright(KICKED)
    exact.data.ctrl[:] = [3.0, -1.5]
    mujoco.mj_forward(exact.model, exact.data)
    native = exact.data.qacc.copy()
    # The same state in a model without the callback's numeric: unconstrained forward
    # dynamics, then the Python constraint forces.
    m = build_scene_spec(BENCHMARK).compile()
    m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    d = mujoco.MjData(m)
    d.qpos[:], d.qvel[:], d.ctrl[:] = exact.data.qpos, exact.data.qvel, exact.data.ctrl
    mujoco.mj_forward(m, d)
    python = KnifeEdgeConstraints(m, exact.constraints.tau)
    python.evaluate(d)
    np.testing.assert_allclose(native, python.accelerations(d, d.qacc_smooth), rtol=1e-11, atol=1e-11)
    exact.data.ctrl[:] = 0.0


def test_callback_leaves_other_models_alone(exact: Simulation) -> None:
    """The global mjcb_control only acts on models carrying the bikesim numeric."""
    m = build_scene_spec(BENCHMARK).compile()
    m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    np.testing.assert_array_equal(d.qfrc_passive, 0.0)
    assert d.qacc[2] == pytest.approx(-BENCHMARK.g)


def test_exact_mode_keeps_rolling_and_energy(exact: Simulation) -> None:
    exact.set_upright(UprightState(speed=5.0, lean_rate=0.5))
    e0 = exact.energy()
    exact.step(int(1.0 / exact.timestep))
    assert np.max(exact.slip_speeds()) < 1e-9
    assert abs(exact.energy() - e0) / e0 < 1e-9


def test_lean_sign_convention(exact: Simulation) -> None:
    """Leaned to the right at rest, gravity makes the lean grow positive."""
    exact.set_upright(UprightState(speed=0.0, lean=0.01))
    exact.step(200)
    assert exact.lean() > 0.01


def test_steer_sign_convention(exact: Simulation) -> None:
    """Steered to the right while rolling, the heading ψ (positive right) grows."""
    exact.set_upright(UprightState(speed=3.0, steer=0.05))
    exact.step(100)
    assert exact.yaw_roll_pitch()[0] > 0.0
    assert exact.yaw_roll_pitch_rates()[0] == pytest.approx(
        3.0 * 0.05 * math.cos(BENCHMARK.lam) / 1.02, rel=0.05
    )


def test_pedal_torque_accelerates() -> None:
    sim = Simulation(mode="exact")
    sim.set_upright(UprightState(speed=2.0))
    sim.data.ctrl[sim.model.actuator(names.PEDAL).id] = 10.0
    sim.step(400)
    assert sim.forward_speed() > 2.0


@pytest.mark.parametrize("mode", ["fast", "exact"])
def test_same_inputs_give_bit_identical_trajectories(mode: str) -> None:
    runs = []
    for _ in range(2):
        sim = Simulation(mode=mode)
        sim.set_upright(KICKED)
        sim.data.ctrl[:] = [1.0, 0.2]
        sim.step(300)
        runs.append(np.concatenate([sim.data.qpos, sim.data.qvel]))
    np.testing.assert_array_equal(runs[0], runs[1])


@pytest.mark.parametrize("mode", ["fast", "exact"])
def test_divergence_is_reported(mode: str) -> None:
    sim = Simulation(mode=mode)
    sim.set_upright(UprightState(speed=5.0))
    sim.data.qvel[0] = math.nan
    with pytest.raises(SimulationDiverged, match="diverged at t ="):
        sim.step()


def test_a_mujoco_warning_writes_no_log_file(tmp_path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    sim = Simulation(mode="fast")
    sim.set_upright(UprightState(speed=5.0))
    sim.data.qvel[0] = 1e300  # MuJoCo warns: huge value in QVEL
    with pytest.raises(SimulationDiverged, match="MuJoCo warnings: mjWARN_BADQ"):
        sim.step()
    assert list(tmp_path.iterdir()) == []


def test_bad_mode_is_a_clear_error() -> None:
    with pytest.raises(ParameterError, match="^mode: must be one of fast, exact"):
        Simulation(mode="knife")
    with pytest.raises(ParameterError, match="^exact_integrator"):
        Simulation(mode="exact", exact_integrator="euler")


def test_exact_mode_runs_in_multithreaded_rollouts(exact: Simulation) -> None:
    """The knife-edge callback is native and reentrant: mujoco.rollout on two threads
    gives bit-identical trajectories to sequential stepping."""
    from mujoco import rollout

    m, d = exact.model, exact.data
    exact.set_upright(UprightState(speed=5.0, lean_rate=0.5))
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state = np.zeros(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, d, state, spec)
    states, _ = rollout.rollout(
        m, [mujoco.MjData(m) for _ in range(2)], np.tile(state, (4, 1)), np.zeros((4, 400, m.nu))
    )
    exact.step(400)
    mujoco.mj_getState(m, d, state, spec)
    for k in range(4):
        np.testing.assert_array_equal(states[k, -1], state)


@pytest.mark.parametrize(
    ("field", "value", "rule"),
    [
        ("speed", math.nan, "finite"),
        ("lean", math.pi / 2, "pi/2"),
        ("steer", -2.0, "pi/2"),
        ("lean_rate", "fast", "finite"),
    ],
)
def test_initial_state_is_validated(field: str, value: object, rule: str) -> None:
    kwargs: dict[str, object] = {"speed": 3.0, field: value}
    with pytest.raises(ParameterError, match=f"^{field}: .*{re.escape(rule)}"):
        UprightState(**kwargs)  # type: ignore[arg-type]


def test_upright_state_with_a_heading(exact: Simulation) -> None:
    exact.set_upright(UprightState(speed=3.0, lean=0.1, steer=0.05, lean_rate=0.2, yaw=0.7))
    assert exact.yaw_roll_pitch()[0] == pytest.approx(0.7, abs=1e-14)
    assert exact.lean() == pytest.approx(0.1, abs=1e-14)
    assert np.max(exact.slip_speeds()) < 1e-13
