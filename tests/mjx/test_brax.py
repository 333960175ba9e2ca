"""The Brax adapter: actions in [-1, 1] mapped to the box, states converted field for field.

Skipped without Brax (extra ``mjx-rl``)."""

from __future__ import annotations

import numpy as np
import pytest

jax = pytest.importorskip("jax")
pytest.importorskip("brax")

from bikesim.mjx.brax import BraxBicycleEnv, from_brax, scale_action  # noqa: E402


def test_scale_action_maps_the_unit_box_onto_the_action_box() -> None:
    low, high = np.array([-50.0, -20.0]), np.array([50.0, 20.0])
    assert np.array_equal(scale_action(np.array([-1.0, -1.0]), low, high), low)
    assert np.array_equal(scale_action(np.array([1.0, 1.0]), low, high), high)
    assert np.array_equal(scale_action(np.array([0.0, 0.5]), low, high), [0.0, 10.0])


@pytest.mark.slow
def test_brax_step_is_the_batched_step_with_scaled_actions() -> None:
    env = BraxBicycleEnv(task="balance", target_speed=3.0)
    state = jax.jit(env.reset)(jax.random.PRNGKey(1))
    unit = np.array([0.2, -0.4])
    stepped = jax.jit(env.step)(state, unit)
    direct = jax.jit(env.env.step)(from_brax(state), env.scale(unit))
    assert np.allclose(np.asarray(stepped.obs), np.asarray(direct.obs), rtol=0, atol=1e-6)
    assert float(stepped.reward) == pytest.approx(float(direct.reward), abs=1e-6)
