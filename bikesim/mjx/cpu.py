"""JAX's CPU backend: the XLA flag under which large batched steps do not stall.

With XLA:CPU's concurrency-optimized HLO scheduler (its default), a jitted, vmapped bicycle
step of 1024 envs or more did not return on a 2-core machine (jax 0.10.2): every thread
asleep, one pool worker waiting in ``CpuPjRtRawLoadedExecutable::Execute`` for work that no
thread runs (gdb).  Single-threaded Eigen (``--xla_cpu_multi_thread_eigen=false``) and
synchronous dispatch did not avoid it; ``--xla_cpu_enable_concurrency_optimized_scheduler=false``
did in every run since (``docs/mjx.md``).  XLA reads the flags when JAX creates its CPU
backend, so :func:`disable_concurrency_optimized_scheduler` must run before JAX's first
computation.  The flag concerns the CPU backend only.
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
