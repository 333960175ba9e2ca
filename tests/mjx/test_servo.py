"""The mechanism servo in JAX (:mod:`bikesim.mjx.servo`) equals the native callback's and the
Python realization's efforts (float64), for both servos, at random states of the mechanism.
Skipped without the ``mjx`` extra."""

from __future__ import annotations

import numpy as np
import pytest

jax = pytest.importorskip("jax")
pytest.importorskip("mujoco.mjx")
jax.config.update("jax_enable_x64", True)

from mujoco import mjx  # noqa: E402

from bikesim.mechanism import MECHANISM_PRESETS, Pose, inverse_kinematics, rotation_servo  # noqa: E402
from bikesim.mjx.servo import ServoRealization  # noqa: E402
from bikesim.model import ModelOptions  # noqa: E402
from bikesim.parameters import CRESCENDO  # noqa: E402
from bikesim.reference.standstill import load_shift_servo  # noqa: E402
from bikesim.sim.unmanned import UnmannedSimulation  # noqa: E402
from bikesim.states import UprightState  # noqa: E402

LIGHT, PROTOTYPE = MECHANISM_PRESETS["light-4kg"], MECHANISM_PRESETS["prototype"]
SERVOS = {
    "shift": (PROTOTYPE, load_shift_servo(CRESCENDO, PROTOTYPE)),
    "rotation": (LIGHT, rotation_servo(LIGHT, CRESCENDO.g)),
}


@pytest.mark.parametrize("kind", list(SERVOS))
def test_jax_servo_equals_c_and_python(kind: str) -> None:
    """Twelve random poses, joint rates and commands (some beyond the range, some saturating):
    the four efforts of JAX, C and Python agree to 1e-9 relative to the limits."""
    mech, servo = SERVOS[kind]
    sim = UnmannedSimulation(
        CRESCENDO, mech, mode="exact", options=ModelOptions.for_timestep(0.005), servo=servo
    )
    realization = ServoRealization(sim.model)
    apply = jax.jit(lambda d: realization.apply(d)[0].ctrl)
    rng = np.random.default_rng(11)
    limits = np.array([mech.torque_limit] * 2 + [mech.force_limit] * 2)
    worst = 0.0
    for _ in range(12):
        sim.set_upright(UprightState(speed=float(rng.uniform(0, 5)), lean=float(rng.uniform(-0.2, 0.2))))
        pose = Pose(*(rng.uniform(-1, 1, 3) * (0.6 * servo.command_range / 0.95, 0.01, 0.3)))
        sim.joints.set_positions(inverse_kinematics(mech, pose).as_array())
        sim.joints.set_rates(rng.uniform(-1, 1, 4) * (2.0, 2.0, 0.3, 0.3))
        command = float(rng.uniform(-1.5, 1.5) * servo.command_range)
        sim.command(command)
        sim.forward()  # the native servo writes the four efforts
        c_efforts = sim.joints.efforts()
        d = mjx.put_data(sim.model, sim.data)  # the servo reads qpos, qvel and ctrl only
        jax_efforts = np.asarray(apply(d))[realization.actuators]
        python = servo.efforts(mech, command, sim.joints.positions(), sim.joints.rates())
        worst = max(worst, float(np.max(np.abs(jax_efforts - c_efforts) / limits)))
        np.testing.assert_allclose(python, c_efforts, rtol=0, atol=1e-9 * limits.max())
    assert worst <= 1e-9
