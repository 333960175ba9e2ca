"""Rollouts written to disk: the ``.npz``, its JSON sidecar and the video, each atomically."""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from bikesim.rollout.errors import RolloutInputError
from bikesim.rollout.run import DEFAULT_ENV, DEFAULT_STEPS, RolloutResult, run_rollouts


@contextlib.contextmanager
def _atomic_files(paths: Sequence[Path]) -> Iterator[dict[Path, Path]]:
    """Temporary files beside ``paths``, moved onto them (``os.replace``) if the block
    succeeds and removed if it does not."""
    temps: dict[Path, Path] = {}
    try:
        umask = os.umask(0)
        os.umask(umask)
        for path in paths:
            fd, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=f".tmp{path.suffix}")
            os.close(fd)
            os.chmod(name, 0o666 & ~umask)
            temps[path] = Path(name)
        yield temps
        for path in paths:
            os.replace(temps[path], path)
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


def _check_output(path: Path, suffix: str, option: str) -> None:
    if path.suffix.lower() != suffix:
        raise RolloutInputError(f"must end in {suffix}, got {str(path)!r}", option)
    if not path.parent.is_dir():
        raise RolloutInputError(f"directory {str(path.parent)!r} does not exist", option)
    if path.is_dir():
        raise RolloutInputError(f"{str(path)!r} is a directory", option)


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
) -> RolloutResult:
    """:func:`run_rollouts`, written to ``out`` (``.npz``), ``out.with_suffix(".json")`` and
    ``video`` (``.mp4``), each atomically: nothing is written unless the whole run succeeds."""
    out = Path(out)
    _check_output(out, ".npz", "out")
    video_path = None if video is None else Path(video)
    targets = [out, out.with_suffix(".json")]
    if video_path is not None:
        _check_output(video_path, ".mp4", "video")
        if video_path.resolve() in {t.resolve() for t in targets}:
            raise RolloutInputError(f"{str(video_path)!r} is also a data file", "video")
        targets.insert(0, video_path)
    with _atomic_files(targets) as temps:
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
        _write_json(temps[targets[-1]], result.metadata)
    return result
