"""Train PPO with Brax's trainer on the batched MJX ``Bicycle-v0`` (``balance`` at 3 m/s) and
evaluate the policy in the gymnasium environment.

    pip install -e ".[mjx]" brax
    python scripts/train/train_mjx_ppo.py --num-timesteps 600000 --num-envs 128

The batched environment is :class:`bikesim.mjx.brax.BraxBicycleEnv` (float32, the
gymnasium defaults: exact contact mode, 5 ms × 4 = 20 ms control step); Brax's PPO acts in
[-1, 1] and the adapter scales the actions to the box (±50 N m pedal, ±20 N m steer).
Episodes are 500 control steps (10 s), observations normalized by Brax's running statistics.

Writes, for ``--out NAME`` (default ``docs/rl/mjx_ppo_balance_3mps``, relative to the
repository root):

* ``NAME.npz`` — the policy network's parameters and the observation normalizer's state as
  arrays (``policy/...``, ``normalizer/...``: each leaf named by its path in Brax's pytree);
* ``NAME.json`` — format ``bikesim-brax-policy/1``: network sizes, env kwargs, action box,
  PPO settings, training steps and wall time, the learning curve (Brax's evaluator on the
  batched env, deterministic policy), the gymnasium evaluation, versions;
* ``NAME.md`` — the comparison with the stable-baselines3 run (``docs/rl/ppo_balance_3mps.*``);
* ``NAME.learning_curve.png`` — eval episode length against wall time, both trainers.

The gymnasium evaluation reloads the policy from ``NAME.npz`` (no pickle) and runs
:func:`bikesim.control.evaluation.evaluate_policy` over 100 seeded episodes.
"""

from __future__ import annotations

import argparse
import csv
import functools
import json
import os
import platform
import shlex
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
FORMAT = "bikesim-brax-policy/1"
EPISODE_LENGTH = 500  # control steps = 10 s, the gymnasium env's time limit
SB3_BASE = "docs/rl/ppo_balance_3mps"


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--num-timesteps", type=int, default=600_000)
    p.add_argument("--num-envs", type=int, default=128)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default="docs/rl/mjx_ppo_balance_3mps")
    p.add_argument("--episodes", type=int, default=100, help="gymnasium evaluation episodes")
    p.add_argument("--target-speed", type=float, default=3.0)
    p.add_argument("--unroll-length", type=int, default=20)
    p.add_argument("--batch-size", type=int, default=256)
    p.add_argument("--num-minibatches", type=int, default=8)
    p.add_argument("--num-updates-per-batch", type=int, default=4)
    p.add_argument("--learning-rate", type=float, default=3e-4)
    p.add_argument("--entropy-cost", type=float, default=1e-3)
    p.add_argument("--discounting", type=float, default=0.99)
    p.add_argument("--reward-scaling", type=float, default=0.1)
    p.add_argument("--num-evals", type=int, default=11)
    p.add_argument("--num-eval-envs", type=int, default=64)
    p.add_argument("--hidden", type=int, nargs="+", default=[64, 64], help="policy and value MLP sizes")
    return p.parse_args(argv)


def resolve(out: str) -> Path:
    path = Path(out)
    return path if path.is_absolute() else ROOT / path


# -- the policy as numbers -----------------------------------------------------------------


def flatten(tree: Any, prefix: str) -> dict[str, np.ndarray]:
    """Each leaf of ``tree`` as an array named ``prefix`` + its key path."""
    import jax

    leaves, _ = jax.tree_util.tree_flatten_with_path(tree)
    return {prefix + jax.tree_util.keystr(path): np.asarray(leaf) for path, leaf in leaves}


def unflatten(template: Any, arrays: Any, prefix: str) -> Any:
    """``template`` with its leaves replaced by ``arrays[prefix + key path]``."""
    import jax
    import jax.numpy as jnp

    leaves, treedef = jax.tree_util.tree_flatten_with_path(template)
    values = []
    for path, leaf in leaves:
        value = np.asarray(arrays[prefix + jax.tree_util.keystr(path)])
        if value.shape != np.shape(leaf):
            raise ValueError(f"{prefix}{jax.tree_util.keystr(path)}: shape {value.shape} != {np.shape(leaf)}")
        values.append(jnp.asarray(value, dtype=jnp.asarray(leaf).dtype))
    return jax.tree_util.tree_unflatten(treedef, values)


def make_networks(obs_size: int, action_size: int, hidden: list[int]) -> Any:
    from brax.training.acme import running_statistics
    from brax.training.agents.ppo import networks as ppo_networks

    return ppo_networks.make_ppo_networks(
        obs_size,
        action_size,
        preprocess_observations_fn=running_statistics.normalize,
        policy_hidden_layer_sizes=tuple(hidden),
        value_hidden_layer_sizes=tuple(hidden),
    )


def templates(networks: Any, obs_size: int) -> tuple[Any, Any]:
    """Fresh normalizer state and policy parameters of the right structure."""
    import jax
    import jax.numpy as jnp
    from brax.training.acme import running_statistics, specs

    normalizer = running_statistics.init_state(specs.Array((obs_size,), jnp.dtype("float32")))
    policy = networks.policy_network.init(jax.random.PRNGKey(0))
    return normalizer, policy


def load_policy(base: Path) -> Any:
    """``obs -> action [N m]`` (numpy in and out) of the policy saved at ``base``.npz/.json:
    Brax's deterministic inference function, jitted, scaled to the action box."""
    import jax
    import jax.numpy as jnp
    from brax.training.agents.ppo import networks as ppo_networks

    from bikesim.mjx.brax import scale_action

    meta = json.loads(base.with_suffix(".json").read_text())
    if meta.get("format") != FORMAT:
        raise ValueError(f"not a {FORMAT} file: {meta.get('format')!r}")
    obs_size, action_size = meta["observation_size"], meta["action_size"]
    networks = make_networks(obs_size, action_size, meta["network"]["policy_hidden_layer_sizes"])
    normalizer_t, policy_t = templates(networks, obs_size)
    with np.load(base.with_suffix(".npz")) as arrays:
        params = (unflatten(normalizer_t, arrays, "normalizer"), unflatten(policy_t, arrays, "policy"))
    inference = jax.jit(ppo_networks.make_inference_fn(networks)(params, deterministic=True))
    low, high = np.asarray(meta["action_low"]), np.asarray(meta["action_high"])
    key = jax.random.PRNGKey(0)  # unused by the deterministic policy

    def policy(obs: Any) -> np.ndarray:
        a, _ = inference(jnp.asarray(obs, jnp.float32), key)
        return np.asarray(scale_action(np.asarray(a, np.float64), low, high))

    return policy


# -- the stable-baselines3 run -------------------------------------------------------------


def sb3_summary() -> dict[str, Any]:
    """The SB3 run's monitor file: wall time [s] and env steps when 100 consecutive training
    episodes were all full-length (l == 500) for the first time; its total training time."""
    rows = []
    with open(ROOT / f"{SB3_BASE}.monitor.csv") as f:
        next(f)  # the JSON header line
        for row in csv.DictReader(f):
            rows.append((float(row["r"]), int(row["l"]), float(row["t"])))
    lengths = np.array([r[1] for r in rows])
    times = np.array([r[2] for r in rows])
    steps = np.cumsum(lengths)
    full = (lengths == EPISODE_LENGTH).astype(int)
    run = np.convolve(full, np.ones(100, int), "valid")  # run[i]: episodes i .. i+99
    hit = np.flatnonzero(run == 100)
    first = int(hit[0]) + 99 if hit.size else None
    meta = json.loads((ROOT / f"{SB3_BASE}.json").read_text())
    return {
        "episodes": len(rows),
        "times": times.tolist(),
        "lengths": lengths.tolist(),
        "to_100_seconds": float(times[first]) if first is not None else None,
        "to_100_steps": int(steps[first]) if first is not None else None,
        "to_100_episode": first + 1 if first is not None else None,
        "total_steps": meta["training"]["timesteps"],
        "total_seconds": meta["training"]["wall_seconds"],
        "env_kwargs": meta["env_kwargs"],
    }


# -- the run -------------------------------------------------------------------------------


def train(args: argparse.Namespace) -> tuple[Any, dict[str, Any]]:
    import jax
    from brax.training.agents.ppo import networks as ppo_networks
    from brax.training.agents.ppo import train as ppo

    from bikesim.mjx.brax import BraxBicycleEnv, patch_jax_for_brax

    patch_jax_for_brax()
    env = BraxBicycleEnv(task="balance", target_speed=args.target_speed, dtype="float32")
    curve: list[dict[str, float]] = []
    start = time.monotonic()

    def progress(step: int, metrics: dict[str, Any]) -> None:
        point = {
            "steps": int(step),
            "wall_seconds": time.monotonic() - start,
            "eval_reward": float(metrics["eval/episode_reward"]),
            "eval_length": float(metrics["eval/avg_episode_length"]),
        }
        curve.append(point)
        print(
            f"steps {point['steps']:>8d}  wall {point['wall_seconds']:7.1f} s  "
            f"eval reward {point['eval_reward']:8.2f}  length {point['eval_length']:6.1f}",
            flush=True,
        )

    network_factory = functools.partial(
        ppo_networks.make_ppo_networks,
        policy_hidden_layer_sizes=tuple(args.hidden),
        value_hidden_layer_sizes=tuple(args.hidden),
    )
    ppo_kwargs = dict(
        num_timesteps=args.num_timesteps,
        num_envs=args.num_envs,
        episode_length=EPISODE_LENGTH,
        normalize_observations=True,
        unroll_length=args.unroll_length,
        batch_size=args.batch_size,
        num_minibatches=args.num_minibatches,
        num_updates_per_batch=args.num_updates_per_batch,
        learning_rate=args.learning_rate,
        entropy_cost=args.entropy_cost,
        discounting=args.discounting,
        reward_scaling=args.reward_scaling,
        num_evals=args.num_evals,
        num_eval_envs=args.num_eval_envs,
        deterministic_eval=True,
        seed=args.seed,
    )
    _, params, _ = ppo.train(
        environment=env, progress_fn=progress, network_factory=network_factory, **ppo_kwargs
    )
    wall = time.monotonic() - start
    steps = curve[-1]["steps"] if curve else args.num_timesteps
    full = [p for p in curve if p["eval_length"] >= EPISODE_LENGTH]
    import brax

    gym_kwargs = {k: v for k, v in env.env.definition.arguments.items() if v is not None}
    for k in ("render_mode", "width", "height", "camera_name"):
        gym_kwargs.pop(k, None)
    meta: dict[str, Any] = {
        "format": FORMAT,
        "algorithm": "PPO (brax.training.agents.ppo)",
        "env_id": "bikesim/Bicycle-v0",
        "env_kwargs": gym_kwargs,
        "batched_env": {
            "class": "bikesim.mjx.brax.BraxBicycleEnv",
            "dtype": str(env.env.dtype),
            "timestep": float(env.env.definition.timestep),
            "frame_skip": int(env.env.frame_skip),
            "control_step": float(env.env.dt),
        },
        "observation_size": env.observation_size,
        "action_size": env.action_size,
        "action_low": env.env.action_low.tolist(),
        "action_high": env.env.action_high.tolist(),
        "action_scaling": "action = low + (a + 1) / 2 * (high - low), a in [-1, 1] (tanh policy)",
        "network": {
            "policy_hidden_layer_sizes": list(args.hidden),
            "value_hidden_layer_sizes": list(args.hidden),
            "activation": "swish",
            "distribution": "tanh_normal",
            "observation_normalization": "brax running_statistics (welford), applied inside the network",
        },
        "arrays": "NAME.npz: policy/<key path> (policy network params), normalizer/<key path>",
        "ppo": ppo_kwargs,
        "training": {
            "timesteps": steps,
            "wall_seconds": wall,
            "seed": args.seed,
            "to_100_seconds": full[0]["wall_seconds"] if full else None,
            "to_100_steps": full[0]["steps"] if full else None,
            "to_100_definition": (
                f"first eval where Brax's evaluator (batched env, {args.num_eval_envs} envs, "
                f"deterministic policy) had mean episode length {EPISODE_LENGTH}, i.e. every eval "
                "episode full-length; wall time since the start of train(), compile and evals included"
            ),
            "learning_curve": curve,
        },
        "versions": {
            "brax": brax.__version__,
            "jax": jax.__version__,
            "python": platform.python_version(),
        },
        "cores": os.cpu_count(),
        "device": str(jax.devices()[0].platform),
    }
    return params, meta


def save(base: Path, params: Any, meta: dict[str, Any]) -> None:
    normalizer, policy = params[0], params[1]
    arrays = {**flatten(normalizer, "normalizer"), **flatten(policy, "policy")}
    base.parent.mkdir(parents=True, exist_ok=True)
    np.savez(base.with_suffix(".npz"), **arrays)  # type: ignore[arg-type]
    base.with_suffix(".json").write_text(json.dumps(meta, indent=2) + "\n")


def plot(base: Path, meta: dict[str, Any], sb3: dict[str, Any]) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    curve = meta["training"]["learning_curve"]
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(
        [p["wall_seconds"] / 60 for p in curve],
        [p["eval_length"] for p in curve],
        "o-",
        label="Brax PPO on MJX: eval episode length (batched env, deterministic)",
    )
    lengths = np.asarray(sb3["lengths"], float)
    if lengths.size >= 20:
        smooth = np.convolve(lengths, np.ones(20) / 20, "valid")
        ax.plot(
            np.asarray(sb3["times"])[19:] / 60,
            smooth,
            "-",
            alpha=0.8,
            label="SB3 PPO: training episode length (mean of 20)",
        )
    ax.axhline(EPISODE_LENGTH, color="grey", lw=0.8, ls="--")
    ax.set_xlabel("wall time [min]")
    ax.set_ylabel("episode length [control steps]")
    ax.set_title("balance at 3 m/s")
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    path = base.with_name(base.name + ".learning_curve.png")
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def fmt_time(seconds: float | None) -> str:
    return "not reached" if seconds is None else f"{seconds / 60:.1f} min"


def report(base: Path, meta: dict[str, Any], sb3: dict[str, Any], png: Path, command: str) -> None:
    tr, ev = meta["training"], meta["gymnasium_evaluation"]
    ppo = meta["ppo"]
    lines = [
        "# PPO on MJX with Brax: balance at 3 m/s",
        "",
        f"`{command}` (brax {meta['versions']['brax']}, jax {meta['versions']['jax']}, "
        f"{meta['device']}, {meta['cores']} cores, {meta['idle_cores_before']} idle before the run "
        f"(/proc/stat over 1 s); `XLA_FLAGS={meta['xla_flags']}`).",
        "",
        "| trainer | env steps | wall time total | wall time to 100 % "
        "| success (100 seeded gymnasium episodes) | cores |",
        "|---|---|---|---|---|---|",
        f"| Brax PPO, batched MJX env ({ppo['num_envs']} envs, float32, exact mode 5 ms × 4) "
        f"| {tr['timesteps']} | {fmt_time(tr['wall_seconds'])} | {fmt_time(tr['to_100_seconds'])} "
        f"(at {tr['to_100_steps'] or '-'} steps; a) "
        f"| {ev['success_rate']:.0%} (mean length {ev['mean_length']:.0f}) "
        f"| {meta['cores']} |",
        f"| stable-baselines3 PPO, 1 gymnasium env (fast mode 0.25 ms × 80) | {sb3['total_steps']} "
        f"| {fmt_time(sb3['total_seconds'])} | {fmt_time(sb3['to_100_seconds'])} "
        f"(at {sb3['to_100_steps'] or '-'} steps; b) | 100 % (`docs/rl/evaluation.md`) | 1 torch thread |",
        "",
        f"(a) {tr['to_100_definition']}.",
        "(b) first time 100 consecutive training episodes in the SB3 Monitor file "
        f"(`{SB3_BASE}.monitor.csv`, stochastic policy) were all full-length (l = {EPISODE_LENGTH}); "
        f"wall time `t` of the 100th (episode {sb3['to_100_episode']}).",
        "",
        "The definitions differ (deterministic evals every "
        f"~{tr['timesteps'] // max(ppo['num_evals'] - 1, 1)} steps vs the stochastic training episodes), "
        "and so do the environments the two trainers ran: the gymnasium evaluation of the Brax policy "
        'uses `gymnasium.make("bikesim/Bicycle-v0", task="balance", target_speed=3.0)` (its defaults, '
        "the same model as the batched env) while the SB3 policy was trained and evaluated in the fast "
        "contact mode.",
        "",
        "PPO settings: "
        + ", ".join(
            f"{k} {ppo[k]}"
            for k in (
                "unroll_length",
                "batch_size",
                "num_minibatches",
                "num_updates_per_batch",
                "learning_rate",
                "entropy_cost",
                "discounting",
                "reward_scaling",
                "num_evals",
                "num_eval_envs",
            )
        )
        + f"; policy and value MLPs {meta['network']['policy_hidden_layer_sizes']} (swish), "
        "observations normalized (Brax running statistics), episode length 500.",
        "",
        "| env steps | wall [s] | eval reward | eval episode length |",
        "|---|---|---|---|",
        *(
            f"| {p['steps']} | {p['wall_seconds']:.0f} | {p['eval_reward']:.1f} | {p['eval_length']:.1f} |"
            for p in tr["learning_curve"]
        ),
        "",
        f"![learning curve]({png.name})",
        "",
        f"Files: `{base.name}.npz` (policy parameters and observation normalizer), `{base.name}.json` "
        "(metadata, learning curve, evaluation).",
        "",
    ]
    base.with_suffix(".md").write_text("\n".join(lines))


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    base = resolve(args.out)
    from bikesim.mjx.cpu import disable_concurrency_optimized_scheduler
    from bikesim.validation.speed import idle_cores

    idle = idle_cores()  # before the run

    xla_flags = disable_concurrency_optimized_scheduler()  # before JAX's first computation
    command = "python scripts/train/train_mjx_ppo.py " + shlex.join(sys.argv[1:] if argv is None else argv)
    params, meta = train(args)
    meta["idle_cores_before"] = round(idle, 1)
    meta["xla_flags"] = xla_flags
    save(base, params, meta)
    print(
        f"trained {meta['training']['timesteps']} steps in {meta['training']['wall_seconds']:.0f} s",
        flush=True,
    )

    import gymnasium as gym

    import bikesim.envs  # noqa: F401  (registers the environments)
    from bikesim.control.evaluation import evaluate_policy

    policy = load_policy(base)  # from the saved arrays: checks the round trip
    env = gym.make("bikesim/Bicycle-v0", task="balance", target_speed=args.target_speed)
    t = time.monotonic()
    result = evaluate_policy(env, policy, episodes=args.episodes)
    result["wall_seconds"] = time.monotonic() - t
    env.close()
    print(f"gymnasium evaluation: {result}", flush=True)
    meta["gymnasium_evaluation"] = result
    base.with_suffix(".json").write_text(json.dumps(meta, indent=2) + "\n")

    sb3 = sb3_summary()
    png = plot(base, meta, sb3)
    report(base, meta, sb3, png, command)
    print(
        f"SB3: 100 consecutive full episodes at {sb3['to_100_seconds']} s ({sb3['to_100_steps']} steps); "
        f"total {sb3['total_seconds']:.0f} s",
        flush=True,
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
