"""``bikesim rollout``: seeded episodes of a gymnasium environment, recorded (:mod:`bikesim.rollout`)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from bikesim.cli.args import NamedParameters, UsageError, add_command, add_mode_option, int_arg, speed_arg
from bikesim.cli.output import CommandResult, dumps
from bikesim.envs.defaults import BICYCLE
from bikesim.envs.tasks import TASKS

#: ``--params`` when not given.
DEFAULT_PARAMS = "benchmark"
#: The most control steps (episodes x steps) one ``bikesim rollout`` may record.
MAX_ROLLOUT_STEPS = 10_000_000


def add_parsers(commands: argparse._SubParsersAction) -> None:
    """Register ``rollout``."""
    rollout = add_command(
        commands,
        "rollout",
        "Episodes of the gymnasium environment under a policy, recorded to an .npz file with a JSON "
        "sidecar (the format: python -m pydoc bikesim.rollout); open-loop policies run batched on "
        "mujoco.rollout.",
        _cmd_rollout,
        default_params=DEFAULT_PARAMS,
        unmanned=True,
    )
    rollout.add_argument(
        "--env",
        default=None,
        metavar="ID",
        help="gymnasium id; default bikesim/Bicycle-v0, or bikesim/UnmannedBicycle-v1 for an "
        "unmanned --params",
    )
    rollout.add_argument(
        "--policy",
        default="zero",
        metavar="POLICY",
        help="zero, random (the action space sampled, seeded per episode), lqr (bikesim.control."
        "BicyclePolicy), an .npz file whose 'actions' array, shape (T, 2) in N m, is applied "
        "open-loop to every episode, or a trained policy NAME.zip with its NAME.json (bikesim."
        "rollout.trained; needs bikesim[rl]), run in the env it was trained in unless --env, --mode, "
        "--task, --target-speed or a --params other than the default say otherwise; default zero",
    )
    rollout.add_argument(
        "--episodes", type=int_arg(1), default=1, metavar="N", help="number of episodes; default 1"
    )
    rollout.add_argument(
        "--steps",
        type=int_arg(1),
        default=BICYCLE.max_episode_steps,
        metavar="T",
        help=f"most control steps per episode; default {BICYCLE.max_episode_steps} (the envs' episode)",
    )
    rollout.add_argument(
        "--seed",
        type=int_arg(0),
        default=0,
        metavar="S",
        help="episode i is reset with seed S + i; default 0",
    )
    rollout.add_argument(
        "--out", required=True, metavar="PATH", help="the .npz file (and PATH.json beside it)"
    )
    rollout.add_argument(
        "--video",
        default=None,
        metavar="PATH",
        help="also render episode 0 to this .mp4 (needs bikesim[video] and a GL context: MUJOCO_GL=egl "
        "or osmesa when headless)",
    )
    rollout.add_argument("--task", choices=TASKS, default=None, help="the env's task; default balance")
    add_mode_option(
        rollout,
        "contact mode: exact (knife-edge constraints) or fast (soft contacts); default: the env's own "
        "(exact for every bikesim env) or, with a trained policy, the one it was trained in",
    )
    rollout.add_argument(
        "--target-speed", type=speed_arg, default=None, metavar="V", help="target speed [m/s]; default 5"
    )
    rollout.add_argument(
        "--no-batch",
        action="store_true",
        help="step every episode with env.step (by default zero, random and file policies run on "
        "mujoco.rollout, with identical results)",
    )


def _cmd_rollout(args: argparse.Namespace) -> CommandResult:
    from bikesim.cli.signals import terminated
    from bikesim.rollout import RolloutInputError, write_rollouts  # imports mujoco when run

    named: NamedParameters = args.params
    if args.episodes * args.steps > MAX_ROLLOUT_STEPS:
        raise UsageError(
            f"argument --steps: --episodes {args.episodes} x --steps {args.steps} is more than "
            f"{MAX_ROLLOUT_STEPS} control steps"
        )
    env_id = args.env or ("bikesim/Bicycle-v0" if named.mechanism is None else "bikesim/UnmannedBicycle-v1")
    # The set itself where --balance-inertia changed it (the file as named would be refused).
    env_kwargs: dict[str, Any] = {"params": named.params if args.balance_inertia else named.spec}
    if args.policy.endswith(".zip"):
        env_id, env_kwargs = _trained_env(args)
    elif named.mechanism is not None:
        if env_id == "bikesim/Bicycle-v0":
            raise UsageError(
                f"argument --env: {env_id} has no tilt mechanism; --params {named.spec} is an unmanned "
                "bicycle (use bikesim/UnmannedBicycle-v1)"
            )
        env_kwargs = {"params": named.params, "mechanism": named.mechanism}
    for key in ("mode", "task", "target_speed"):
        if getattr(args, key) is not None:
            env_kwargs[key] = getattr(args, key)
    given = env_kwargs.get("params")
    params_label = named.spec if not isinstance(given, str | None) else given or f"{env_id}'s default"
    try:
        result = write_rollouts(
            args.out,
            env_id,
            env_kwargs,
            args.policy,
            args.episodes,
            args.steps,
            args.seed,
            batch=not args.no_batch,
            video=args.video,
            progress=not args.json,
            cancelled=terminated,
        )
    except RolloutInputError as exc:
        option = None if exc.option is None else "--" + exc.option.replace("_", "-")
        detail = exc.detail
        if option == "--env" and args.policy.endswith(".zip"):  # the env_kwargs came from the policy's JSON
            option, detail = "--policy", f"the env_kwargs of {args.policy[:-4]}.json: {detail}"
        raise UsageError(detail if option is None else f"argument {option}: {detail}") from None
    summary = result.summary()
    out = Path(args.out)
    diverged = summary["diverged"]
    error = None
    if diverged:
        error = (
            f"{diverged} of {summary['episodes']} episodes diverged (info_diverged in {out}); the files are "
            "written, but their trajectories end in a diverged simulation"
        )
    files = [str(out), str(out.with_suffix(".json"))] + ([] if args.video is None else [str(args.video)])
    if args.json:
        return CommandResult(dumps({**summary, "files": files}), 1 if diverged else 0, error)
    env = result.metadata["env"]
    lines = [
        f"Rollouts of {result.metadata['env_id']} ({env['mode']} mode, {env['task']} task, target speed "
        f"{env['target_speed']:g} m/s); policy {args.policy}; seed {args.seed} + episode; "
        f"parameters {params_label}",
        f"{summary['episodes']} episodes of at most {summary['steps']} steps of {env['dt']:g} s: mean "
        f"length {summary['mean_length']:g} steps, mean return {summary['mean_return']:.6g}, "
        f"{summary['terminated']} terminated, {summary['truncated']} truncated",
        f"batched on mujoco.rollout: {summary['batched_episodes']} episodes; stepped with env.step: "
        f"{summary['stepped_episodes']}; {summary['wall_time_s']:.3g} s",
        "wrote " + ", ".join(files),
    ]
    return CommandResult("\n".join(lines) + "\n", 1 if diverged else 0, error)


def _trained_env(args: argparse.Namespace) -> tuple[str, dict[str, Any]]:
    """The env a trained policy was trained in (its JSON), with the options given on the command line."""
    from bikesim.rollout import RolloutInputError
    from bikesim.rollout.trained import trained_env

    try:
        trained_id, env_kwargs = trained_env(args.policy)
    except RolloutInputError as exc:
        raise UsageError(f"argument --policy: {exc.detail}") from None
    env_id = args.env or trained_id
    named: NamedParameters = args.params
    if named.spec != DEFAULT_PARAMS:
        env_kwargs.update(
            {"params": named.params if args.balance_inertia else named.spec}
            if named.mechanism is None
            else {"params": named.params, "mechanism": named.mechanism}
        )
    return env_id, env_kwargs
