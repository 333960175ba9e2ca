"""Trained policies load with one call (:func:`bikesim.rollout.load_policy`, ``bikesim rollout
--policy FILE.zip``), normalization included; bad files give one-line errors."""

from __future__ import annotations

import base64
import json
import pickle
import shutil
import zipfile
from pathlib import Path

import numpy as np
import pytest

from bikesim.cli import main
from bikesim.rollout import RolloutInputError, load_policy
from bikesim.rollout.trained import POLICY_FORMAT, metadata_path, trained_env

DOCS = Path(__file__).resolve().parents[2] / "docs" / "rl"
SHIPPED = DOCS / "ppo_balance_3mps.zip"


def test_metadata_alone_names_the_training_env() -> None:
    env_id, kwargs = trained_env(SHIPPED)
    assert env_id == "bikesim/Bicycle-v0"
    assert kwargs["mode"] == "fast" and kwargs["target_speed"] == 3.0
    assert json.loads(metadata_path(SHIPPED).read_text())["format"] == POLICY_FORMAT


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda meta: meta.update(format="other"), "format must be"),
        (lambda meta: meta.pop("env_id"), "env_id must be a string"),
        (lambda meta: None, None),
    ],
)
def test_malformed_metadata_is_refused_with_the_file_named(tmp_path: Path, change, message) -> None:
    zip_path = tmp_path / "p.zip"
    shutil.copy(SHIPPED, zip_path)
    meta = json.loads(metadata_path(SHIPPED).read_text())
    change(meta)
    metadata_path(zip_path).write_text(json.dumps(meta))
    if message is None:
        assert trained_env(zip_path)[0] == "bikesim/Bicycle-v0"
        return
    with pytest.raises(RolloutInputError, match=message):
        trained_env(zip_path)


def test_missing_files_are_named(tmp_path: Path) -> None:
    with pytest.raises(RolloutInputError, match="must be an existing .zip"):
        trained_env(tmp_path / "none.zip")
    shutil.copy(SHIPPED, tmp_path / "p.zip")
    with pytest.raises(RolloutInputError, match=r"no '.*p\.json' beside it"):
        load_policy(tmp_path / "p.zip")


@pytest.mark.parametrize(
    "path",
    [
        SHIPPED,
        DOCS / "unmanned" / "ppo_tilt_1p5mps.zip",
        DOCS / "unmanned" / "ppo_hands_free_heading_seed0.zip",
    ],
    ids=lambda p: p.stem,
)
def test_loaded_policy_acts_as_stable_baselines3_with_its_vecnormalize(path: Path) -> None:
    """The numpy actor read from the weights alone equals stable-baselines3's own predict (its
    ``load``, which unpickles, is trusted here: these are the project's own files)."""
    sb3 = pytest.importorskip("stable_baselines3")
    policy = load_policy(path)
    model = sb3.PPO.load(path, device="cpu")
    env = policy.make_env()
    vecnormalize = pickle.loads(path.with_suffix(".vecnormalize.pkl").read_bytes())
    low, high = env.action_space.low, env.action_space.high
    rng = np.random.default_rng(0)
    for seed in range(5):
        obs, _ = env.reset(seed=seed)
        obs = obs + 0.05 * rng.standard_normal(obs.shape).astype(obs.dtype)  # off the reset state
        expected, _ = model.predict(vecnormalize.normalize_obs(obs[None, :]), deterministic=True)
        a = np.clip(expected[0], -1, 1)
        np.testing.assert_allclose(policy(obs), low + 0.5 * (a + 1) * (high - low), rtol=1e-5, atol=1e-5)


def _marker_pickle(marker: Path) -> bytes:
    """A pickle that, when unpickled, creates ``marker`` (what a crafted model file would do)."""

    class Payload:
        def __reduce__(self):
            return (Path.touch, (marker,))

    return pickle.dumps(Payload())


def _rewritten(source: Path, target: Path, replace: dict[str, bytes]) -> None:
    with zipfile.ZipFile(source) as old, zipfile.ZipFile(target, "w") as new:
        for item in old.namelist():
            new.writestr(item, replace.get(item, old.read(item)))
    shutil.copy(metadata_path(source), metadata_path(target))


def test_a_crafted_model_file_runs_no_code(tmp_path: Path) -> None:
    """Two crafted zips that would run code under stable-baselines3's ``load``: a pickled object
    in ``data`` (never read) and a pickle in place of the weights (refused)."""
    pytest.importorskip("torch")
    marker = tmp_path / "ran"
    data = json.loads(zipfile.ZipFile(SHIPPED).read("data"))
    payload = base64.b64encode(_marker_pickle(marker)).decode()
    data["extra"] = {":type:": "<class 'object'>", ":serialized:": payload}
    _rewritten(SHIPPED, tmp_path / "data.zip", {"data": json.dumps(data).encode()})
    assert load_policy(tmp_path / "data.zip").actor is not None
    _rewritten(SHIPPED, tmp_path / "weights.zip", {"policy.pth": _marker_pickle(marker)})
    with pytest.raises(RolloutInputError, match=r"policy\.pth refused \(weights only\)"):
        load_policy(tmp_path / "weights.zip")
    assert not marker.exists()
    (tmp_path / "plain.zip").write_bytes(b"not a zip")
    shutil.copy(metadata_path(SHIPPED), tmp_path / "plain.json")
    with pytest.raises(RolloutInputError, match="not a stable-baselines3 model file"):
        load_policy(tmp_path / "plain.zip")


def test_rollout_runs_a_trained_policy_in_its_training_env(tmp_path: Path, capsys) -> None:
    pytest.importorskip("stable_baselines3")
    out = tmp_path / "ppo.npz"
    assert (
        main(["rollout", "--policy", str(SHIPPED), "--episodes", "2", "--steps", "100", "--out", str(out)])
        == 0
    )
    sidecar = json.loads(out.with_suffix(".json").read_text())
    assert sidecar["env"]["mode"] == "fast" and sidecar["env"]["frame_skip"] == 80
    assert sidecar["policy"]["name"] == "trained" and sidecar["policy"]["algorithm"] == "PPO"
    with np.load(out) as npz:
        assert not npz["terminated"].any()
    capsys.readouterr()


def test_rollout_refuses_a_policy_of_another_env_size(tmp_path: Path, capsys) -> None:
    pytest.importorskip("stable_baselines3")
    argv = [
        "rollout",
        "--policy",
        str(SHIPPED),
        "--env",
        "bikesim/UnmannedBicycle-v0",
        "--params",
        "unmanned",
    ]
    assert main([*argv, "--out", str(tmp_path / "x.npz")]) == 2
    err = capsys.readouterr().err
    assert "trained on 2 actions, this env has 3" in err
    assert not list(tmp_path.iterdir())


def test_without_the_rl_extra_the_error_says_how_to_install_it(monkeypatch: pytest.MonkeyPatch) -> None:
    import builtins

    real_import = builtins.__import__

    def no_torch(name, *args, **kwargs):
        if name == "torch":
            raise ImportError("No module named 'torch'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_torch)
    with pytest.raises(RolloutInputError, match=r"needs the rl extra \(pip install 'bikesim\[rl\]'\)"):
        load_policy(SHIPPED)


def _policy_with(tmp_path: Path, change) -> Path:
    zip_path = tmp_path / "p.zip"
    shutil.copy(SHIPPED, zip_path)
    meta = json.loads(metadata_path(SHIPPED).read_text())
    text = change(meta)
    metadata_path(zip_path).write_text(text if isinstance(text, str) else json.dumps(meta))
    return zip_path


@pytest.mark.parametrize(
    ("change", "fragment"),
    [
        (lambda m: m["observation_normalization"]["var"].__setitem__(0, -1.0), "var must be >= 0"),
        (lambda m: m.update(action_low=[-1e308, -1e308]), "action_low must be 2 finite numbers of magnitude"),
        (lambda m: m.update(action_low=m["action_high"]), "action_low must be below action_high"),
        (lambda m: m["observation_normalization"].update(clip=1e300), "epsilon and clip must be positive"),
        (lambda m: m["observation_normalization"].update(epsilon=10**30), "epsilon and clip must be"),
        (lambda m: "[" * 100_000 + "]" * 100_000, "is not a policy's JSON: RecursionError"),
        (lambda m: m["env_kwargs"].update(render_mode="human"), "render_mode is not a setting of the policy"),
        (lambda m: m["env_kwargs"].update(bogus=1), "the env_kwargs of"),
        (lambda m: m["env_kwargs"].update(frame_skip=10**9), "frame_skip: must be an integer in [1, 4000]"),
        (lambda m: m["env_kwargs"].update(reward_weights=5), "reward_weights: must be None"),
    ],
)
def test_a_bad_policy_json_is_one_line_and_exit_2(tmp_path: Path, capsys, change, fragment: str) -> None:
    pytest.importorskip("torch")
    path = _policy_with(tmp_path, change)
    out = tmp_path / "x.npz"
    assert main(["rollout", "--policy", str(path), "--steps", "10", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("bikesim: error: argument --policy: "), err
    assert fragment in err[0], err[0]
    assert not out.exists()


def test_a_policy_json_must_be_a_small_regular_file(tmp_path: Path) -> None:
    import os

    zip_path = tmp_path / "p.zip"
    shutil.copy(SHIPPED, zip_path)
    os.mkfifo(metadata_path(zip_path))  # would block a plain open() for ever
    with pytest.raises(RolloutInputError, match="must be a regular file"):
        trained_env(zip_path)
    metadata_path(zip_path).unlink()
    metadata_path(zip_path).write_text(" " * (2 << 20))
    with pytest.raises(RolloutInputError, match="larger than 1048576 bytes"):
        trained_env(zip_path)
