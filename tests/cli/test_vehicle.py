"""``bikesim vehicle`` (:mod:`bikesim.cli.vehicle`): values against the closed form, output
shapes, and bad input on one line with exit status 2."""

from __future__ import annotations

import json
import math
from typing import Any

import pytest

from bikesim.cli import main
from bikesim.vehicles.kinematics import instant_centre, parallel_steering_slip
from bikesim.vehicles.parameters import VEHICLE_PRESETS


def run_json(capsys: pytest.CaptureFixture[str], argv: list[str]) -> Any:
    status = main(["vehicle", *argv, "--json"])
    out, err = capsys.readouterr()
    assert status == 0, err
    assert err == ""
    return json.loads(out)


def test_ackermann_car_matches_the_closed_form(capsys: pytest.CaptureFixture[str]) -> None:
    out = run_json(capsys, ["--kind", "car", "--steer", "8", "--speed", "2", "--duration", "0.3"])
    p = VEHICLE_PRESETS["car"]
    closed = instant_centre(p.wheels(p.steer_angles(math.radians(8.0))))
    assert closed.point is not None
    assert out["centre_closed_form"] == pytest.approx(list(closed.point), abs=1e-6)
    assert out["centre_error_over_wheelbase"] <= 0.005
    assert out["max_slip_speed"] <= 1e-4
    assert [w["name"] for w in out["wheels"]] == list(p.wheel_names)
    assert out["steer_commanded_deg"] == pytest.approx(
        [math.degrees(a) for a in p.steer_angles(math.radians(8))]
    )
    for w in out["wheels"]:
        assert abs(w["rolling_speed"] - w["required_speed"]) <= 1e-5
        assert w["slip_lateral"] == pytest.approx(w["closed_form_slip_lateral"], abs=1e-6)


def test_parallel_car_slips_at_the_front(capsys: pytest.CaptureFixture[str]) -> None:
    out = run_json(
        capsys,
        ["--kind", "car", "--steering", "parallel", "--steer", "8", "--speed", "2", "--duration", "0.3"],
    )
    lateral = {w["name"]: abs(w["slip_lateral"]) for w in out["wheels"]}
    closed = parallel_steering_slip(1.6, 1.2, math.radians(8.0))
    expected = closed.slip_speed(out["chassis_velocity"]["yaw_rate"])
    assert lateral["front_left"] + lateral["front_right"] == pytest.approx(expected, rel=0.01)
    assert max(lateral["rear_left"], lateral["rear_right"]) <= 1e-4
    assert out["closed_form_residual"] > 0.01


def test_straight_run_has_no_centre(capsys: pytest.CaptureFixture[str]) -> None:
    out = run_json(capsys, ["--kind", "three-wheeler", "--steer", "0", "--speed", "1.5", "--duration", "0.2"])
    assert out["centre_closed_form"] is None and out["centre_measured"] is None
    assert out["centre_error_over_wheelbase"] is None
    assert out["chassis_velocity"]["vx"] == pytest.approx(1.5, rel=1e-5)


def test_negative_steer_turns_left(capsys: pytest.CaptureFixture[str]) -> None:
    out = run_json(capsys, ["--kind", "articulated", "--steer", "-20", "--speed", "2", "--duration", "0.2"])
    assert out["centre_measured"][1] < 0.0
    assert out["chassis_velocity"]["yaw_rate"] < 0.0


def test_text_output(capsys: pytest.CaptureFixture[str]) -> None:
    status = main(["vehicle", "--kind", "car-4ws", "--steer", "10", "--speed", "2", "--duration", "0.2"])
    out, err = capsys.readouterr()
    assert status == 0 and err == ""
    assert out.startswith("Vehicle: car-4ws, ackermann steering, steer 10 deg, 2 m/s")
    assert "closed form: (0.8" in out
    for name in VEHICLE_PRESETS["car-4ws"].wheel_names:
        assert any(line.startswith(name) for line in out.splitlines())


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (
            ["--kind", "three-wheeler", "--steering", "parallel", "--steer", "5", "--speed", "2"],
            "steering: 'parallel'",
        ),
        (["--kind", "bus", "--steer", "5", "--speed", "2"], "argument --kind: invalid choice"),
        (["--steer", "5", "--speed", "2"], "--kind"),
        (
            ["--kind", "car", "--steer", "95", "--speed", "2"],
            "argument --steer: '95' must satisfy |steer| < 90",
        ),
        (["--kind", "car", "--steer", "5", "--speed", "0"], "argument --speed: '0' must be > 0"),
        (["--kind", "car", "--steer", "5", "--speed", "2", "--duration", "0.01"], "argument --duration"),
        (["--kind", "car", "--steer", "x", "--speed", "2"], "argument --steer: 'x' is not a number"),
        (
            ["--kind", "car", "--steer", "5", "--speed", "2", "--timestep", "0.01"],
            "solref_normal: must be >= 2",
        ),
    ],
)
def test_bad_input_is_one_line_and_status_2(
    capsys: pytest.CaptureFixture[str], argv: list[str], message: str
) -> None:
    status = main(["vehicle", *argv])
    out, err = capsys.readouterr()
    assert status == 2
    assert out == ""
    assert err.count("\n") == 1 and err.startswith("bikesim: error: ")
    assert message in err
