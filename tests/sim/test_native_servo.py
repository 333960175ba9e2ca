"""The mechanism servo realized in native code: the same dynamics as the Python realization
(:meth:`bikesim.mechanism.servo.PlatformServo.efforts`) for both servos, inside ``mj_step``
and ``mujoco.rollout``, the numeric's layout equal in C and Python, clear errors."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from bikesim.mechanism import MECHANISM_PRESETS, PlatformServo, platform_state, rotation_servo
from bikesim.model import ModelOptions
from bikesim.model.unmanned import DELTA_JOINTS, PSI_JOINTS
from bikesim.parameters import CRESCENDO
from bikesim.reference.standstill import load_shift_servo
from bikesim.sim import SimulationDiverged, UprightState
from bikesim.sim.unmanned import COMMAND_ACTUATOR, UnmannedSimulation

LIGHT = MECHANISM_PRESETS["light-4kg"]
PROTOTYPE = MECHANISM_PRESETS["prototype"]
START = UprightState(speed=5.5, lean_rate=0.3)
SERVOS = {
    "rotation": (LIGHT, rotation_servo(LIGHT, CRESCENDO.g)),
    "shift": (PROTOTYPE, load_shift_servo(CRESCENDO, PROTOTYPE)),
}


def _command(servo: PlatformServo, k: int) -> float:
    """A command that swings the platform both ways (control step k of 10 ms): ±8 N m of tilt
    torque, or ±60 % of the load's travel."""
    scale = 8.0 if servo.kind == "rotation" else 0.6 * servo.command_range
    return scale * math.sin(2 * math.pi * 0.7 * k * 0.01)


@pytest.mark.parametrize("kind", list(SERVOS))
@pytest.mark.parametrize(("mode", "timestep"), [("fast", None), ("exact", 0.005)])
def test_native_servo_equals_the_python_realization(kind: str, mode: str, timestep: float | None) -> None:
    """Same timestep, same commands: lean and platform pose agree to ≤ 1e-9 over 5 s with the
    Python realization (PlatformServo.efforts applied before every physics step) as the
    reference."""
    mech, servo = SERVOS[kind]
    options = None if timestep is None else ModelOptions.for_timestep(timestep)
    python = UnmannedSimulation(CRESCENDO, mech, mode=mode, options=options)
    native = UnmannedSimulation(CRESCENDO, mech, mode=mode, options=options, servo=servo)
    for sim in (python, native):
        sim.set_upright(START)
    per_control = round(0.01 / native.timestep)
    worst_lean = worst_pose = 0.0
    swing = 0.0
    for k in range(500):
        command = _command(servo, k)
        for _ in range(per_control):
            python.joints.apply(
                servo.efforts(mech, command, python.joints.positions(), python.joints.rates())
            )
            python.step()
        native.command(command)
        native.step(per_control)
        pose, _, _ = platform_state(mech, python.joints.positions(), python.joints.rates())
        u, w, B = native.platform()[:3]
        worst_lean = max(worst_lean, abs(python.lean() - native.lean()))
        worst_pose = max(worst_pose, abs(pose.u - u), abs(pose.w - w), abs(pose.B - B))
        swing = max(swing, abs(pose.B) if kind == "rotation" else abs(pose.u))
    assert swing > (0.1 if kind == "rotation" else 0.05)  # the platform really turned or shifted
    assert worst_lean <= 1e-9
    assert worst_pose <= 1e-9


def test_native_servo_runs_in_multithreaded_rollouts() -> None:
    """``mujoco.rollout`` on two threads, the command in the control sequence, gives the
    trajectory of sequential stepping bit for bit."""
    from mujoco import rollout

    mech, servo = SERVOS["shift"]
    sim = UnmannedSimulation(
        CRESCENDO, mech, mode="exact", options=ModelOptions.for_timestep(0.005), servo=servo
    )
    m, d = sim.model, sim.data
    sim.set_upright(START)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state = np.zeros(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, d, state, spec)
    ctrl = np.zeros((200, m.nu))
    ctrl[:, m.actuator(COMMAND_ACTUATOR).id] = [_command(servo, k // 2) for k in range(200)]
    states, _ = rollout.rollout(
        m, [mujoco.MjData(m) for _ in range(2)], np.tile(state, (3, 1)), np.tile(ctrl, (3, 1, 1))
    )
    for k in range(200):
        d.ctrl[:] = ctrl[k]
        sim.step()
    mujoco.mj_getState(m, d, state, spec)
    for k in range(3):
        np.testing.assert_array_equal(states[k, -1], state)
    assert abs(sim.platform()[0]) > 0.02


@pytest.mark.parametrize("kind", list(SERVOS))
def test_command_is_clipped_to_the_actuator_range(kind: str) -> None:
    """A command beyond the command actuator's ctrlrange acts as the range's end (as MuJoCo
    clips any control); the range is the servo's."""
    mech, servo = SERVOS[kind]
    results = []
    for factor in (1.0, 5.0):
        sim = UnmannedSimulation(CRESCENDO, mech, mode="fast", servo=servo)
        assert float(sim.model.actuator(COMMAND_ACTUATOR).ctrlrange[1]) == servo.command_range
        sim.set_upright(START)
        sim.command(factor * servo.command_range)
        sim.step(400)
        results.append(sim.platform())
    np.testing.assert_array_equal(results[0], results[1])


def test_load_position_servo_moves_the_load_where_commanded() -> None:
    """Held at a command of half the travel, the platform settles there within 2 mm (the
    servo's sag under the bars' uncompensated weight), level and at its height, after 0.5 s
    (the bicycle at rest, falling slowly meanwhile)."""
    mech, servo = SERVOS["shift"]
    sim = UnmannedSimulation(
        CRESCENDO, mech, mode="exact", options=ModelOptions.for_timestep(0.005), servo=servo
    )
    sim.set_upright(UprightState(speed=0.0))
    target = 0.5 * servo.command_range
    sim.command(target)
    sim.step(100)  # 0.5 s
    u, w, B = sim.platform()[:3]
    assert abs(u - target) < 2e-3
    assert abs(w) < 2e-3 and abs(B) < 2e-2


def test_singular_mechanism_pose_is_reported() -> None:
    """A pose without a Jacobian stops the run with a clear reason, not NaN efforts: leg 1
    folded to zero length (δ₁ = −L) and leg 2 laid along the base (ψ₂ = 0) at the platform
    width from it, so that the platform's joint sits on leg 1's base pivot."""
    mech, servo = SERVOS["rotation"]
    sim = UnmannedSimulation(CRESCENDO, mech, mode="fast", servo=servo)
    sim.set_upright(START)
    qpos, joint = sim.data.qpos, sim.model.joint
    qpos[joint(DELTA_JOINTS[0]).qposadr[0]] = -mech.L
    qpos[joint(PSI_JOINTS[1]).qposadr[0]] = -mech.nominal_angle
    qpos[joint(DELTA_JOINTS[1]).qposadr[0]] = mech.b - mech.a - mech.L
    with pytest.raises(SimulationDiverged, match="singular pose"):
        sim.step()


def test_command_needs_the_servo() -> None:
    sim = UnmannedSimulation(CRESCENDO, LIGHT, mode="fast")
    with pytest.raises(ValueError, match="^command: this simulation was built without servo="):
        sim.command(1.0)
