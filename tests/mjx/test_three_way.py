"""The exact mode's physics written three times — C (``bikesim/sim/native/callback.c``), numpy
(:mod:`bikesim.sim.rolling`) and JAX (:mod:`bikesim.mjx.rolling`) — gives one constraint force
and one acceleration on shared states: wheels rolling, lifted and lying flat, the unmanned
bicycle's loop closure, its joint limits active, and its mechanism servo (the tilt
realization) driving it.  Float64; skipped without the ``mjx`` extra."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from collections.abc import Callable
from functools import cache
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pytest

jax = pytest.importorskip("jax")
pytest.importorskip("mujoco.mjx")
jax.config.update("jax_enable_x64", True)

from bikesim.mechanism import MECHANISM_PRESETS, Pose, inverse_kinematics  # noqa: E402
from bikesim.mjx.physics import BatchedPhysics  # noqa: E402
from bikesim.model import ModelOptions  # noqa: E402
from bikesim.model.unmanned import DELTA_JOINTS  # noqa: E402
from bikesim.parameters import CRESCENDO  # noqa: E402
from bikesim.reference.standstill import load_shift_servo  # noqa: E402
from bikesim.sim import Simulation, UnmannedSimulation  # noqa: E402
from bikesim.sim.native import install_native_callback  # noqa: E402
from bikesim.sim.rolling import ENGAGE_HEIGHT, KnifeEdgeConstraints  # noqa: E402
from bikesim.states import UprightState  # noqa: E402

TOL = 1e-10
PROTOTYPE = MECHANISM_PRESETS["prototype"]
OPTIONS = ModelOptions.for_timestep(0.005)


def _plain() -> Simulation:
    return Simulation(mode="exact", options=OPTIONS)


def _unmanned(servo: bool = False) -> UnmannedSimulation:
    return UnmannedSimulation(
        CRESCENDO,
        PROTOTYPE,
        mode="exact",
        options=OPTIONS,
        servo=load_shift_servo(CRESCENDO, PROTOTYPE) if servo else None,
    )


def _rolling(sim: Simulation) -> None:
    sim.set_upright(UprightState(speed=4.0, lean=0.05, steer=0.02, lean_rate=0.3, steer_rate=-0.2))


def _lifted(sim: Simulation) -> None:
    _rolling(sim)
    sim.data.qpos[2] += 2.0 * ENGAGE_HEIGHT
    sim.forward()


def _near(sim: Simulation) -> None:
    _rolling(sim)
    sim.data.qpos[2] += 0.5 * ENGAGE_HEIGHT
    sim.forward()


def _flat(sim: Simulation) -> None:
    sim.set_meijaard_state(np.array([0, 0, -0.05, 0, math.radians(88.0), 0, 0, 0, 0]), np.zeros(9))


def _mechanism_moving(sim: Simulation) -> None:
    _rolling(sim)
    assert isinstance(sim, UnmannedSimulation)
    sim.joints.set_positions(inverse_kinematics(sim.mechanism, Pose(0.02, 0.003, 0.1)).as_array())
    sim.joints.set_rates(np.array([1.5, -1.0, 0.2, -0.1]))
    sim.forward()


def _at_limits(sim: Simulation) -> None:
    """Both legs a hair past the ends of their strokes, moving on outwards."""
    _rolling(sim)
    assert isinstance(sim, UnmannedSimulation)
    m, d = sim.model, sim.data
    for name, sign in zip(DELTA_JOINTS, (1.0, -1.0), strict=True):
        joint = m.joint(name)
        low, high = m.jnt_range[joint.id]
        d.qpos[joint.qposadr[0]] = (high if sign > 0 else low) + sign * 1e-4
        d.qvel[joint.dofadr[0]] = sign * 0.05
    sim.forward()


def _servo_driving(sim: Simulation) -> None:
    _mechanism_moving(sim)
    assert isinstance(sim, UnmannedSimulation)
    sim.command(0.6 * load_shift_servo(CRESCENDO, PROTOTYPE).command_range)
    sim.forward()


#: name: (the bicycle, the state it is put in).
CASES: dict[str, tuple[str, Callable[[Simulation], None]]] = {
    "rolling": ("plain", _rolling),
    "near the ground": ("plain", _near),
    "lifted": ("plain", _lifted),
    "lying flat": ("plain", _flat),
    "loop closure": ("unmanned", _mechanism_moving),
    "joint limits": ("unmanned", _at_limits),
    "servo": ("unmanned with servo", _servo_driving),
}
BICYCLES: dict[str, Callable[[], Simulation]] = {
    "plain": _plain,
    "unmanned": _unmanned,
    "unmanned with servo": lambda: _unmanned(servo=True),
}


@cache
def _bicycle(name: str) -> tuple[Simulation, BatchedPhysics, Callable[..., Any]]:
    """(the simulation with MuJoCo's contacts off, its MJX twin, the jitted exact forward):
    one compile per bicycle, shared by its states."""
    sim = BICYCLES[name]()
    sim.model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    physics = BatchedPhysics(sim.model)

    def exact_forward(d: Any) -> tuple[Any, dict[str, Any]]:
        out, found = physics._exact_forward(d)
        return out, dict(found)

    return sim, physics, jax.jit(exact_forward)


def _c(sim: Simulation) -> tuple[np.ndarray, np.ndarray, mujoco.MjData]:
    """(q̈ of the native callback — ``mj_forward`` with it installed —, the unconstrained q̈,
    and the data of that callback-free forward), MuJoCo's own contacts off on all sides."""
    m, d = sim.model, sim.data
    install_native_callback()
    mujoco.mj_forward(m, d)
    qacc = d.qacc.copy()
    free = mujoco.MjData(m)
    free.qpos[:], free.qvel[:], free.ctrl[:], free.time = d.qpos, d.qvel, d.ctrl, d.time
    callback = mujoco.get_mjcb_control()
    mujoco.set_mjcb_control(None)
    try:
        mujoco.mj_forward(m, free)
    finally:
        mujoco.set_mjcb_control(callback)
    return qacc, free.qacc_smooth.copy(), free


def _numpy(sim: Simulation, free: mujoco.MjData) -> np.ndarray:
    """q̈ of :mod:`bikesim.sim.rolling` from the callback-free forward (the simulation's own
    constraint set: its wheels, connects and limits)."""
    rolling: KnifeEdgeConstraints = sim.constraints
    rolling.evaluate(free)
    return rolling.accelerations(free, free.qacc_smooth)


def _force(m: mujoco.MjModel, d: mujoco.MjData, qacc: np.ndarray, qacc_free: np.ndarray) -> np.ndarray:
    """The generalized constraint force M (q̈ − q̈_free)."""
    out = np.zeros(m.nv)
    mujoco.mj_mulM(m, d, out, qacc - qacc_free)
    return out


@pytest.mark.parametrize("case", list(CASES))
def test_c_numpy_and_jax_give_one_constraint_force(case: str) -> None:
    bicycle, state = CASES[case]
    sim, physics, exact_forward = _bicycle(bicycle)
    state(sim)
    c_qacc, qacc_free, free = _c(sim)
    # The servo's efforts are what C wrote into ctrl at the step start: all three use them.
    numpy_qacc = _numpy(sim, free)
    d = physics.put(sim.data)
    if physics.servo is not None:
        d = physics.servo.apply(d)[0]
        np.testing.assert_allclose(np.asarray(d.ctrl), sim.data.ctrl, rtol=0, atol=1e-9)
    d, rolling = exact_forward(d)
    jax_qacc = np.asarray(d.qacc)
    m = sim.model
    forces = {
        name: _force(m, free, q, qacc_free)
        for name, q in (("C", c_qacc), ("numpy", numpy_qacc), ("JAX", jax_qacc))
    }
    scale = max(1.0, float(np.max(np.abs(forces["C"]))))
    for name in ("numpy", "JAX"):
        np.testing.assert_allclose(
            forces[name], forces["C"], rtol=0, atol=TOL * scale, err_msg=f"{name} force"
        )
    for name, q in (("numpy", numpy_qacc), ("JAX", jax_qacc)):
        np.testing.assert_allclose(
            q, c_qacc, rtol=TOL, atol=TOL * max(1.0, float(np.max(np.abs(c_qacc)))), err_msg=name
        )
    engaged = tuple(bool(x) for x in np.asarray(rolling["engaged"]))
    assert engaged == sim.wheels_engaged()
    if case == "lifted" or case == "lying flat":
        assert engaged == (False, False)
    else:
        assert engaged == (True, True)
    if case == "joint limits":  # the limits act: the legs' accelerations are held
        assert np.linalg.norm(forces["C"]) > 1.0


def _run_without_a_compiler(code: str, tmp_path: Path) -> None:
    """Run ``code`` in a process with no C compiler and an empty native cache; it must print
    ``ok`` and leave the cache unmade."""
    env = {**os.environ, "CC": str(tmp_path / "no-compiler"), "BIKESIM_CACHE_DIR": str(tmp_path / "cache")}
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip() == "ok" and not (tmp_path / "cache").exists()


def test_batched_physics_needs_nothing_native(tmp_path: Path) -> None:
    """Built from a saved exact-mode model in a process with no C compiler and an empty cache:
    the layout is read from the model, nothing is compiled or loaded."""
    sim = _unmanned(servo=True)
    model_file = tmp_path / "unmanned.mjb"
    mujoco.mj_saveModel(sim.model, str(model_file), None)
    code = (
        "import jax, mujoco; jax.config.update('jax_enable_x64', True)\n"
        "from bikesim.mjx.physics import BatchedPhysics\n"
        "import bikesim.sim.native.build as build\n"
        f"p = BatchedPhysics(mujoco.MjModel.from_binary_path({str(model_file)!r}))\n"
        "assert p.mode == 'exact' and len(p.layout.limits) == 4 and p.servo is not None\n"
        "assert build.native_library.cache_info().currsize == 0\n"
        "print('ok')\n"
    )
    _run_without_a_compiler(code, tmp_path)


def test_the_batched_env_is_built_without_a_simulation(tmp_path: Path) -> None:
    """``BatchedUnmannedBicycleEnv`` is made from the gymnasium env's build alone: with no C
    compiler, an empty cache and ``Simulation`` made unusable, nothing native is compiled or
    loaded; its model is the gymnasium env's (the steer lock included)."""
    code = (
        "import jax; jax.config.update('jax_enable_x64', True)\n"
        "import bikesim.sim.simulation as simulation\n"
        "def refuse(*args, **kwargs): raise AssertionError('a Simulation was made')\n"
        "simulation.Simulation.__init__ = refuse\n"
        "import bikesim.sim.native.build as build\n"
        "from bikesim.mjx.env import BatchedUnmannedBicycleEnv\n"
        "env = BatchedUnmannedBicycleEnv(mode='exact', lock_steer=True)\n"
        "assert env.physics.mode == 'exact' and env.physics.servo is not None\n"
        "assert build.native_library.cache_info().currsize == 0\n"
        "print('ok')\n"
    )
    _run_without_a_compiler(code, tmp_path)
    from bikesim.envs.unmanned import UnmannedBicycleEnv
    from bikesim.mjx.env import BatchedUnmannedBicycleEnv

    batched = BatchedUnmannedBicycleEnv(mode="exact", lock_steer=True).build.scene.model
    gym_model = UnmannedBicycleEnv(mode="exact", lock_steer=True).sim.model
    for field in ("jnt_stiffness", "dof_damping", "actuator_ctrlrange", "numeric_data", "body_mass"):
        np.testing.assert_array_equal(getattr(batched, field), getattr(gym_model, field), err_msg=field)
