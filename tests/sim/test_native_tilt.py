"""The tilt torque realized in native code (issue #11): the same dynamics as the Python
realization, inside ``mj_step`` and ``mujoco.rollout``, clear errors."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from bikesim.mechanism import MechanismParameters, platform_state
from bikesim.model import ModelOptions
from bikesim.model.unmanned import DELTA_JOINTS, PSI_JOINTS
from bikesim.parameters import CRESCENDO
from bikesim.sim import SimulationDiverged, UprightState
from bikesim.sim.unmanned import TILT_ACTUATOR, TiltTorqueController, UnmannedSimulation

MECH = MechanismParameters()
TILT = TiltTorqueController(MECH, g=CRESCENDO.g, kp_rotation=30.0, kd_rotation=3.0)
START = UprightState(speed=5.5, lean_rate=0.3)


def _command(k: int) -> float:
    """A tilt torque that swings the platform both ways [N m] (control step k of 10 ms)."""
    return 8.0 * math.sin(2 * math.pi * 0.7 * k * 0.01)


@pytest.mark.parametrize(("mode", "timestep"), [("fast", None), ("exact", 0.005)])
def test_native_tilt_equals_the_python_realization(mode: str, timestep: float | None) -> None:
    """Same timestep, same commands: lean and platform pose agree to ≤ 1e-9 over 5 s with the
    Python realization (TiltTorqueController.efforts applied before every physics step) as
    the reference."""
    options = None if timestep is None else ModelOptions.for_timestep(timestep)
    python = UnmannedSimulation(CRESCENDO, MECH, mode=mode, options=options)
    native = UnmannedSimulation(CRESCENDO, MECH, mode=mode, options=options, tilt=TILT)
    for sim in (python, native):
        sim.set_upright(START)
    per_control = round(0.01 / native.timestep)
    worst_lean = worst_pose = 0.0
    swing = 0.0
    for k in range(500):
        torque = _command(k)
        for _ in range(per_control):
            python.joints.apply(TILT.efforts(torque, python.joints.positions(), python.joints.rates()))
            python.step()
        native.tilt_command(torque)
        native.step(per_control)
        pose, _, _ = platform_state(MECH, python.joints.positions(), python.joints.rates())
        u, w, B = native.platform()[:3]
        worst_lean = max(worst_lean, abs(python.lean() - native.lean()))
        worst_pose = max(worst_pose, abs(pose.u - u), abs(pose.w - w), abs(pose.B - B))
        swing = max(swing, abs(pose.B))
    assert swing > 0.1  # the platform really turned
    assert worst_lean <= 1e-9
    assert worst_pose <= 1e-9


def test_native_tilt_runs_in_multithreaded_rollouts() -> None:
    """``mujoco.rollout`` on two threads, the tilt command in the control sequence, gives the
    trajectory of sequential stepping bit for bit."""
    from mujoco import rollout

    sim = UnmannedSimulation(
        CRESCENDO, MECH, mode="exact", options=ModelOptions.for_timestep(0.005), tilt=TILT
    )
    m, d = sim.model, sim.data
    sim.set_upright(START)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state = np.zeros(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, d, state, spec)
    ctrl = np.zeros((200, m.nu))
    tilt = m.actuator(TILT_ACTUATOR).id
    ctrl[:, tilt] = [_command(k // 2) for k in range(200)]
    states, _ = rollout.rollout(
        m, [mujoco.MjData(m) for _ in range(2)], np.tile(state, (3, 1)), np.tile(ctrl, (3, 1, 1))
    )
    for k in range(200):
        d.ctrl[:] = ctrl[k]
        sim.step()
    mujoco.mj_getState(m, d, state, spec)
    for k in range(3):
        np.testing.assert_array_equal(states[k, -1], state)
    assert abs(sim.platform()[2]) > 0.05


def test_tilt_command_is_clipped_to_the_actuator_range() -> None:
    """A command beyond the tilt actuator's ctrlrange acts as the range's end (as MuJoCo
    clips any control)."""
    limit = None
    results = []
    for factor in (1.0, 5.0):
        sim = UnmannedSimulation(CRESCENDO, MECH, mode="fast", tilt=TILT)
        limit = float(sim.model.actuator(TILT_ACTUATOR).ctrlrange[1])
        sim.set_upright(START)
        sim.tilt_command(factor * limit)
        sim.step(400)
        results.append(sim.platform())
    assert limit is not None and limit > 0
    np.testing.assert_array_equal(results[0], results[1])


def test_singular_mechanism_pose_is_reported() -> None:
    """A pose without a Jacobian stops the run with a clear reason, not NaN efforts: leg 1
    folded to zero length (δ₁ = −L) and leg 2 laid along the base (ψ₂ = 0) at the platform
    width from it, so that the platform's joint sits on leg 1's base pivot."""
    sim = UnmannedSimulation(CRESCENDO, MECH, mode="fast", tilt=TILT)
    sim.set_upright(START)
    qpos, joint = sim.data.qpos, sim.model.joint
    qpos[joint(DELTA_JOINTS[0]).qposadr[0]] = -MECH.L
    qpos[joint(PSI_JOINTS[1]).qposadr[0]] = -MECH.nominal_angle
    qpos[joint(DELTA_JOINTS[1]).qposadr[0]] = MECH.b - MECH.a - MECH.L
    with pytest.raises(SimulationDiverged, match="singular pose"):
        sim.step()


def test_tilt_command_needs_the_tilt_realization() -> None:
    sim = UnmannedSimulation(CRESCENDO, MECH, mode="fast")
    with pytest.raises(ValueError, match="^tilt_command: this simulation was built without tilt="):
        sim.tilt_command(1.0)
