"""The ``bikesim`` command line (:mod:`bikesim.cli`): output shapes, values, and bad input."""

from __future__ import annotations

import dataclasses
import json
import math
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from bikesim import cli
from bikesim.cli import linear as cli_linear
from bikesim.cli import main, max_relative_error, parse_leans, parse_speeds
from bikesim.parameters import BENCHMARK, save_parameters
from bikesim.reference.linear import canonical_matrices, critical_speeds, eigenvalues, state_space
from bikesim.reference.steady_turn import SteadyTurnSolver


def run_json(capsys: pytest.CaptureFixture[str], argv: list[str]) -> Any:
    """Run ``main(argv + ['--json'])``; check status 0 and an empty stderr; the parsed stdout."""
    status = main([*argv, "--json"])
    out, err = capsys.readouterr()
    assert status == 0, err
    assert err == ""
    return json.loads(out)


def as_complex(rows: list[list[list[float]]]) -> np.ndarray:
    array = np.asarray(rows, dtype=float)
    assert array.ndim == 3 and array.shape[1:] == (4, 2)
    return array[..., 0] + 1j * array[..., 1]


def assert_plain_floats(value: Any) -> None:
    """Every number in a JSON value is a float (not an int, a string or a bool)."""
    if isinstance(value, list):
        for item in value:
            assert_plain_floats(item)
    else:
        assert type(value) is float, value


def assert_close_relative(actual: np.ndarray, expected: np.ndarray, rtol: float) -> None:
    error = np.abs(actual - expected) / np.abs(expected)
    assert np.all(error <= rtol), f"max relative error {error.max():.3g} > {rtol}"


# -- --speeds ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("spec", "expected"),
    [
        ("0,0.5,1", [0.0, 0.5, 1.0]),
        (" 3 , 5 ", [3.0, 5.0]),
        ("4.5", [4.5]),
        ("0,0.5,..,2", [0.0, 0.5, 1.0, 1.5, 2.0]),
        ("1,3,..,9", [1.0, 3.0, 5.0, 7.0, 9.0]),
        ("0,1,..,1", [0.0, 1.0]),
        ("0, 0.1, .., 0.3", [0.0, 0.1, 0.2, 0.3]),
    ],
)
def test_parse_speeds(spec: str, expected: list[float]) -> None:
    assert parse_speeds(spec) == pytest.approx(expected, rel=0, abs=1e-15)


def test_parse_speeds_progression_has_exact_ends_and_tolerant_endpoint() -> None:
    speeds = parse_speeds("0,0.5,..,10")
    assert len(speeds) == 21
    assert speeds[0] == 0.0 and speeds[-1] == 10.0
    assert np.allclose(np.diff(speeds), 0.5, rtol=0, atol=1e-14)
    # 0.1 is not exactly representable: the endpoint is found within the tolerance.
    speeds = parse_speeds("0,0.1,..,0.7")
    assert len(speeds) == 8 and speeds[-1] == 0.7
    assert parse_speeds(cli.DEFAULT_TABLE_SPEEDS) == [float(v) for v in range(11)]


@pytest.mark.parametrize(
    ("spec", "fragment"),
    [
        ("", "no speeds"),
        ("1,,2", "empty"),
        ("1,x", "'x' is not a number"),
        ("nan", "finite"),
        ("1,inf", "finite"),
        ("-1", ">= 0"),
        ("0,..,10", "first,second,..,last"),
        ("0,1,..", "first,second,..,last"),
        ("0,1,..,5,6", "first,second,..,last"),
        ("1,1,..,5", "step"),
        ("2,1,..,0", "step"),
        ("0,1,..,0.5", "second"),
        ("0,0.3,..,1", "not on the progression"),
        ("0,1e-9,..,1", "at most"),
    ],
)
def test_parse_speeds_rejects(spec: str, fragment: str) -> None:
    with pytest.raises(ValueError) as info:
        parse_speeds(spec)
    assert fragment in str(info.value)
    assert "\n" not in str(info.value)


# -- linear -----------------------------------------------------------------------------------


def test_linear_json_equals_canonical_matrices(capsys: pytest.CaptureFixture[str]) -> None:
    data = run_json(capsys, ["linear", "--params", "benchmark"])
    assert set(data) == {"M", "C1", "K0", "K2"}
    mats = canonical_matrices(BENCHMARK)
    for key in ("M", "C1", "K0", "K2"):
        assert_plain_floats(data[key])
        assert np.array_equal(np.asarray(data[key]), getattr(mats, key))
    assert {k: data[k] for k in ("M", "C1", "K0", "K2")} == mats.as_dict()


def test_linear_json_with_speed_adds_state_space(capsys: pytest.CaptureFixture[str]) -> None:
    data = run_json(capsys, ["linear", "--params", "benchmark", "--speed", "5"])
    assert set(data) == {"M", "C1", "K0", "K2", "A", "B"}
    A, B = state_space(BENCHMARK, 5.0)
    assert np.asarray(data["A"]).shape == (4, 4) and np.asarray(data["B"]).shape == (4, 2)
    assert np.array_equal(np.asarray(data["A"]), A)
    assert np.array_equal(np.asarray(data["B"]), B)
    assert_plain_floats(data["A"])
    assert_plain_floats(data["B"])


def test_linear_text(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["linear", "--params", "benchmark", "--speed", "4"]) == 0
    out, err = capsys.readouterr()
    assert err == ""
    for key in ("M:", "C1:", "K0:", "K2:", "A:", "B:"):
        assert key in out
    assert "80.81722" in out  # M[0, 0], printed with up to 14 significant digits
    assert f"{canonical_matrices(BENCHMARK).M[0, 1]:.14g}" in out


def test_python_dash_m_linear_json() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "bikesim", "linear", "--params", "benchmark", "--json"],
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""
    data = json.loads(result.stdout)
    assert data == canonical_matrices(BENCHMARK).as_dict()


# -- params files -----------------------------------------------------------------------------


def test_params_from_toml_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    variant = dataclasses.replace(BENCHMARK, mB=70.0, c=0.1)
    path = tmp_path / "variant.toml"
    save_parameters(variant, path)
    data = run_json(capsys, ["linear", "--params", str(path)])
    assert data == canonical_matrices(variant).as_dict()
    assert data != canonical_matrices(BENCHMARK).as_dict()
    data = run_json(capsys, ["critical-speeds", "--params", str(path), "--source", "reference"])
    weave, capsize = critical_speeds(variant)
    assert (data["weave"], data["capsize"]) == (weave, capsize)


def test_params_from_json_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "bench.json"
    save_parameters(BENCHMARK, path)
    data = run_json(capsys, ["eig", "--params", str(path), "--source", "reference", "--speeds", "2"])
    assert np.array_equal(as_complex(data["eigenvalues"]), eigenvalues(BENCHMARK, [2.0]))


# -- eig --------------------------------------------------------------------------------------


def test_eig_reference_equals_eigenvalues(capsys: pytest.CaptureFixture[str]) -> None:
    data = run_json(
        capsys, ["eig", "--params", "benchmark", "--source", "reference", "--speeds", "0,0.5,..,10"]
    )
    assert set(data) == {"source", "speeds", "eigenvalues"}
    assert data["source"] == "reference"
    speeds = parse_speeds("0,0.5,..,10")
    assert data["speeds"] == speeds
    assert_plain_floats(data["speeds"])
    assert_plain_floats(data["eigenvalues"])
    values = as_complex(data["eigenvalues"])
    assert values.shape == (21, 4)
    assert np.array_equal(values, eigenvalues(BENCHMARK, speeds))


def test_eig_mujoco_exact_matches_reference(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["eig", "--params", "benchmark", "--source", "mujoco", "--mode", "exact", "--speeds", "3,5"]
    data = run_json(capsys, argv)
    assert set(data) == {"source", "mode", "method", "speeds", "eigenvalues"}
    assert (data["source"], data["mode"], data["method"]) == ("mujoco", "exact", "step")
    assert data["speeds"] == [3.0, 5.0]
    values = as_complex(data["eigenvalues"])
    assert values.shape == (2, 4)
    # The MuJoCo model, identified by finite differences, against the formulas of the paper
    # (measured: 9.9e-10 at the default timestep, README's validation table).
    assert_close_relative(values, eigenvalues(BENCHMARK, [3.0, 5.0]), rtol=1e-8)


def test_eig_mujoco_defaults_to_the_exact_mode_and_the_step_map(capsys: pytest.CaptureFixture[str]) -> None:
    data = run_json(capsys, ["eig", "--params", "benchmark", "--source", "mujoco", "--speeds", "5"])
    assert (data["mode"], data["method"]) == ("exact", "step")  # the envs' mode
    values = as_complex(data["eigenvalues"])
    assert values.shape == (1, 4)
    # Sorted by real, then imaginary part.
    keys = [(z.real, z.imag) for z in values[0]]
    assert keys == sorted(keys)
    # The knife edge: within 1e-9 of the reference (measured 1.4e-10 at 5 m/s).
    assert_close_relative(values, eigenvalues(BENCHMARK, [5.0]), rtol=1e-9)


def test_eig_mujoco_fast_mode_is_close_to_the_knife_edge(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["eig", "--params", "benchmark", "--source", "mujoco", "--mode", "fast", "--speeds", "5"]
    values = as_complex(run_json(capsys, argv)["eigenvalues"])
    # The soft contacts are close to, not equal to, the knife edge (measured 1.1e-3 at 5 m/s).
    assert_close_relative(values, eigenvalues(BENCHMARK, [5.0]), rtol=3e-3)


def test_eig_text_has_one_row_per_speed(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["eig", "--params", "benchmark", "--source", "reference", "--speeds", "1,2,7"]) == 0
    out, err = capsys.readouterr()
    assert err == ""
    rows = [line for line in out.splitlines() if line.strip().split(" ")[0] in ("1.0", "2.0", "7.0")]
    assert len(rows) == 3
    assert f"{eigenvalues(BENCHMARK, [7.0])[0, 0].real:.9f}" in rows[2]


# -- critical-speeds --------------------------------------------------------------------------


def test_critical_speeds_reference(capsys: pytest.CaptureFixture[str]) -> None:
    data = run_json(capsys, ["critical-speeds", "--params", "benchmark", "--source", "reference"])
    assert set(data) == {"source", "weave", "capsize"}
    assert (data["weave"], data["capsize"]) == critical_speeds(BENCHMARK)
    assert_plain_floats([data["weave"], data["capsize"]])


def test_critical_speeds_mujoco(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["critical-speeds", "--params", "benchmark", "--source", "mujoco", "--mode", "exact"]
    data = run_json(capsys, argv)
    assert set(data) == {"source", "mode", "method", "weave", "capsize"}
    weave, capsize = critical_speeds(BENCHMARK)
    assert data["weave"] == pytest.approx(weave, rel=1e-6)
    assert data["capsize"] == pytest.approx(capsize, rel=1e-6)


def test_critical_speeds_absent_is_null(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(cli_linear, "critical_speeds", lambda p: (None, None))
    data = run_json(capsys, ["critical-speeds", "--params", "benchmark", "--source", "reference"])
    assert data["weave"] is None and data["capsize"] is None
    assert main(["critical-speeds", "--params", "benchmark", "--source", "reference"]) == 0
    assert "none" in capsys.readouterr().out


# -- table ------------------------------------------------------------------------------------


def test_table_json(capsys: pytest.CaptureFixture[str]) -> None:
    data = run_json(capsys, ["table", "--params", "benchmark", "--speeds", "5"])
    assert {"speeds", "reference", "fast", "exact", "critical_speeds"} <= set(data)
    assert data["speeds"] == [5.0]
    reference = as_complex(data["reference"])
    assert np.array_equal(reference, eigenvalues(BENCHMARK, [5.0]))
    assert_close_relative(as_complex(data["exact"]), reference, rtol=1e-6)
    assert_close_relative(as_complex(data["fast"]), reference, rtol=2e-2)
    errors = data["max_relative_error"]
    assert set(errors) == {"fast", "exact"}
    assert errors["exact"][0] < 1e-6 and errors["fast"][0] < 2e-2
    crit = data["critical_speeds"]
    assert set(crit) == {"reference", "fast", "exact"}
    for value in crit.values():
        assert set(value) == {"weave", "capsize"}
    assert (crit["reference"]["weave"], crit["reference"]["capsize"]) == critical_speeds(BENCHMARK)
    assert crit["exact"]["weave"] == pytest.approx(crit["reference"]["weave"], rel=1e-6)
    assert crit["exact"]["capsize"] == pytest.approx(crit["reference"]["capsize"], rel=1e-6)


def test_table_text(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["table", "--params", "benchmark", "--speeds", "5"]) == 0
    out, err = capsys.readouterr()
    assert err == ""
    for fragment in ("reference", "MuJoCo fast", "MuJoCo exact", "max rel. error", "weave", "capsize"):
        assert fragment in out
    assert f"{critical_speeds(BENCHMARK)[0]:.10f}" in out


def test_max_relative_error_pairs_roots() -> None:
    ref = np.array([-2.0, -1 - 1j, -1 + 1j, 3.0])
    assert max_relative_error(ref, ref[::-1]) == 0.0
    assert max_relative_error(ref, ref * (1 + 1e-3)) == pytest.approx(1e-3)


# -- --lean (number lists of either sign) ------------------------------------------------------


def test_parse_leans_allows_negative_and_progressions() -> None:
    assert parse_leans("-30,-20,..,30") == [-30.0, -20.0, -10.0, 0.0, 10.0, 20.0, 30.0]
    assert parse_leans(" 5, -5 ") == [5.0, -5.0]
    assert parse_leans("-0") == [0.0] and math.copysign(1.0, parse_leans("-0")[0]) == 1.0


@pytest.mark.parametrize(
    ("spec", "fragment"),
    [
        ("90", "|lean| < 90"),
        ("-89.9,-90", "|lean| < 90"),
        ("nan", "finite"),
        ("5,x", "'x'"),
        ("", "no leans"),
    ],
)
def test_parse_leans_rejects(spec: str, fragment: str) -> None:
    with pytest.raises(ValueError) as info:
        parse_leans(spec)
    assert fragment in str(info.value)
    assert "\n" not in str(info.value)


def test_parse_speeds_still_rejects_negative() -> None:
    with pytest.raises(ValueError, match="must be >= 0"):
        parse_speeds("1,-2")


# -- equilibria -------------------------------------------------------------------------------

TURN_KEYS = [
    "lean_deg",
    "steer_deg",
    "speed",
    "steer_torque",
    "pitch_deg",
    "yaw_rate",
    "radius_rear",
    "radius_front",
    "radius_com",
    "stable",
]


def test_equilibria_json_at_speed(capsys: pytest.CaptureFixture[str]) -> None:
    data = run_json(capsys, ["equilibria", "--params", "benchmark", "--lean", "5,10", "--speed", "5"])
    assert isinstance(data, list) and len(data) == 2
    solver = SteadyTurnSolver(BENCHMARK)
    for lean_deg, turn in zip((5.0, 10.0), data, strict=True):
        assert list(turn) == [*TURN_KEYS, "equilibrium"] and turn.pop("equilibrium") is True
        assert type(turn["stable"]) is bool
        assert_plain_floats([turn[key] for key in TURN_KEYS[:-1]])
        assert turn["lean_deg"] == pytest.approx(lean_deg, abs=1e-12)
        assert turn["speed"] == 5.0
        assert turn == solver.solve(lean=math.radians(lean_deg), speed=5.0).as_dict()
    # 5 and 10 deg at 5 m/s are self-stable turns to the right.
    assert all(turn["stable"] and turn["steer_deg"] > 0 and turn["yaw_rate"] > 0 for turn in data)


def test_equilibria_json_at_steer(capsys: pytest.CaptureFixture[str]) -> None:
    data = run_json(capsys, ["equilibria", "--params", "benchmark", "--lean", "5,10", "--steer", "3"])
    assert [list(turn) for turn in data] == [[*TURN_KEYS, "equilibrium"]] * 2
    for lean_deg, turn in zip((5.0, 10.0), data, strict=True):
        assert turn["steer_deg"] == pytest.approx(3.0, abs=1e-12)
        assert turn["lean_deg"] == pytest.approx(lean_deg, abs=1e-12)
    # More lean at the same steer needs more speed.
    assert 0.0 < data[0]["speed"] < data[1]["speed"]


def test_equilibria_negative_leans_mirror(capsys: pytest.CaptureFixture[str]) -> None:
    right = run_json(capsys, ["equilibria", "--params", "benchmark", "--lean", "10", "--steer", "3"])[0]
    # A value starting with '-' right after the option (argparse alone would call it an option).
    left = run_json(capsys, ["equilibria", "--params", "benchmark", "--lean", "-10", "--steer", "-3"])[0]
    left_list = run_json(capsys, ["equilibria", "--params", "benchmark", "--lean", "-10,-5", "--steer", "-3"])
    assert left_list[0] == left
    for key in ("lean_deg", "steer_deg", "steer_torque", "yaw_rate"):
        assert left[key] == pytest.approx(-right[key], rel=1e-9, abs=1e-12)
    for key in ("speed", "pitch_deg", "radius_rear", "radius_front", "radius_com"):
        assert left[key] == pytest.approx(right[key], rel=1e-9, abs=1e-12)


def test_equilibria_text(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["equilibria", "--params", "benchmark", "--lean", "5,10,20,30", "--speed", "5"]) == 0
    out, err = capsys.readouterr()
    assert err == ""
    for fragment in ("lean [deg]", "steer [deg]", "T_delta [N m]", "R rear [m]", "stable", "benchmark"):
        assert fragment in out
    rows = [
        line.split() for line in out.splitlines() if line.strip().startswith(("5.0", "10.0", "20.0", "30.0"))
    ]
    assert [row[0] for row in rows] == ["5.000000", "10.000000", "20.000000", "30.000000"]
    assert [row[-1] for row in rows] == ["yes", "yes", "no", "no"]
    turn = SteadyTurnSolver(BENCHMARK).solve(lean=math.radians(30.0), speed=5.0)
    assert rows[3][6] == f"{turn.radius_rear:.6f}"


def test_equilibria_no_turn_is_a_row_with_its_reason_and_exit_1(capsys: pytest.CaptureFixture[str]) -> None:
    status = main(["equilibria", "--params", "benchmark", "--lean", "5,60", "--speed", "5", "--json"])
    out, err = capsys.readouterr()
    assert status == 1
    found, missing = json.loads(out)
    assert found["equilibrium"] is True and found["lean_deg"] == pytest.approx(5.0)
    assert missing == {"lean_deg": 60.0, "equilibrium": False, "reason": "the root search did not converge"}
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("bikesim: error: no steady turn with speed 5.0 m/s at lean 60.0 deg: the root")
    assert main(["equilibria", "--params", "benchmark", "--lean", "0,5", "--speed", "5"]) == 0
    assert "0.000000     0.000000" in capsys.readouterr().out  # lean 0: upright straight running


# -- simulate ---------------------------------------------------------------------------------

SERIES = ["t", "lean", "steer", "yaw", "speed", "energy"]
FIG4 = ["simulate", "--params", "benchmark", "--speed", "4.6", "--lean-rate", "0.5", "--duration", "1"]


def test_simulate_mujoco_exact_matches_reference(capsys: pytest.CaptureFixture[str]) -> None:
    ref = run_json(capsys, [*FIG4, "--source", "reference"])
    sim = run_json(capsys, [*FIG4, "--source", "mujoco", "--mode", "exact"])
    for data in (ref, sim):
        assert list(data) == [*SERIES, "stopped"]
        assert data["stopped"] is None
        assert len(data["t"]) == 101
        for key in SERIES:
            assert len(data[key]) == 101
            assert_plain_floats(data[key])
    assert sim["t"] == ref["t"]
    assert ref["t"][0] == 0.0 and ref["t"][-1] == 1.0
    assert np.allclose(np.diff(ref["t"]), 0.01, rtol=0, atol=1e-12)
    assert ref["lean"][0] == 0.0 and ref["speed"][0] == pytest.approx(4.6, abs=1e-12)
    # MuJoCo's knife-edge model against the integrated reference equations, sample by sample.
    lean_error = np.abs(np.asarray(sim["lean"]) - np.asarray(ref["lean"]))
    assert np.max(lean_error) < 1e-6
    assert np.max(np.abs(np.asarray(sim["steer"]) - np.asarray(ref["steer"]))) < 1e-6
    assert np.max(np.abs(np.asarray(sim["yaw"]) - np.asarray(ref["yaw"]))) < 1e-6
    assert np.max(np.abs(np.asarray(sim["speed"]) - np.asarray(ref["speed"]))) < 1e-6
    # Both conserve energy, with the same zero (the floor): MuJoCo's RK4 at the envs' 5 ms to
    # within 7e-10 of it.
    assert np.max(np.abs(np.asarray(sim["energy"]) - np.asarray(ref["energy"]))) < 1e-9 * ref["energy"][0]
    assert np.ptp(ref["energy"]) < 1e-8 * ref["energy"][0]
    # The kick leans the bicycle right first (Meijaard et al. 2007, Fig. 4).
    assert max(ref["lean"][:20]) > 0.01


def test_simulate_steer_torque_same_sign_in_both(capsys: pytest.CaptureFixture[str]) -> None:
    argv = [
        "simulate",
        "--params",
        "benchmark",
        "--speed",
        "5",
        "--steer-torque",
        "-0.3",
        "--duration",
        "0.5",
    ]
    ref = run_json(capsys, [*argv, "--source", "reference"])
    sim = run_json(capsys, [*argv, "--source", "mujoco", "--mode", "exact"])
    assert np.max(np.abs(np.asarray(sim["steer"]) - np.asarray(ref["steer"]))) < 1e-6
    # Steering left at speed leans the bicycle right (the countersteer).
    assert ref["steer"][10] < 0.0 and ref["lean"][-1] > 0.0


@pytest.mark.parametrize("source", ["reference", "mujoco"])
def test_simulate_stops_when_fallen(source: str, capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["simulate", "--params", "benchmark", "--source", source, "--speed", "3", "--lean-rate", "0.5"]
    data = run_json(capsys, [*argv, "--duration", "5"])
    assert isinstance(data["stopped"], str) and "45" in data["stopped"]
    assert data["t"][-1] < 2.0  # weave-unstable at 3 m/s: it falls within 2 s
    assert abs(data["lean"][-1]) >= math.radians(45.0) - 1e-9
    assert all(abs(x) < math.radians(45.0) for x in data["lean"][:-1])
    assert len({len(data[key]) for key in SERIES}) == 1


def test_simulate_text(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["simulate", "--params", "benchmark", "--source", "reference", "--speed", "5"]
    assert main([*argv, "--lean-rate", "-1e-3", "--duration", "0.05"]) == 0
    out, err = capsys.readouterr()
    assert err == ""
    for fragment in ("t [s]", "lean [rad]", "steer [rad]", "yaw [rad]", "energy [J]", "(6 samples)"):
        assert fragment in out
    assert "lean rate -0.001 rad/s" in out
    rows = [line.split() for line in out.splitlines() if line.startswith("0.0")]
    assert [row[0] for row in rows] == [
        "0.000000",
        "0.010000",
        "0.020000",
        "0.030000",
        "0.040000",
        "0.050000",
    ]
    assert float(rows[-1][1]) < 0.0  # kicked to the left


def test_simulate_sample_is_a_multiple_of_the_timestep(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["simulate", "--params", "benchmark", "--source", "mujoco", "--speed", "5", "--duration", "0.01"]
    data = run_json(capsys, [*argv, "--mode", "fast", "--sample", "0.0025"])  # fast: 0.25 ms
    assert len(data["t"]) == 5 and data["t"][-1] == pytest.approx(0.01, abs=1e-15)
    assert main([*argv, "--sample", "0.0025"]) == 2  # the default, exact at the envs' 5 ms
    assert "not a multiple of the MuJoCo timestep 0.005 s" in capsys.readouterr().err


def test_simulate_defaults_to_the_envs_exact_mode_and_step(capsys: pytest.CaptureFixture[str]) -> None:
    default = run_json(capsys, [*FIG4, "--source", "mujoco"])
    exact = [*FIG4, "--source", "mujoco", "--mode", "exact", "--timestep", "0.005"]
    assert default == run_json(capsys, exact)
    reference = run_json(capsys, [*FIG4, "--source", "reference"])
    assert np.max(np.abs(np.asarray(default["lean"]) - np.asarray(reference["lean"]))) < 1e-8


# -- compare ----------------------------------------------------------------------------------

ROW_KEYS = {"mode", "quantity", "mujoco", "reference", "error", "tolerance", "pass"}


def _fake_report(fail: bool) -> Callable[..., list[Any]]:
    from bikesim.validation.regression import Row

    def report(
        params: object, mode: str, progress: Callable[[str], None] | None = None, **_: object
    ) -> list[Any]:
        assert progress is not None
        progress("eigenvalues")
        return [
            Row("eigenvalues (max relative error)", float("nan"), float("nan"), 1e-9, 1e-4),
            Row("weave speed [m/s]", 4.3, 4.29, 2e-3 if fail and mode == "fast" else 1e-9, 1e-4),
        ]

    return report


def test_compare_json_stub_nan_is_null_and_failure_exits_1(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import bikesim.validation.regression

    monkeypatch.setattr(bikesim.validation.regression, "regression_report", _fake_report(fail=True))
    status = main(["compare", "--params", "benchmark", "--json"])
    out, err = capsys.readouterr()
    assert status == 1
    # With --json too, stderr carries only the progress lines (issue #13: progress on long runs).
    assert all(line.startswith("bikesim compare: ") for line in err.splitlines()) and err
    data = json.loads(out)
    assert set(data) == {"rows", "passed"} and data["passed"] is False
    assert [row["mode"] for row in data["rows"]] == ["fast", "fast", "exact", "exact"]
    assert all(set(row) == ROW_KEYS for row in data["rows"])
    assert data["rows"][0]["mujoco"] is None and data["rows"][0]["reference"] is None
    assert [row["pass"] for row in data["rows"]] == [True, False, True, True]
    monkeypatch.setattr(bikesim.validation.regression, "regression_report", _fake_report(fail=False))
    assert main(["compare", "--params", "benchmark", "--mode", "exact", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["passed"] is True and [row["mode"] for row in data["rows"]] == ["exact", "exact"]


def test_compare_text_stub(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    import bikesim.validation.regression

    monkeypatch.setattr(bikesim.validation.regression, "regression_report", _fake_report(fail=True))
    status = main(["compare", "--params", "benchmark"])
    out, err = capsys.readouterr()
    assert status == 1
    for fragment in ("quantity", "MuJoCo", "reference", "error", "tolerance", "pass", "FAIL"):
        assert fragment in out
    assert out.splitlines()[-1] == "3 of 4 passed"
    lines = err.splitlines()
    assert lines[:2] == [
        "bikesim compare: fast mode: eigenvalues",
        "bikesim compare: exact mode: eigenvalues",
    ]
    assert lines[2:] == ["bikesim: error: 1 of 4 regression quantities exceed their tolerance"]
    monkeypatch.setattr(bikesim.validation.regression, "regression_report", _fake_report(fail=False))
    assert main(["compare", "--params", "benchmark", "--mode", "fast"]) == 0
    out, err = capsys.readouterr()
    assert out.splitlines()[-1] == "2 of 2 passed"
    assert err.splitlines() == ["bikesim compare: fast mode: eigenvalues"]


@pytest.mark.slow
def test_compare_exact_json(capsys: pytest.CaptureFixture[str]) -> None:
    # The full exact-mode regression (~10 s): eigenvalues, critical speeds, four runs, four turns
    # and the two rows of each of two stable turn-family members.
    assert main(["compare", "--params", "benchmark", "--mode", "exact", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data) == {"rows", "passed"}
    assert data["passed"] is True
    rows = data["rows"]
    assert len(rows) == 31
    family = [row["quantity"] for row in rows if row["quantity"].startswith("family ")]
    assert len(family) == 4 and family[0].startswith("family lean 10 deg")
    assert family[0].endswith("lean [rad]")
    assert family[2].startswith("family speed 5 m/s")
    for row in rows:
        assert set(row) == ROW_KEYS
        assert row["mode"] == "exact" and isinstance(row["quantity"], str) and row["pass"] is True
        assert type(row["error"]) is float and type(row["tolerance"]) is float
        assert row["error"] <= row["tolerance"]
    assert rows[0]["mujoco"] is None and rows[0]["reference"] is None  # the eigenvalue row
    assert all(type(row["mujoco"]) is float for row in rows[1:])


# -- help and errors --------------------------------------------------------------------------


@pytest.mark.parametrize("argv", [["--help"], ["table", "--help"], ["eig", "-h"], ["--version"]])
def test_help_exits_zero(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    assert main(argv) == 0
    out, err = capsys.readouterr()
    assert "bikesim" in out
    assert err == ""


def _unknown_key_file(tmp_path: Path) -> str:
    path = tmp_path / "unknown.toml"
    save_parameters(BENCHMARK, path)
    path.write_text(path.read_text() + "bogus_key = 1.0\n")
    return str(path)


def _invalid_value_file(tmp_path: Path) -> str:
    path = tmp_path / "negative.toml"
    save_parameters(dataclasses.replace(BENCHMARK, mF=1.0), path)
    path.write_text(path.read_text().replace("mF = 1.0", "mF = -1.0"))
    return str(path)


def _missing_key_file(tmp_path: Path) -> str:
    path = tmp_path / "missing.json"
    values = BENCHMARK.to_dict()
    del values["rF"]
    path.write_text(json.dumps(values))
    return str(path)


def _syntax_error_file(tmp_path: Path) -> str:
    path = tmp_path / "broken.toml"
    path.write_text("w = = 1\n")
    return str(path)


def _wrong_suffix_file(tmp_path: Path) -> str:
    path = tmp_path / "bike.yaml"
    path.write_text("w: 1\n")
    return str(path)


Files = Callable[[Path], str]
BAD_INPUT: list[tuple[list[str], str]] = [
    (["linear", "--params", "nosuch"], "nosuch"),
    (["linear", "--params", "{unknown}"], "bogus_key"),
    (["linear", "--params", "{invalid}"], "mF"),
    (["linear", "--params", "{missing}"], "rF"),
    (["linear", "--params", "{syntax}"], "broken.toml"),
    (["linear", "--params", "{suffix}"], "bike.yaml"),
    (["linear", "--params", "{absent}"], "absent.toml"),
    (["linear"], "--params"),
    (["linear", "--params", "benchmark", "--speed", "x"], "--speed"),
    (["linear", "--params", "benchmark", "--speed", "-1"], "--speed"),
    (["linear", "--params", "benchmark", "--bogus"], "--bogus"),
    (["eig", "--params", "benchmark", "--source", "bogus", "--speeds", "1"], "--source"),
    (["eig", "--params", "benchmark", "--source", "reference", "--speeds", "1,x"], "--speeds"),
    (["eig", "--params", "benchmark", "--source", "reference", "--speeds", "0,0,..,5"], "--speeds"),
    (["eig", "--params", "benchmark", "--source", "reference", "--speeds", "nan"], "--speeds"),
    (["eig", "--params", "benchmark", "--source", "reference", "--speeds", ""], "--speeds"),
    (["eig", "--params", "benchmark", "--source", "reference"], "--speeds"),
    (["eig", "--params", "benchmark", "--mode", "exact", "--speeds", "1"], "--mode"),  # reference by default
    (["eig", "--params", "benchmark", "--source", "mujoco", "--mode", "slow", "--speeds", "1"], "--mode"),
    (
        ["eig", "--params", "benchmark", "--source", "mujoco", "--method", "euler", "--speeds", "1"],
        "--method",
    ),
    (["eig", "--params", "benchmark", "--source", "reference", "--mode", "exact", "--speeds", "1"], "--mode"),
    (["critical-speeds", "--params", "benchmark", "--source", "reference", "--method", "step"], "--method"),
    (["critical-speeds", "--params", "benchmark", "--method", "step"], "--method"),  # reference by default
    (["table", "--params", "benchmark", "--speeds", "1,-2"], "--speeds"),
    (["table", "--params", "benchmark", "--source", "reference"], "--source"),
    (["nosuchcommand"], "nosuchcommand"),
    (["equilibria", "--params", "benchmark", "--lean", "5", "--speed", "5", "--steer", "3"], "--steer"),
    (["equilibria", "--params", "benchmark", "--lean", "5"], "--speed --steer"),
    (["equilibria", "--params", "benchmark", "--lean", "90", "--speed", "5"], "--lean"),
    (["equilibria", "--params", "benchmark", "--lean", "5,inf", "--speed", "5"], "--lean"),
    (["equilibria", "--params", "benchmark", "--lean", "5", "--speed", "-1"], "--speed"),
    (["equilibria", "--params", "benchmark", "--lean", "5", "--steer", "95"], "--steer"),
    (["equilibria", "--params", "benchmark", "--speed", "5"], "--lean"),
    (
        [
            "simulate",
            "--params",
            "benchmark",
            "--source",
            "mujoco",
            "--speed",
            "5",
            "--duration",
            "1",
            "--sample",
            "0.0003",
        ],
        "--sample",
    ),
    (
        ["simulate", "--params", "benchmark", "--source", "reference", "--speed", "5", "--duration", "-1"],
        "--duration",
    ),
    (
        ["simulate", "--params", "benchmark", "--source", "reference", "--speed", "5", "--duration", "0"],
        "--duration",
    ),
    (
        [
            "simulate",
            "--params",
            "benchmark",
            "--source",
            "reference",
            "--speed",
            "5",
            "--duration",
            "1",
            "--sample",
            "0",
        ],
        "--sample",
    ),
    (
        ["simulate", "--params", "benchmark", "--source", "reference", "--speed", "5", "--duration", "0.001"],
        "--sample",
    ),
    (
        ["simulate", "--params", "benchmark", "--source", "reference", "--speed", "-1", "--duration", "1"],
        "--speed",
    ),
    (
        ["simulate", "--params", "benchmark", "--source", "reference", "--speed", "nan", "--duration", "1"],
        "--speed",
    ),
    (
        [
            "simulate",
            "--params",
            "benchmark",
            "--source",
            "reference",
            "--mode",
            "exact",
            "--speed",
            "5",
            "--duration",
            "1",
        ],
        "--mode",
    ),
    (
        [
            "simulate",
            "--params",
            "benchmark",
            "--source",
            "reference",
            "--speed",
            "5",
            "--duration",
            "1",
            "--lean",
            "50",
        ],
        "--lean",
    ),
    (
        [
            "simulate",
            "--params",
            "benchmark",
            "--source",
            "mujoco",
            "--speed",
            "5",
            "--duration",
            "1",
            "--steer-torque",
            "25",
        ],
        "--steer-torque",
    ),
    (["simulate", "--params", "benchmark", "--speed", "5", "--duration", "1"], "--source"),
    (["simulate", "--params", "benchmark", "--source", "reference", "--duration", "1"], "--speed"),
    (["compare", "--params", "benchmark", "--mode", "slow"], "--mode"),
    (["compare", "--params", "benchmark", "--source", "mujoco"], "--source"),
    ([], "COMMAND"),
]


@pytest.mark.parametrize(("argv", "fragment"), BAD_INPUT, ids=[" ".join(a) or "(none)" for a, _ in BAD_INPUT])
def test_bad_input_exits_2_with_one_line(
    argv: list[str], fragment: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    files: dict[str, Files] = {
        "unknown": _unknown_key_file,
        "invalid": _invalid_value_file,
        "missing": _missing_key_file,
        "syntax": _syntax_error_file,
        "suffix": _wrong_suffix_file,
        "absent": lambda d: str(d / "absent.toml"),
    }
    argv = [a.format(**{k: f(tmp_path) for k, f in files.items()}) if "{" in a else a for a in argv]
    status = main(argv)
    out, err = capsys.readouterr()
    assert status == 2
    assert out == ""
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("bikesim: error: ")
    assert fragment in lines[0]
    assert "Traceback" not in err and "usage:" not in err


@pytest.mark.parametrize(
    "error",
    [
        "bikesim.sim.native.NativeBuildError",
        "RuntimeError",
    ],
)
def test_library_failure_exits_1_with_one_line(
    error: str, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import bikesim.sim.native
    import bikesim.validation.identify

    exc_type = bikesim.sim.native.NativeBuildError if "Native" in error else RuntimeError

    def fail(*args: object, **kwargs: object) -> None:
        raise exc_type("compiling callback.c failed:\nline one\nline two")

    monkeypatch.setattr(bikesim.validation.identify, "Identifier", fail)
    status = main(["eig", "--params", "benchmark", "--source", "mujoco", "--mode", "exact", "--speeds", "1"])
    out, err = capsys.readouterr()
    assert status == 1
    assert out == ""
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("bikesim: error: compiling callback.c failed")
    assert "line two" in lines[0]


def test_json_numbers_are_finite(capsys: pytest.CaptureFixture[str]) -> None:
    data = run_json(capsys, ["eig", "--params", "benchmark", "--source", "reference", "--speeds", "0,10"])
    flat = np.asarray(data["eigenvalues"]).ravel()
    assert all(math.isfinite(x) for x in flat)


def test_equilibria_of_the_unmanned_bicycle_with_the_platform_held(
    capsys: pytest.CaptureFixture[str],
) -> None:
    from bikesim.mechanism import UNMANNED_PRESETS, Pose
    from bikesim.reference.unmanned_turn import UnmannedTurnSolver

    argv = [
        "equilibria",
        "--params",
        "unmanned",
        "--platform",
        "0.04,0,10",
        "--lean",
        "-5,5",
        "--speed",
        "5.5",
    ]
    assert main([*argv, "--json"]) == 0
    turns = json.loads(capsys.readouterr().out)
    unmanned = UNMANNED_PRESETS["unmanned"]
    expected = UnmannedTurnSolver(unmanned.bicycle, unmanned.mechanism).solve(
        Pose(0.04, 0.0, math.radians(10.0)), 5.5, lean=math.radians(5.0)
    )
    assert turns[1]["steer_deg"] == pytest.approx(math.degrees(expected.steer), rel=1e-12)
    assert turns[1]["force_u"] == pytest.approx(expected.wrench[0], rel=1e-9)
    assert turns[0]["radius_rear"] > turns[1]["radius_rear"]  # tighter towards the shifted load
    assert main(argv) == 0 and "F_u [N]" in capsys.readouterr().out
    assert main(["equilibria", "--params", "unmanned", "--lean", "5", "--steer", "2"]) == 2
    assert "--speed" in capsys.readouterr().err
    assert (
        main(["equilibria", "--params", "benchmark", "--platform", "0,0,0", "--lean", "5", "--speed", "5"])
        == 2
    )
    assert "no tilt mechanism" in capsys.readouterr().err


def test_simulate_timestep_runs_mujoco_at_the_envs_step(capsys) -> None:
    base = [
        "simulate",
        "--params",
        "benchmark",
        "--speed",
        "4.6",
        "--lean-rate",
        "0.5",
        "--duration",
        "1",
        "--json",
    ]
    assert main([*base, "--source", "mujoco", "--mode", "exact", "--timestep", "0.005"]) == 0
    mujoco_run = json.loads(capsys.readouterr().out)
    assert main([*base, "--source", "reference"]) == 0
    reference = json.loads(capsys.readouterr().out)
    assert len(mujoco_run["lean"]) == len(reference["lean"]) == 101
    assert max(abs(a - b) for a, b in zip(mujoco_run["lean"], reference["lean"], strict=True)) < 1e-8
    assert main([*base, "--source", "reference", "--timestep", "0.005"]) == 2
    assert "applies only to --source mujoco" in capsys.readouterr().err
