"""JAX's CPU backend: the XLA flag under which large batched steps do not stall.

A jitted, vmapped bicycle step of 1024 envs or more can hang on JAX's CPU backend (jax
0.10.2, a 2-core machine): every thread asleep, one pool worker waiting in
``CpuPjRtRawLoadedExecutable::Execute`` for work that no thread runs (gdb).  It is a race;
XLA's defaults, single-threaded Eigen and synchronous dispatch each stalled in some runs,
``--xla_cpu_enable_concurrency_optimized_scheduler=false`` in none
(``docs/results/mjx_cpu_stall.md``, ``docs/mjx.md``).  XLA reads the flags when JAX creates
its CPU backend, so :func:`disable_concurrency_optimized_scheduler` must run before JAX's
first computation.  The flag concerns the CPU backend only.
"""

from __future__ import annotations

import os
from collections.abc import MutableMapping

#: The flag, as ``XLA_FLAGS`` takes it.
SCHEDULER_FLAG = "--xla_cpu_enable_concurrency_optimized_scheduler=false"


def disable_concurrency_optimized_scheduler(environ: MutableMapping[str, str] = os.environ) -> str:
    """Add :data:`SCHEDULER_FLAG` to ``environ["XLA_FLAGS"]`` (once) and return the flags."""
    flags = environ.get("XLA_FLAGS", "")
    if SCHEDULER_FLAG not in flags.split():
        flags = f"{flags} {SCHEDULER_FLAG}".strip()
        environ["XLA_FLAGS"] = flags
    return flags
