"""Measured sets that break the inertia triangle inequality: accepted by the reference with a
warning, refused by the MuJoCo model with the option named, built from the nearest balanced
set on request — and then the MuJoCo model equals the reference of that same set."""

from __future__ import annotations

import dataclasses
import json
import math
import warnings

import numpy as np
import pytest

from bikesim.cli import main
from bikesim.model import build_scene_spec
from bikesim.parameters import (
    BENCHMARK,
    ParameterError,
    TriangleInequalityWarning,
    WhippleParameters,
    balance_inertia,
    principal_moments,
    save_parameters,
    triangle_excesses,
)
from bikesim.parameters.inertia import BALANCE_MARGIN
from bikesim.reference.linear import canonical_matrices, critical_speeds


def _measured(**changes: float) -> WhippleParameters:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TriangleInequalityWarning)
        return dataclasses.replace(BENCHMARK, **changes)


# I_B's x–z principal moments are 2 and 10: I_yy = 12.3 breaks the inequality by 0.3 (2.4 %).
BROKEN_FRAME = {"IByy": 12.3}
# A tilted x–z block: its principal axes are not the paper's.
BROKEN_TILTED = {"IBxx": 1.0, "IBzz": 12.0, "IBxz": 0.5}
BROKEN_WHEEL = {"IRyy": 2.03 * BENCHMARK.IRxx}


def _tensor(p: WhippleParameters) -> np.ndarray:
    return np.array([[p.IBxx, 0, p.IBxz], [0, p.IByy, 0], [p.IBxz, 0, p.IBzz]])


def test_benchmark_obeys_it() -> None:
    assert triangle_excesses(BENCHMARK) == []
    assert balance_inertia(BENCHMARK) == (BENCHMARK, {})


def test_warning_names_the_body_its_moments_and_the_excess() -> None:
    with pytest.warns(
        TriangleInequalityWarning, match=r"IBxx, IByy, IBzz, IBxz \(rear frame\).*by 0\.3 kg m²"
    ):
        dataclasses.replace(BENCHMARK, **BROKEN_FRAME)
    (excess,) = triangle_excesses(_measured(**BROKEN_FRAME))
    assert excess.excess == pytest.approx(0.3, rel=1e-12)
    assert excess.relative == pytest.approx(0.3 / 12.3, rel=1e-12)


def test_reference_models_are_defined_for_a_measured_set() -> None:
    p = _measured(**BROKEN_FRAME)
    M = canonical_matrices(p).M
    assert np.all(np.isfinite(M)) and np.linalg.det(M) > 0
    weave, capsize = critical_speeds(p)
    assert weave is not None and capsize is not None


@pytest.mark.parametrize("changes", [BROKEN_FRAME, BROKEN_TILTED, BROKEN_WHEEL])
def test_mujoco_model_refuses_it_naming_the_body_and_the_option(changes: dict[str, float]) -> None:
    with pytest.raises(ParameterError, match=r"triangle inequality.*--balance-inertia"):
        build_scene_spec(_measured(**changes))


@pytest.mark.parametrize("changes", [BROKEN_FRAME, BROKEN_TILTED])
def test_balancing_moves_each_principal_moment_by_a_third_of_the_excess_axes_kept(
    changes: dict[str, float],
) -> None:
    p = _measured(**changes)
    (excess,) = triangle_excesses(p)
    balanced, changed = balance_inertia(p)
    assert triangle_excesses(balanced) == []
    shift = (excess.excess + BALANCE_MARGIN * excess.principal[2]) / 3
    new = principal_moments(balanced.IBxx, balanced.IByy, balanced.IBzz, balanced.IBxz)
    np.testing.assert_allclose(np.array(new) - excess.principal, [shift, shift, -shift], atol=1e-13)
    # Same principal axes, and the change is the projection's length √3 · shift (Frobenius),
    # shorter than lowering the largest moment alone by the excess.
    _, before = np.linalg.eigh(_tensor(p))
    _, after = np.linalg.eigh(_tensor(balanced))
    np.testing.assert_allclose(np.abs(before.T @ after), np.eye(3), atol=1e-12)
    distance = np.linalg.norm(_tensor(balanced) - _tensor(p))
    assert distance == pytest.approx(math.sqrt(3) * shift, rel=1e-9)
    assert distance < excess.excess
    assert set(changed) <= {"IBxx", "IByy", "IBzz", "IBxz"}
    build_scene_spec(balanced)  # MuJoCo accepts it


def test_balanced_wheel_keeps_its_diameters_equal() -> None:
    balanced, changed = balance_inertia(_measured(**BROKEN_WHEEL))
    assert set(changed) == {"IRxx", "IRyy"}
    assert 2 * balanced.IRxx >= balanced.IRyy
    assert changed["IRxx"][1] - changed["IRxx"][0] == pytest.approx(changed["IRyy"][0] - changed["IRyy"][1])


def test_cli_compares_mujoco_with_the_reference_of_the_same_balanced_set(tmp_path, capsys) -> None:
    path = tmp_path / "measured.toml"
    save_parameters(_measured(**BROKEN_FRAME), path)
    assert main(["critical-speeds", "--params", str(path), "--source", "reference", "--json"]) == 0
    raw = json.loads(capsys.readouterr().out)
    assert main(["critical-speeds", "--params", str(path), "--source", "mujoco", "--mode", "exact"]) == 2
    assert "--balance-inertia" in capsys.readouterr().err
    results = {}
    for source in ("reference", "mujoco"):
        argv = ["critical-speeds", "--params", str(path), "--source", source, "--balance-inertia", "--json"]
        assert main([*argv, "--mode", "exact"] if source == "mujoco" else argv) == 0
        out, err = capsys.readouterr()
        results[source] = json.loads(out)
        assert "warning: --balance-inertia: IByy 12.3 -> " in err
    balanced, _ = balance_inertia(_measured(**BROKEN_FRAME))
    assert results["mujoco"]["adjusted_parameters"]["IByy"] == [12.3, balanced.IByy]
    expected = critical_speeds(balanced)
    assert results["reference"]["weave"] == pytest.approx(expected[0], rel=1e-12)
    assert results["mujoco"]["weave"] == pytest.approx(expected[0], rel=1e-8)
    assert results["mujoco"]["capsize"] == pytest.approx(expected[1], rel=1e-8)
    assert raw["weave"] != results["reference"]["weave"]  # the adjustment is a different bicycle


def test_rollout_honours_balance_inertia(tmp_path, capsys) -> None:
    path = tmp_path / "measured.toml"
    save_parameters(_measured(**BROKEN_FRAME), path)
    argv = ["rollout", "--params", str(path), "--steps", "20", "--out", str(tmp_path / "r.npz")]
    assert main(argv) == 2
    assert "--balance-inertia" in capsys.readouterr().err
    assert main([*argv, "--balance-inertia"]) == 0
    err = capsys.readouterr().err
    assert "warning: --balance-inertia: IByy 12.3 -> " in err
    balanced, _ = balance_inertia(_measured(**BROKEN_FRAME))
    assert json.loads((tmp_path / "r.json").read_text())["params"]["IByy"] == balanced.IByy
