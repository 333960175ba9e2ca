"""Build and load the knife-edge constraint callback (``knife_edge.c`` beside this module).

The exact contact mode needs the rolling constraint forces inside MuJoCo's own
pipeline (every RK4 stage, every finite-difference evaluation), at C speed and
without the GIL; a ctypes function pointer installed as ``mjcb_control`` does
that.  The C file is compiled on first use against the headers and the library
of the installed ``mujoco`` wheel, and cached under ``$BIKESIM_CACHE_DIR``
(default ``~/.cache/bikesim``) keyed by the source and the MuJoCo version, so an
upgrade of MuJoCo rebuilds it.  A C compiler (``cc``) is required for the exact
mode; the fast mode never uses it.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import subprocess
import sysconfig
import tempfile
from functools import cache
from pathlib import Path
from typing import Any

import mujoco

SOURCE = Path(__file__).resolve().parent / "knife_edge.c"
CALLBACK = "bikesim_knife_edge_control"


class NativeBuildError(RuntimeError):
    """The knife-edge callback could not be compiled or loaded."""


def _cache_dir() -> Path:
    root = os.environ.get("BIKESIM_CACHE_DIR") or Path.home() / ".cache" / "bikesim"
    return Path(root)


def _mujoco_library() -> Path:
    folder = Path(mujoco.__file__).resolve().parent
    libs = sorted(folder.glob("libmujoco.so*")) + sorted(folder.glob("libmujoco*.dylib"))
    if not libs:
        raise NativeBuildError(f"no libmujoco shared library in the mujoco package ({folder})")
    return libs[0]


def library_path() -> Path:
    """Path of the compiled callback library, building it if needed."""
    lib = _mujoco_library()
    include = lib.parent / "include"
    source = SOURCE.read_bytes()
    key = hashlib.sha256(source + mujoco.__version__.encode() + str(lib).encode()).hexdigest()[:16]
    target = _cache_dir() / f"knife_edge-{key}{sysconfig.get_config_var('SHLIB_SUFFIX') or '.so'}"
    if target.exists():
        return target
    compiler = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if compiler is None:
        raise NativeBuildError("the exact contact mode needs a C compiler (cc or $CC) to build its callback")
    target.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=target.parent) as tmp:
        out = Path(tmp) / target.name
        cmd = [
            compiler,
            "-O2",
            "-shared",
            "-fPIC",
            "-I",
            str(include),
            str(SOURCE),
            "-o",
            str(out),
            str(lib),
            f"-Wl,-rpath,{lib.parent}",
            "-lm",
        ]
        result = subprocess.run(cmd, capture_output=True, text=True, check=False)
        if result.returncode != 0:
            raise NativeBuildError(f"compiling {SOURCE.name} failed:\n{result.stderr.strip()}")
        os.replace(out, target)  # atomic: concurrent builders never see a partial file
    return target


@cache
def knife_edge_callback() -> Any:
    """The C ``mjcb_control`` function (loaded once per process)."""
    try:
        lib = ctypes.CDLL(str(library_path()))
    except OSError as exc:
        raise NativeBuildError(f"loading the knife-edge callback failed: {exc}") from None
    return getattr(lib, CALLBACK)


def install_knife_edge_callback() -> None:
    """Install the callback as ``mjcb_control`` (idempotent).

    The callback acts only on models carrying the ``bikesim_knife_edge`` numeric,
    so other models in the process are unaffected.  Refuses to replace a control
    callback installed by someone else.
    """
    callback = knife_edge_callback()
    current = mujoco.get_mjcb_control()
    if (
        current is not None
        and ctypes.cast(current, ctypes.c_void_p).value != ctypes.cast(callback, ctypes.c_void_p).value
    ):
        raise NativeBuildError("mjcb_control is already set by another component; the exact mode needs it")
    mujoco.set_mjcb_control(callback)
