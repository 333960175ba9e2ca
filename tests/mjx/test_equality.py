"""The unmanned bicycle's loop closure on MJX has MuJoCo C's reference acceleration.

MuJoCo C subtracts J̇v from a connect's reference acceleration; MJX (4.1, 4.2) does not, and
:class:`bikesim.mjx.equality.ConnectBias` adds it.  At a state where the mechanism moves
fast, MJX's connect rows and its constrained acceleration equal C's ``mj_forward``.
Skipped without the ``mjx`` extra.
"""

from __future__ import annotations

import numpy as np
import pytest

jax = pytest.importorskip("jax")
pytest.importorskip("mujoco.mjx")
jax.config.update("jax_enable_x64", True)

import mujoco  # noqa: E402
from mujoco import mjx  # noqa: E402

from bikesim.mjx.physics import BatchedPhysics  # noqa: E402
from bikesim.sim import UnmannedSimulation  # noqa: E402
from bikesim.states import UprightState  # noqa: E402


def test_connect_rows_equal_mujoco_c() -> None:
    sim = UnmannedSimulation(mode="fast")
    sim.set_upright(UprightState(speed=5.0, lean=0.05, steer=0.02, lean_rate=0.3, steer_rate=-0.2))
    m, d = sim.model, sim.data
    dofs = [m.jnt_dofadr[m.joint(name).id] for name in ("psi1", "psi2", "delta1", "delta2", "platform_hinge")]
    d.qvel[dofs] = np.random.default_rng(5).uniform(-2.0, 2.0, len(dofs))  # rad/s, m/s
    mujoco.mj_forward(m, d)
    rows = d.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY
    assert rows.sum() == 3  # the one connect

    physics = BatchedPhysics(sim.model)
    data = physics.put(d)
    got = jax.jit(physics.forward)(data)
    without = jax.jit(lambda x: mjx.forward(physics.model, x))(data)
    aref, aref_without = (np.asarray(x._impl.efc_aref)[:3] for x in (got, without))
    # Round-off: the rows' stiffness (4e6 s⁻²) times that of a position difference (1e-16 m).
    assert np.max(np.abs(aref - d.efc_aref[rows])) < 1e-8
    assert np.max(np.abs(aref_without - d.efc_aref[rows])) > 1e-2  # the term is there to be missed
    # The solver stops at its tolerance in each engine: the accelerations agree to its noise.
    assert np.max(np.abs(np.asarray(got.qacc) - d.qacc)) < 1e-7 * np.max(np.abs(d.qacc))
