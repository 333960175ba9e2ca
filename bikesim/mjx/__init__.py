"""The bicycles on MuJoCo's batched engine MJX (``pip install "bikesim[mjx]"``).

* :mod:`~bikesim.mjx.physics` — :class:`BatchedPhysics`: the bicycle model of a C
  simulation on MJX, both contact modes (the exact mode's rolling constraints in JAX,
  :mod:`~bikesim.mjx.rolling`);
* :mod:`~bikesim.mjx.env` — :class:`BatchedBicycleEnv`: ``Bicycle-v0`` as pure
  ``reset(key)`` / ``step(state, action)`` functions to jit and vmap;
* :mod:`~bikesim.mjx.state` — its :class:`State`, field for field Brax's.

``docs/mjx.md`` has the equivalence with the C envs, the float32 drift and the speed.

Importing it adds XLA's ``--xla_cpu_enable_concurrency_optimized_scheduler=false`` to
``XLA_FLAGS`` (:mod:`bikesim.mjx.cpu`: without it, batches of 1024 envs and more can stall
on JAX's CPU backend); XLA reads it when JAX makes its backends, so where JAX computed
something before this import, a ``RuntimeWarning`` says how to set it.  It imports MJX with
stdout held, so that MJX's "Failed to import warp" lines (printed where the optional ``warp``
package is absent) do not reach a command's output.
"""

from __future__ import annotations

import contextlib
import importlib.util
import io
import os
import sys
import warnings
from typing import TYPE_CHECKING

from bikesim._lazy import lazy_exports
from bikesim.mjx.cpu import SCHEDULER_FLAG, disable_concurrency_optimized_scheduler

for _module in ("jax", "mujoco.mjx"):
    try:
        _found = importlib.util.find_spec(_module) is not None
    except ModuleNotFoundError:
        _found = False
    if not _found:
        raise ImportError(f"bikesim.mjx needs {_module}: pip install 'bikesim[mjx]'")


def _set_cpu_scheduler_flag() -> None:
    before = os.environ.get("XLA_FLAGS", "").split()
    disable_concurrency_optimized_scheduler()
    bridge = sys.modules.get("jax._src.xla_bridge")
    if SCHEDULER_FLAG not in before and getattr(bridge, "_backends", None):
        warnings.warn(
            f"bikesim.mjx: JAX made its backends before {SCHEDULER_FLAG} was set; on the CPU, batches of "
            f"1024 envs or more can stall (docs/mjx.md): set XLA_FLAGS={SCHEDULER_FLAG} before JAX's first "
            "computation, or import bikesim.mjx first",
            RuntimeWarning,
            stacklevel=3,
        )


#: What MJX 4.2 prints on import where the optional ``warp`` package is absent
#: (``mujoco/mjx/warp/__init__.py``: a bare ``print`` to stdout, where ``--json`` output goes).
WARP_ABSENT_LINES = ("Failed to import warp:", "Failed to import mujoco_warp:")


def _import_mjx_quietly() -> None:
    """Import ``mujoco.mjx`` once with stdout held: the lines of :data:`WARP_ABSENT_LINES` are
    dropped (nothing here uses Warp), anything else MJX prints is passed on."""
    held = io.StringIO()
    with contextlib.redirect_stdout(held):
        import mujoco.mjx  # noqa: F401
    for line in held.getvalue().splitlines():
        if not line.startswith(WARP_ABSENT_LINES):
            print(line)


_set_cpu_scheduler_flag()
_import_mjx_quietly()

_EXPORTS = {
    "BatchedPhysics": "physics",
    "BatchedBicycleEnv": "env",
    "State": "state",
    "PipelineState": "state",
}
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
__all__ = ["BatchedBicycleEnv", "BatchedPhysics", "PipelineState", "State"]

if TYPE_CHECKING:
    from bikesim.mjx.env import BatchedBicycleEnv
    from bikesim.mjx.physics import BatchedPhysics
    from bikesim.mjx.state import PipelineState, State
