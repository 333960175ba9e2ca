"""Shared fixtures.  Slow tests carry ``@pytest.mark.slow`` and run with ``-m slow``."""

from __future__ import annotations

import dataclasses
import os

# Headless offscreen rendering for the rgb_array tests (before mujoco is imported).
os.environ.setdefault("MUJOCO_GL", "egl")

import pytest

from bikesim.parameters import BENCHMARK, WhippleParameters


@pytest.fixture(scope="session")
def heavy_front() -> WhippleParameters:
    """A non-benchmark bicycle: front frame twice as heavy, 50 % more trail."""
    return dataclasses.replace(
        BENCHMARK, mH=8.0, IHxx=0.11784, IHyy=0.12, IHzz=0.01416, IHxz=-0.01512, c=0.12
    )


_NATIVE: dict[str, str | None] = {}


def native_unavailable() -> str | None:
    """Why the native callback (the exact mode, the tilt torque) cannot be built here, or None."""
    if "why" not in _NATIVE:
        from bikesim.sim.native import NativeBuildError, native_callback

        try:
            native_callback()
            _NATIVE["why"] = None
        except NativeBuildError as exc:
            _NATIVE["why"] = str(exc)
    return _NATIVE["why"]


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo[None]):  # type: ignore[no-untyped-def]
    """Without a C compiler, a test that fails because the native callback cannot be built is
    reported as skipped, with that reason (the rest of the suite still runs)."""
    outcome = yield
    report = outcome.get_result()
    if report.failed and call.excinfo is not None:
        why = native_unavailable()
        text = str(report.longrepr) + "".join(content for _, content in report.sections)
        if why is not None and ("NativeBuildError" in text or "compile: " in text or "cache: " in text):
            report.outcome = "skipped"
            report.longrepr = (
                str(item.path),
                item.location[1] or 0,
                f"Skipped: needs the native callback: {why}",
            )
