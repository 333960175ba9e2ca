"""The §V single-track model with Coulomb sliding (Feve & Huret 1998).

Tolerances: the closed forms are exact, compared to 1e-12 relative (round-off).  The
simulator integrates with rtol = atol = 1e-10 and locates the case switches as events,
so simulated onsets, stop times and energy balances agree with the closed forms to
~1e-8 relative (a few hundred integration steps, each accurate to 1e-10).
"""

from __future__ import annotations

import dataclasses
import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pytest

from bikesim.parameters import ParameterError
from bikesim.vehicles import sliding as sl
from bikesim.vehicles import sliding_sim

# A small car (the shape of the bikesim car preset): 166 kg, CoM 0.7 m ahead of the rear axle.
P = sl.SingleTrackParameters(mass=166.0, yaw_inertia=60.0, a=0.9, b=0.7, friction=0.5)
SIM_RTOL = 1e-8


def test_static_load_split() -> None:
    assert P.front_load + P.rear_load == pytest.approx(P.mass * P.g, rel=1e-15)
    # Moment balance about the centre of mass: N_f a = N_r b.
    assert P.front_load * P.a == pytest.approx(P.rear_load * P.b, rel=1e-15)
    assert P.front_load == pytest.approx(P.mass * P.g * P.b / P.wheelbase, rel=1e-15)


@pytest.mark.parametrize("deg", [-30.0, -5.0, 2.0, 10.0, 35.0])
def test_slow_ramp_onsets_are_f_g_cos_delta_and_f_g(deg: float) -> None:
    steer = math.radians(deg)
    onset = sl.circle_onset(P, steer)
    fg = P.friction * P.g
    # Front |F_f| = m a_y b/(L cos δ) against f m g b/L; rear |F_r| = m a_y a/L against f m g a/L.
    assert onset.front_lateral_acceleration == pytest.approx(fg * math.cos(steer), rel=1e-12)
    assert onset.rear_lateral_acceleration == pytest.approx(fg, rel=1e-12)
    assert onset.first == "front" and onset.behaviour == "understeer"
    assert onset.drive == 0.0


def test_onsets_independent_of_centre_of_mass_position() -> None:
    steer = math.radians(15.0)
    forward = dataclasses.replace(P, a=0.3, b=1.3)
    assert sl.circle_onset(forward, steer).front_lateral_acceleration == pytest.approx(
        sl.circle_onset(P, steer).front_lateral_acceleration, rel=1e-12
    )


def test_ramp_drive_is_the_power_balance() -> None:
    steer, ramp = math.radians(20.0), 0.3
    kappa = math.tan(steer) / P.wheelbase
    # T = ½ u² [m (1 + b²κ²) + I κ²] on the no-slip circle, so D u = dT/dt.
    effective_mass = P.mass * (1.0 + (P.b * kappa) ** 2) + P.yaw_inertia * kappa**2
    assert sl.ramp_drive(P, steer, ramp) == pytest.approx(ramp * effective_mass, rel=1e-15)


def _onset_from_simulation(
    steer: float, ramp: float, t_end: float
) -> tuple[sliding_sim.SlidingRun, str, float]:
    drive = sl.ramp_drive(P, steer, ramp)
    run = sliding_sim.simulate(P, sl.rolling_velocity(P, 2.0, steer), t_end, steer, drive, dt=0.1)
    t_switch, mode = run.switches[1]
    axle = "front" if mode[0] else "rear"
    i = int(np.searchsorted(run.t, t_switch))
    u, _, r = run.state[i, 3:6]
    return run, axle, abs(float(u * r))


@pytest.mark.parametrize(("deg", "ramp"), [(20.0, 0.05), (-12.0, 0.2), (20.0, 1.5)])
def test_simulated_onset_matches_closed_form(deg: float, ramp: float) -> None:
    steer = math.radians(deg)
    onset = sl.circle_onset(P, steer, ramp)
    u_onset = min(onset.speed(P, "front"), onset.speed(P, "rear"))
    run, axle, ay = _onset_from_simulation(steer, ramp, t_end=(u_onset - 2.0) / ramp + 1.0)
    assert axle == onset.first
    expected = onset.front_lateral_acceleration if axle == "front" else onset.rear_lateral_acceleration
    assert ay == pytest.approx(expected, rel=SIM_RTOL)
    # Before the onset the speed grows at exactly the ramp (constant D, no sliding).
    assert run.state[1, 3] - run.state[0, 3] == pytest.approx(ramp * (run.t[1] - run.t[0]), rel=SIM_RTOL)


def test_balanced_ramp_separates_understeer_from_oversteer() -> None:
    steer = math.radians(20.0)
    ramp = sl.balanced_ramp(P, steer)
    at = sl.circle_onset(P, steer, ramp)
    assert at.front_lateral_acceleration == pytest.approx(at.rear_lateral_acceleration, rel=1e-10)
    assert sl.circle_onset(P, steer, 0.9 * ramp).first == "front"
    assert sl.circle_onset(P, steer, 1.1 * ramp).first == "rear"


def test_understeer_after_front_onset() -> None:
    steer, ramp = math.radians(20.0), 0.05
    onset = sl.circle_onset(P, steer, ramp)
    t_onset = (onset.speed(P, "front") - 2.0) / ramp
    run = sliding_sim.simulate(
        P, sl.rolling_velocity(P, 2.0, steer), t_onset + 8.0, steer, onset.drive, dt=0.1
    )
    after = run.t > t_onset + 1.0
    u, r = run.state[after, 3], run.state[after, 5]
    assert set(run.case(i) for i in np.nonzero(after)[0]) == {"front only"}
    # The front slides outwards (s_f < 0 in a right turn): yaw rate below the kinematic u tan δ / L.
    assert np.all(run.slips[after, 0] < 0.0)
    assert np.all(r < u * math.tan(steer) / P.wheelbase)


def test_oversteer_after_rear_onset() -> None:
    steer = math.radians(20.0)
    ramp = 1.2 * sl.balanced_ramp(P, steer)
    onset = sl.circle_onset(P, steer, ramp)
    t_onset = (onset.speed(P, "rear") - 2.0) / ramp
    run = sliding_sim.simulate(
        P, sl.rolling_velocity(P, 2.0, steer), t_onset + 0.5, steer, onset.drive, dt=0.01
    )
    after = run.t > t_onset + 0.1
    u, r = run.state[after, 3], run.state[after, 5]
    assert run.switches[1][1] == (0, -1)  # rear only, sliding outwards
    assert np.all(r > u * math.tan(steer) / P.wheelbase)  # the yaw rate runs away: oversteer


@pytest.mark.parametrize(("deg", "ramp", "t_end"), [(0.0, 0.0, 5.0), (20.0, 0.0, 5.0), (20.0, 1.5, 4.0)])
def test_energy_balance(deg: float, ramp: float, t_end: float) -> None:
    steer = math.radians(deg)
    drive = sl.ramp_drive(P, steer, ramp)
    run = sliding_sim.simulate(P, sl.rolling_velocity(P, 4.0, steer), t_end, steer, drive, dt=0.05)
    energy = np.array([sl.kinetic_energy(P, s[3:6]) for s in run.state])
    scale = energy[0] + abs(run.drive_work[-1])
    np.testing.assert_allclose(energy - energy[0], run.friction_work + run.drive_work, atol=SIM_RTOL * scale)
    assert np.all(np.diff(run.friction_work) <= 1e-9 * scale)  # friction only dissipates
    if ramp == 0.0:  # no drive, no sliding: the kinetic energy is conserved
        np.testing.assert_allclose(energy, energy[0], rtol=SIM_RTOL)
        assert run.switches == [(0.0, (0, 0))]


def test_no_sliding_circle_about_fixed_centre() -> None:
    steer = math.radians(25.0)
    run = sliding_sim.simulate(P, sl.rolling_velocity(P, 3.0, steer), 6.0, steer, dt=0.1)
    # The IRC is on the rear axle line, L / tan δ to the right; in the ground frame it
    # stays at G(0) + (−b, L / tan δ) (ψ(0) = 0).
    centre = np.array([-P.b, P.wheelbase / math.tan(steer)])
    radius = math.hypot(P.b, P.wheelbase / math.tan(steer))
    distances = np.hypot(run.state[:, 0] - centre[0], run.state[:, 1] - centre[1])
    np.testing.assert_allclose(distances, radius, rtol=SIM_RTOL)
    np.testing.assert_allclose(run.slips, 0.0, atol=1e-9)


def test_sideways_slide_stops_at_coulomb_time() -> None:
    v0 = 1.5
    run = sliding_sim.simulate(P, np.array([0.0, v0, 0.0]), 0.6, 0.0, dt=0.001)
    fg = P.friction * P.g
    # Both axles slide (case "both"), the forces f N_f + f N_r = f m g; moments cancel (N_f a = N_r b).
    assert run.case(0) == "both"
    t_stop = run.switches[-1][0]
    assert t_stop == pytest.approx(v0 / fg, rel=SIM_RTOL)
    assert run.state[-1, 1] == pytest.approx(v0**2 / (2 * fg), rel=SIM_RTOL)
    np.testing.assert_allclose(run.state[:, 5], 0.0, atol=1e-12)
    assert run.case(len(run.t) - 1) == "no sliding"


def test_spin_with_both_axles_sliding_decays_linearly() -> None:
    p = dataclasses.replace(P, a=0.8, b=0.8)  # equal loads: the friction forces cancel, a pure torque
    r0 = 2.0
    run = sliding_sim.simulate(p, np.array([0.0, 0.0, r0]), 2.0, 0.0, dt=0.01)
    torque = p.friction * (p.front_load * p.a + p.rear_load * p.b)
    t_stop = r0 * p.yaw_inertia / torque
    assert run.switches[-1][0] == pytest.approx(t_stop, rel=SIM_RTOL)
    np.testing.assert_allclose(run.state[:, :2], 0.0, atol=1e-12)  # the centre of mass stays put


def test_bad_inputs_are_named() -> None:
    with pytest.raises(ParameterError, match="^mass"):
        dataclasses.replace(P, mass=-1.0)
    with pytest.raises(ParameterError, match="^friction"):
        dataclasses.replace(P, friction=math.nan)
    with pytest.raises(ValueError, match="^steer"):
        sl.circle_onset(P, 0.0)
    with pytest.raises(ValueError, match="^ramp"):
        sl.circle_onset(P, 0.2, -1.0)
    with pytest.raises(ValueError, match="^drive"):
        P.rear_lateral_limit(P.friction * P.rear_load)
    with pytest.raises(ValueError, match="^dt"):
        sliding_sim.simulate(P, np.array([1.0, 0.0, 0.0]), 1.0, 0.0, dt=0.0)
    with pytest.raises(ValueError, match="^velocity0"):
        sliding_sim.simulate(P, np.array([1.0, 0.0]), 1.0, 0.0)


def test_mujoco_onset_script_quick(tmp_path: Path) -> None:
    """The MuJoCo comparison (scripts/studies/sliding_onset.py --quick): the same axle slides first,
    at the closed-form lateral acceleration within the issue's 2 %."""
    script = Path(__file__).resolve().parents[2] / "scripts" / "studies" / "sliding_onset.py"
    spec = importlib.util.spec_from_file_location("sliding_onset", script)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    doc = tmp_path / "doc.md"
    doc.write_text("x\n<!-- sliding-onset:start -->\n<!-- sliding-onset:end -->\ny\n")
    assert (
        module.main(["--quick", "--out", str(tmp_path), "--figures", str(tmp_path), "--doc", str(doc)]) == 0
    )
    data = json.loads((tmp_path / "sliding_onset.json").read_text())
    assert [c["closed_form"]["first"] for c in data["cases"]] == ["front", "rear", "front"]
    for c in data["cases"]:
        assert c["mujoco"]["first"] == c["model"]["first"] == c["closed_form"]["first"]
        assert abs(c["mujoco"]["first_ay_rel_error_force"]) < 0.02
    assert (tmp_path / "sliding_yaw.png").stat().st_size > 0
    assert "| understeer |" in doc.read_text()
