"""The reference's compiled state derivative (``bikesim/reference/native/whipple.c``) against its
numpy formulas, which are the definition: equal to 1e-12 over random states, torques and
parameter sets; without a C compiler the reference falls back to the formulas."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from bikesim.mechanism import MECHANISM_PRESETS
from bikesim.mechanism.parameters import PROTOTYPE, MechanismParameters
from bikesim.parameters import resolve_parameters
from bikesim.reference import compiled
from bikesim.reference.nonlinear import Torques, WhippleModel
from bikesim.reference.unmanned_dynamics import UnmannedBicycleModel

needs_cc = pytest.mark.skipif(
    shutil.which("cc") is None and shutil.which("gcc") is None, reason="no C compiler"
)


def _random_states(model: WhippleModel, rng: np.random.Generator, n: int) -> list[tuple]:
    states = []
    while len(states) < n:
        psi, phi, delta = rng.uniform(-np.pi, np.pi), rng.uniform(-0.6, 0.6), rng.uniform(-1.0, 1.0)
        guess = np.array(
            [*rng.uniform(-5, 5, 2), 0.0, psi, phi, 0.0, delta, *rng.uniform(-9, 9, 2), 0.0, 0.0]
        )
        try:
            q = model.complete(guess)
        except ValueError:  # no pitch puts both wheels down: not a state of the model
            continue
        u = rng.uniform(-1, 1, 3) * (3.0, 5.0, 40.0)
        torques = Torques(*rng.uniform(-1, 1, 3) * (5.0, 5.0, 20.0))
        states.append((q, u, torques))
    return states


@needs_cc
@pytest.mark.parametrize("params", ["benchmark", "crescendo"])
def test_the_compiled_derivative_equals_the_formulas(params: str) -> None:
    model = WhippleModel(resolve_parameters(params))
    model.state_derivative(*_random_states(model, np.random.default_rng(0), 1)[0])
    assert isinstance(model.compiled, compiled.CompiledWhipple)
    worst = 0.0
    for q, u, torques in _random_states(model, np.random.default_rng(7), 300):
        qd, qdd = model.state_derivative(q, u, torques)
        qd_ref, qdd_ref = model.state_derivative_numpy(q, u, torques)
        np.testing.assert_allclose(qd, qd_ref, rtol=0, atol=1e-12 * max(1.0, np.abs(qd_ref).max()))
        np.testing.assert_allclose(qdd, qdd_ref, rtol=0, atol=1e-12 * max(1.0, np.abs(qdd_ref).max()))
        worst = max(worst, float(np.abs(qdd - qdd_ref).max() / max(1.0, np.abs(qdd_ref).max())))
    assert worst > 0.0  # two computations, not one: they differ by round-off


@needs_cc
@pytest.mark.parametrize("params", ["benchmark", "crescendo"])
def test_the_compiled_completion_and_sample_equal_the_formulas(params: str) -> None:
    """``complete`` (the pitch by Newton, the contact angles) and ``sample_state`` (q̇, the
    energies, the constraint residuals); where the formulas find no pitch, neither does C."""
    model = WhippleModel(resolve_parameters(params))
    rng = np.random.default_rng(5)
    for _ in range(300):
        guess = np.array([1.0, 2.0, 0.0, rng.uniform(-3, 3), rng.uniform(-1.2, 1.2), 0.0,
                          rng.uniform(-1.5, 1.5), 1.0, 2.0, 0.0, 0.0])  # fmt: skip
        try:
            expected = model.complete_numpy(guess, 0.0)
        except ValueError:
            with pytest.raises(ValueError, match="^no pitch angle"):
                model.complete(guess, 0.0)
            continue
        q = model.complete(guess, 0.0)
        np.testing.assert_allclose(q, expected, rtol=0, atol=1e-12)
        u = rng.uniform(-1, 1, 3) * (2.0, 3.0, 30.0)
        compiled_sample = model.sample_state(q, u)
        kept, model.compiled = model.compiled, None  # the formulas' path
        formulas = model.sample_state(q, u)
        model.compiled = kept
        np.testing.assert_allclose(compiled_sample[0], formulas[0], rtol=0, atol=1e-12 * 30)
        for got, want in zip(compiled_sample[1:], formulas[1:], strict=True):
            assert abs(got - want) <= 1e-12 * max(1.0, abs(want))
    assert isinstance(model.compiled, compiled.CompiledWhipple)


@needs_cc
@pytest.mark.parametrize("mechanism", [PROTOTYPE, MECHANISM_PRESETS["light-4kg"]], ids=["prototype", "4kg"])
def test_the_compiled_unmanned_derivative_equals_the_formulas(mechanism: MechanismParameters) -> None:
    """18 coordinates: the bicycle, the mechanism's joints and platform pose (closed by inverse
    kinematics), the contact angles; random rates, torques and the four efforts."""
    model = UnmannedBicycleModel(resolve_parameters("crescendo"), mechanism)
    rng = np.random.default_rng(11)
    for _ in range(100):
        q = np.zeros(18)
        q[3], q[4], q[6] = rng.uniform(-np.pi, np.pi), rng.uniform(-0.5, 0.5), rng.uniform(-0.8, 0.8)
        q[7:9] = rng.uniform(-9, 9, 2)
        q[13:16] = rng.uniform(-1, 1, 3) * (0.1, 0.02, 0.2)  # the platform pose u, w, B
        q = model.complete(q)
        u = rng.uniform(-1, 1, 6) * (2.0, 3.0, 30.0, 0.3, 0.1, 1.0)
        torques, efforts = Torques(*rng.uniform(-1, 1, 3) * 5.0), rng.uniform(-30, 30, 4)
        qd, qdd = model.state_derivative(q, u, torques, efforts)
        qd_ref, qdd_ref = model.state_derivative_numpy(q, u, torques, efforts)
        np.testing.assert_allclose(qd, qd_ref, rtol=0, atol=1e-12 * max(1.0, np.abs(qd_ref).max()))
        np.testing.assert_allclose(qdd, qdd_ref, rtol=0, atol=1e-12 * max(1.0, np.abs(qdd_ref).max()))
    assert isinstance(model.compiled, compiled.CompiledDerivative)


@needs_cc
def test_the_outputs_are_fresh_arrays_and_bad_shapes_are_refused() -> None:
    model = WhippleModel(resolve_parameters("benchmark"))
    (q, u, _), (q2, u2, _) = _random_states(model, np.random.default_rng(1), 2)
    _, qdd = model.state_derivative(q, u)
    again = model.state_derivative(q2, u2)
    assert not np.shares_memory(qdd, again[1])
    np.testing.assert_array_equal(model.state_derivative(q, u)[1], qdd)  # the first kept
    with pytest.raises(ValueError, match="^state: 11 coordinates and 3 speeds"):
        model.state_derivative(q[:9], u)


@needs_cc
@pytest.mark.parametrize("damage", ["truncated", "zeroed"])
def test_a_damaged_cached_library_is_rebuilt_before_it_is_loaded(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, damage: str
) -> None:
    monkeypatch.setenv("BIKESIM_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv("CC", raising=False)
    target = compiled.library_path()
    good = target.read_bytes()
    target.write_bytes(good[: len(good) // 2] if damage == "truncated" else bytes(len(good)))
    assert compiled.library_path() == target
    assert target.read_bytes() == good  # rebuilt (its digest did not match) before any load
    assert compiled.library.__wrapped__() is not None


def test_without_a_compiler_the_formulas_run(tmp_path: Path) -> None:
    code = (
        "import numpy as np\n"
        "from bikesim.parameters import BENCHMARK\n"
        "from bikesim.reference.nonlinear import WhippleModel\n"
        "m = WhippleModel(BENCHMARK)\n"
        "q = m.complete(np.array([0, 0, 0, 0.2, 0.1, 0, 0.3, 0, 0, 0, 0.0]))\n"
        "qd, qdd = m.state_derivative(q, np.array([0.1, 0.2, -15.0]))\n"
        "assert m.compiled is None\n"
        "assert np.array_equal(qdd, m.state_derivative_numpy(q, np.array([0.1, 0.2, -15.0]))[1])\n"
        "print('ok')\n"
    )
    env = {**os.environ, "CC": str(tmp_path / "no-compiler"), "BIKESIM_CACHE_DIR": str(tmp_path / "cache")}
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip() == "ok"
