"""The CPU scheduler flag is added to ``XLA_FLAGS`` once, keeping the flags already there."""

from __future__ import annotations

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
