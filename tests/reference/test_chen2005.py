"""Chen, Dao & Yang (2005): their vehicle reconstructed from Table 1 (preset ``chen2005``), and
the columns of their Table 2 that its geometry pins down, to the printed digits."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import pytest

from bikesim.parameters import CHEN2005, POINT_C, PRESETS, TABLE1, fork_offset
from bikesim.reference import published

SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "studies" / "chen2005_table2.py"


def _script():
    spec = importlib.util.spec_from_file_location("chen2005_table2", SCRIPT)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_reconstruction_keeps_chens_geometry() -> None:
    assert PRESETS["chen2005"] is CHEN2005
    eps, r = math.radians(TABLE1.rake_deg), TABLE1.r
    height_c = -POINT_C[2]
    # Eq. (33): L_AB, rear contact to where the fork line meets the ground, is w + c.
    l_ab = -TABLE1.rho_b[0] + TABLE1.rho_e[0] + (height_c - TABLE1.rho_e[2]) * math.tan(eps)
    assert CHEN2005.w + CHEN2005.c == pytest.approx(l_ab, rel=1e-14)
    assert fork_offset(CHEN2005) == pytest.approx(0.0, abs=1e-15)  # ρ_d lies on the fork axis
    # ρ_d's printed length is the fork-axis distance from e to the wheel centre, to its digits.
    assert (height_c - TABLE1.rho_e[2] - r) / math.cos(eps) == pytest.approx(TABLE1.rho_d[2], abs=5e-4)
    assert CHEN2005.mR + CHEN2005.mB + CHEN2005.mH + CHEN2005.mF == pytest.approx(21.1)


def test_table2_at_ten_degrees_to_the_printed_digits() -> None:
    script = _script()
    lean = 10
    steer = published.CHEN2005_TABLE2[lean]["steer_deg"]
    ours, printed = script.row(TABLE1, lean, steer), script.printed(lean)
    tolerance = script.kinematic_tolerance(lean, steer)
    for key in script.KINEMATIC:
        assert abs(ours[key] - printed[key]) <= tolerance[key], key


def test_fig8_the_radius_depends_on_the_speed_as_well_as_the_steer() -> None:
    """Chen's Fig. 8 reading (radius a function of the steer alone) holds only at small lean: at
    20° steer the rear radius is 3.70 m at 2 m/s and 2.64 m at 5 m/s; at 2° the kinematic
    w / (δ cos λ) within a few per cent at either speed."""
    from bikesim.reference.steady_turn import SteadyTurnSolver

    solver = SteadyTurnSolver(CHEN2005)
    slow, fast = (solver.solve(steer=math.radians(20.0), speed=v).radius_rear for v in (2.0, 5.0))
    assert slow == pytest.approx(3.70, abs=0.01) and fast == pytest.approx(2.64, abs=0.01)
    small = [solver.solve(steer=math.radians(2.0), speed=v).radius_rear for v in (2.0, 5.0)]
    kinematic = CHEN2005.w / (math.radians(2.0) * math.cos(CHEN2005.lam))
    assert all(r == pytest.approx(kinematic, rel=0.05) for r in small)


def test_table2_other_columns_follow_the_speed_and_the_rear_contact_angle_is_minus_the_pitch() -> None:
    """Point c's velocity in the body frame and the wheel rates within the speed's sub-percent
    offset (a few per cent for the small components); Chen's α_r within 0.015° of the exact
    pitch, which is −α_R in the reference identically, while his own pitch column is not."""
    script = _script()
    worst_own = 0.0
    for lean, entry in published.CHEN2005_TABLE2.items():
        ours, printed = script.row(TABLE1, lean, entry["steer_deg"]), script.printed(lean)
        assert ours["alpha_r_deg"] == pytest.approx(-ours["pitch_deg"], abs=1e-12)
        assert abs(abs(printed["alpha_r_deg"]) - ours["alpha_r_deg"]) < 0.015
        worst_own = max(worst_own, abs(abs(printed["alpha_r_deg"]) - abs(printed["pitch_deg"])))
        for key, rel in (("v_x", 0.01), ("rear_wheel_rate", 0.01), ("front_wheel_rate", 0.03)):
            assert abs(ours[key]) == pytest.approx(abs(printed[key]), rel=rel), (lean, key)
        for key in ("v_y", "v_z"):
            assert abs(ours[key]) == pytest.approx(abs(printed[key]), rel=0.05), (lean, key)
        assert math.hypot(ours["v_x"], ours["v_y"], ours["v_z"]) == pytest.approx(
            3.6 * ours["speed_c"], rel=1e-12
        )
    assert worst_own > 0.15  # his pitch column departs from his α_r by 0.196° at 25°
