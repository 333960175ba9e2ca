"""The package's compiled C libraries: built on first use by the system's C compiler, cached
under ``$BIKESIM_CACHE_DIR`` (default ``~/.cache/bikesim``) under a name keyed by what they are
built from, and verified before they are loaded: the SHA-256 of the library as built is
written beside it, and a cached file that does not match it (truncated, zeroed, replaced) is
rebuilt, never loaded — loading one can end the process with SIGBUS or SIGSEGV, or run
another library's code.

Two libraries are built here: MuJoCo's control callback and the upright start
(:mod:`bikesim.sim.native.build`, linked against the installed MuJoCo) and the reference
model's compiled dynamics (:mod:`bikesim.reference.compiled`, plain C).  Nothing here imports
MuJoCo.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import subprocess
import sysconfig
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path


class NativeBuildError(RuntimeError):
    """A native library could not be compiled or loaded (the message names the stage:
    ``cache``, ``compile`` or ``load``)."""


def cache_dir() -> Path:
    """Where the compiled libraries are kept (``$BIKESIM_CACHE_DIR``, default ``~/.cache/bikesim``)."""
    root = os.environ.get("BIKESIM_CACHE_DIR") or Path.home() / ".cache" / "bikesim"
    return Path(root)


#: The compiler's flags: optimized, and no contraction of a multiply and an add into one fused
#: operation, so that the C arithmetic rounds as the Python and numpy formulas it transcribes.
COMPILE_FLAGS = ("-O2", "-ffp-contract=off", "-shared", "-fPIC")


def library_target(stem: str, key: bytes) -> Path:
    """The cached library ``stem-<16 hex digits of sha256(key and the compile flags)>`` with the
    platform's suffix."""
    suffix = sysconfig.get_config_var("SHLIB_SUFFIX") or ".so"
    digest = hashlib.sha256(key + " ".join(COMPILE_FLAGS).encode()).hexdigest()
    return cache_dir() / f"{stem}-{digest[:16]}{suffix}"


def digest_path(target: Path) -> Path:
    """The file beside a cached library holding the SHA-256 of its bytes as built."""
    return target.with_name(target.name + ".sha256")


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def verified(target: Path) -> bool:
    """Whether ``target`` is exactly the library a build wrote (its digest file matches)."""
    try:
        return digest_path(target).read_text().strip() == sha256(target)
    except (OSError, UnicodeDecodeError):
        return False


def compile_library(
    target: Path,
    sources: Sequence[Path],
    *,
    what: str,
    needs: str,
    headers: Mapping[str, str] | None = None,
    include: Sequence[str] = (),
    link: Sequence[str] = (),
) -> None:
    """Compile ``sources`` into the shared library ``target`` (atomically, with its digest).

    ``what`` names the library in messages ("the native callback"), ``needs`` says who needs
    a compiler; ``headers`` are written beside the sources (name → text) and ``include`` /
    ``link`` are extra include folders and link arguments.  Failures name their stage.
    """
    compiler = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if compiler is None:
        raise NativeBuildError(
            f"compile: {needs} a C compiler (cc, gcc or $CC) to build {what}; none was found"
        )
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        tmp_dir = tempfile.TemporaryDirectory(dir=target.parent)
    except OSError as exc:
        raise NativeBuildError(
            f"cache: cannot write {what}'s cache folder {str(target.parent)!r} "
            f"({exc.strerror or exc}); set BIKESIM_CACHE_DIR to a writable folder"
        ) from None
    with tmp_dir as tmp:
        out = Path(tmp) / target.name
        for name, text in (headers or {}).items():
            (Path(tmp) / name).write_text(text, encoding="utf-8")
        includes = [arg for folder in include for arg in ("-I", folder)]
        cmd = [compiler, *COMPILE_FLAGS, *includes, "-I", tmp, *map(str, sources), "-o", str(out),
               *link, "-lm"]  # fmt: skip
        try:
            result = subprocess.run(cmd, capture_output=True, text=True, check=False)
        except OSError as exc:
            raise NativeBuildError(
                f"compile: cannot run the C compiler {compiler!r}: {exc.strerror or exc}"
            ) from None
        if result.returncode != 0 or not out.exists():
            said = (
                " | ".join(line for line in result.stderr.strip().splitlines() if line.strip())
                or "no message"
            )
            command = " ".join(cmd)
            raise NativeBuildError(
                f"compile: `{command}` exited with status {result.returncode}; it said: {said}"
            )
        digest = Path(tmp) / digest_path(target).name
        digest.write_text(sha256(out) + "\n")
        # Atomic: concurrent builders never see a partial file; one that reads the library of one
        # build beside the digest of another only rebuilds.
        os.replace(out, target)
        os.replace(digest, digest_path(target))


def load_fresh(path: Path, what: str) -> ctypes.CDLL:
    """Load the library at ``path`` from a copy under a name of its own: the dynamic loader
    hands back a library it already loaded from the same path, however the file has changed
    (after a rebuild)."""
    fresh = path.with_name(f"{path.stem}-{os.getpid()}{path.suffix}")
    try:
        shutil.copyfile(path, fresh)
        return ctypes.CDLL(str(fresh))
    except OSError as exc:
        raise NativeBuildError(f"load: the freshly built {what} {str(path)!r} does not load: {exc}") from None
    finally:
        fresh.unlink(missing_ok=True)
