"""What a rollout shows while it runs: the progress bar, and the video of episode 0."""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from bikesim.rollout.errors import RolloutError

if TYPE_CHECKING:
    import gymnasium as gym


class _NoBar:
    def update(self, n: int = 1) -> None:
        del n

    def close(self) -> None:
        pass


def progress_bar(total: int, enabled: bool) -> Any:
    """A tqdm bar on stderr, or a silent stand-in (disabled, or tqdm not installed)."""
    if not enabled:
        return _NoBar()
    try:
        from tqdm import tqdm
    except ImportError:
        return _NoBar()
    return tqdm(total=total, unit="step", file=sys.stderr, desc="bikesim rollout", dynamic_ncols=True)


class VideoWriter:
    """Frames of episode 0 streamed to an mp4 with imageio (the ``video`` extra)."""

    def __init__(self, path: Path, fps: int) -> None:
        imageio = import_imageio()
        self.path, self.fps, self.frames = path, fps, 0
        self._writer = imageio.get_writer(str(path), format="FFMPEG", fps=fps, ffmpeg_log_level="error")

    def add(self, env: gym.Env) -> None:
        self._writer.append_data(np.asarray(env.render()))
        self.frames += 1

    def close(self) -> None:
        self._writer.close()


def import_imageio() -> Any:
    try:
        import imageio
        import imageio_ffmpeg  # noqa: F401  (the ffmpeg binary imageio writes mp4 with)
    except ImportError as exc:
        raise RolloutError(
            f"--video needs imageio and imageio-ffmpeg ({exc}); pip install 'bikesim[video]'"
        ) from None
    return imageio


def prepare_gl() -> None:
    """Headless rendering: MUJOCO_GL=egl unless set, if mujoco is not imported yet (it reads
    the variable on import)."""
    if "mujoco" not in sys.modules:
        os.environ.setdefault("MUJOCO_GL", "egl")
