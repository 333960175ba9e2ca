"""The bicycles on MuJoCo's batched engine MJX (``pip install "bikesim[mjx]"``).

* :mod:`~bikesim.mjx.physics` — :class:`BatchedPhysics`: the bicycle model of a C
  simulation on MJX, both contact modes (the exact mode's rolling constraints in JAX,
  :mod:`~bikesim.mjx.rolling`);
* :mod:`~bikesim.mjx.env` — :class:`BatchedBicycleEnv`: ``Bicycle-v0`` as pure
  ``reset(key)`` / ``step(state, action)`` functions to jit and vmap;
* :mod:`~bikesim.mjx.state` — its :class:`State`, field for field Brax's.

``docs/mjx.md`` has the equivalence with the C envs, the float32 drift and the speed.
"""

from __future__ import annotations

import importlib.util
from typing import TYPE_CHECKING

from bikesim._lazy import lazy_exports

for _module in ("jax", "mujoco.mjx"):
    try:
        _found = importlib.util.find_spec(_module) is not None
    except ModuleNotFoundError:
        _found = False
    if not _found:
        raise ImportError(f"bikesim.mjx needs {_module}: pip install 'bikesim[mjx]'")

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
