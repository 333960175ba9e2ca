"""``bikesim/UnmannedBicycle-v1``: the load's lateral position as the mechanism action (or v0's
tilt torque, or the raw efforts), hands-free riding, lateral pushes, an off-centre cargo and the
scenarios."""

from __future__ import annotations

import pickle

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import bikesim  # noqa: F401  (registers the environments)
from bikesim.envs import SCENARIOS, make_scenario
from bikesim.envs.disturbances import Cargo, LateralPushes
from bikesim.envs.unmanned import UnmannedBicycleEnv, UnmannedBicycleEnvV0
from bikesim.mechanism import MECHANISM_PRESETS, effort_limits, workspace_travel
from bikesim.mechanism.servo import SHIFT_RANGE_FRACTION

ENV_ID = "bikesim/UnmannedBicycle-v1"
PROTOTYPE = MECHANISM_PRESETS["prototype"]
AT_REST = {"target_speed": 0.0, "reset_noise_scale": 0.0}


def test_ids_and_defaults() -> None:
    v1, v0 = gym.make(ENV_ID).unwrapped, gym.make("bikesim/UnmannedBicycle-v0").unwrapped
    assert type(v1) is UnmannedBicycleEnv and type(v0) is UnmannedBicycleEnvV0
    assert v1.mechanism == PROTOTYPE and v1.mechanism_action == "shift" and v1.servo is not None
    assert v0.mechanism == MECHANISM_PRESETS["light-4kg"] and v0.mechanism_action == "rotation"


@pytest.mark.parametrize("action", ["shift", "rotation", "efforts"])
def test_passes_gymnasium_checks(action: str) -> None:
    env = UnmannedBicycleEnv(mechanism_action=action)
    check_env(env, skip_render_check=True)
    assert env.observation_space.shape == (13,)


def test_load_position_range_is_the_workspace_travel() -> None:
    env = UnmannedBicycleEnv()
    travel = SHIFT_RANGE_FRACTION * workspace_travel(PROTOTYPE, "u")
    assert env.action_space.shape == (3,)
    assert env.action_space.high[2] == pytest.approx(travel, rel=1e-6)
    assert env.action_space.low[2] == pytest.approx(-travel, rel=1e-6)


def test_raw_efforts_are_the_four_actuators() -> None:
    env = UnmannedBicycleEnv(mechanism_action="efforts")
    assert env.action_space.shape == (6,)
    np.testing.assert_allclose(env.action_space.high[2:], effort_limits(PROTOTYPE), rtol=1e-6)
    assert env.servo is None and env.supports_batched_rollout


def test_load_goes_where_commanded_and_zero_mechanism_keeps_it_centred() -> None:
    env = UnmannedBicycleEnv(**AT_REST)
    held = UnmannedBicycleEnv(**AT_REST, zero_mechanism=True)
    target = 0.1
    for e in (env, held):
        e.reset(seed=0)
    for _ in range(15):  # 0.3 s
        obs, *_ = env.step(np.array([0.0, 0.0, target], dtype=np.float32))
        obs_held, _, _, _, info = held.step(np.array([0.0, 0.0, target], dtype=np.float32))
    assert obs[9] == pytest.approx(target, abs=3e-3)  # u, within the servo's sag
    assert abs(obs[10]) < 0.02  # the platform kept level
    assert abs(obs_held[9]) < 1e-6
    assert info["reward_effort"] < 0  # the ignored action still costs
    assert pickle.loads(pickle.dumps(held)).zero_mechanism


def test_hands_free_ignores_the_steer_action_but_leaves_the_steer_free() -> None:
    steer = np.array([0.0, 5.0, 0.0], dtype=np.float32)
    riding = {"target_speed": 5.5, "reset_noise_scale": 0.0}
    free, hands_free = UnmannedBicycleEnv(**riding), UnmannedBicycleEnv(**riding, hands_free=True)
    free.reset(seed=0)
    obs, _ = hands_free.reset(seed=0, options={"initial_state": {"speed": 5.5, "lean_rate": 0.3}})
    for _ in range(10):
        obs_free, *_ = free.step(steer)
        obs, *_ = hands_free.step(steer)
    assert abs(obs_free[1]) > 0.05
    assert 1e-4 < abs(obs[1]) < 0.05  # the fork steers itself into the lean


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"mechanism_action": "tilt"}, "mechanism_action"),
        ({"lock_steer": True, "hands_free": True}, "hands_free"),
        ({"zero_mechanism": True, "mechanism_action": "efforts"}, "zero_mechanism"),
        ({"hands_free": 1}, "hands_free"),
        ({"mechanism": "prototype"}, "mechanism"),
        ({"pushes": {"impulse": 1.0}}, "pushes: missing key 'interval'"),
        ({"pushes": {"impulse": -1.0, "interval": 1.0}}, "pushes.impulse"),
        ({"pushes": {"impulse": 1.0, "interval": 1.0, "at": 2}}, "pushes: unknown key 'at'"),
        ({"cargo": {"mass": 0.0}}, "cargo.mass"),
        ({"cargo": {"weight": 3.0}}, "cargo: unknown key 'weight'"),
        ({"task": "heading", "task_options": {"period": -1.0}}, "task_options: period"),
        ({"task_options": {"period": 4.0}}, "task_options: unknown option 'period' for task 'balance'"),
    ],
)
def test_bad_arguments_are_refused_with_their_name(kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        UnmannedBicycleEnv(**kwargs)


def test_v0_pickles_with_its_own_arguments() -> None:
    env = UnmannedBicycleEnvV0(zero_tilt=True)
    env.reset(seed=0)
    copy = pickle.loads(pickle.dumps(env))
    assert copy.zero_tilt and "zero_mechanism" not in copy.definition.arguments
    action = np.array([0.0, 1.0, 5.0], dtype=np.float32)
    np.testing.assert_array_equal(env.step(action)[0], copy.step(action)[0])


# -- pushes and cargo -------------------------------------------------------------------------


def test_pushes_are_seeded_survive_pickling_and_lean_the_bicycle_their_way() -> None:
    pushes = {"impulse": 3.0, "interval": 1.0}
    a, b = UnmannedBicycleEnv(**AT_REST, pushes=pushes), UnmannedBicycleEnv(**AT_REST, pushes=pushes)
    a.reset(seed=5)
    b.reset(seed=5)
    np.testing.assert_array_equal(a._pushes.times, b._pushes.times)
    assert not a.supports_batched_rollout
    zero = np.zeros(3, dtype=np.float32)
    for _ in range(3):
        a.step(zero)
    copy = pickle.loads(pickle.dumps(a))
    for _ in range(100):
        np.testing.assert_array_equal(a.step(zero)[0], copy.step(zero)[0])
    # A single push to the right at rest leans the frame to the right.
    one = UnmannedBicycleEnv(**AT_REST)
    one.reset(seed=0)
    one.sim.push(2.0 / one.dt)
    obs, *_ = one.step(zero)
    one.sim.push(0.0)
    assert obs[2] > 0.01  # lean rate to the right


def test_lateral_pushes_schedule() -> None:
    rng = np.random.default_rng(0)
    drawn = LateralPushes(2.0, 0.5).draw(rng, 100.0)
    times, impulses = drawn.times, drawn.impulses
    gaps = np.diff(times)
    assert np.all((gaps >= 0.25) & (gaps <= 0.75)) and times[-1] < 100.0
    assert np.all(np.abs(impulses) <= 2.0) and len(times) > 150
    with pytest.raises(ValueError, match="pushes.interval"):
        LateralPushes(1.0, 1e-3).draw(rng, 100.0)


def test_cargo_side_is_drawn_and_its_weight_leans_the_bicycle() -> None:
    """A cargo on one side at rest, the load centred: the bicycle starts to fall towards the
    cargo; both sides occur over a few seeds, and a seed repeats its side."""
    env = UnmannedBicycleEnv(**AT_REST, cargo={"mass": 8.0, "offset": 0.2}, zero_mechanism=True)
    sides = []
    for seed in range(6):
        env.reset(seed=seed)
        for _ in range(10):
            obs, *_ = env.step(np.zeros(3, dtype=np.float32))
        sides.append(env.cargo_side)
        assert np.sign(obs[0]) == env.cargo_side
    assert set(sides) == {-1.0, 1.0}
    env.reset(seed=2)
    assert env.cargo_side == sides[2]
    assert Cargo.from_any({"mass": 5.0}) == Cargo(mass=5.0)


# -- scenarios ----------------------------------------------------------------------------------


@pytest.mark.parametrize("name", list(SCENARIOS))
def test_scenarios_make_their_env(name: str) -> None:
    env = make_scenario(name)
    s = SCENARIOS[name]
    assert env.spec is not None and env.spec.max_episode_steps == s.episode_steps
    base = env.unwrapped
    assert isinstance(base, UnmannedBicycleEnv) and base.mechanism == PROTOTYPE
    assert base.hands_free == s.env_kwargs.get("hands_free", False)
    ablation = make_scenario(name, zero_mechanism=True).unwrapped
    assert isinstance(ablation, UnmannedBicycleEnv) and ablation.zero_mechanism
    assert s.succeeded(False, 0.05) and not s.succeeded(True, 0.0)
    assert s.succeeded(False, float("nan")) == (s.heading_tolerance is None)


def test_unknown_scenario_is_refused() -> None:
    with pytest.raises(ValueError, match="scenario: must be one of standstill"):
        make_scenario("track-stand")


def test_docstring_ranges_are_the_computed_ones() -> None:
    """The action table's travel and torque figures are those the envs compute."""
    doc = UnmannedBicycleEnv.__doc__ or ""
    light = MECHANISM_PRESETS["light-4kg"]
    shift = UnmannedBicycleEnv().action_space.high[2]
    shift_light = UnmannedBicycleEnv(mechanism=light).action_space.high[2]
    torque = UnmannedBicycleEnv(mechanism_action="rotation").action_space.high[2]
    torque_light = UnmannedBicycleEnv(mechanism=light, mechanism_action="rotation").action_space.high[2]
    assert f"U = {shift:.3f} m for the prototype, {shift_light:.3f} m for the light" in doc
    assert f"±{torque:.1f} N m for the prototype (±{torque_light:.1f} N m for the light" in doc


def test_hands_free_speed_is_inside_the_prototypes_self_stable_range() -> None:
    """The scenarios' docstring names the prototype's weave and capsize speeds (the frozen-
    mechanism linear model's) and the hands-free speed lies between them."""
    from bikesim.envs import scenarios
    from bikesim.parameters import CRESCENDO
    from bikesim.reference.linear import critical_speeds
    from bikesim.reference.unmanned import frozen_parameters

    weave, capsize = critical_speeds(frozen_parameters(CRESCENDO, PROTOTYPE))
    assert weave is not None and capsize is not None
    assert f"self-stable range {weave:.2f}–{capsize:.2f} m/s" in " ".join((scenarios.__doc__ or "").split())
    assert weave < SCENARIOS["hands-free-heading"].env_kwargs["target_speed"] < capsize


def test_scenario_docstring_impulses_are_the_design_studys() -> None:
    """The rejected impulses the scenarios' docstring quotes are those of the committed design
    study (``docs/results/mechanism_design.json``, ``scripts/studies/mechanism_design.py``)."""
    import json
    from pathlib import Path

    from bikesim.envs import scenarios

    study = json.loads(
        (Path(__file__).resolve().parents[2] / "docs" / "results" / "mechanism_design.json").read_text()
    )
    proto = next(r for r in study["variants"] if r["label"] == "prototype")
    doc = " ".join((scenarios.__doc__ or "").split())
    rest, slow = proto["speeds"]["0"], proto["speeds"]["0.25"]
    assert f"rejects a single push of {rest['steer']['impulse']:.2f} N s" in doc
    assert f"with the mechanism, {rest['steer+load']['impulse']:.1f} N s" in doc
    assert f"steer alone rejects {slow['steer']['impulse']:.1f} N s" in doc
    assert f"steer and mechanism {slow['steer+load']['impulse']:.0f} N s" in doc


def test_riding_away_ends_a_speed_tolerant_episode() -> None:
    """With ``speed_tolerance`` the episode ends when the speed leaves the band around the
    target (full pedal from rest passes 0.1 m/s within a second); without it, it runs on."""
    pedal = np.array([50.0, 0.0, 0.0], dtype=np.float32)
    ended = []
    for tolerance in (0.1, None):
        env = UnmannedBicycleEnv(**AT_REST, speed_tolerance=tolerance)
        env.reset(seed=0)
        for _k in range(50):
            obs, _, terminated, _, _ = env.step(pedal)
            if terminated:
                break
        ended.append((terminated, obs[4]))
    (stopped, v_stopped), (running, v_running) = ended
    assert stopped and 0.1 < v_stopped < 0.5
    assert not running and v_running > 0.5
    with pytest.raises(ValueError, match="speed_tolerance"):
        UnmannedBicycleEnv(speed_tolerance=-1.0)


def test_speed_hold_drives_the_pedal_by_the_speed_loop() -> None:
    """With ``speed_hold`` the pedal action is ignored and the env's PI holds the target speed;
    the episode is stepped (not batched) and pickles with its integrator."""
    pedal = np.array([50.0, 0.0, 0.0], dtype=np.float32)
    env = UnmannedBicycleEnv(target_speed=5.5, reset_noise_scale=0.0, speed_hold=True)
    obs, _ = env.reset(seed=0, options={"initial_state": {"speed": 5.0}})  # self-stable: it runs on
    for _ in range(150):
        obs, _, terminated, *_ = env.step(pedal)
        assert not terminated
    assert abs(obs[5]) < 0.05  # speed error: held at 5.5 m/s despite the full-pedal action
    assert not env.supports_batched_rollout
    copy = pickle.loads(pickle.dumps(env))
    np.testing.assert_array_equal(env.step(pedal)[0], copy.step(pedal)[0])
    with pytest.raises(ValueError, match="speed_hold: must be True or False"):
        UnmannedBicycleEnv(speed_hold=1)


def test_carry_scenario_docstring_figures_are_the_cargos() -> None:
    """The cargo's moment about the contact line and the load shift that cancels it, as the
    scenarios' docstring quotes them, from the scenario's cargo and the prototype's load."""
    from bikesim.envs import scenarios

    g = UnmannedBicycleEnv().params.g
    cargo = Cargo.from_any(SCENARIOS["hands-free-carry"].env_kwargs["cargo"])
    assert cargo is not None
    moment = cargo.mass * g * cargo.offset
    shift = cargo.mass * cargo.offset / PROTOTYPE.m_load
    doc = " ".join((scenarios.__doc__ or "").split())
    assert f"{cargo.mass:g} kg pannier {cargo.offset:g} m off" in doc
    assert f"{moment:.1f} N m about the contact line" in doc
    assert f"{PROTOTYPE.m_load:g} kg about {1000 * shift:.0f} mm to the other side" in doc
