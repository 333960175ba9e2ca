"""Reading the small files a user hands the package (parameter sets, a trained policy's JSON):
only regular files, and only up to a size — so that ``/dev/zero`` is refused at once instead of
filling the memory, and a FIFO is refused instead of blocking forever."""

from __future__ import annotations

import os
import stat
from pathlib import Path

#: Largest parameter or policy-metadata file read [bytes] (the largest shipped one is ~3 kB).
MAX_TEXT_FILE = 1 << 20


class InputFileError(ValueError):
    """A file that is not a regular file, too large, unreadable or not UTF-8 (one line, naming it)."""


def read_small_text(path: str | Path, what: str, limit: int = MAX_TEXT_FILE) -> str:
    """The UTF-8 text of the regular file ``path`` of at most ``limit`` bytes; ``what`` names it
    in the message of the :class:`InputFileError` otherwise."""
    path = Path(path)
    try:
        # O_NONBLOCK: opening a FIFO with no writer returns at once (it is refused below).
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as exc:
        raise InputFileError(f"{path}: cannot read {what} ({exc.strerror})") from None
    with os.fdopen(fd, "rb") as f:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            raise InputFileError(f"{path}: {what} must be a regular file")
        try:
            data = f.read(limit + 1)
        except OSError as exc:
            raise InputFileError(f"{path}: cannot read {what} ({exc.strerror})") from None
    if len(data) > limit:
        raise InputFileError(f"{path}: {what} is larger than {limit} bytes")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputFileError(
            f"{path.name}: {what} is not UTF-8 text ({exc.reason} at byte {exc.start})"
        ) from None
