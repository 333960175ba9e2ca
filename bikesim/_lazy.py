"""Package namespaces whose names are imported from their submodules on first use (PEP 562).

``import bikesim.sim`` must not import mujoco for a caller that wants only
:mod:`bikesim.sim.modes`, nor ``import bikesim.envs`` gymnasium for one that wants only the
task specification; their ``__init__`` modules list what they export and where it lives,
and the submodule is imported when a name is first looked up.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Mapping
from typing import Any


def lazy_exports(
    package: str, exports: Mapping[str, str]
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """``(__getattr__, __dir__)`` for ``package``: ``exports`` maps each name to the submodule
    (relative to ``package``) that defines it; a looked-up name is cached in the package."""

    def __getattr__(name: str) -> Any:
        module = exports.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(f"{package}.{module}"), name)
        setattr(sys.modules[package], name, value)
        return value

    def __dir__() -> list[str]:
        return sorted(set(exports) | set(vars(sys.modules[package])))

    return __getattr__, __dir__
