"""The batched MJX environment equals the gymnasium one (float64, CPU).

For both bicycles (the unmanned one as ``UnmannedBicycle-v1``, load position, and ``-v0``, tilt
torque), each task and contact mode (in the default suite the plain bicycle's
exact mode; the rest, the fast mode's 80 physics steps per control step among them, in the
slow suite), 8 seeded episodes of 200 control steps with the same seeded actions: the
observations, rewards and terminations of ``BatchedBicycleEnv`` (jit and vmap over the 8)
equal the gymnasium env's to 1e-9, from its reset states (:mod:`bikesim.mjx.equivalence`).
The unmanned bicycle's fast mode is compared with both Newton solvers at 1e-14: at the
model's 1e-10 its stiff loop closure lets a solver stop land an iteration apart in a few
steps (measured 3.2e-8; ``docs/mjx.md``).  Skipped without the ``mjx`` extra.
"""

from __future__ import annotations

import numpy as np
import pytest

jax = pytest.importorskip("jax")
pytest.importorskip("mujoco.mjx")
jax.config.update("jax_enable_x64", True)

from bikesim.mjx.env import BatchedBicycleEnv  # noqa: E402
from bikesim.mjx.equivalence import BICYCLES, compare_envs  # noqa: E402
from bikesim.states import UprightState  # noqa: E402

#: The bound of the issue; measured: ~1e-13, ~1e-11 for the unmanned bicycle (v1's fast mode over
#: 50 control steps).
TOLERANCE = 1e-9
#: Both engines' Newton tolerance for the unmanned bicycle's fast mode.
UNMANNED_FAST_SOLVER_TOLERANCE = 1e-14

CASES = [
    ("plain", "exact", "balance"),
    ("plain", "exact", "heading"),
    ("plain", "exact", "path"),
    *(
        pytest.param(bicycle, mode, task, marks=pytest.mark.slow)
        for bicycle, mode, task in (
            ("plain", "fast", "balance"),
            ("plain", "fast", "heading"),
            ("plain", "fast", "path"),
            ("unmanned", "exact", "balance"),
            ("unmanned", "exact", "heading"),
            ("unmanned", "exact", "path"),
            ("unmanned", "fast", "balance"),
            ("unmanned", "fast", "heading"),
            ("unmanned-v0", "exact", "balance"),
            ("unmanned-v0", "fast", "balance"),
        )
    ),
]


@pytest.mark.parametrize(("bicycle", "mode", "task"), CASES)
def test_batched_env_equals_gymnasium(bicycle: str, mode: str, task: str) -> None:
    solver = UNMANNED_FAST_SOLVER_TOLERANCE if bicycle.startswith("unmanned") and mode == "fast" else None
    # v1's random load positions at 5 m/s make its fast-mode episodes unstable: the soft solve's
    # 1e-14 differences grow ≈ 4 s⁻¹ (4.1e-11 after 50 control steps, 2.7e-9 after 100;
    # docs/mjx.md), so its fast mode is compared over the first 50.
    steps = 50 if (bicycle, mode) == ("unmanned", "fast") else 200
    agreement = compare_envs(bicycle, mode, task, seeds=8, steps=steps, solver_tolerance=solver)
    assert agreement.max_obs_error <= TOLERANCE
    assert agreement.max_reward_error <= TOLERANCE
    assert agreement.termination_differs == 0


def test_terminations_agree_step_for_step() -> None:
    """Full-range random torques at 3 m/s: episodes fall, at the same step in both.  A falling
    bicycle amplifies round-off exponentially (measured: 1.4e-7 in the observations by the
    fall), so the bound here is 1e-6."""
    agreement = compare_envs("plain", "exact", "balance", seeds=8, steps=200, amplitude=1.0, target_speed=3.0)
    assert agreement.terminated >= 4
    assert agreement.termination_differs == 0
    assert agreement.max_obs_error <= 1e-6


@pytest.mark.parametrize("bicycle", ["plain", pytest.param("unmanned", marks=pytest.mark.slow)])
def test_reset_is_on_the_rolling_constraints(bicycle: str) -> None:
    """The JAX upright state (Newton for pitch and height, the dependent rates) equals
    ``Simulation.set_upright``'s, and a reset draws within the gymnasium env's noise box."""
    gym_class, batched_class = BICYCLES[bicycle]
    batched = batched_class(mode="exact", task="balance", target_speed=4.0)
    sim = gym_class(mode="exact", task="balance", target_speed=4.0).sim
    upright = jax.jit(batched.physics.upright)
    rng = np.random.default_rng(3)
    for _ in range(4):
        draw = rng.uniform(-1, 1, 5) * (2, 0.3, 0.3, 1, 1) + (4, 0, 0, 0, 0)
        speed, lean, steer, lean_rate, steer_rate = draw.tolist()
        sim.set_upright(UprightState(speed, lean, steer, lean_rate, steer_rate))
        d = upright(speed, lean, steer, lean_rate, steer_rate)
        assert np.max(np.abs(np.asarray(d.qpos) - sim.data.qpos)) < 1e-12
        assert np.max(np.abs(np.asarray(d.qvel) - sim.data.qvel)) < 1e-11
    states = jax.jit(jax.vmap(batched.reset))(jax.random.split(jax.random.PRNGKey(0), 16))
    speed_error = np.asarray(states.obs)[:, 5]
    assert np.all(np.abs(speed_error) <= 0.1) and np.std(speed_error) > 0.01
    assert np.all(np.abs(np.asarray(states.obs)[:, 0]) <= 0.02)


def test_dtype_must_match_jax() -> None:
    with pytest.raises(ValueError, match="dtype: float32 needs 64-bit JAX off"):
        BatchedBicycleEnv(dtype="float32")
    with pytest.raises(ValueError, match="render_mode: the batched environment does not render"):
        BatchedBicycleEnv(render_mode="rgb_array")


def test_what_the_batched_env_does_not_do_is_refused() -> None:
    """Pushes, the cargo and raw efforts are not in the batched step: refused, not ignored."""
    from bikesim.mjx.env import BatchedUnmannedBicycleEnv

    with pytest.raises(ValueError, match="pushes: the batched environment does not apply"):
        BatchedBicycleEnv(pushes={"impulse": 1.0, "interval": 1.0})
    with pytest.raises(ValueError, match="cargo: the batched environment does not place"):
        BatchedUnmannedBicycleEnv(cargo={"mass": 5.0})
    with pytest.raises(ValueError, match="mechanism_action: the batched environment needs a servo"):
        BatchedUnmannedBicycleEnv(mechanism_action="efforts")
