"""The unmanned bicycle's parameter files and presets, and the CLI commands that take them
(issue #4 item 7)."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from bikesim.cli import main
from bikesim.mechanism import MechanismParameters
from bikesim.mechanism.parameters import (
    MECHANISM_PRESETS,
    PROTOTYPE,
    UNMANNED_PRESETS,
    UnmannedParameters,
    resolve_any_parameters,
    save_unmanned_parameters,
)
from bikesim.parameters import BENCHMARK, CRESCENDO, ParameterError, save_parameters

CUSTOM = UnmannedParameters(BENCHMARK, MechanismParameters(m_load=6.0, stroke=0.08))


def test_presets_resolve() -> None:
    assert resolve_any_parameters("unmanned") == UnmannedParameters(CRESCENDO, PROTOTYPE)
    assert resolve_any_parameters("unmanned-4kg") == UnmannedParameters(CRESCENDO, MechanismParameters())
    assert resolve_any_parameters("benchmark") == BENCHMARK
    assert set(UNMANNED_PRESETS) == {"unmanned", "unmanned-4kg"}
    assert MECHANISM_PRESETS == {"prototype": PROTOTYPE, "light-4kg": MechanismParameters()}
    assert PROTOTYPE.m_load == 15.0 and MechanismParameters().m_load == 4.0


@pytest.mark.parametrize("suffix", [".toml", ".json"])
def test_files_round_trip(tmp_path: Path, suffix: str) -> None:
    path = tmp_path / f"bike{suffix}"
    save_unmanned_parameters(CUSTOM, path)
    assert resolve_any_parameters(str(path)) == CUSTOM
    plain = tmp_path / f"plain{suffix}"
    save_parameters(BENCHMARK, plain)
    assert resolve_any_parameters(str(plain)) == BENCHMARK


def test_mechanism_table_may_be_partial(tmp_path: Path) -> None:
    path = tmp_path / "bike.json"
    path.write_text(
        json.dumps({"bicycle": CRESCENDO.to_dict(), "mechanism": {"m_load": 2.5}}), encoding="utf-8"
    )
    got = resolve_any_parameters(str(path))
    assert isinstance(got, UnmannedParameters)
    assert got.mechanism == MechanismParameters(m_load=2.5)


@pytest.mark.parametrize(
    ("values", "message"),
    [
        ({"bicycle": {}, "mechanism": {}, "rider": {}}, "rider: unknown key in bike.json"),
        ({"bicycle": None}, "bicycle: missing table in bike.json"),
        ({"bicycle": "x", "mechanism": {}}, "bicycle: missing table"),
        ({"mechanism": {"size": 1.0}}, "mechanism.size: unknown key in bike.json"),
        ({"mechanism": {"b": -0.3}}, "mechanism.b: must be > 0"),
        ({"mechanism": {"L": 0.01}}, "mechanism.L: the mechanism cannot be assembled"),
    ],
)
def test_bad_files_name_the_field_and_the_rule(
    tmp_path: Path, values: dict[str, object], message: str
) -> None:
    values = {"bicycle": CRESCENDO.to_dict(), **values}
    path = tmp_path / "bike.json"
    path.write_text(json.dumps(values), encoding="utf-8")
    with pytest.raises(ParameterError, match=message.replace(".", r"\.")):
        resolve_any_parameters(str(path))


def test_bad_bicycle_table_names_its_symbol(tmp_path: Path) -> None:
    bicycle = {**CRESCENDO.to_dict(), "rR": -1.0}
    path = tmp_path / "bike.json"
    path.write_text(json.dumps({"bicycle": bicycle, "mechanism": {}}), encoding="utf-8")
    with pytest.raises(ParameterError, match="rR"):
        resolve_any_parameters(str(path))


def test_plain_bicycle_commands_refuse_the_unmanned_bicycle(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["linear", "--params", "unmanned"]) == 2
    _, err = capsys.readouterr()
    assert "'unmanned' is an unmanned bicycle; linear takes a plain bicycle" in err
    assert err.count("\n") == 1


def test_rollout_of_the_unmanned_bicycle(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    params = tmp_path / "bike.toml"
    save_unmanned_parameters(CUSTOM, params)
    out = tmp_path / "run.npz"
    argv = [
        "rollout",
        "--params",
        str(params),
        "--policy",
        "lqr",
        "--steps",
        "20",
        "--out",
        str(out),
        "--json",
    ]
    assert main(argv) == 0
    capsys.readouterr()
    sidecar = json.loads(out.with_suffix(".json").read_text(encoding="utf-8"))
    assert sidecar["env_id"] == "bikesim/UnmannedBicycle-v1"
    assert sidecar["params"] == BENCHMARK.to_dict()
    assert sidecar["mechanism"] == dataclasses.asdict(CUSTOM.mechanism)
    assert len(sidecar["observation_units"]) == 13
    with np.load(out) as data:
        assert data["actions"].shape == (1, 20, 3)
        assert data["observations"].shape == (1, 21, 13)


def test_rollout_refuses_the_plain_env_with_a_mechanism(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = [
        "rollout",
        "--params",
        "unmanned",
        "--env",
        "bikesim/Bicycle-v0",
        "--out",
        str(tmp_path / "r.npz"),
    ]
    assert main(argv) == 2
    _, err = capsys.readouterr()
    assert "argument --env: bikesim/Bicycle-v0 has no tilt mechanism" in err


@pytest.mark.slow
def test_compare_unmanned_exact_passes(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["compare", "--params", "unmanned", "--mode", "exact", "--json"]) == 0
    out, _ = capsys.readouterr()
    data = json.loads(out)
    assert data["passed"]
    quantities = [row["quantity"] for row in data["rows"]]
    assert sum("welded frame" in q for q in quantities) == 3
    assert sum("platform driven" in q for q in quantities) == 2
    assert sum("static balance" in q for q in quantities) == 2
