"""Issue #13's measured failures as regression tests: each ends in exit 2 and one line naming
the field or argument and the rule — never a traceback, a hang or an exit 0 on a diverged run."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from bikesim.cli import main
from bikesim.parameters import BENCHMARK, save_parameters


def _exit_2_with(capsys: pytest.CaptureFixture[str], argv: list[str], *fragments: str) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("bikesim: error: "), err
    for fragment in fragments:
        assert fragment in err[0], err[0]


def _benchmark_toml(tmp_path: Path, name: str, replace: tuple[str, str] | None = None) -> str:
    path = tmp_path / name
    save_parameters(BENCHMARK, path)
    if replace is not None:
        text = path.read_text()
        assert replace[0] in text
        path.write_text(text.replace(*replace))
    return str(path)


@pytest.mark.parametrize(
    ("content", "fragments"),
    [
        ("[" * 200_000 + "]" * 200_000, ("nested too deeply",)),
        ("w = " + "9" * 5000, ("cannot be read as a number",)),
    ],
)
def test_pathological_files(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], content: str, fragments
) -> None:
    suffix = ".json" if content.startswith("[") else ".toml"
    path = tmp_path / f"bad{suffix}"
    path.write_text(content)
    _exit_2_with(capsys, ["linear", "--params", str(path)], "--params", *fragments)


def test_deep_toml_and_huge_integer_in_the_mechanism(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    deep = tmp_path / "deep.toml"
    deep.write_text("a = " + "[" * 100_000 + "]" * 100_000 + "\n")
    _exit_2_with(capsys, ["linear", "--params", str(deep)], "nested too deeply")
    bicycle = Path(_benchmark_toml(tmp_path, "b.toml")).read_text()
    unmanned = tmp_path / "u.toml"
    unmanned.write_text("[bicycle]\n" + bicycle + "\n[mechanism]\na = " + "9" * 401 + "\n")
    _exit_2_with(capsys, ["compare", "--params", str(unmanned)], "mechanism.a", "must be finite")


@pytest.mark.parametrize(
    ("replace", "fragments"),
    [
        (("w = 1.02", "w = 1e300"), ("w: must satisfy |w| <= 100 m",)),
        (("mB = 85.0", "mB = 1e300"), ("mB: must be in",)),
        (("g = 9.81", "g = 1e300"), ("g: must be <= 100",)),
        (("zB = -0.9", "zB = 0.9"), ("zB: the centre of mass must be above the ground",)),
    ],
)
def test_magnitudes_outside_the_physical_ranges(tmp_path, capsys, replace, fragments) -> None:
    path = _benchmark_toml(tmp_path, "p.toml", replace)
    for command in (["linear"], ["critical-speeds", "--source", "reference"]):
        _exit_2_with(capsys, [*command, "--params", path], *fragments)


B = ["--params", "benchmark"]
SIM = ["simulate", *B, "--speed", "5"]


@pytest.mark.parametrize(
    ("argv", "fragments"),
    [
        (["eig", *B, "--source", "reference", "--speeds", "1e300"], ("--speeds", "<= 100")),
        (["linear", *B, "--speed", "1e308"], ("--speed", "<= 100")),
        (
            ["vehicle", "--kind", "car", "--steer", "5", "--speed", "2", "--timestep", "1e-12"],
            ("--timestep",),
        ),
        (["rollout", "--target-speed", "1e9", "--out", "x.npz"], ("--target-speed", "<= 100")),
        (
            [
                "vehicle",
                "--kind",
                "car",
                "--steer",
                "5",
                "--speed",
                "2",
                "--timestep",
                "1e-6",
                "--duration",
                "100",
            ],
            ("--timestep", "more than the 4e+05"),
        ),
        (
            [*SIM, "--source", "reference", "--steer-torque", "1e9", "--duration", "1"],
            ("steer motor's range",),
        ),
        ([*SIM, "--source", "mujoco", "--duration", "1e9", "--sample", "1e4"], ("--duration", "3600")),
        (
            [*SIM, "--source", "reference", "--duration", "1", "--lean-rate", "1e9"],
            ("--lean-rate", "100 rad/s"),
        ),
    ],
)
def test_arguments_outside_their_ranges(capsys, argv, fragments) -> None:
    _exit_2_with(capsys, argv, *fragments)


def test_output_whose_parent_is_a_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "afile").write_text("")
    _exit_2_with(
        capsys, ["rollout", "--out", str(tmp_path / "afile" / "x.npz")], "is a file, not a directory"
    )


def test_sidecar_place_taken_by_a_directory_writes_nothing(tmp_path: Path, capsys) -> None:
    (tmp_path / "run.json").mkdir()
    _exit_2_with(capsys, ["rollout", "--steps", "3", "--out", str(tmp_path / "run.npz")], "is a directory")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.json"]


def test_stale_temporary_files_of_dead_runs_are_removed(tmp_path: Path, capsys) -> None:
    dead = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True
    )
    stale = tmp_path / f".run.npz.bikesim-{dead.stdout.strip()}.abc.tmp.npz"
    stale.write_text("left by a killed run")
    assert main(["rollout", "--steps", "3", "--out", str(tmp_path / "run.npz")]) == 0
    capsys.readouterr()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.json", "run.npz"]
    sidecar = json.loads((tmp_path / "run.json").read_text())
    import hashlib

    assert sidecar["npz_sha256"] == hashlib.sha256((tmp_path / "run.npz").read_bytes()).hexdigest()


def test_a_diverged_rollout_exits_1_and_says_so(tmp_path: Path, capsys, monkeypatch) -> None:
    import bikesim.rollout as rollout

    real = rollout.write_rollouts

    def diverging(*args, **kwargs):
        result = real(*args, **kwargs)
        result.arrays["info_diverged"][0, -1] = 1.0
        return result

    monkeypatch.setattr(rollout, "write_rollouts", diverging)
    assert main(["rollout", "--episodes", "2", "--steps", "3", "--out", str(tmp_path / "d.npz")]) == 1
    assert "1 of 2 episodes diverged" in capsys.readouterr().err


def test_sigterm_leaves_no_temporary_file(tmp_path: Path) -> None:
    out = tmp_path / "long.npz"
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2])}
    proc = subprocess.Popen(
        [sys.executable, "-m", "bikesim", "rollout", "--mode", "fast", "--episodes", "50", "--steps", "500",
         "--no-batch", "--out", str(out)],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env, text=True,
    )  # fmt: skip
    deadline = time.monotonic() + 60
    while not any(tmp_path.iterdir()) and time.monotonic() < deadline:  # wait for the temporary files
        time.sleep(0.05)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + signal.SIGTERM, err[-2000:]
    assert "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_obs_bounds_of_the_envs_document_the_ranges() -> None:
    import gymnasium as gym

    import bikesim  # noqa: F401

    with pytest.raises(ValueError, match=r"target_speed: must be a number in \[0, 100\]"):
        gym.make("bikesim/Bicycle-v0", target_speed=1e9)
    with pytest.raises(ValueError, match=r"reset_noise_scale: must be a number in \[0, 10\]"):
        gym.make("bikesim/Bicycle-v0", reset_noise_scale=1e9)
    assert np.isfinite(gym.make("bikesim/Bicycle-v0", target_speed=100.0).reset(seed=0)[0]).all()


@pytest.mark.parametrize(
    ("argv", "fragments"),
    [
        (["table", "--params", "benchmark", "--speeds", ",".join(["5"] * 501)],
         ("argument --speeds: at most 500 values when each is two MuJoCo linearizations, got 501",)),
        (["eig", "--params", "benchmark", "--source", "mujoco", "--speeds", "0,0.01,..,5.01"],
         ("argument --speeds: at most 500 values", "got 502")),
        (["equilibria", "--params", "benchmark", "--speed", "5", "--lean", ",".join(["5"] * 501)],
         ("argument --lean: at most 500 values when each is a steady turn solved",)),
        (["table", "--params", "benchmark", "--speeds", "0:10:1"],
         ("is not a number; write e.g. 0,0.5,1 or 0,0.5,..,10",)),
    ],
)  # fmt: skip
def test_lists_solved_point_by_point_are_bounded(capsys: pytest.CaptureFixture[str], argv, fragments) -> None:
    _exit_2_with(capsys, argv, *fragments)


def test_a_bicycle_that_would_lift_a_wheel_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = _benchmark_toml(tmp_path, "behind.toml", ("xB = 0.3", "xB = -0.5"))
    for command in (["equilibria", "--speed", "5", "--lean", "0"], ["linear"], ["simulate", "--speed", "5"]):
        _exit_2_with(
            capsys, [*command, "--params", path], "must lie between the rear and front contacts", "-344.696 N"
        )


def test_sigterm_lands_within_a_second_in_a_long_native_run() -> None:
    """One sample of an hour is 14.4 million MuJoCo steps; in one native call SIGTERM waited
    for all of them (over 120 s).  Stepped in slices, it lands at the next slice."""
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2])}
    proc = subprocess.Popen(
        [sys.executable, "-m", "bikesim", "simulate", "--params", "benchmark", "--source", "mujoco",
         "--speed", "5", "--duration", "3600", "--sample", "3600"],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env, text=True,
    )  # fmt: skip
    time.sleep(6.0)  # imported, built, and well inside the hour's stepping
    assert proc.poll() is None
    sent = time.monotonic()
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + signal.SIGTERM, err[-2000:]
    assert time.monotonic() - sent < 5.0  # a slice is ≈ 0.1 s; the margin is for a loaded machine


def test_a_huge_value_gives_a_short_line(capsys: pytest.CaptureFixture[str]) -> None:
    _exit_2_with(
        capsys, ["linear", "--params", "benchmark", "--speed", "9" * 100_000], "--speed", "characters cut"
    )
    assert main(["linear", "--params", "benchmark", "--speed", "9" * 100_000]) == 2
    assert len(capsys.readouterr().err) < 2100
