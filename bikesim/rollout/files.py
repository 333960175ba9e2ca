"""Rollouts written to disk: the ``.npz``, its JSON sidecar and the video, together and atomically.

Every output's place is checked before the run; the files are written to temporary files
beside their targets and moved into place last, all or none, recoverably under any signal
(:func:`_atomic_files`, :mod:`bikesim.rollout.commit`).  The
sidecar records the ``.npz``'s SHA-256 (``npz_sha256``), so a pair that does not belong
together can always be told."""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import stat
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from bikesim.rollout.commit import commit, recover, temporary_file
from bikesim.rollout.errors import RolloutInputError
from bikesim.rollout.run import DEFAULT_ENV, DEFAULT_STEPS, RolloutResult, run_rollouts


@contextlib.contextmanager
def _atomic_files(
    paths: Sequence[Path], cancelled: Callable[[], bool] | None = None
) -> Iterator[dict[Path, Path]]:
    """Temporary files beside ``paths``, moved onto them if the block succeeds (one
    :func:`~bikesim.rollout.commit.commit`: all or none, recoverable under any signal) and
    removed if it does not.  First, commits into the same directories that a killed process
    left unfinished are finished or rolled back (:func:`~bikesim.rollout.commit.recover`)."""
    temps: dict[Path, Path] = {}
    try:
        for directory in dict.fromkeys(path.parent for path in paths):
            recover(directory)
        for path in paths:
            temps[path] = temporary_file(path)
        yield temps
        if cancelled is not None and cancelled():  # a termination the run could not see
            raise KeyboardInterrupt
        commit(temps)
    finally:
        for temp in temps.values():
            with contextlib.suppress(FileNotFoundError):
                temp.unlink()


def _write_npz(path: Path, arrays: Mapping[str, np.ndarray]) -> None:
    with open(path, "wb") as f:
        np.savez_compressed(f, **arrays)  # type: ignore[arg-type]
        f.flush()
        os.fsync(f.fileno())


def _write_json(path: Path, payload: Mapping[str, Any]) -> None:
    with open(path, "w", encoding="utf-8") as f:
        json.dump(payload, f, indent=2, allow_nan=False)
        f.write("\n")
        f.flush()
        os.fsync(f.fileno())


def _check_output(path: Path, suffix: str | None, option: str) -> None:
    """``path`` can be written: the suffix, a directory to put it in that we may write, and no
    directory in its place — checked for every output before anything runs."""
    if suffix is not None and path.suffix.lower() != suffix:
        raise RolloutInputError(f"must end in {suffix}, got {str(path)!r}", option)
    parent = path.parent
    if parent.exists() and not parent.is_dir():
        raise RolloutInputError(f"{str(parent)!r} is a file, not a directory", option)
    if not parent.is_dir():
        raise RolloutInputError(f"directory {str(parent)!r} does not exist", option)
    if not os.access(parent, os.W_OK | os.X_OK):
        raise RolloutInputError(f"directory {str(parent)!r} is not writable", option)
    if path.is_dir():
        raise RolloutInputError(f"{str(path)!r} is a directory", option)
    if path.exists() and not _may_replace(path):
        raise RolloutInputError(
            f"{str(path)!r} belongs to another user in a sticky directory: it cannot be replaced", option
        )


def _may_replace(path: Path) -> bool:
    """Whether this process may rename another file onto ``path`` (and ``path`` away): not
    where the directory is sticky and neither it nor the file is ours (root may)."""
    euid = os.geteuid() if hasattr(os, "geteuid") else 0
    parent = path.parent.stat()
    if euid == 0 or not parent.st_mode & stat.S_ISVTX:
        return True
    return euid in (parent.st_uid, path.stat().st_uid)


def write_rollouts(
    out: str | Path,
    env_id: str = DEFAULT_ENV,
    env_kwargs: Mapping[str, Any] | None = None,
    policy: str = "zero",
    episodes: int = 1,
    steps: int = DEFAULT_STEPS,
    seed: int = 0,
    *,
    batch: bool = True,
    video: str | Path | None = None,
    progress: bool = False,
    cancelled: Callable[[], bool] | None = None,
) -> RolloutResult:
    """:func:`run_rollouts`, written to ``out`` (``.npz``), ``out.with_suffix(".json")`` and
    ``video`` (``.mp4``), together: nothing is written unless the whole run succeeds (and
    ``cancelled()``, if given, is false when it ends: a signal handler's flag)."""
    out = Path(out)
    _check_output(out, ".npz", "out")
    video_path = None if video is None else Path(video)
    targets = [out, out.with_suffix(".json")]
    _check_output(targets[1], None, "out")  # the sidecar's place, before anything runs
    if video_path is not None:
        _check_output(video_path, ".mp4", "video")
        if video_path.resolve() in {t.resolve() for t in targets}:
            raise RolloutInputError(f"{str(video_path)!r} is also a data file", "video")
        targets.insert(0, video_path)
    with _atomic_files(targets, cancelled) as temps:
        result = run_rollouts(
            env_id,
            env_kwargs,
            policy,
            episodes,
            steps,
            seed,
            batch=batch,
            video=None if video_path is None else temps[video_path],
            progress=progress,
        )
        result.metadata["npz"] = out.name
        if video_path is not None:
            result.metadata["video"]["file"] = video_path.name
        _write_npz(temps[out], result.arrays)
        result.metadata["npz_sha256"] = hashlib.sha256(temps[out].read_bytes()).hexdigest()
        _write_json(temps[targets[-1]], result.metadata)
    return result
