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
    """Frames of episode 0 streamed to an mp4 with imageio (the ``video`` extra).

    Rendering dominates a rollout with video: with software OpenGL (EGL or OSMesa on a machine
    without a GPU) a frame takes 70–90 ms at any size from 160 × 120 to 640 × 480, against
    ≈ 0.2 ms for the env step it shows.  So the frames get their own progress bar (``frames``
    expected, on stderr), whose estimate is the video's: the steps' bar cannot know it."""

    def __init__(self, path: Path, fps: int, frames: int | None = None, progress: bool = False) -> None:
        imageio = import_imageio()
        self.path, self.fps, self.frames = path, fps, 0
        self._writer = imageio.get_writer(str(path), format="FFMPEG", fps=fps, ffmpeg_log_level="error")
        self._bar: Any = _NoBar()
        if progress and frames is not None:
            try:
                from tqdm import tqdm

                self._bar = tqdm(total=frames, unit="frame", file=sys.stderr, desc="bikesim rollout video",
                                 position=1, leave=False, dynamic_ncols=True)  # fmt: skip
            except ImportError:
                pass

    def add(self, env: gym.Env) -> None:
        self._writer.append_data(np.asarray(env.render()))
        self.frames += 1
        self._bar.update(1)

    def close(self) -> None:
        self._bar.close()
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
