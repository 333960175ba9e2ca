"""Progress on stderr for long commands (issue #13 item 7): silent below 5 s, a heartbeat
within the long stages of ``compare``."""

from __future__ import annotations

import time

import pytest

from bikesim.cli.compare import Heartbeat
from bikesim.cli.output import Progress


def test_progress_is_silent_for_short_runs(capsys: pytest.CaptureFixture[str]) -> None:
    bar = Progress(10.0, "short")
    for x in range(11):
        bar.to(float(x))
    bar.close()
    assert capsys.readouterr().err == ""


def test_heartbeat_repeats_the_stage_until_stopped(capsys: pytest.CaptureFixture[str]) -> None:
    beat = Heartbeat(every=0.05)
    beat.stage("exact mode: a long stage")
    time.sleep(0.18)
    beat.stop()
    time.sleep(0.1)
    lines = capsys.readouterr().err.splitlines()
    assert lines[0] == "bikesim compare: exact mode: a long stage"
    assert len(lines) >= 3 and all("still running" in line for line in lines[1:])
    time.sleep(0.1)
    assert capsys.readouterr().err == ""  # nothing after stop()
