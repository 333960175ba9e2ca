"""Trained policies load with one call (:func:`bikesim.rollout.load_policy`, ``bikesim rollout
--policy FILE.zip``), normalization included; bad files give one-line errors."""

from __future__ import annotations

import json
import pickle
import shutil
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


def test_loaded_policy_acts_as_stable_baselines3_with_its_vecnormalize() -> None:
    pytest.importorskip("stable_baselines3")
    policy = load_policy(SHIPPED)
    env = policy.make_env()
    vecnormalize = pickle.loads((DOCS / "ppo_balance_3mps.vecnormalize.pkl").read_bytes())
    high = env.action_space.high
    for seed in range(5):
        obs, _ = env.reset(seed=seed)
        expected, _ = policy.model.predict(vecnormalize.normalize_obs(obs[None, :]), deterministic=True)
        np.testing.assert_allclose(policy(obs), np.clip(expected[0], -1, 1) * high, rtol=1e-6)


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

    def no_sb3(name, *args, **kwargs):
        if name == "stable_baselines3":
            raise ImportError("No module named 'stable_baselines3'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_sb3)
    with pytest.raises(RolloutInputError, match=r"needs the rl extra \(pip install 'bikesim\[rl\]'\)"):
        load_policy(SHIPPED)
