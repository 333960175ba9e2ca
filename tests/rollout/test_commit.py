"""Several files replaced together (:mod:`bikesim.rollout.commit`): a signal at any point, a
failed rename or a process killed between any two renames leaves the earlier files whole or the
new ones all in place — never a mix, never a lost result (issue #23: with the rename window
widened, SIGTERM after the first rename left ``run.json`` alone; a SIGKILL there, then the next
rollout, deleted the earlier result)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

import bikesim.rollout.commit as commit_module
from bikesim.rollout import RolloutInputError, write_rollouts
from bikesim.rollout.commit import commit, recover, temporary_file

#: os.replace calls of a commit of two existing targets: journal, two backups, two moves, done.
RENAMES = 6
OLD = {"run.npz": "old npz", "run.json": "old json"}
NEW = {"run.npz": "new npz", "run.json": "new json"}


def _staged(directory: Path) -> dict[Path, Path]:
    for name, text in OLD.items():
        (directory / name).write_text(text)
    temps = {}
    for name, text in NEW.items():
        temp = temporary_file(directory / name)
        temp.write_text(text)
        temps[directory / name] = temp
    return temps


def _contents(directory: Path) -> dict[str, str]:
    return {p.name: p.read_text() for p in directory.iterdir()}


@pytest.mark.parametrize("at", range(RENAMES))
def test_a_sigterm_at_any_rename_lands_after_the_commit(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, at: int
) -> None:
    temps = _staged(tmp_path)
    real, calls = os.replace, []

    def replace(src, dst) -> None:
        if len(calls) == at:
            os.kill(os.getpid(), signal.SIGTERM)  # the CLI's handler would exit here
        calls.append(src)
        real(src, dst)

    def exit_143(signum, frame) -> None:
        raise SystemExit(143)

    previous = signal.signal(signal.SIGTERM, exit_143)
    monkeypatch.setattr(commit_module.os, "replace", replace)
    try:
        with pytest.raises(SystemExit):
            commit(temps)
    finally:
        signal.signal(signal.SIGTERM, previous)
    assert len(calls) == RENAMES
    assert _contents(tmp_path) == NEW


@pytest.mark.parametrize("at", range(1, RENAMES))
def test_a_failed_rename_restores_the_earlier_files(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, at: int
) -> None:
    temps = _staged(tmp_path)
    real, calls = os.replace, []

    def replace(src, dst) -> None:
        calls.append(src)
        if len(calls) == at + 1:  # once: the rollback's own renames succeed
            raise PermissionError(13, "injected")
        real(src, dst)

    monkeypatch.setattr(commit_module.os, "replace", replace)
    with pytest.raises(PermissionError):
        commit(temps)
    monkeypatch.undo()
    for temp in temps.values():  # the caller removes its temporary files (_atomic_files)
        temp.unlink(missing_ok=True)
    assert _contents(tmp_path) == OLD


KILLED_COMMIT = """
import os, sys
from pathlib import Path
import bikesim.rollout.commit as c
directory, at = Path(sys.argv[1]), int(sys.argv[2])
temps = {}
for name, text in (("run.npz", "new npz"), ("run.json", "new json")):
    temps[directory / name] = c.temporary_file(directory / name)
    temps[directory / name].write_text(text)
real, calls = os.replace, []
def replace(src, dst):
    if len(calls) == at:
        os._exit(137)  # as SIGKILL: no handler, no finally
    calls.append(src)
    real(src, dst)
os.replace = replace
c.commit(temps)
os._exit(137)  # at == RENAMES: killed after the commit was marked done, its backups not removed
"""


@pytest.mark.parametrize("at", range(RENAMES + 1))
def test_a_process_killed_between_any_two_renames_is_recovered(tmp_path: Path, at: int) -> None:
    for name, text in OLD.items():
        (tmp_path / name).write_text(text)
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2])}
    child = subprocess.run(
        [sys.executable, "-c", KILLED_COMMIT, str(tmp_path), str(at)], env=env, check=False
    )
    assert child.returncode == 137
    recover(tmp_path)  # what the next rollout into this directory does first
    assert _contents(tmp_path) == (NEW if at == RENAMES else OLD)


def test_a_long_file_name_within_the_limit_is_written(tmp_path: Path) -> None:
    out = tmp_path / ("r" * 236 + ".npz")  # 240 characters; the temporary names stay under 255
    write_rollouts(out, episodes=1, steps=3)
    assert out.exists() and out.with_suffix(".json").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([out.name, out.with_suffix(".json").name])


def test_another_users_file_in_a_sticky_directory_is_refused_before_the_run(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    if not hasattr(os, "geteuid"):
        pytest.skip("no user ids")
    sticky = tmp_path / "shared"
    sticky.mkdir()
    (sticky / "run.npz").write_text("theirs")
    sticky.chmod(0o1777)
    owner = (sticky / "run.npz").stat().st_uid
    monkeypatch.setattr(os, "geteuid", lambda: owner + 1)  # another user than the file's and the folder's
    with pytest.raises(RolloutInputError, match="belongs to another user in a sticky directory"):
        write_rollouts(sticky / "run.npz", episodes=1, steps=3)
    assert _contents(sticky) == {"run.npz": "theirs"}
