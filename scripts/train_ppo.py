"""Train PPO (stable-baselines3) on ``balance`` at 3 m/s — below the self-stable speed —
and evaluate it against the LQR and a zero-action baseline.

    pip install -e ".[rl]"
    python scripts/train_ppo.py [--timesteps 400000] [--out docs/rl]

Writes the policy (``ppo_balance_3mps.zip`` with its ``vecnormalize.pkl``), the learning
curve (``learning_curve.png``, ``monitor.csv``) and ``evaluation.json``/``.md`` (success
over 100 seeded episodes: not terminated within the 10 s episode) to ``--out``.
Actions are normalized to [−1, 1] with gymnasium's ``RescaleAction``; observations and
rewards with stable-baselines3's ``VecNormalize``.  Control at 50 Hz (the fast mode,
frame_skip 80 at its 0.25 ms step).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.wrappers import RescaleAction

import bikesim  # noqa: F401  (registers the environments)

ENV_ID = "bikesim/Bicycle-v0"
#: The shipped policy's setting: the fast mode at its 0.25 ms, 80 steps per action (20 ms);
#: named explicitly, as the environment's defaults have since become the exact mode at 5 ms.
ENV_KWARGS: dict[str, Any] = {
    "task": "balance",
    "target_speed": 3.0,
    "mode": "fast",
    "timestep": 0.00025,
    "frame_skip": 80,
    "max_episode_steps": 500,
}
OUT = Path(__file__).resolve().parent.parent / "docs" / "rl"


def make_env(monitor_file: str | None = None) -> gym.Env:
    from stable_baselines3.common.monitor import Monitor

    env = RescaleAction(gym.make(ENV_ID, **ENV_KWARGS), np.float32(-1.0), np.float32(1.0))
    return Monitor(env, monitor_file)


def evaluate(policy: Any, episodes: int = 100, seed0: int = 10_000) -> dict[str, float]:
    """Success rate and mean episode length over seeded episodes; policy(obs_raw) -> action in N m."""
    env = gym.make(ENV_ID, **ENV_KWARGS)
    successes, lengths = 0, []
    for i in range(episodes):
        obs, _ = env.reset(seed=seed0 + i)
        terminated = truncated = False
        n = 0
        while not (terminated or truncated):
            obs, _, terminated, truncated, _ = env.step(policy(obs))
            n += 1
        successes += int(not terminated)
        lengths.append(n)
    return {
        "success_rate": successes / episodes,
        "mean_length": float(np.mean(lengths)),
        "episodes": episodes,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--timesteps", type=int, default=400_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--eval-episodes", type=int, default=100)
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args(argv)
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import torch
        from stable_baselines3 import PPO
        from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize
    except ImportError as exc:
        print(f"train_ppo: needs the rl extra (pip install -e '.[rl]'): {exc}", file=sys.stderr)
        return 1
    torch.set_num_threads(1)
    args.out.mkdir(parents=True, exist_ok=True)
    monitor = str(args.out / "monitor")
    venv = VecNormalize(
        DummyVecEnv([lambda: make_env(monitor)]), norm_obs=True, norm_reward=True, clip_obs=10.0
    )
    model = PPO(
        "MlpPolicy",
        venv,
        seed=args.seed,
        n_steps=2048,
        batch_size=256,
        learning_rate=3e-4,
        gamma=0.99,
        gae_lambda=0.95,
        ent_coef=0.0,
        policy_kwargs={"net_arch": [64, 64]},
        verbose=0,
    )
    start = time.perf_counter()
    model.learn(total_timesteps=args.timesteps)
    train_seconds = time.perf_counter() - start
    model.save(args.out / "ppo_balance_3mps.zip")
    venv.save(str(args.out / "vecnormalize.pkl"))

    venv.training = False
    scale = np.asarray(gym.make(ENV_ID, **ENV_KWARGS).unwrapped.action_space.high)  # type: ignore[attr-defined]

    def ppo_policy(obs: np.ndarray) -> np.ndarray:
        action, _ = model.predict(venv.normalize_obs(obs[None, :]), deterministic=True)
        return np.clip(action[0], -1.0, 1.0) * scale

    results: dict[str, Any] = {"ppo": evaluate(ppo_policy, args.eval_episodes)}
    results["zero"] = evaluate(lambda obs: np.zeros(2), args.eval_episodes)
    try:
        from bikesim.control import BicyclePolicy

        lqr = BicyclePolicy(gym.make(ENV_ID, **ENV_KWARGS).unwrapped, "balance")
        results["lqr"] = evaluate(lqr, args.eval_episodes)
    except ImportError:
        results["lqr"] = None
    results["training"] = {
        "timesteps": args.timesteps,
        "wall_seconds": train_seconds,
        "seed": args.seed,
        "env": ENV_ID,
        "env_kwargs": ENV_KWARGS,
    }
    (args.out / "evaluation.json").write_text(json.dumps(results, indent=2) + "\n")

    data = np.genfromtxt(args.out / "monitor.monitor.csv", delimiter=",", skip_header=2)
    rewards, lengths = data[:, 0], data[:, 1]
    steps = np.cumsum(lengths)
    window = max(1, len(rewards) // 50)
    smooth = np.convolve(rewards, np.ones(window) / window, mode="valid")
    fig, ax = plt.subplots(figsize=(6.5, 4.0))
    ax.plot(steps, rewards, ".", ms=2, color="0.7", label="episode return")
    ax.plot(steps[window - 1 :], smooth, color="tab:blue", label=f"moving mean ({window} episodes)")
    ax.axhline(
        ENV_KWARGS["max_episode_steps"], color="0.4", ls="--", lw=0.8, label="upright for the whole episode"
    )
    ax.set_xlabel("environment steps")
    ax.set_ylabel("episode return")
    ax.set_title("PPO, balance at 3 m/s (bikesim/Bicycle-v0, 50 Hz)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out / "learning_curve.png", dpi=130)
    lines = ["| policy | success (100 seeded episodes) | mean length [steps] |", "|---|---|---|"]
    for name in ("ppo", "lqr", "zero"):
        r = results[name]
        if r is not None:
            lines.append(f"| {name} | {100 * r['success_rate']:.0f} % | {r['mean_length']:.0f} |")
    lines.append(f"\nTraining: {args.timesteps} steps in {train_seconds / 60:.1f} min (seed {args.seed}).")
    (args.out / "evaluation.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
