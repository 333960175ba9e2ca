"""Tests of :mod:`bikesim.parameters`: validation rules, messages, file round trips, presets."""

from __future__ import annotations

import dataclasses
import json
import math
import re
import sys

import pytest

from bikesim.parameters import (
    BENCHMARK,
    ParameterError,
    TriangleInequalityWarning,
    WhippleParameters,
    load_parameters,
    resolve_parameters,
    save_parameters,
)

FIELDS = [f.name for f in dataclasses.fields(WhippleParameters)]
FORMATS = [".toml", ".json"]


def replaced(**changes) -> WhippleParameters:
    return dataclasses.replace(BENCHMARK, **changes)


def raises_for(field: str, rule: str = ""):
    """``pytest.raises`` for a ParameterError whose message starts with ``field:`` and names ``rule``."""
    return pytest.raises(ParameterError, match=rf"^{re.escape(field)}: .*{rule}")


# -- value rules ----------------------------------------------------------------------------


@pytest.mark.parametrize("field", FIELDS)
@pytest.mark.parametrize("value", ["1.0", True, None], ids=["str", "bool", "None"])
def test_non_numeric_is_rejected(field, value):
    with raises_for(field, "must be a real number"):
        replaced(**{field: value})


@pytest.mark.parametrize("field", FIELDS)
@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_is_rejected(field, value):
    with raises_for(field, "must be finite"):
        replaced(**{field: value})


@pytest.mark.parametrize("field", ["mR", "mB", "mH", "mF", "rR", "rF", "w", "g"])
@pytest.mark.parametrize("value", [0.0, -1.0])
def test_non_positive_mass_radius_wheelbase_gravity(field, value):
    with raises_for(field, "must be > 0"):
        replaced(**{field: value})


@pytest.mark.parametrize("lam", [math.pi / 2, -math.pi / 2, 2.0])
def test_steer_axis_tilt_must_be_less_than_right_angle(lam):
    with raises_for("lam", r"\|lam\| < pi/2"):
        replaced(lam=lam)


@pytest.mark.parametrize(
    ("changes", "fields"),
    [
        ({"IBxz": 10.0}, "IBxx, IByy, IBzz, IBxz"),  # x–z block determinant < 0
        ({"IHxx": -0.05892}, "IHxx, IHyy, IHzz, IHxz"),
        ({"IRxx": -0.0603}, "IRxx, IRyy"),
        ({"IFyy": 0.0}, "IFxx, IFyy"),
    ],
)
def test_inertia_must_be_positive_definite(changes, fields):
    with raises_for(fields, "positive definite"):
        replaced(**changes)


@pytest.mark.parametrize(
    ("changes", "fields"),
    [
        ({"IRyy": 2.01 * BENCHMARK.IRxx}, "IRxx, IRyy"),  # axle moment above the thin-disk limit
        ({"IFyy": 2.01 * BENCHMARK.IFxx}, "IFxx, IFyy"),
        # I_B's x–z principal moments are 2 and 10: I_yy > 12 breaks the inequality.
        ({"IByy": 12.5}, "IBxx, IByy, IBzz, IBxz"),
    ],
)
def test_inertia_triangle_inequality_is_a_warning(changes, fields):
    # Measured sets break it by measurement error; the reference accepts them (bikesim.parameters.inertia).
    with pytest.warns(TriangleInequalityWarning, match=re.escape(fields) + ".*triangle inequality"):
        replaced(**changes)


def test_thin_disk_wheels_pass():
    # The benchmark's IRyy = 0.12 is within 0.5 % of 2 IRxx = 0.1206 (it is built at import);
    # the thin-disk limit itself passes, and so does a value above it by round-off only.
    BENCHMARK.validate()
    replaced(IRyy=2 * BENCHMARK.IRxx, IFyy=2 * BENCHMARK.IFxx)
    replaced(IRyy=2 * BENCHMARK.IRxx * (1 + 4 * sys.float_info.epsilon))


# -- geometry rules -------------------------------------------------------------------------


def test_overlapping_wheels():
    # The wheel centres must be more than rR + rF = 0.65 m apart.
    with raises_for("w", "wheels overlap"):
        replaced(w=0.6)


@pytest.mark.parametrize("c", [0.5, -0.3])
def test_steer_axis_must_meet_front_wheel(c):
    # Fork offset |cos(lam) (rF tan(lam) - c)| >= rF for trail far ahead or behind.
    with raises_for("c", "steer axis misses the front wheel"):
        replaced(c=c)


@pytest.mark.parametrize(
    ("changes", "front"), [({"xB": -0.5}, "front -344.696 N"), ({"xB": 3.0, "mB": 200.0}, "rear -")]
)
def test_the_whole_centre_of_mass_lies_between_the_contacts(changes, front):
    # Behind the rear contact (or ahead of the front one) a wheel would lift at rest.
    with raises_for("xB, xH", "must lie between the rear and front contacts") as info:
        replaced(**changes)
    assert front in str(info.value)


def test_head_tube_behind_rear_axle():
    # A steer axis tilted ~76° back meets the rear axle's height behind the rear axle,
    # while still passing through the front wheel.
    with raises_for("lam", "behind the rear axle"):
        replaced(lam=1.32)


# -- dict construction -------------------------------------------------------------------------


@pytest.mark.parametrize("field", FIELDS)
def test_missing_key(field):
    values = BENCHMARK.to_dict()
    del values[field]
    with raises_for(field, "missing key"):
        WhippleParameters.from_dict(values)


def test_unknown_key():
    with raises_for("head_angle", "unknown key"):
        WhippleParameters.from_dict({**BENCHMARK.to_dict(), "head_angle": 72.0})


def test_from_dict_needs_a_mapping():
    with pytest.raises(ParameterError, match="must be a table"):
        WhippleParameters.from_dict([1.0, 2.0])  # type: ignore[arg-type]


def test_ints_are_stored_as_float():
    values = {k: (int(v) if v.is_integer() else v) for k, v in BENCHMARK.to_dict().items()}
    assert isinstance(values["mB"], int)
    params = WhippleParameters.from_dict(values)
    assert params == BENCHMARK
    assert all(type(v) is float for v in params.to_dict().values())


def test_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        BENCHMARK.w = 2.0  # type: ignore[misc]


# -- files ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("suffix", FORMATS)
def test_save_load_round_trip(tmp_path, suffix):
    # Awkward binary fractions, to check that every digit survives.
    params = replaced(lam=math.pi / 10 + 1e-13, xB=0.1 + 0.2, IBxz=BENCHMARK.IBxz / 3)
    path = tmp_path / f"bike{suffix}"
    save_parameters(params, path)
    loaded = load_parameters(path)
    assert loaded == params
    assert loaded.to_dict() == params.to_dict()


@pytest.mark.parametrize("suffix", FORMATS)
def test_file_with_extra_key(tmp_path, suffix):
    path = tmp_path / f"bike{suffix}"
    values = {**BENCHMARK.to_dict(), "extra": 1.0}
    path.write_text(_dump(values, suffix), encoding="utf-8")
    with raises_for("extra", f"unknown key in {path.name}"):
        load_parameters(path)


@pytest.mark.parametrize("suffix", FORMATS)
def test_file_with_missing_key(tmp_path, suffix):
    path = tmp_path / f"bike{suffix}"
    values = BENCHMARK.to_dict()
    del values["IFyy"]
    path.write_text(_dump(values, suffix), encoding="utf-8")
    with raises_for("IFyy", f"missing key in {path.name}"):
        load_parameters(path)


def test_file_value_of_wrong_type(tmp_path):
    path = tmp_path / "bike.toml"
    path.write_text(_dump(BENCHMARK.to_dict(), ".toml").replace("w = 1.02", 'w = "1.02"'), encoding="utf-8")
    with raises_for("w", "must be a real number"):
        load_parameters(path)


@pytest.mark.parametrize(("suffix", "text"), [(".toml", "w = = 1.02\n"), (".json", '{"w": 1.02,')])
def test_invalid_syntax(tmp_path, suffix, text):
    path = tmp_path / f"bike{suffix}"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ParameterError, match=rf"^bike{re.escape(suffix)}: not valid {suffix[1:].upper()}"):
        load_parameters(path)


def test_json_top_level_must_be_an_object(tmp_path):
    path = tmp_path / "bike.json"
    path.write_text("[1.02, 0.08]", encoding="utf-8")
    with raises_for("bike.json", "must be a table"):
        load_parameters(path)


def test_wrong_suffix(tmp_path):
    path = tmp_path / "bike.yaml"
    with raises_for("bike.yaml", r"must end in \.toml or \.json"):
        save_parameters(BENCHMARK, path)
    path.write_text(_dump(BENCHMARK.to_dict(), ".toml"), encoding="utf-8")
    with raises_for("bike.yaml", r"must end in \.toml or \.json"):
        load_parameters(path)


def test_missing_file(tmp_path):
    with pytest.raises(ParameterError, match="cannot read parameter file"):
        load_parameters(tmp_path / "absent.toml")


def test_non_utf8_file(tmp_path):
    path = tmp_path / "bike.toml"
    path.write_bytes(b"w = 1.02 # \xff\n")
    with pytest.raises(ParameterError):
        load_parameters(path)


# -- presets and resolution ----------------------------------------------------------------------


def test_resolve_preset():
    assert resolve_parameters("benchmark") is BENCHMARK


def test_resolve_parameters_object_and_path(tmp_path):
    params = replaced(mH=8.0)
    assert resolve_parameters(params) is params
    path = tmp_path / "bike.json"
    save_parameters(params, path)
    assert resolve_parameters(path) == params
    assert resolve_parameters(str(path)) == params


def test_resolve_unknown_preset():
    expected = r"^params: 'benchmrk' is neither a preset \(benchmark, crescendo, chen2005\)"
    with pytest.raises(ParameterError, match=expected):
        resolve_parameters("benchmrk")


def _dump(values: dict[str, float], suffix: str) -> str:
    """Write a flat table as TOML or JSON, independently of save_parameters."""
    if suffix == ".json":
        return json.dumps(values)
    return "".join(f"{k} = {v!r}\n" for k, v in values.items())


def test_numpy_scalars_are_accepted():
    import numpy as np

    p = dataclasses.replace(BENCHMARK, mB=np.int64(85), w=np.float64(1.02))
    assert p.mB == 85.0 and type(p.mB) is float


def test_integer_too_large_for_a_float(tmp_path):
    path = tmp_path / "bike.json"
    values = BENCHMARK.to_dict()
    path.write_text(json.dumps(values).replace('"mB": 85.0', '"mB": 1' + "0" * 400))
    with pytest.raises(ParameterError, match="^mB: must be finite"):
        load_parameters(path)


def test_json_duplicate_key(tmp_path):
    path = tmp_path / "bike.json"
    path.write_text(json.dumps(BENCHMARK.to_dict())[:-1] + ', "mB": 90.0}')
    with pytest.raises(ParameterError, match="^mB: key appears more than once"):
        load_parameters(path)


def test_a_parameter_file_must_be_a_small_regular_file(tmp_path):
    import os

    fifo = tmp_path / "fifo.toml"
    os.mkfifo(fifo)  # a plain open() would block until a writer came
    with raises_for(str(fifo), "parameter file must be a regular file"):
        load_parameters(fifo)
    big = tmp_path / "big.toml"
    big.write_text("#" * (2 << 20))
    with raises_for(str(big), "larger than 1048576 bytes"):
        load_parameters(big)
    zero = tmp_path / "zero.toml"
    zero.symlink_to("/dev/zero")  # endless: read whole, it would fill the memory
    with raises_for(str(zero), "parameter file must be a regular file"):
        load_parameters(zero)


@pytest.mark.parametrize(
    ("changes", "fields"),
    [({"IRxx": 1e-300, "IRyy": 1e-300}, "IRxx, IRyy"),
     ({"IBxx": 1e-300, "IByy": 1e-300, "IBzz": 1e-300, "IBxz": 0.0}, "IBxx, IByy, IBzz, IBxz")],
)  # fmt: skip
def test_inertias_below_round_off_are_refused(changes, fields):
    # MuJoCo's compiler refused them with its own text ("inertia must have positive eigenvalues").
    with raises_for(fields, r"every principal moment >= 1e-12 kg m²"):
        replaced(**changes)
