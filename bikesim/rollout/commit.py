"""Replacing several files together, recoverably — whatever signal lands wherever.

:func:`commit` moves temporary files (written beside their targets by :func:`temporary_file`)
onto the targets ``T₁ … Tₙ``:

1. a journal beside ``T₁`` names every target, its temporary file, the backup name it will get
   and whether it existed; it is written whole (fsynced, then renamed into place);
2. each existing target is renamed to its backup, then each temporary file onto its target;
3. the journal is marked done (renamed), the backups are removed, then the journal.

SIGINT and SIGTERM are held back from step 1 to step 3 and delivered when it is over (in the
main thread; their handlers then run as usual), so a signal never splits a commit.  A failure
inside it (a rename refused) rolls it back at once.  A process killed outright (SIGKILL, a
power cut) leaves its journal; the next commit into that directory, or :func:`recover`, rolls it
back — the backups renamed onto their targets, a target that did not exist removed again — or,
if it was marked done, only removes the backups.  The earlier files are thus restored whole, or
the new ones are all in place: never a mix, never a lost result.

Temporary names are ``.PREFIX.bikesim-PID.RANDOM.tmp`` (``.old`` for backups), ``PREFIX`` the
target's name cut to :data:`NAME_PREFIX` characters, so that they stay within the file-name
limit (255 bytes) for any target name that is itself within it.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import tempfile
import threading
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import TypedDict

#: Tag of every temporary, backup and journal file name.
TAG = ".bikesim-"
#: Characters of a target's name kept in its temporary names (the rest: tag, pid, random part).
NAME_PREFIX = 100
#: The signals held back during a commit.
HELD_SIGNALS = tuple(s for s in (getattr(signal, "SIGINT", None), getattr(signal, "SIGTERM", None)) if s)


class Entry(TypedDict):
    """One target of a commit, as its journal records it (absolute paths)."""

    target: str
    temp: str
    backup: str
    existed: bool


def _prefix(path: Path) -> str:
    return f".{path.name[:NAME_PREFIX]}{TAG}{os.getpid()}."


def temporary_file(path: Path) -> Path:
    """An empty new file beside ``path``, ``.PREFIX.bikesim-PID.RANDOM.tmp`` + its suffix (the
    video writer picks its format by it), mode as the umask gives a new file."""
    fd, name = tempfile.mkstemp(dir=path.parent, prefix=_prefix(path), suffix=".tmp" + path.suffix)
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(name, 0o666 & ~umask)
    return Path(name)


@contextlib.contextmanager
def signals_held() -> Iterator[None]:
    """SIGINT and SIGTERM recorded instead of handled inside the block and raised again after it
    (their own handlers then run); outside the main thread, where Python cannot set handlers,
    a no-op."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    pending: list[int] = []

    def hold(signum: int, _frame: object) -> None:
        pending.append(signum)

    previous = {s: signal.signal(s, hold) for s in HELD_SIGNALS}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
        for s in dict.fromkeys(pending):
            signal.raise_signal(s)


def _fsync_write(path: Path, text: str) -> None:
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())


def _undo(entries: list[Entry]) -> None:
    """Roll a commit back: each backup onto its target; each target that did not exist before
    and whose temporary file was moved onto it removed; the temporary files removed."""
    for e in entries:
        target, temp, backup = Path(e["target"]), Path(e["temp"]), Path(e["backup"])
        if e["existed"]:
            if backup.exists():
                os.replace(backup, target)
        elif not temp.exists() and target.exists():
            target.unlink()
        with contextlib.suppress(FileNotFoundError):
            temp.unlink()


def _finish(entries: list[Entry]) -> None:
    for e in entries:
        with contextlib.suppress(FileNotFoundError):
            Path(e["backup"]).unlink()


def commit(temps: Mapping[Path, Path]) -> None:
    """Move each temporary file onto its target (``{target: temp}``, in order), all or none
    (module docstring); the targets' earlier files are restored if any move fails."""
    first = next(iter(temps))
    journal = first.parent / f"{_prefix(first)}journal"
    done = journal.with_name(journal.name + ".done")
    with signals_held():
        entries = [
            Entry(target=str(t.absolute()), temp=str(p.absolute()), existed=t.exists(),
                  backup=str(t.absolute().with_name(p.name.replace(".tmp", ".old", 1))))
            for t, p in temps.items()
        ]  # fmt: skip
        staged = journal.with_name(journal.name + ".tmp")
        _fsync_write(staged, json.dumps({"pid": os.getpid(), "entries": entries}))
        os.replace(staged, journal)
        try:
            for e in entries:
                if e["existed"]:
                    os.replace(e["target"], e["backup"])
            for e in entries:
                os.replace(e["temp"], e["target"])
            os.replace(journal, done)
        except BaseException:
            _undo(entries)
            journal.unlink()
            raise
        _finish(entries)
        done.unlink()


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # exists, another user's
        return True
    return True


def _parse(name: str) -> tuple[int, str] | None:
    """(process id, kind) of a name ``.PREFIX.bikesim-PID.RANDOM.tmp…`` (kind ``tmp``),
    ``….RANDOM.old…`` (``old``) or ``….journal[.done|.tmp]`` (``journal``, ``journal.done``,
    ``journal.tmp``); None for any other name."""
    if TAG not in name:
        return None
    parts = name.rsplit(TAG, 1)[1].split(".")
    if not parts[0].isdigit() or len(parts) < 2:
        return None
    if parts[1] == "journal":
        return int(parts[0]), ".".join(parts[1:3])
    return (int(parts[0]), parts[2]) if len(parts) > 2 and parts[2] in ("tmp", "old") else None


def recover(directory: Path) -> None:
    """Finish or roll back the commits into ``directory`` of processes that no longer exist
    (their journals), then remove those processes' temporary files; a backup (``old``) is only
    ever touched through its journal."""
    dead: list[tuple[str, Path]] = []
    for path in directory.glob(f".*{TAG}*"):
        parsed = _parse(path.name)
        if parsed is not None and parsed[0] != os.getpid() and not _alive(parsed[0]):
            dead.append((parsed[1], path))
    for kind, journal in sorted(dead):
        if kind not in ("journal", "journal.done"):
            continue
        try:
            entries = json.loads(journal.read_text(encoding="utf-8"))["entries"]
        except (OSError, ValueError, KeyError, TypeError):
            continue  # not a journal this code wrote: left alone
        if kind == "journal.done":
            _finish(entries)
        else:
            _undo(entries)
        journal.unlink()
    for kind, stale in dead:
        if kind in ("tmp", "journal.tmp"):
            with contextlib.suppress(OSError):
                stale.unlink()
