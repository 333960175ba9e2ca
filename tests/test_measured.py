"""Measured bicycles in BicycleParameters' layout (``<Name>Benchmark.txt``, value+/-uncertainty):
read with their uncertainties, propagated to the critical speeds; and, where BicycleParameters
is installed, every bicycle it ships compared with it (matrices, eigenvalues, critical speeds)."""

from __future__ import annotations

import dataclasses
import json
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from bikesim.cli import main
from bikesim.parameters import (
    CRESCENDO,
    MeasuredParameters,
    ParameterError,
    TriangleInequalityWarning,
    parse_benchmark_text,
    read_benchmark_file,
    resolve_parameters,
)
from bikesim.reference.linear import canonical_matrices, critical_speeds, eigenvalues
from bikesim.reference.stability import critical_speeds_of
from bikesim.reference.uncertainty import critical_speed_uncertainty

# Standard uncertainties of a sample file written here in BicycleParameters' format: 0.2 % of
# each value (lengths and masses of a measured bicycle are of that order), g exact.
RELATIVE_SIGMA = 2e-3


def _write_bicycle(root: Path, name: str = "Sample") -> Path:
    folder = root / "bicycles" / name / "Parameters"
    folder.mkdir(parents=True)
    lines = [
        f"{k} = {v!r}" if k == "g" else f"{k} = {v!r}+/-{abs(v) * RELATIVE_SIGMA!r}"
        for k, v in CRESCENDO.to_dict().items()
    ]
    lines.insert(3, "IRzz = " + repr(CRESCENDO.IRxx) + "+/-0.0")  # redundant entries some files carry
    lines.insert(4, "yB = 0.0+/-0.0")
    (folder / f"{name}Benchmark.txt").write_text("\n".join(lines) + "\n")
    return root / "bicycles" / name


def test_reads_a_benchmark_file_and_its_folder_with_the_uncertainties(tmp_path: Path) -> None:
    bicycle = _write_bicycle(tmp_path)
    measured = read_benchmark_file(bicycle)
    assert measured.nominal == CRESCENDO
    assert read_benchmark_file(bicycle / "Parameters" / "SampleBenchmark.txt") == measured
    assert measured.uncertainty["IBxx"] == pytest.approx(CRESCENDO.IBxx * RELATIVE_SIGMA)
    assert "g" not in measured.uncertainty and "IRzz" not in measured.uncertainty
    assert resolve_parameters(str(bicycle)) == CRESCENDO


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("w = 1.0\nw = 1.1", "w: appears more than once"),
        ("w 1.0", "line 1: expected 'symbol = value"),
        ("w = one", "w: not a number"),
        ("w = 1.0+/--0.1", "w: the uncertainty must be >= 0"),
        ("w = inf", "w: must be finite"),
        ("IRzz = 5.0\nIRxx = 0.1", r"IRzz: must equal IRxx = 0\.1"),
        ("yB = 0.1", r"yB: must equal 0"),
        ("w = 1.0", "c: missing key"),
    ],
)
def test_malformed_files_name_the_symbol_and_the_rule(text: str, message: str) -> None:
    with pytest.raises(ParameterError, match=message):
        parse_benchmark_text(text, "SampleBenchmark.txt")


def test_a_folder_without_the_layout_is_refused(tmp_path: Path) -> None:
    with pytest.raises(ParameterError, match=r"Parameters/.*Benchmark\.txt"):
        read_benchmark_file(tmp_path)


def test_implicit_derivatives_equal_finite_differences_of_the_root_found_speeds(tmp_path: Path) -> None:
    measured = read_benchmark_file(_write_bicycle(tmp_path))
    result = critical_speed_uncertainty(measured)
    assert result.weave == pytest.approx(critical_speeds(CRESCENDO)[0])
    for name in ("zB", "lam", "IHxz"):
        sigma = measured.uncertainty[name]
        plus = critical_speeds(
            dataclasses.replace(CRESCENDO, **{name: getattr(CRESCENDO, name) + sigma / 100})
        )
        minus = critical_speeds(
            dataclasses.replace(CRESCENDO, **{name: getattr(CRESCENDO, name) - sigma / 100})
        )
        for k in range(2):
            finite = (plus[k] - minus[k]) / (2 * sigma / 100) * sigma
            assert result.contributions[name][k] == pytest.approx(finite, rel=1e-4, abs=1e-9)
    total = math.sqrt(sum(c[0] ** 2 for c in result.contributions.values()))
    assert total == pytest.approx(result.weave_std)


@pytest.mark.slow
def test_first_order_uncertainty_matches_monte_carlo(tmp_path: Path) -> None:
    measured = read_benchmark_file(_write_bicycle(tmp_path))
    result = critical_speed_uncertainty(measured)
    rng = np.random.default_rng(0)
    names = sorted(measured.uncertainty)
    samples = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TriangleInequalityWarning)
        for _ in range(400):
            draw = {k: getattr(CRESCENDO, k) + measured.uncertainty[k] * rng.standard_normal() for k in names}
            samples.append(critical_speeds(dataclasses.replace(CRESCENDO, **draw), v_max=10.0))
    weave, capsize = (np.array([s[k] for s in samples], dtype=float) for k in range(2))
    # 400 draws estimate a standard deviation to about ±3.5 % (1/√(2·400)); allow 4 of those.
    assert result.weave_std == pytest.approx(np.std(weave, ddof=1), rel=0.14)
    assert result.capsize_std == pytest.approx(np.std(capsize, ddof=1), rel=0.14)


def test_cli_reports_the_propagated_uncertainty(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bicycle = str(_write_bicycle(tmp_path))
    argv = ["critical-speeds", "--params", bicycle, "--source", "reference", "--uncertainty", "--json"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    expected = critical_speed_uncertainty(read_benchmark_file(bicycle))
    assert out["weave"] == pytest.approx(expected.weave) and out["weave_std"] == pytest.approx(
        expected.weave_std
    )
    assert set(out["contributions"]) == set(read_benchmark_file(bicycle).uncertainty)
    assert main(["critical-speeds", "--params", "benchmark", "--source", "reference", "--uncertainty"]) == 2
    assert "carries no uncertainties" in capsys.readouterr().err
    assert main([*argv[:3], "--source", "mujoco", "--uncertainty"]) == 2
    assert "reference only" in capsys.readouterr().err


def test_zero_uncertainty_propagates_to_zero() -> None:
    result = critical_speed_uncertainty(MeasuredParameters(CRESCENDO, {"w": 0.0}))
    assert result.weave_std == 0.0 and result.contributions == {}


# -- every bicycle BicycleParameters ships (optional: needs the package) ---------------------


def _shipped() -> list[Path]:
    try:
        import bicycleparameters
    except ImportError:
        return []
    root = Path(bicycleparameters.__file__).parent / "app-data" / "bicycles"
    return sorted(p for p in root.glob("*/Parameters/*Benchmark.txt"))


@pytest.mark.skipif(
    not _shipped(), reason="BicycleParameters is not installed (pip install bicycleparameters)"
)
@pytest.mark.parametrize("path", _shipped(), ids=lambda p: p.parent.parent.name)
def test_every_shipped_bicycle_equals_bicycleparameters(path: Path) -> None:
    import bicycleparameters as bp

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", TriangleInequalityWarning)
            p = read_benchmark_file(path).nominal
    except ParameterError as exc:
        # A set with more bodies than the Whipple model's four (e.g. Rigid's G and S) is refused, named.
        assert "unknown key" in str(exc)
        return
    name = path.parent.parent.name
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        bike = bp.Bicycle(name, pathToData=str(path.parents[3]))
        theirs = [np.asarray(m, dtype=float) for m in bike.canonical(nominal=True)]
        ours = canonical_matrices(p)
        for mine, other in zip((ours.M, ours.C1, ours.K0, ours.K2), theirs, strict=True):
            np.testing.assert_allclose(mine, other, rtol=1e-12, atol=1e-12 * np.max(np.abs(other)))
        speeds = [0.0, 2.0, 5.0, 8.0]
        their_eig = np.sort_complex(np.asarray(bike.eig(speeds)[0], dtype=complex))
        np.testing.assert_allclose(np.sort_complex(eigenvalues(p, speeds)), their_eig, rtol=1e-9, atol=1e-9)

        def eig(v: float) -> np.ndarray:
            return np.asarray(bike.eig([v])[0][0], dtype=complex)

        theirs_crit = critical_speeds_of(eig)
    for mine_v, their_v in zip(critical_speeds(p), theirs_crit, strict=True):
        assert (mine_v is None) == (their_v is None)
        if mine_v is not None:
            assert mine_v == pytest.approx(their_v, rel=1e-9)


def test_an_uncertainty_too_large_to_propagate_names_itself(tmp_path: Path) -> None:
    bicycle = _write_bicycle(tmp_path)
    path = bicycle / "Parameters" / "SampleBenchmark.txt"
    text = path.read_text().splitlines()
    path.write_text(
        "\n".join(f"IBxx = {CRESCENDO.IBxx!r}+/-1e300" if t.startswith("IBxx") else t for t in text)
    )
    with pytest.raises(
        ParameterError, match=r"^IBxx: its uncertainty 1e\+300 in .* is too large to propagate"
    ):
        critical_speed_uncertainty(read_benchmark_file(bicycle))
