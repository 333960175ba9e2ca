"""A fuzz suite for bad input (issue #13 item 2): malformed parameter files (TOML and JSON, the
plain and the unmanned bicycle) through the reference commands, and malformed values of every
numeric option, with the outcome of each in a category: exit 0 (valid after all), 1 (a
computation that found nothing, one line) or 2 (bad input, one line naming the field or
argument) — never a traceback, never another status.  Seeded, so a failure reproduces."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from bikesim.cli import main
from bikesim.mechanism import MechanismParameters
from bikesim.mechanism.parameters import UnmannedParameters, save_unmanned_parameters
from bikesim.parameters import BENCHMARK, save_parameters


def _reliability_script():  # the malformed values are scripts/checks/reliability.py's, one list for both
    import importlib.util

    path = Path(__file__).resolve().parents[2] / "scripts" / "checks" / "reliability.py"
    spec = importlib.util.spec_from_file_location("reliability", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


_SCRIPT = _reliability_script()
#: Values a field may be replaced with (TOML / JSON text).
GARBAGE = [value for value in _SCRIPT.GARBAGE if len(value) < 4000] + ["{}"]
COMMANDS = (
    ["linear"],
    ["eig", "--source", "reference", "--speeds", "3,5"],
    ["critical-speeds", "--source", "reference"],
    ["equilibria", "--lean", "5", "--speed", "5"],
)


def _outcome(capsys: pytest.CaptureFixture[str], argv: list[str]) -> tuple[int, str]:
    status = main(argv)
    _, err = capsys.readouterr()
    assert "Traceback" not in err, argv
    assert status in (0, 1, 2), (argv, status, err)
    if status:
        lines = [line for line in err.splitlines() if not line.startswith("bikesim: warning:")]
        assert len(lines) == 1 and lines[0].startswith("bikesim: error: "), (argv, err)
        return status, lines[0]
    return status, ""


def _toml_value(value: str) -> str:
    return value if not value.startswith("{") else "{}"


def _mutations(rng: np.random.Generator, fields: list[str], n: int) -> list[tuple[str, str]]:
    """(field, replacement) pairs, seeded."""
    return [
        (fields[int(rng.integers(len(fields)))], GARBAGE[int(rng.integers(len(GARBAGE)))]) for _ in range(n)
    ]


@pytest.mark.parametrize("fmt", ["toml", "json"])
def test_fuzzed_bicycle_files(tmp_path: Path, capsys: pytest.CaptureFixture[str], fmt: str) -> None:
    rng = np.random.default_rng(13)
    counts = {0: 0, 1: 0, 2: 0}
    base = tmp_path / f"base.{fmt}"
    save_parameters(BENCHMARK, base)
    text = base.read_text()
    for i, (field, value) in enumerate(_mutations(rng, list(BENCHMARK.to_dict()), 24)):
        path = tmp_path / f"m{i}.{fmt}"
        if fmt == "toml":
            lines = [f"{field} = {_toml_value(value)}" if line.startswith(f"{field} =") else line
                     for line in text.splitlines()]  # fmt: skip
            path.write_text("\n".join(lines) + "\n")
        else:
            table = json.loads(text)
            try:
                table[field] = json.loads(value)
            except json.JSONDecodeError:  # nan, inf, 1e400: JSON has no such numbers; write them raw
                table[field] = "__RAW__"
            path.write_text(json.dumps(table).replace('"__RAW__"', value))
        command = COMMANDS[i % len(COMMANDS)]
        status, line = _outcome(capsys, [command[0], "--params", str(path), *command[1:]])
        counts[status] += 1
        if status == 2:
            assert field in line or path.name in line, line
    # Truncated and binary files.
    for j, junk in enumerate([text[: len(text) // 2], "\x00\xff\xfe" * 10, "", "[[[", text + text]):
        path = tmp_path / f"j{j}.{fmt}"
        path.write_bytes(junk.encode("latin-1"))
        status, _ = _outcome(capsys, ["linear", "--params", str(path)])
        counts[status] += 1
    assert counts[2] >= 15  # mostly refused; the few valid replacements (e.g. 2.0) pass


def test_fuzzed_unmanned_files(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rng = np.random.default_rng(4)
    base = tmp_path / "u.toml"
    save_unmanned_parameters(UnmannedParameters(BENCHMARK, MechanismParameters()), base)
    text = base.read_text()
    mechanism_fields = [f for f in MechanismParameters.__dataclass_fields__]
    for i, (field, value) in enumerate(_mutations(rng, mechanism_fields, 12)):
        in_mechanism = False
        lines = []
        for line in text.splitlines():
            in_mechanism = in_mechanism or line.strip() == "[mechanism]"
            lines.append(
                f"{field} = {_toml_value(value)}" if in_mechanism and line.startswith(f"{field} =") else line
            )
        path = tmp_path / f"u{i}.toml"
        path.write_text("\n".join(lines) + "\n")
        status, line = _outcome(capsys, ["rollout", "--params", str(path), "--steps", "1", "--out",
                                         str(tmp_path / f"r{i}.npz")])  # fmt: skip
        if status == 2:
            assert field in line or path.name in line, line


REF = ["--params", "benchmark", "--source", "reference", "--speed", "5"]
NUMERIC_OPTIONS = {
    ("linear", "--speed"): ["linear", "--params", "benchmark"],
    ("eig", "--speeds"): ["eig", "--params", "benchmark", "--source", "reference"],
    ("equilibria", "--lean"): ["equilibria", "--params", "benchmark", "--speed", "5"],
    ("equilibria", "--speed"): ["equilibria", "--params", "benchmark", "--lean", "5"],
    ("simulate", "--lean-rate"): ["simulate", *REF, "--duration", "0.05"],
    ("simulate", "--duration"): ["simulate", *REF],
    ("rollout", "--episodes"): ["rollout", "--steps", "1", "--out", "OUT"],
    ("vehicle", "--speed"): ["vehicle", "--kind", "car", "--steer", "5", "--duration", "1.0"],
}  # fmt: skip
BAD_NUMBERS = [*_SCRIPT.NUMBERS, "é"]


@pytest.mark.parametrize(("command", "option"), list(NUMERIC_OPTIONS))
def test_fuzzed_numeric_options(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], command: str, option: str
) -> None:
    base = [
        tmp_path.joinpath("x.npz").as_posix() if a == "OUT" else a for a in NUMERIC_OPTIONS[command, option]
    ]
    for value in BAD_NUMBERS:
        status, line = _outcome(capsys, [*base, f"{option}={value}"])
        if status == 2:
            assert option in line or "argument" in line, line
        elif value in ("nan", "inf", "-inf", "1e400", "1e9"):
            pytest.fail(f"{command} {option}={value} was accepted (status {status})")


def test_fuzzed_policy_files(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Entries of a trained policy's JSON replaced by malformed values: ``rollout --policy`` ends
    in exit 0 (valid after all) or one line, exit 2, naming ``--policy`` — never a traceback."""
    pytest.importorskip("torch")
    rng = np.random.default_rng(23)
    for i in range(24):
        keys = _SCRIPT.POLICY_KEYS[int(rng.integers(len(_SCRIPT.POLICY_KEYS)))]
        value = _SCRIPT.GARBAGE[int(rng.integers(len(_SCRIPT.GARBAGE)))]
        path = _SCRIPT.policy_case(tmp_path, i, keys, value)
        argv = ["rollout", "--policy", str(path), "--steps", "2", "--out", str(tmp_path / f"o{i}.npz")]
        status, line = _outcome(capsys, argv)
        assert status in (0, 2), (keys, value, line)
        if status == 2:
            assert line.startswith("bikesim: error: argument --policy: "), (keys, value, line)


@pytest.mark.parametrize("env_id", ["bikesim/Bicycle-v0", "bikesim/UnmannedBicycle-v1"])
def test_fuzzed_env_arguments(env_id: str) -> None:
    """Constructor arguments given malformed values: accepted, or a ``ValueError`` whose message
    starts with the argument's name (gymnasium's own ``render_mode`` and ``max_episode_steps``
    handling aside); ``scripts/checks/reliability.py`` counts every case."""
    rng = np.random.default_rng(7)
    keys = _SCRIPT.env_arguments(env_id)
    for _ in range(30):
        key = keys[int(rng.integers(len(keys)))]
        value = _SCRIPT.ENV_VALUES[int(rng.integers(len(_SCRIPT.ENV_VALUES)))]
        result = _SCRIPT.env_kwarg_outcome(env_id, key, value)
        assert not result.startswith("bad"), (key, value, result)
