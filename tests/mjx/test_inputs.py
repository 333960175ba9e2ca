"""The batched environment checks its inputs like the gymnasium one (issue #23 item 6): solver
options named in a ``ValueError``; an action of the wrong shape refused when traced (an (N,)
or (N, 1) array was broadcast to every actuator); a NaN or infinite action, which the
gymnasium env refuses, ends the episode with ``info["invalid_action"]``.  Skipped without the
``mjx`` extra."""

from __future__ import annotations

import pytest

jax = pytest.importorskip("jax")
pytest.importorskip("mujoco.mjx")
jax.config.update("jax_enable_x64", True)

import jax.numpy as jnp  # noqa: E402

from bikesim.mjx.env import BatchedBicycleEnv  # noqa: E402


@pytest.mark.parametrize(
    ("solver", "message"),
    [
        ({"solver_iterations": 0}, r"^solver_iterations: must be None or an integer in \[1, 1000\]"),
        ({"solver_iterations": -1}, r"^solver_iterations: must be None or an integer"),
        ({"solver_iterations": 2.0}, r"^solver_iterations: must be None or an integer"),
        ({"solver_tolerance": float("nan")}, r"^solver_tolerance: must be None or a number in \(0, 1\)"),
        ({"solver_tolerance": 0.0}, r"^solver_tolerance: must be None or a number in \(0, 1\)"),
    ],
)
def test_bad_solver_options_are_named(solver, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        BatchedBicycleEnv(dtype="float64", **solver)


@pytest.fixture(scope="module")
def env() -> BatchedBicycleEnv:
    return BatchedBicycleEnv(dtype="float64")


@pytest.mark.parametrize("shape", [(1,), (3,), (2, 1)])
def test_an_action_of_another_shape_is_refused(env: BatchedBicycleEnv, shape) -> None:
    # Refused before the state is read (as when traced), so no reset is needed.
    with pytest.raises(ValueError, match=r"action: expected shape \(2,\) per env"):
        env.step(None, jnp.zeros(shape))  # type: ignore[arg-type]


@pytest.mark.slow  # compiles the step: minutes on 2 cores
def test_a_non_finite_action_ends_the_episode_and_says_so(env: BatchedBicycleEnv) -> None:
    step = jax.jit(env.step)
    state = env.reset(jax.random.PRNGKey(0))
    good = step(state, jnp.array([1e30, -1e30]))  # finite: clipped, as the gymnasium env clips it
    assert float(good.done) == 0.0 and float(good.info["invalid_action"]) == 0.0
    for bad in ([jnp.inf, 0.0], [0.0, jnp.nan]):
        out = step(state, jnp.array(bad))
        assert float(out.done) == 1.0 and float(out.info["invalid_action"]) == 1.0
        assert bool(jnp.all(jnp.isfinite(out.obs)))
    assert set(state.info) == set(good.info)  # one pytree structure for reset and step
