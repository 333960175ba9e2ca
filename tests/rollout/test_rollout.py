"""``bikesim rollout`` and :mod:`bikesim.rollout`: file format, determinism, padding,
atomic writes, the batched path against the stepping loop, and bad input."""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

from bikesim.cli import main
from bikesim.envs.bicycle import BicycleEnv
from bikesim.envs.defaults import BICYCLE
from bikesim.envs.observations import OBSERVATION
from bikesim.envs.scenarios import SCENARIOS
from bikesim.envs.tasks import TASKS
from bikesim.rollout import RolloutInputError, run_rollouts, write_rollouts
from bikesim.rollout import batched as batched_module
from bikesim.rollout import files as files_module
from bikesim.rollout import video as video_module
from bikesim.rollout.batched import NATIVE_CHUNK
from bikesim.rollout.policies import RolloutPolicy
from bikesim.sim import Simulation

OBS_DIM = len(OBSERVATION)
NU = 2
INFO_KEYS = (
    "lean", "steer", "speed", "heading_error", "slip", "energy", "diverged", "time",
    "reward_alive", "reward_lean", "reward_speed", "reward_heading", "reward_progress", "reward_effort",
)  # fmt: skip
SIDECAR_KEYS = {
    "format", "created", "versions", "env_id", "env_kwargs", "env", "params", "policy", "seed",
    "episodes", "steps", "arrays", "batched_episodes", "stepped_episodes", "observation_units", "npz",
}  # fmt: skip


def run_cli(capsys: pytest.CaptureFixture[str], argv: list[str]) -> tuple[int, str, str]:
    status = main(["rollout", *argv])
    out, err = capsys.readouterr()
    return status, out, err


def load(path: Path) -> dict[str, np.ndarray]:
    with np.load(path, allow_pickle=False) as npz:
        return {key: npz[key] for key in npz.files}


def assert_same_arrays(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> None:
    """Every array the same, in the same order, bit for bit (signs of zeros and NaNs too)."""
    assert list(a) == list(b)
    for key in a:
        assert a[key].dtype == b[key].dtype and a[key].shape == b[key].shape, key
        assert a[key].tobytes() == b[key].tobytes(), key


def leftovers(directory: Path) -> list[str]:
    """Temporary files of the atomic writes (names starting with a dot)."""
    return sorted(p.name for p in directory.iterdir() if p.name.startswith("."))


# -- the file format --------------------------------------------------------------------------


def test_cli_writes_arrays_with_documented_shapes(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "zero.npz"
    status, stdout, err = run_cli(
        capsys, ["--policy", "zero", "--episodes", "3", "--steps", "20", "--seed", "4", "--out", str(out)]
    )
    assert status == 0, err
    assert "wrote" in stdout and str(out) in stdout
    arrays = load(out)
    N, T = 3, 20
    assert arrays["times"].shape == (N, T + 1)
    assert arrays["observations"].shape == (N, T + 1, OBS_DIM)
    assert arrays["actions"].shape == (N, T, NU)
    assert arrays["rewards"].shape == (N, T)
    assert arrays["lengths"].shape == (N,) and arrays["lengths"].dtype == np.int64
    assert arrays["terminated"].dtype == bool and arrays["truncated"].dtype == bool
    assert set(arrays) == {
        "times", "observations", "actions", "rewards", "lengths", "terminated", "truncated",
        *(f"info_{key}" for key in INFO_KEYS),
    }  # fmt: skip
    for key in INFO_KEYS:
        assert arrays[f"info_{key}"].shape == (N, T)
    # The bicycle stays up for 0.2 s at 5 m/s: every episode runs all steps.
    assert np.all(arrays["lengths"] == T)
    assert not arrays["terminated"].any() and not arrays["truncated"].any()
    assert np.all(np.isfinite(arrays["observations"]))
    np.testing.assert_array_equal(arrays["actions"], 0.0)
    np.testing.assert_allclose(
        arrays["times"], np.arange(T + 1) * BICYCLE.control_period + np.zeros((N, 1)), rtol=0, atol=1e-12
    )
    np.testing.assert_array_equal(arrays["info_time"], arrays["times"][:, 1:])
    np.testing.assert_array_equal(arrays["info_lean"], arrays["observations"][:, 1:, 0])
    np.testing.assert_array_equal(arrays["info_speed"], arrays["observations"][:, 1:, 4])
    np.testing.assert_array_equal(arrays["info_diverged"], 0.0)
    terms = sum(
        arrays[f"info_reward_{t}"] for t in ("alive", "lean", "speed", "heading", "progress", "effort")
    )
    np.testing.assert_allclose(arrays["rewards"], terms, rtol=0, atol=1e-12)
    # Episode i is seeded with seed + i: the reset noise differs between episodes.
    assert len({tuple(arrays["observations"][i, 0]) for i in range(N)}) == N


def test_json_sidecar(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run.npz"
    status, _, err = run_cli(
        capsys,
        ["--episodes", "2", "--steps", "10", "--seed", "7", "--task", "heading", "--target-speed", "4.5",
         "--mode", "fast", "--out", str(out)],
    )  # fmt: skip
    assert status == 0, err
    meta = json.loads(out.with_suffix(".json").read_text(encoding="utf-8"))
    assert SIDECAR_KEYS <= set(meta)
    assert set(meta["versions"]) >= {"bikesim", "mujoco", "gymnasium", "numpy"}
    assert meta["env_id"] == "bikesim/Bicycle-v0"
    assert meta["env_kwargs"] == {
        "params": "benchmark",
        "mode": "fast",
        "task": "heading",
        "target_speed": 4.5,
    }
    assert meta["env"]["task"] == "heading" and meta["env"]["target_speed"] == 4.5
    # The fast mode at its 0.25 ms, the default control period kept.
    assert meta["env"]["frame_skip"] == 80 and meta["env"]["dt"] == pytest.approx(BICYCLE.control_period)
    assert meta["params"]["rR"] == 0.3 and len(meta["params"]) == 26
    assert meta["policy"]["name"] == "zero"
    assert (meta["seed"], meta["episodes"], meta["steps"]) == (7, 2, 10)
    assert meta["npz"] == "run.npz"
    assert meta["batched_episodes"] == [0, 1] and meta["stepped_episodes"] == []
    arrays = load(out)
    assert set(meta["arrays"]) == set(arrays)
    for name, entry in meta["arrays"].items():
        assert entry["shape"] == list(arrays[name].shape), name
        assert entry["dtype"] == str(arrays[name].dtype)
        assert entry["unit"]
    assert meta["arrays"]["actions"]["unit"] == "N m"
    assert meta["arrays"]["info_energy"]["unit"] == "J"
    assert [u["unit"] for u in meta["observation_units"]] == [o.unit for o in OBSERVATION]
    assert "T" in meta["created"] and meta["created"].endswith("+00:00")


def test_json_summary_on_stdout(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "s.npz"
    status, stdout, err = run_cli(capsys, ["--episodes", "2", "--steps", "5", "--out", str(out), "--json"])
    assert status == 0 and err == "", err  # no progress bar with --json
    summary = json.loads(stdout)
    assert summary["episodes"] == 2 and summary["steps"] == 5 and summary["mean_length"] == 5.0
    assert summary["files"] == [str(out), str(out.with_suffix(".json"))]


# -- determinism, padding, policies -----------------------------------------------------------


def test_same_seed_same_arrays(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    paths = [tmp_path / "a.npz", tmp_path / "b.npz", tmp_path / "c.npz"]
    for path, seed in zip(paths, ("3", "3", "4"), strict=True):
        status, _, err = run_cli(
            capsys, ["--episodes", "2", "--steps", "15", "--seed", seed, "--out", str(path)]
        )
        assert status == 0, err
    a, b, c = (load(p) for p in paths)
    assert_same_arrays(a, b)
    assert not np.array_equal(a["observations"], c["observations"])
    # Episode 1 of seed 3 is episode 0 of seed 4.
    assert_same_arrays({k: v[1:] for k, v in a.items()}, {k: v[:1] for k, v in c.items()})


def test_fall_is_padded_with_nan(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "fall.npz"
    T = 200
    status, _, err = run_cli(
        capsys, ["--target-speed", "0.5", "--episodes", "2", "--steps", str(T), "--out", str(out)]
    )
    assert status == 0, err
    arrays = load(out)
    lengths = arrays["lengths"]
    assert np.all(lengths < T) and np.all(lengths > 0)
    assert arrays["terminated"].all() and not arrays["truncated"].any()
    for i, n in enumerate(lengths):
        assert np.all(np.isfinite(arrays["observations"][i, : n + 1]))
        assert np.all(np.isnan(arrays["observations"][i, n + 1 :]))
        assert np.all(np.isnan(arrays["times"][i, n + 1 :]))
        for key in ("actions", "rewards", "info_lean", "info_diverged", "info_reward_alive"):
            assert np.all(np.isfinite(arrays[key][i, :n])), key
            assert np.all(np.isnan(arrays[key][i, n:])), key
        # It fell: the last lean is past the env's fall limit (pi/4) or a body touched the ground.
        assert abs(arrays["observations"][i, n, 0]) > 0.3


def test_random_policy_is_reproducible(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    paths = [tmp_path / f"r{k}.npz" for k in range(3)]
    argv = ["--policy", "random", "--episodes", "2", "--steps", "12", "--seed", "5"]
    for path, extra in zip(paths, ([], [], ["--no-batch"]), strict=True):
        status, _, err = run_cli(capsys, [*argv, *extra, "--out", str(path)])
        assert status == 0, err
    a, b, stepped = (load(p) for p in paths)
    assert_same_arrays(a, b)
    assert_same_arrays(a, stepped)
    actions = a["actions"]
    assert np.all(np.abs(actions[..., 0]) <= 50.0) and np.all(np.abs(actions[..., 1]) <= 20.0)
    assert not np.array_equal(actions[0], actions[1])  # seeds 5 and 6
    # The samples are those of the action space seeded with seed + i.
    import gymnasium as gym

    space = gym.make("bikesim/Bicycle-v0").action_space
    space.seed(6)
    expected = np.array([space.sample() for _ in range(12)], dtype=np.float64)
    np.testing.assert_array_equal(actions[1], expected)


def test_file_policy_is_open_loop(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    T = 25
    steer = 2.0 * np.sin(np.linspace(0.0, 3.0, T + 5))
    actions = np.stack([np.full(T + 5, 1.0), steer], axis=1)
    actions[3, 1] = 100.0  # outside the steer range: the env clips it, the file records it
    policy = tmp_path / "actions.npz"
    np.savez(policy, actions=actions)
    outs = [tmp_path / "f.npz", tmp_path / "g.npz"]
    for out, extra in zip(outs, ([], ["--no-batch"]), strict=True):
        status, _, err = run_cli(
            capsys, ["--policy", str(policy), "--episodes", "2", "--steps", str(T), "--out", str(out), *extra]
        )
        assert status == 0, err
    batched, stepped = load(outs[0]), load(outs[1])
    assert_same_arrays(batched, stepped)
    np.testing.assert_array_equal(batched["actions"][0], actions[:T])
    np.testing.assert_array_equal(batched["actions"][1], actions[:T])
    meta = json.loads(outs[0].with_suffix(".json").read_text(encoding="utf-8"))
    assert meta["policy"]["name"] == "file" and meta["policy"]["rows"] == T + 5
    assert len(meta["policy"]["sha256"]) == 64


@pytest.mark.skipif(importlib.util.find_spec("bikesim.control") is None, reason="bikesim.control not present")
def test_lqr_policy_runs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "lqr.npz"
    status, _, err = run_cli(
        capsys, ["--policy", "lqr", "--episodes", "1", "--steps", "30", "--out", str(out)]
    )
    assert status == 0, err
    arrays = load(out)
    assert arrays["lengths"][0] == 30
    meta = json.loads(out.with_suffix(".json").read_text(encoding="utf-8"))
    assert meta["stepped_episodes"] == [0] and meta["policy"]["name"] == "lqr"


def test_lqr_policy_without_control_module(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(sys.modules, "bikesim.control", None)  # import raises ImportError
    out = tmp_path / "lqr.npz"
    status, stdout, err = run_cli(capsys, ["--policy", "lqr", "--steps", "5", "--out", str(out)])
    assert status == 1 and stdout == ""
    assert err.startswith("bikesim: error: the lqr policy needs bikesim.control") and err.count("\n") == 1
    assert not out.exists()


def test_time_limit_truncates_in_both_paths() -> None:
    kwargs = {"max_episode_steps": 10}
    batched = run_rollouts(env_kwargs=kwargs, policy="zero", episodes=2, steps=15, seed=0)
    stepped = run_rollouts(env_kwargs=kwargs, policy="zero", episodes=2, steps=15, seed=0, batch=False)
    assert_same_arrays(batched.arrays, stepped.arrays)
    np.testing.assert_array_equal(batched.arrays["lengths"], 10)
    assert batched.arrays["truncated"].all() and not batched.arrays["terminated"].any()
    assert batched.metadata["env"]["max_episode_steps"] == 10


# -- batched against stepping -----------------------------------------------------------------


@pytest.mark.parametrize("mode", ["fast", "exact"])
def test_batched_equals_stepping_for_zero_policy(mode: str) -> None:
    """mujoco.rollout with the action repeated over frame_skip physics steps reproduces
    env.step bit for bit (the documented finding); the brief's bound is 1e-9."""
    args: dict[str, Any] = dict(env_kwargs={"mode": mode}, policy="zero", episodes=3, steps=50, seed=11)
    batched = run_rollouts(**args)
    stepped = run_rollouts(**args, batch=False)
    assert batched.metadata["batched_episodes"] == [0, 1, 2] and batched.metadata["stepped_episodes"] == []
    assert stepped.metadata["stepped_episodes"] == [0, 1, 2] and stepped.metadata["batched_episodes"] == []
    a, b = batched.arrays, stepped.arrays
    np.testing.assert_allclose(a["observations"], b["observations"], rtol=0, atol=1e-9)
    assert_same_arrays(a, b)  # in fact identical, every array


def test_batched_equals_stepping_through_a_fall() -> None:
    args: dict[str, Any] = dict(
        env_kwargs={"target_speed": 0.5}, policy="zero", episodes=2, steps=200, seed=0
    )
    batched, stepped = run_rollouts(**args), run_rollouts(**args, batch=False)
    assert np.all(batched.arrays["lengths"] < 200)
    assert_same_arrays(batched.arrays, stepped.arrays)


@pytest.mark.parametrize("env_id", ["bikesim/Bicycle-v0", "bikesim/UnmannedBicycle-v1"])
@pytest.mark.parametrize("task", TASKS)
def test_batched_equals_stepping_with_random_actions(env_id: str, task: str) -> None:
    """Random actions fall within the first chunks: the chunks stop with the episode, two
    episodes are in flight, and every array equals the stepping loop's bit for bit."""
    args: dict[str, Any] = dict(
        env_id=env_id, env_kwargs={"task": task}, policy="random", episodes=5, steps=160
    )
    batched, stepped = run_rollouts(**args, seed=3), run_rollouts(**args, seed=3, batch=False)
    assert batched.metadata["batched_episodes"] == [0, 1, 2, 3, 4]
    assert batched.arrays["terminated"].any() and (batched.arrays["lengths"] > NATIVE_CHUNK).any()
    assert_same_arrays(batched.arrays, stepped.arrays)


@pytest.mark.parametrize("env_id", ["bikesim/Bicycle-v0", "bikesim/UnmannedBicycle-v1"])
@pytest.mark.parametrize(
    ("task", "options"),
    [
        ("heading", {"period": 0.1}),  # changes inside chunks, several per chunk
        ("heading", {"period": 0.02}),  # one every control step
        ("path", {"spacing": 0.1, "reach": 1.0, "count": 40}),  # a waypoint reached every step, then the last
        ("path", {"spacing": 3.0, "reach": 0.9, "max_turn": 0.0}),  # reached now and then, on the way
    ],
)
def test_batched_equals_stepping_as_the_targets_move(
    env_id: str, task: str, options: dict[str, float]
) -> None:
    """The batched path advances a chunk's task at once: its heading changes and waypoints,
    wherever they fall in a chunk, give the stepping loop's arrays bit for bit."""
    kwargs = {"task": task, "task_options": options}
    args: dict[str, Any] = dict(env_id=env_id, env_kwargs=kwargs, policy="zero", episodes=2, steps=150)
    batched, stepped = run_rollouts(**args, seed=4), run_rollouts(**args, seed=4, batch=False)
    assert batched.metadata["batched_episodes"] == [0, 1]
    heading, distance = batched.arrays["observations"][:, :, 7], batched.arrays["observations"][:, :, 8]
    moves = np.count_nonzero(np.abs(np.diff(heading)) > 0.05) + np.count_nonzero(np.diff(distance) > 0.05)
    assert moves >= 4  # the targets did move
    assert_same_arrays(batched.arrays, stepped.arrays)


@pytest.mark.parametrize("name", list(SCENARIOS))
def test_batched_equals_stepping_in_the_unmanned_scenarios(name: str) -> None:
    """The scenarios with pushes or a speed loop (applied between steps) are stepped."""
    kwargs = dict(SCENARIOS[name].env_kwargs)
    args: dict[str, Any] = dict(
        env_id="bikesim/UnmannedBicycle-v1", env_kwargs=kwargs, policy="random", episodes=3, steps=60
    )
    batched, stepped = run_rollouts(**args, seed=5), run_rollouts(**args, seed=5, batch=False)
    batchable = "pushes" not in kwargs and not kwargs.get("speed_hold", False)
    assert batched.metadata["batched_episodes"] == ([0, 1, 2] if batchable else [])
    assert_same_arrays(batched.arrays, stepped.arrays)


def test_random_plan_is_what_sample_draws_step_by_step() -> None:
    for env_id in ("bikesim/Bicycle-v0", "bikesim/UnmannedBicycle-v1"):
        env = gym.make(env_id)
        nu = env.action_space.shape[0]  # type: ignore[index]
        plan = RolloutPolicy("random", open_loop=True, nu=nu).plan(env, 7, 50)
        env.action_space.seed(7)
        steps = [np.asarray(env.action_space.sample(), dtype=np.float64) for _ in range(50)]
        np.testing.assert_array_equal(plan, np.array(steps))


def test_first_bad_step_marks_frozen_and_reset_states() -> None:
    fs = 4
    t = 0.1 * np.arange(1, 13)
    states = np.stack([t, np.ones(12)], axis=1)
    assert batched_module._first_bad_step(states, 0.0, fs) == sys.maxsize
    frozen = states.copy()
    frozen[6:] = frozen[5]  # a warning in physics step 5 (control step 1) froze the rollout
    assert batched_module._first_bad_step(frozen, 0.0, fs) == 1
    reset = states.copy()
    reset[8:, 0] = 0.1 * np.arange(1, 5)  # a reset in physics step 8: control step 1 or 2
    assert batched_module._first_bad_step(reset, 0.0, fs) == 1
    nan = states.copy()
    nan[3, 1] = np.nan
    assert batched_module._first_bad_step(nan, 0.0, fs) == 0


@pytest.mark.parametrize("mode", ["fast", "exact"])
def test_episode_with_a_warning_is_stepped(monkeypatch: pytest.MonkeyPatch, mode: str) -> None:
    """A rolled-out episode that may hold a MuJoCo warning (fast mode: mujoco.rollout) or that
    diverged (exact mode: rolled in C) is run again with env.step."""
    if mode == "fast":
        monkeypatch.setattr(batched_module, "_first_bad_step", lambda states, time0, fs: 3)
    else:
        original = Simulation.roll

        def diverging(self: Simulation, *args: Any) -> tuple[np.ndarray, int]:
            rows, _ = original(self, *args)
            return rows[:3], 1  # a MuJoCo warning in the fourth step

        monkeypatch.setattr(Simulation, "roll", diverging)
    args: dict[str, Any] = dict(env_kwargs={"mode": mode}, policy="zero", episodes=2, steps=10, seed=2)
    result = run_rollouts(**args)
    assert result.metadata["stepped_episodes"] == [0, 1] and result.metadata["batched_episodes"] == []
    assert_same_arrays(result.arrays, run_rollouts(**args, batch=False).arrays)


# -- atomic writes ----------------------------------------------------------------------------


def _failing_after(monkeypatch: pytest.MonkeyPatch, target: Any, name: str, calls: int) -> None:
    original = getattr(target, name)
    count = {"n": 0}

    def failing(*args: Any, **kwargs: Any) -> Any:
        count["n"] += 1
        if count["n"] > calls:
            raise RuntimeError("injected failure")
        return original(*args, **kwargs)

    monkeypatch.setattr(target, name, failing)


@pytest.mark.parametrize("batch", [False, True])
def test_failure_leaves_no_partial_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch, batch: bool
) -> None:
    if batch:  # each chunk's outcome at once: the second episode's fails
        _failing_after(monkeypatch, BicycleEnv, "outcomes", 1)
    else:
        _failing_after(monkeypatch, BicycleEnv, "step", 15)
    out = tmp_path / "run.npz"
    argv = ["--episodes", "2", "--steps", "10", "--out", str(out)] + ([] if batch else ["--no-batch"])
    status, stdout, err = run_cli(capsys, argv)
    assert status == 1 and stdout == ""
    assert err.strip().endswith("bikesim: error: injected failure")
    assert not out.exists() and not out.with_suffix(".json").exists()
    assert list(tmp_path.iterdir()) == []


def test_failure_keeps_the_previous_files(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    out = tmp_path / "run.npz"
    write_rollouts(out, episodes=1, steps=5)
    before = out.read_bytes(), out.with_suffix(".json").read_bytes()
    _failing_after(monkeypatch, BicycleEnv, "step", 3)
    with pytest.raises(RuntimeError, match="injected failure"):
        write_rollouts(out, episodes=1, steps=5, batch=False)
    assert (out.read_bytes(), out.with_suffix(".json").read_bytes()) == before
    assert leftovers(tmp_path) == []


def test_interrupt_leaves_no_partial_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def interrupted(*args: Any, **kwargs: Any) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(files_module, "_write_json", interrupted)  # the npz is written by then
    out = tmp_path / "run.npz"
    with pytest.raises(KeyboardInterrupt):
        write_rollouts(out, episodes=1, steps=5)
    assert list(tmp_path.iterdir()) == []


# -- progress bar -----------------------------------------------------------------------------


def test_progress_bar_without_tqdm(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "tqdm", None)
    bar = video_module.progress_bar(10, enabled=True)
    assert isinstance(bar, video_module._NoBar)
    result = run_rollouts(episodes=1, steps=3, progress=True)
    assert result.arrays["lengths"][0] == 3


def test_progress_bar_on_stderr(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("tqdm")
    status, _, err = run_cli(capsys, ["--episodes", "1", "--steps", "5", "--out", str(tmp_path / "p.npz")])
    assert status == 0 and "5/5" in err, err


# -- bad input --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--episodes", "-1"], "argument --episodes: '-1' must be an integer >= 1"),
        (["--episodes", "0"], "argument --episodes: '0' must be an integer >= 1"),
        (["--steps", "2.5"], "argument --steps: '2.5' is not an integer"),
        (["--seed", "-2"], "argument --seed: '-2' must be an integer >= 0"),
        (["--policy", "missing.npz"], "argument --policy: must be zero, random, lqr, an existing .npz"),
        (["--policy", "greedy"], "argument --policy: must be zero, random, lqr, an existing .npz"),
        (["--env", "bikesim/Unicycle-v0"], "argument --env: unknown environment id 'bikesim/Unicycle-v0'"),
        (["--env", "CartPole-v1"], "argument --env: cannot make 'CartPole-v1'"),
        (["--task", "race"], "argument --task: invalid choice"),
        (["--mode", "slow"], "argument --mode: invalid choice"),
        (["--target-speed", "-1"], "argument --target-speed: speed '-1' must be >= 0"),
        (["--params", "nonsense"], "argument --params:"),
        (["--video", "clip.gif"], "argument --video: must end in .mp4"),
        (["--episodes", "100000", "--steps", "1000"], "argument --steps: --episodes 100000 x --steps 1000"),
    ],
)
def test_bad_input_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str], message: str
) -> None:
    out = tmp_path / "bad.npz"
    status, stdout, err = run_cli(capsys, ["--steps", "5", "--out", str(out), *argv])
    assert status == 2, err
    assert stdout == ""
    assert err.startswith(f"bikesim: error: {message}"), err
    assert err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("out", "message"),
    [("run.txt", "argument --out: must end in .npz"), ("nowhere/run.npz", "argument --out: directory")],
)
def test_bad_out_path_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], out: str, message: str
) -> None:
    status, _, err = run_cli(capsys, ["--steps", "5", "--out", str(tmp_path / out)])
    assert status == 2 and err.startswith(f"bikesim: error: {message}"), err


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ({"u": np.zeros((10, 2))}, "has no 'actions' array"),
        ({"actions": np.zeros((10, 3))}, "'actions' must have shape (T, 2)"),
        ({"actions": np.zeros((3, 2))}, "'actions' has 3 rows, fewer than the 5 steps"),
        ({"actions": np.full((10, 2), np.nan)}, "'actions' must be finite"),
    ],
)
def test_bad_policy_file_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], content: dict[str, np.ndarray], message: str
) -> None:
    policy = tmp_path / "policy.npz"
    np.savez(policy, **content)  # type: ignore[arg-type]
    status, _, err = run_cli(
        capsys, ["--policy", str(policy), "--steps", "5", "--out", str(tmp_path / "o.npz")]
    )
    assert status == 2 and err.startswith("bikesim: error: argument --policy:"), err
    assert message in err
    assert not (tmp_path / "o.npz").exists()


def test_unreadable_policy_file_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    policy = tmp_path / "policy.npz"
    policy.write_text("not an npz", encoding="utf-8")
    status, _, err = run_cli(
        capsys, ["--policy", str(policy), "--steps", "5", "--out", str(tmp_path / "o.npz")]
    )
    assert status == 2 and "is not a readable .npz file" in err, err


def test_api_rejects_bad_counts() -> None:
    with pytest.raises(RolloutInputError, match="^episodes: must be an integer >= 1"):
        run_rollouts(episodes=-1)
    with pytest.raises(RolloutInputError, match="^steps: must be an integer >= 1"):
        run_rollouts(steps=0)


# -- video ------------------------------------------------------------------------------------


def test_video_without_imageio_ffmpeg(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)
    out = tmp_path / "v.npz"
    status, _, err = run_cli(capsys, ["--steps", "5", "--out", str(out), "--video", str(tmp_path / "v.mp4")])
    assert status == 1
    assert err.startswith("bikesim: error: --video needs imageio and imageio-ffmpeg") and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


@pytest.mark.skipif(
    importlib.util.find_spec("imageio_ffmpeg") is None or importlib.util.find_spec("imageio") is None,
    reason="the video extra (imageio, imageio-ffmpeg) is not installed",
)
def test_video_of_episode_zero(tmp_path: Path) -> None:
    """In a fresh interpreter, so that MUJOCO_GL (egl unless set) applies before mujoco loads."""
    out, video = tmp_path / "v.npz", tmp_path / "v.mp4"
    proc = subprocess.run(
        [sys.executable, "-m", "bikesim", "rollout", "--episodes", "2", "--steps", "10", "--out", str(out),
         "--video", str(video), "--json"],
        capture_output=True, text=True, env={**os.environ}, timeout=300, check=False,
    )  # fmt: skip
    if proc.returncode == 1 and "cannot render" in proc.stderr:
        pytest.skip(f"no GL context: {proc.stderr.strip()}")
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["files"][-1] == str(video)
    import imageio.v3 as iio

    frames = iio.imread(video)
    assert frames.shape == (11, 480, 640, 3)  # the reset and 10 steps
    assert frames.std() > 0
    meta = json.loads(out.with_suffix(".json").read_text(encoding="utf-8"))
    fps = round(1 / BICYCLE.control_period)
    assert meta["video"] == {"episode": 0, "frames": 11, "fps": fps, "file": "v.mp4"}
    assert leftovers(tmp_path) == []
