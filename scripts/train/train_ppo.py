"""Train PPO (stable-baselines3) on a bikesim task and save the policy so that
:func:`bikesim.rollout.load_policy` and ``bikesim rollout --policy FILE.zip`` run it.

    pip install -e ".[rl]"
    python scripts/train/train_ppo.py --preset bicycle-3mps          # the shipped Bicycle-v0 policy
    python scripts/train/train_ppo.py --preset unmanned-tilt         # tilt study: all three torques
    python scripts/train/train_ppo.py --preset unmanned-no-tilt      # tilt study: tilt held at zero
    python scripts/train/train_ppo.py --preset standstill --seed 1   # a mechanism scenario (v1)
    python scripts/train/train_ppo.py --preset standstill-ablation --seed 1

Presets (:data:`PRESETS`):

* ``bicycle-3mps`` — ``balance`` at 3 m/s, below the self-stable speed, on ``Bicycle-v0`` in
  the fast mode at 0.25 ms × 80 (20 ms); writes ``docs/rl/ppo_balance_3mps.*`` and
  ``evaluation.json``/``.md`` (success over 100 seeded episodes against the LQR and zero
  action).
* ``unmanned-tilt`` / ``unmanned-no-tilt`` — the tilt study's task on
  ``UnmannedBicycle-v0`` at its defaults (exact mode, 5 ms × 4): ``balance`` at 1.5 m/s from
  an initial lean drawn uniformly in ±0.2 rad (rest of the state exact), with all three
  torques or with the tilt action ignored (``zero_tilt=True``); writes
  ``docs/rl/unmanned/ppo_{tilt,no_tilt}_1p5mps.*``.
* ``standstill``, ``low-speed``, ``hands-free-heading``, ``hands-free-carry`` and each with
  ``-ablation`` — the mechanism scenarios of ``UnmannedBicycle-v1``
  (:data:`bikesim.envs.scenarios.SCENARIOS`), with all inputs or with the mechanism action
  ignored (``zero_mechanism=True``); one run per ``--seed``, written as
  ``docs/rl/unmanned/ppo_<scenario>[_ablation]_seed<K>.*``.  A curriculum
  (:data:`SCENARIO_CURRICULUM`) ramps the pushes (at rest, 0.25 m/s) or the cargo's offset
  (carrying) up over the first 60 % of the steps.
  ``scripts/train/mechanism_tasks.py`` evaluates them beside the LQR baselines.

Every preset writes the policy (``NAME.zip`` and ``NAME.json``: env, observation
normalization, action bounds, training run; plus stable-baselines3's own
``NAME.vecnormalize.pkl``), the learning curve (``NAME.learning_curve.png`` and the
``NAME.monitor.csv`` it is drawn from: return against environment steps and wall time).
Actions are normalized to [−1, 1] with gymnasium's ``RescaleAction``; observations and
rewards with ``VecNormalize``.  One environment, one torch thread.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.wrappers import RescaleAction

import bikesim  # noqa: F401  (registers the environments)
from bikesim.control.evaluation import evaluate_policy
from bikesim.envs.disturbances import Cargo, LateralPushes
from bikesim.envs.scenarios import SCENARIO_ENV_ID, SCENARIOS
from bikesim.rollout.trained import load_policy, policy_metadata, save_policy

ROOT = Path(__file__).resolve().parents[2]


@dataclass(frozen=True)
class Preset:
    env_id: str
    env_kwargs: dict[str, Any]
    out: Path
    name: str
    timesteps: int
    title: str
    log_std_init: float | tuple[float, ...] = 0.0
    """The policy's initial log standard deviation in the normalized action space (SB3's 0: a
    standard deviation of 1, the whole action range); a tuple gives one per action."""
    curriculum: str | None = None
    """What a curriculum ramps from 10 % to the scenario's over the first 60 % of the steps
    (:func:`curriculum_callback`): ``"pushes"`` (their impulse) or ``"cargo"`` (its offset)."""


#: The unmanned bicycle's tilt-study task on v0 (see the module docstring).
TILT_TASK: dict[str, Any] = {"task": "balance", "target_speed": 1.5, "initial_lean_range": 0.2}
#: Environment steps of each scenario's training runs (each run ≤ 60 CPU-minutes here; the
#: ablations get the same).  ``hands-free-carry``: 10⁶ (28–30 CPU-min) — at 6·10⁵, with the
#: cargo ramp ending at 3.6·10⁵, one seed of three still dropped 8 % of its episodes.
SCENARIO_TIMESTEPS = {
    "standstill": 1_000_000,
    "low-speed": 1_000_000,
    "hands-free-heading": 600_000,
    "hands-free-carry": 1_000_000,
}
#: The initial exploration noise of each scenario (log standard deviation, normalized actions):
#: at rest and at 0.25 m/s a noise of the whole pedal range ends every episode within a few
#: steps (the speed leaves its ±0.1 m/s band), so PPO starts with a standard deviation of
#: e^−2 ≈ 0.14 of the ranges there (the same for the ablations); hands-free keeps SB3's 1.
SCENARIO_LOG_STD = {"standstill": -2.0, "low-speed": -2.0, "hands-free-heading": 0.0, "hands-free-carry": 0.0}
#: What each scenario's training ramps up (:func:`curriculum_callback`).  From rest (and at
#: 0.25 m/s) the scenario's pushes are near the best controller's limit, and PPO started at
#: them learned nothing in 500 000 steps (its episodes stayed as short as the zero action's).
#: With the full 0.2 m cargo offset from the start, one seed of three learned to carry it on
#: one side only (48 % of the episodes: every one with the cargo on the left, none on the
#: right) and stayed there for 500 000 steps; a small offset first is nearly symmetric.
SCENARIO_CURRICULUM: dict[str, str | None] = {
    "standstill": "pushes",
    "low-speed": "pushes",
    "hands-free-heading": None,
    "hands-free-carry": "cargo",
}
CURRICULUM_START, CURRICULUM_RAMP = 0.1, 0.6


def scenario_preset(name: str, ablation: bool) -> Preset:
    """The preset of a scenario's PPO (all inputs) or of its ablation (the mechanism action
    ignored, ``zero_mechanism=True``), on ``UnmannedBicycle-v1``."""
    s = SCENARIOS[name]
    slug = name.replace("-", "_")
    kwargs = {**s.env_kwargs, **({"zero_mechanism": True} if ablation else {})}
    what = "mechanism action ignored (ablation)" if ablation else "pedal, steer, load position"
    return Preset(
        SCENARIO_ENV_ID,
        kwargs,
        ROOT / "docs" / "rl" / "unmanned",
        f"ppo_{slug}_ablation" if ablation else f"ppo_{slug}",
        SCENARIO_TIMESTEPS[name],
        f"PPO, unmanned bicycle, {name}: {what}",
        SCENARIO_LOG_STD[name],
        SCENARIO_CURRICULUM[name],
    )


PRESETS = {
    # The shipped policy's setting: the fast mode at its 0.25 ms, 80 steps per action (20 ms);
    # named explicitly, as the environment's defaults have since become the exact mode at 5 ms.
    "bicycle-3mps": Preset(
        "bikesim/Bicycle-v0",
        {
            "task": "balance",
            "target_speed": 3.0,
            "mode": "fast",
            "timestep": 0.00025,
            "frame_skip": 80,
            "max_episode_steps": 500,
        },
        ROOT / "docs" / "rl",
        "ppo_balance_3mps",
        600_000,
        "PPO, balance at 3 m/s (bikesim/Bicycle-v0, 50 Hz)",
    ),
    "unmanned-tilt": Preset(
        "bikesim/UnmannedBicycle-v0",
        TILT_TASK,
        ROOT / "docs" / "rl" / "unmanned",
        "ppo_tilt_1p5mps",
        1_500_000,
        "PPO, unmanned bicycle at 1.5 m/s, pedal + steer + tilt",
    ),
    "unmanned-no-tilt": Preset(
        "bikesim/UnmannedBicycle-v0",
        {**TILT_TASK, "zero_tilt": True},
        ROOT / "docs" / "rl" / "unmanned",
        "ppo_no_tilt_1p5mps",
        1_500_000,
        "PPO, unmanned bicycle at 1.5 m/s, tilt held at zero",
    ),
    **{
        f"{name}{'-ablation' if ablation else ''}": scenario_preset(name, ablation)
        for name in SCENARIO_TIMESTEPS
        for ablation in (False, True)
    },
}


def make_training_env(preset: Preset, monitor_file: str) -> gym.Env:
    from stable_baselines3.common.monitor import Monitor

    env = gym.make(preset.env_id, **preset.env_kwargs)
    return Monitor(RescaleAction(env, np.float32(-1.0), np.float32(1.0)), monitor_file)


def plot_learning_curve(monitor_csv: Path, out: Path, title: str, episode_steps: int) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    data = np.genfromtxt(monitor_csv, delimiter=",", skip_header=2, ndmin=2)
    rewards, lengths, wall = data[:, 0], data[:, 1], data[:, 2]
    steps = np.cumsum(lengths)
    window = max(1, len(rewards) // 50)
    smooth = np.convolve(rewards, np.ones(window) / window, mode="valid")
    fig, ax = plt.subplots(figsize=(6.5, 4.0))
    ax.plot(steps, rewards, ".", ms=2, color="0.7", label="episode return")
    ax.plot(steps[window - 1 :], smooth, color="tab:blue", label=f"moving mean ({window} episodes)")
    ax.axhline(episode_steps, color="0.4", ls="--", lw=0.8, label="upright for the whole episode")
    ax.set_xlabel("environment steps")
    ax.set_ylabel("episode return")

    def minutes(s: Any) -> Any:
        return np.interp(np.asarray(s, dtype=float), steps, wall) / 60.0

    def env_steps(m: Any) -> Any:
        return np.interp(np.asarray(m, dtype=float) * 60.0, wall, steps)

    top = ax.secondary_xaxis("top", functions=(minutes, env_steps))
    top.set_xlabel("wall time [min]")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=130)


def seeded(preset: Preset, seed: int) -> Preset:
    """A scenario preset's run of one seed (``NAME_seedK``); other presets keep their name."""
    if preset.env_id != SCENARIO_ENV_ID:
        return preset
    return dataclasses.replace(preset, name=f"{preset.name}_seed{seed}", title=f"{preset.title}, seed {seed}")


def curriculum_callback(training_env: Any, preset: Preset, timesteps: int) -> Any:
    """An SB3 callback that scales the training env's ``preset.curriculum`` (the pushes'
    impulse or the cargo's offset) to ``CURRICULUM_START`` of the scenario's at the start,
    rising linearly to 1 over the first ``CURRICULUM_RAMP`` of ``timesteps``; both are drawn
    or placed at each reset, so the next episodes feel it."""
    from stable_baselines3.common.callbacks import BaseCallback

    base = training_env.venv.envs[0].unwrapped
    what = preset.curriculum
    pushes = LateralPushes.from_any(preset.env_kwargs.get("pushes"))
    cargo = Cargo.from_any(preset.env_kwargs.get("cargo"))
    if {"pushes": pushes, "cargo": cargo}.get(str(what)) is None:
        raise ValueError(f"curriculum: must name the scenario's pushes or cargo, got {what!r}")

    class Curriculum(BaseCallback):
        def _on_rollout_start(self) -> None:
            progress = min(1.0, self.num_timesteps / (CURRICULUM_RAMP * timesteps))
            scale = CURRICULUM_START + (1.0 - CURRICULUM_START) * progress
            if what == "pushes" and pushes is not None:
                base.pushes = LateralPushes(pushes.impulse * scale, pushes.interval)
            elif what == "cargo" and cargo is not None:
                base.cargo = dataclasses.replace(cargo, offset=cargo.offset * scale)

        def _on_step(self) -> bool:
            return True

    return Curriculum()


def train(preset: Preset, timesteps: int, seed: int) -> Path:
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    torch.set_num_threads(1)
    preset.out.mkdir(parents=True, exist_ok=True)
    monitor = str(preset.out / preset.name)  # Monitor appends ".monitor.csv"
    venv = VecNormalize(
        DummyVecEnv([lambda: make_training_env(preset, monitor)]),
        norm_obs=True,
        norm_reward=True,
        clip_obs=10.0,
    )
    model = PPO(
        "MlpPolicy",
        venv,
        seed=seed,
        n_steps=2048,
        batch_size=256,
        learning_rate=3e-4,
        gamma=0.99,
        gae_lambda=0.95,
        ent_coef=0.0,
        policy_kwargs={"net_arch": [64, 64]},
        verbose=0,
    )
    with torch.no_grad():  # SB3's log_std_init is one number; set one per action
        model.policy.log_std[:] = torch.as_tensor(preset.log_std_init, dtype=torch.float32)
    callback = None
    if preset.curriculum is not None:
        callback = curriculum_callback(venv, preset, timesteps)
    start, cpu = time.perf_counter(), time.process_time()
    model.learn(total_timesteps=timesteps, callback=callback)
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    env = gym.make(preset.env_id, **preset.env_kwargs)
    box = env.action_space
    assert isinstance(box, gym.spaces.Box)
    ramp = f"{CURRICULUM_START * 100:g} % to 100 % over the first {CURRICULUM_RAMP * 100:g} %"
    curriculum = {"pushes": f"; pushes ramped from {ramp}", "cargo": f"; cargo offset ramped from {ramp}"}
    hyperparameters = (
        "PPO MlpPolicy [64, 64], n_steps 2048, batch 256, lr 3e-4, gamma 0.99, gae_lambda 0.95, "
        f"ent_coef 0, initial log_std {preset.log_std_init}" + curriculum.get(preset.curriculum or "", "")
    )
    training = {"timesteps": timesteps, "wall_seconds": wall, "cpu_seconds": cpu, "seed": seed,
                "torch_threads": 1, "hyperparameters": hyperparameters}  # fmt: skip
    meta = policy_metadata(preset.env_id, preset.env_kwargs, venv, box.low, box.high, "PPO", training)
    path = save_policy(preset.out / f"{preset.name}.zip", model, meta)
    venv.save(str(preset.out / f"{preset.name}.vecnormalize.pkl"))
    episode_steps = int(preset.env_kwargs.get("max_episode_steps", 500))
    plot_learning_curve(
        preset.out / f"{preset.name}.monitor.csv",
        preset.out / f"{preset.name}.learning_curve.png",
        preset.title,
        episode_steps,
    )
    return path


def write_metadata_only(preset: Preset) -> Path:
    """``NAME.json`` from an existing ``NAME.zip`` and ``NAME.vecnormalize.pkl`` (no training);
    the training run's figures from ``evaluation.json`` where it records them."""
    import pickle

    vecnormalize = pickle.loads((preset.out / f"{preset.name}.vecnormalize.pkl").read_bytes())
    evaluation = preset.out / "evaluation.json"
    training = json.loads(evaluation.read_text()).get("training", {}) if evaluation.is_file() else {}
    training = {k: training[k] for k in ("timesteps", "wall_seconds", "seed") if k in training}
    box = gym.make(preset.env_id, **preset.env_kwargs).action_space
    assert isinstance(box, gym.spaces.Box)
    meta = policy_metadata(preset.env_id, preset.env_kwargs, vecnormalize, box.low, box.high, "PPO", training)
    path = preset.out / f"{preset.name}.json"
    path.write_text(json.dumps(meta, indent=2) + "\n")
    return path


def evaluate_bicycle(preset: Preset, episodes: int) -> None:
    """The shipped policy's table: PPO, LQR and zero action over ``episodes`` seeded episodes."""
    from bikesim.control import BicyclePolicy, ZeroPolicy

    policy = load_policy(preset.out / f"{preset.name}.zip")
    env = policy.make_env()
    results: dict[str, Any] = {
        "ppo": evaluate_policy(env, policy, episodes),
        "lqr": evaluate_policy(env, BicyclePolicy(env, "balance"), episodes),
        "zero": evaluate_policy(env, ZeroPolicy(2), episodes),
        "training": {**policy.training, "env": preset.env_id, "env_kwargs": preset.env_kwargs},
    }
    (preset.out / "evaluation.json").write_text(json.dumps(results, indent=2) + "\n")
    lines = ["| policy | success (100 seeded episodes) | mean length [steps] |", "|---|---|---|"]
    for name in ("ppo", "lqr", "zero"):
        r = results[name]
        lines.append(f"| {name} | {100 * r['success_rate']:.0f} % | {r['mean_length']:.0f} |")
    t = policy.training
    lines.append(
        f"\nTraining: {t['timesteps']} steps in {t['wall_seconds'] / 60:.1f} min (seed {t['seed']})."
    )
    (preset.out / "evaluation.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--preset", choices=sorted(PRESETS), default="bicycle-3mps")
    parser.add_argument("--timesteps", type=int, default=None, help="default: the preset's")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--eval-episodes", type=int, default=100)
    parser.add_argument(
        "--metadata-only", action="store_true", help="write NAME.json for an existing NAME.zip and exit"
    )
    args = parser.parse_args(argv)
    try:
        import stable_baselines3  # noqa: F401
        import torch  # noqa: F401
    except ImportError as exc:
        print(f"train_ppo: needs the rl extra (pip install -e '.[rl]'): {exc}", file=sys.stderr)
        return 1
    preset = seeded(PRESETS[args.preset], args.seed)
    if args.metadata_only:
        print(f"wrote {write_metadata_only(preset)}")
        return 0
    path = train(preset, args.timesteps or preset.timesteps, args.seed)
    print(f"wrote {path} and {path.with_suffix('.json')}")
    if args.preset == "bicycle-3mps":
        evaluate_bicycle(preset, args.eval_episodes)
    return 0


if __name__ == "__main__":
    sys.exit(main())
