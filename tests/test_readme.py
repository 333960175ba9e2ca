"""The README as pasted (issue #13 item 7): every ``bash`` and ``python`` block runs in a fresh
folder (with ``docs`` and ``scripts`` linked, as in a clone) and ends with exit 0 — except the
set-up and test commands themselves, which CI runs anyway."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SKIP = ("python -m pip install", "python -m pytest")


def _blocks() -> list[tuple[str, str]]:
    text = (ROOT / "README.md").read_text()
    return [(m.group(1), m.group(2)) for m in re.finditer(r"```(bash|python)\n(.*?)```", text, flags=re.S)]


@pytest.mark.slow
@pytest.mark.parametrize(("kind", "block"), _blocks(), ids=[f"{k}-{i}" for i, (k, _) in enumerate(_blocks())])
def test_readme_block_runs_as_pasted(tmp_path: Path, kind: str, block: str) -> None:
    for name in ("docs", "scripts"):
        (tmp_path / name).symlink_to(ROOT / name)
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    if "load_policy" in block or ".zip" in block:  # a trained policy: the rl extra
        pytest.importorskip("stable_baselines3")
    if kind == "python":
        if "bikesim.mjx" in block:
            pytest.importorskip("jax")
        cmd = [sys.executable, "-c", block]
    else:
        lines = [line for line in block.splitlines() if not line.strip().startswith(SKIP)]
        if not any(line.strip() for line in lines):
            pytest.skip("set-up or test commands only")
        cmd = ["bash", "-euo", "pipefail", "-c", "\n".join(lines)]
    result = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=900)
    assert result.returncode == 0, result.stderr[-3000:]
