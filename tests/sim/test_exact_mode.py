"""The exact mode at big steps (issue #11): falls, the frame on the floor, wheels released
lying flat or lifted, one-sided wheel contacts, the mechanism's joint limits — no divergence,
and the native active set equal to its Python mirror."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from bikesim.model import ModelOptions, build_scene_spec, names
from bikesim.model.bicycle import FRAME_CONTYPE
from bikesim.parameters import BENCHMARK
from bikesim.sim import Simulation, UprightState
from bikesim.sim.rolling import ENGAGE_HEIGHT, KnifeEdgeConstraints

#: Starts from which the benchmark bicycle falls over: below its weave speed (4.29 m/s), and
#: released at a lean too large to recover from.
FALLS = {
    "3 m/s kick": UprightState(speed=3.0, lean_rate=0.5),
    "30 deg release": UprightState(speed=5.0, lean=math.radians(30.0)),
}


def _exact(timestep: float, unilateral: bool = False) -> Simulation:
    return Simulation(mode="exact", options=ModelOptions.for_timestep(timestep), unilateral=unilateral)


@pytest.mark.parametrize("timestep", [0.005, 0.01])
@pytest.mark.parametrize("unilateral", [False, True])
@pytest.mark.parametrize("start", list(FALLS))
def test_a_fall_ends_with_the_bicycle_lying_on_the_floor(
    start: str, timestep: float, unilateral: bool
) -> None:
    """10 s uncontrolled: the bicycle falls, its frame meets the floor through MuJoCo's
    contacts and stays there (no divergence, nothing passes through the floor)."""
    sim = _exact(timestep, unilateral)
    run = sim.run(FALLS[start], 10.0, 0.01, fall_lean=None)
    assert np.all(np.isfinite(run.lean))
    assert np.max(np.abs(run.lean)) < math.pi / 2 + 0.05  # never through the floor
    landed = int(np.argmax(np.abs(run.lean) > 1.2))  # the first sample lying down
    assert 0 < landed < 800
    assert np.all(np.abs(run.lean[landed:]) > 0.8)  # and it stays down (a bounce aside)
    # Lying there, the frame's soft contacts only take energy out (no kick, no blow-up).
    assert np.all(np.diff(run.energy[landed + 100 :]) < 0.5)
    assert run.energy[-1] < run.energy[landed + 100]
    m, d = sim.model, sim.data
    frame = (m.geom_contype & FRAME_CONTYPE) != 0
    sim.forward()
    assert d.ncon > 0 and frame[d.contact.geom[: d.ncon]].any()  # the frame on the floor


def _python_accelerations(sim: Simulation) -> np.ndarray:
    """q̈ of ``sim``'s state from bikesim.sim.rolling on a model without the callback."""
    m = build_scene_spec(BENCHMARK).compile()
    m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    d = mujoco.MjData(m)
    d.qpos[:], d.qvel[:], d.ctrl[:] = sim.data.qpos, sim.data.qvel, sim.data.ctrl
    mujoco.mj_forward(m, d)
    python = KnifeEdgeConstraints(m, sim.constraints.tau, unilateral=sim.constraints.unilateral)
    python.evaluate(d)
    return python.accelerations(d, d.qacc_smooth)


def _lift(sim: Simulation, height: float) -> None:
    sim.data.qpos[2] += height
    sim.forward()


def _lay_flat(sim: Simulation, _: float) -> None:
    sim.set_meijaard_state(np.array([0, 0, -0.05, 0, math.radians(88.0), 0, 0, 0, 0]), np.zeros(9))


@pytest.mark.parametrize(
    ("change", "amount", "engaged"),
    [
        (_lift, 0.5 * ENGAGE_HEIGHT, (True, True)),
        (_lift, 2.0 * ENGAGE_HEIGHT, (False, False)),
        (_lay_flat, 0.0, (False, False)),
    ],
)
def test_native_active_set_equals_the_python_mirror(change: object, amount: float, engaged: tuple) -> None:
    """Wheels near the ground stay engaged, lifted or lying flat are released — the C
    callback and bikesim.sim.rolling agree on which, and on q̈."""
    sim = _exact(0.005)
    # MuJoCo's contacts off on both sides: lying flat, the frame would be in the floor.
    sim.model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    sim.set_upright(UprightState(speed=4.0, lean_rate=0.3))
    change(sim, amount)  # type: ignore[operator]
    assert sim.wheels_engaged() == engaged
    mujoco.mj_forward(sim.model, sim.data)
    np.testing.assert_allclose(sim.data.qacc, _python_accelerations(sim), rtol=1e-10, atol=1e-10)


def test_unilateral_contact_releases_a_wheel_the_ground_would_pull() -> None:
    """With ``unilateral=True`` a wheel whose normal force would pull it down is released:
    here a front wheel moving up fast (feedback demands a downward pull); bilateral keeps it."""
    states = {}
    for unilateral in (False, True):
        sim = _exact(0.005, unilateral)
        sim.set_upright(UprightState(speed=4.0))
        # Pitch the front up at 3 rad/s about the rear contact: the front contact rises.
        frame = sim.data.xmat[sim.model.body(names.REAR_FRAME).id].reshape(3, 3)
        sim.data.qvel[3:6] += frame.T @ [0, -3.0, 0]
        sim.forward()
        states[unilateral] = sim.data.qacc.copy()
        np.testing.assert_allclose(sim.data.qacc, _python_accelerations(sim), rtol=1e-10, atol=1e-10)
    assert not np.allclose(states[False], states[True])


def test_mechanism_joint_limits_hold_in_the_exact_mode() -> None:
    """The mechanism's joint ranges are one-sided rows of the callback's solve (MuJoCo's own
    limits are off in the exact mode): a leg pushed out runs into the end of its stroke,
    overshoots by its approach speed × the feedback time constant, and is then held there
    exactly; the rows let go when the push reverses."""
    from bikesim.mechanism import MechanismParameters
    from bikesim.model.unmanned import DELTA_JOINTS
    from bikesim.sim.unmanned import UnmannedSimulation

    mech = MechanismParameters()
    sim = UnmannedSimulation(mechanism=mech, mode="exact", options=ModelOptions.for_timestep(0.005))
    assert len(sim.constraints.limits) == 4
    sim.set_upright(UprightState(speed=4.0))
    q = sim.model.joint(DELTA_JOINTS[0]).qposadr[0]
    reached = -math.inf
    for _ in range(200):
        sim.joints.apply(np.array([0.0, 0.0, 20.0, -20.0]))
        sim.step()
        reached = max(reached, float(sim.data.qpos[q]))
    assert mech.stroke < reached < mech.stroke + 0.01
    assert sim.data.qpos[q] == pytest.approx(mech.stroke, abs=1e-9)
    for _ in range(100):
        sim.joints.apply(np.array([0.0, 0.0, -20.0, 20.0]))
        sim.step()
    assert sim.data.qpos[q] < mech.stroke - 0.01
