"""The CPU scheduler flag is added to ``XLA_FLAGS`` once, keeping the flags already there, and
by ``import bikesim.mjx`` itself (or a warning says how to set it)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("jax")

from bikesim.mjx.cpu import SCHEDULER_FLAG, disable_concurrency_optimized_scheduler


def test_flag_is_added_once_beside_the_users_flags() -> None:
    environ = {"XLA_FLAGS": "--xla_cpu_enable_fast_math=false"}
    flags = disable_concurrency_optimized_scheduler(environ)
    assert flags == f"--xla_cpu_enable_fast_math=false {SCHEDULER_FLAG}" == environ["XLA_FLAGS"]
    assert disable_concurrency_optimized_scheduler(environ) == flags
    empty: dict[str, str] = {}
    assert disable_concurrency_optimized_scheduler(empty) == SCHEDULER_FLAG == empty["XLA_FLAGS"]


def _python(code: str) -> subprocess.CompletedProcess[str]:
    env = {k: v for k, v in os.environ.items() if k != "XLA_FLAGS"}
    env["PYTHONPATH"] = str(Path(__file__).resolve().parents[2])
    return subprocess.run(
        [sys.executable, "-W", "error", "-c", code], env=env, capture_output=True, text=True
    )


def test_importing_bikesim_mjx_sets_the_flag_before_jax_computes() -> None:
    done = _python("import os, jax; import bikesim.mjx; print(os.environ['XLA_FLAGS'])")
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.split() == [SCHEDULER_FLAG]


def test_importing_it_after_jax_computed_says_how_to_set_it() -> None:
    done = _python("import jax.numpy as jnp; jnp.zeros(1) + 1; import bikesim.mjx")
    assert done.returncode != 0 and "RuntimeWarning" in done.stderr
    assert f"set XLA_FLAGS={SCHEDULER_FLAG} before JAX's first computation" in done.stderr


def test_importing_it_prints_nothing() -> None:
    """MJX's "Failed to import warp" lines (stdout, where ``--json`` goes) are held back."""
    done = _python("import bikesim.mjx.physics, bikesim.mjx.env")
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout == ""
    assert "warp" not in done.stderr.lower()


def test_the_mjx_extra_pins_mujoco_and_mujoco_mjx_to_one_version() -> None:
    import tomllib

    pyproject = tomllib.loads((Path(__file__).resolve().parents[2] / "pyproject.toml").read_text())
    pins = dict(r.split("==") for r in pyproject["project"]["optional-dependencies"]["mjx"] if "==" in r)
    assert pins["mujoco"] == pins["mujoco-mjx"]
    from importlib.metadata import version

    assert version("mujoco") == version("mujoco-mjx"), "mujoco and mujoco-mjx installed at two versions"
