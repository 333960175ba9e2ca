"""The native callback's build: each failure names its stage (cache, compile, load) with the
command and what the compiler said; a corrupt cached library is rebuilt."""

from __future__ import annotations

import hashlib
import shutil
from pathlib import Path

import pytest

from bikesim import native
from bikesim.sim.native import NativeBuildError, build

needs_cc = pytest.mark.skipif(
    shutil.which("cc") is None and shutil.which("gcc") is None, reason="no C compiler"
)


def test_missing_compiler_is_a_compile_error(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("BIKESIM_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv("CC", str(tmp_path / "no-such-compiler"))
    with pytest.raises(NativeBuildError, match=r"^compile: cannot run the C compiler .*no-such-compiler"):
        build.library_path()


def test_failing_compiler_shows_the_command_and_its_status(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    false = shutil.which("false")
    if false is None:
        pytest.skip("no `false` program")
    monkeypatch.setenv("BIKESIM_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv("CC", false)
    with pytest.raises(
        NativeBuildError, match=r"^compile: `.*false -O2 .*callback\.c.*` exited with status 1"
    ):
        build.library_path()
    assert not list(tmp_path.glob("callback-*"))  # nothing half-built left in the cache


def test_cache_folder_that_is_a_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    blocker = tmp_path / "cache"
    blocker.write_text("")
    monkeypatch.setenv("BIKESIM_CACHE_DIR", str(blocker))
    with pytest.raises(
        NativeBuildError, match=r"^cache: cannot write .*set BIKESIM_CACHE_DIR to a writable folder"
    ):
        build.library_path()


@needs_cc
def test_corrupt_cached_library_is_rebuilt(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("BIKESIM_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv("CC", raising=False)
    path = build.library_path()
    path.write_bytes(b"not a shared library")
    library = build.native_library.__wrapped__()  # uncached: load, fail, rebuild, load
    assert library.bikesim_control is not None and library.bikesim_upright_pose is not None
    assert path.read_bytes()[:4] == b"\x7fELF" or path.stat().st_size > 1000


@needs_cc
@pytest.mark.parametrize("damage", ["truncated", "zeroed", "another library"])
def test_a_cached_library_that_is_not_the_one_built_is_never_loaded(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, damage: str
) -> None:
    """Loading a truncated file ended the process with SIGBUS, a zeroed one with SIGSEGV, and
    another valid library gave an AttributeError: each is now rebuilt before it is loaded."""
    import subprocess

    monkeypatch.setenv("BIKESIM_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv("CC", raising=False)
    path = build.library_path()
    good = path.read_bytes()
    assert native.digest_path(path).read_text().strip() == hashlib.sha256(good).hexdigest()
    if damage == "truncated":
        path.write_bytes(good[: len(good) // 2])
    elif damage == "zeroed":
        path.write_bytes(bytes(len(good)))
    else:
        source = tmp_path / "other.c"
        source.write_text("int other(void) { return 1; }\n")
        cc = shutil.which("cc") or shutil.which("gcc")
        assert cc is not None
        subprocess.run([cc, "-shared", "-fPIC", str(source), "-o", str(path)], check=True)
    assert build.library_path() == path
    assert path.read_bytes() == good  # rebuilt before anything loaded it
    assert build.native_library.__wrapped__().bikesim_control is not None
