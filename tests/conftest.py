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
