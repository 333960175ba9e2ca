"""SIGTERM for the command line: the run ends as Ctrl-C ends it, through the ``finally`` blocks
that remove temporary files, and the exit status says so (128 + the signal)."""

from __future__ import annotations

#: The signals that ended the run, if any (a SIGTERM that lands inside an extension module's
#: import surfaces as an ``ImportError``, which a caller may swallow: the flag remains).
TERMINATED: list[int] = []


def terminate(signum: int, _frame: object) -> None:
    """The SIGTERM handler: record the signal and raise ``SystemExit(128 + signum)``."""
    TERMINATED.append(signum)
    raise SystemExit(128 + signum)


def terminated() -> bool:
    """Whether a termination signal arrived during this run."""
    return bool(TERMINATED)
