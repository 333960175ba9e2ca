"""Bad input, counted (issue #13): every field of both parameter formats replaced by each of a
list of malformed values, run through the reference commands; every numeric option given each
malformed number; every entry of a trained policy's JSON, through ``rollout --policy``;
every constructor argument of every environment given each malformed value; and the
random-action stress of ``scripts/checks/stress_random_actions.py``.  Each
outcome is put in a category — exit 0 (valid after all), 1 (a computation that found nothing),
2 (bad input, one line naming the field or argument), or anything else (a traceback, another
status, more than one line: a bug).

    python scripts/checks/reliability.py   # → docs/reliability.md, docs/results/reliability.json
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import sys
import tempfile
from collections import Counter
from pathlib import Path
from typing import Any

from bikesim.cli import main
from bikesim.envs.registration import ENV_IDS
from bikesim.parameters import BENCHMARK, save_parameters

ROOT = Path(__file__).resolve().parents[2]
GARBAGE = [
    "nan", "inf", "-inf", "1e400", "-1e400", "0", "-0.0", "-1", "1e300", "-1e300", "1e-300", "9" * 400,
    "9" * 5000, '"text"', "true", "[]", "[1, 2]", '""', '"' + "x" * 2000 + '"', "1e-320", "2.0", "1e6",
]  # fmt: skip
COMMANDS = (
    ["linear"],
    ["eig", "--source", "reference", "--speeds", "3,5"],
    ["critical-speeds", "--source", "reference"],
)
SIM = ["simulate", "--params", "benchmark", "--source", "reference", "--speed", "5"]
NUMERIC = {
    "--speed": ["linear", "--params", "benchmark"],
    "--speeds": ["eig", "--params", "benchmark", "--source", "reference"],
    "--lean": ["equilibria", "--params", "benchmark", "--speed", "5"],
    "--lean-rate": [*SIM, "--duration", "0.05"],
    "--duration": SIM,
    "--steer-torque": [*SIM, "--duration", "0.05"],
    "--target-speed": ["rollout", "--steps", "1", "--out", "OUT"],
    "--episodes": ["rollout", "--steps", "1", "--out", "OUT"],
    "--timestep": ["vehicle", "--kind", "car", "--steer", "5", "--speed", "2", "--duration", "1.0"],
}  # fmt: skip
NUMBERS = [
    "nan",
    "inf",
    "-inf",
    "1e400",
    "",
    " ",
    "1,2,,3",
    "0x10",
    "--",
    "1e-400",
    "5..",
    "-1",
    "1e9",
    "1e308",
]


#: Malformed Python values for the environments' constructor arguments.
ENV_VALUES: list[object] = [None, -1, 0, 2.5, 1e308, float("nan"), float("inf"), "x", [], {}, True, 10**9]
#: The policy JSON's entries that :func:`policy_case` replaces (a path of keys into the JSON).
POLICY_KEYS = (
    ("format",), ("algorithm",), ("env_id",), ("env_kwargs",), ("action_low",), ("action_high",),
    ("observation_normalization",), ("observation_normalization", "mean"),
    ("observation_normalization", "var"), ("observation_normalization", "epsilon"),
    ("observation_normalization", "clip"), ("env_kwargs", "target_speed"), ("env_kwargs", "frame_skip"),
    ("env_kwargs", "max_episode_steps"), ("env_kwargs", "reward_weights"), ("env_kwargs", "render_mode"),
    ("env_kwargs", "bogus"),
)  # fmt: skip
#: The shipped policy the policy cases start from.
POLICY = ROOT / "docs" / "rl" / "ppo_balance_3mps"


#: What bikesim trusts and what it refuses (a fixed section of docs/reliability.md).
TRUST_MODEL = """## Trust model

* **A policy file runs no code.** `load_policy` and `rollout --policy NAME.zip` read only the
  actor's weights from the zip's `policy.pth` with `torch.load(weights_only=True)` (PyTorch's
  restricted unpickler: tensors, nothing else) and evaluate the MLP in numpy; stable-baselines3's
  `load`, which unpickles the zip's `data` entry, is never called.  The sidecar `NAME.json`
  is plain numbers, checked: a regular file of at most 1 MiB, finite normalization of magnitude
  at most 1e6 with variances ≥ 0, action bounds low < high, `env_kwargs` checked by the env
  itself (unknown arguments, frame skips past a 1 s control period, episode lengths) and no
  `render_mode`.  `tests/rollout/test_trained.py` crafts zips with a pickle in every slot.
* **Parameter files** are read only if regular and at most 1 MiB (a FIFO or `/dev/zero` is
  refused at once), then checked field by field; physically impossible sets are refused with
  the reason: a centre of mass at or below the ground, the whole bicycle's centre of mass
  outside the wheelbase (a wheel would lift: the static normal forces are named), principal
  moments below 1e-12 kg m², unreachable platform poses (`equilibria --platform`).
* **No silently wrong simulation.** A non-finite state, a MuJoCo warning or energy rising by
  more than 1e-4 of its start in a run with nothing acting on the bicycle is reported as
  diverged; a frame, fork or rider geom on the ground ends a sampled run as a fall does; a
  low centre of mass shrinks the rider's collision ellipsoid out of the floor.  Stepped on
  past a fall, the envs clip their observations into the space and keep the episode ended.
* **No earlier result lost.** Rollout files are replaced by one journaled commit
  (`bikesim.rollout.commit`): SIGINT and SIGTERM are held back during it; a process killed
  outright is rolled back (or finished) by the next rollout into that directory — proven
  with a kill between every two renames.  Temporary names stay within the file-name limit;
  another user's file in a sticky directory is refused before the run.
* **The native callback** is loaded only if its bytes match the SHA-256 written when it was
  built (a truncated, zeroed or replaced library is rebuilt, never loaded).
* **Signals** land within a fraction of a second: MuJoCo is stepped in native calls of at
  most 20 000 steps.  **Logs**: MuJoCo's `MUJOCO_LOG.TXT` in the working directory is
  turned off (its console message stays; bikesim reports the warnings itself).
* **Headless machines**: without a display the envs declare only `rgb_array`, so
  `check_env` (render check included) passes; `render_mode="human"` is a one-line error.
"""


def env_kwarg_outcome(env_id: str, key: str, value: object) -> str:
    """What ``gymnasium.make(env_id, key=value)`` then a reset and a step do: ``accepted``,
    ``ValueError naming it`` (its message starts with the argument's name), or ``bad: …``."""
    import gymnasium as gym
    import numpy as np

    import bikesim  # noqa: F401

    try:
        given: dict[str, Any] = {key: value}
        env = gym.make(env_id, **given)
        env.reset(seed=0)
        env.step(np.zeros(env.action_space.shape, dtype=np.float32))
        env.close()
    except ValueError as exc:
        first = str(exc).splitlines()[0] if str(exc) else ""
        named = first.startswith((key, f"{key}.", "Expect the `max_episode_steps`")) and len(first) < 2000
        return "ValueError naming it" if named else f"bad: ValueError {first[:80]!r}"
    except Exception as exc:  # anything else escapes a user's script as a bug
        tb = exc.__traceback__
        while tb is not None and tb.tb_next is not None:
            tb = tb.tb_next
        if tb is not None and f"{os.sep}gymnasium{os.sep}" in tb.tb_frame.f_code.co_filename:
            return f"gymnasium's own {type(exc).__name__} (before the env is made)"
        return f"bad: {type(exc).__name__}"
    return "accepted"


def policy_case(folder: Path, index: int, keys: tuple[str, ...], value: str) -> Path:
    """A copy of the shipped policy whose JSON has ``keys`` replaced by the raw JSON ``value``."""
    import shutil

    zip_path = folder / f"policy{index}.zip"
    shutil.copy(POLICY.with_suffix(".zip"), zip_path)
    meta = json.loads(POLICY.with_suffix(".json").read_text())
    table = meta
    for key in keys[:-1]:
        table = table[key]
    table[keys[-1]] = "__RAW__"
    zip_path.with_suffix(".json").write_text(json.dumps(meta).replace('"__RAW__"', value))
    return zip_path


def outcome(argv: list[str]) -> str:
    err = io.StringIO()
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
        try:
            status = main(argv)
        except BaseException as exc:  # a traceback would escape here
            return f"escaped {type(exc).__name__}"
    lines = [line for line in err.getvalue().splitlines() if not line.startswith("bikesim: warning:")]
    if status == 0:
        return "exit 0"
    if status in (1, 2) and len(lines) == 1 and lines[0].startswith("bikesim: error: "):
        return f"exit {status}, one line"
    return f"bad: exit {status}, {len(lines)} lines"


def main_() -> int:
    files: Counter[str] = Counter()
    options: Counter[str] = Counter()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for fmt in ("toml", "json"):
            base = folder / f"base.{fmt}"
            save_parameters(BENCHMARK, base)
            text = base.read_text()
            for field in BENCHMARK.to_dict():
                for k, value in enumerate(GARBAGE):
                    path = folder / f"{field}{k}.{fmt}"
                    if fmt == "toml":
                        rows = [
                            f"{field} = {value}" if row.startswith(f"{field} =") else row
                            for row in text.splitlines()
                        ]
                        path.write_text("\n".join(rows) + "\n")
                    else:
                        table = json.loads(text)
                        table[field] = "__RAW__"
                        path.write_text(json.dumps(table).replace('"__RAW__"', value))
                    command = COMMANDS[k % len(COMMANDS)]
                    files[outcome([command[0], "--params", str(path), *command[1:]])] += 1
        for option, base_argv in NUMERIC.items():
            argv = [str(folder / "x.npz") if a == "OUT" else a for a in base_argv]
            for number in NUMBERS:
                options[outcome([*argv, f"{option}={number}"])] += 1
        policies: Counter[str] = Counter()
        for i, keys in enumerate(POLICY_KEYS):
            for k, value in enumerate(GARBAGE):
                path = policy_case(folder, i * len(GARBAGE) + k, keys, value)
                out = str(folder / f"p{i}_{k}.npz")
                policies[outcome(["rollout", "--policy", str(path), "--steps", "2", "--out", out])] += 1
    kwargs: Counter[str] = Counter()
    for env_id in ENV_IDS:
        for key in env_arguments(env_id):
            for arg in ENV_VALUES:
                kwargs[env_kwarg_outcome(env_id, key, arg)] += 1
    stress = json.loads((ROOT / "docs" / "results" / "stress.json").read_text())
    record = {"parameter_files": dict(files), "numeric_options": dict(options),
              "policy_files": dict(policies), "env_kwargs": dict(kwargs), "stress": stress}  # fmt: skip
    (ROOT / "docs" / "results" / "reliability.json").write_text(json.dumps(record, indent=2) + "\n")
    lines = [
        "# Reliability: bad input and long random runs",
        "",
        "<!-- generated by scripts/checks/reliability.py; do not edit -->",
        "",
        "Every outcome in a category: exit 0 (valid after all), exit 1 with one line (a computation that "
        "found nothing), exit 2 with one line naming the field or argument (bad input); anything else "
        "would be a bug (a traceback, another status, several lines).  Physical ranges: "
        "`bikesim.parameters` (lengths ≤ 100 m, radii ≥ 1 mm, masses 1e-3 to 1e5 kg, inertias ≤ 1e6 kg m², "
        "g ≤ 100 m/s², centres of mass above the ground) and `bikesim.cli.args` (speeds ≤ 100 m/s, "
        "initial rates ≤ 100 rad/s, durations ≤ 3600 s, steer torques within the motor's ±20 N m).",
        "",
        f"## Parameter files: {sum(files.values())} cases (26 fields × {len(GARBAGE)} values × TOML "
        "and JSON, through linear, eig and critical-speeds)",
        "",
        "| outcome | cases |",
        "|---|---|",
        *(f"| {k} | {v} |" for k, v in sorted(files.items())),
        "",
        f"## Numeric options: {sum(options.values())} cases ({len(NUMERIC)} options × {len(NUMBERS)} values)",
        "",
        "| outcome | cases |",
        "|---|---|",
        *(f"| {k} | {v} |" for k, v in sorted(options.items())),
        "",
        f"## Policy files: {sum(policies.values())} cases ({len(POLICY_KEYS)} entries of a policy's JSON × "
        f"{len(GARBAGE)} values, through `rollout --policy`)",
        "",
        "| outcome | cases |",
        "|---|---|",
        *(f"| {k} | {v} |" for k, v in sorted(policies.items())),
        "",
        f"## Environment arguments: {sum(kwargs.values())} cases (every constructor argument of "
        f"{', '.join(ENV_IDS)} × {len(ENV_VALUES)} values, `gymnasium.make`, a reset and a step)",
        "",
        "A value accepted is valid for that argument (an integer width, a bool as a number); every refusal "
        "is a `ValueError` whose message starts with the argument's name (an unknown argument: its name, "
        "then the ones the env takes) — but for `gymnasium.make`'s own handling of `render_mode` and "
        "`max_episode_steps`, which fails before the env is made (`bikesim rollout` checks both itself).",
        "",
        "| outcome | cases |",
        "|---|---|",
        *(f"| {k} | {v} |" for k, v in sorted(kwargs.items())),
        "",
        TRUST_MODEL,
        "## Random bounded actions (`scripts/checks/stress_random_actions.py`)",
        "",
        (ROOT / "docs" / "results" / "stress.md").read_text().strip(),
        "",
        "Exit codes of every command: 0 success; 1 a computation failed or found nothing (with one line on "
        "stderr; `rollout`: an episode diverged, the files written; `table`: a contact mode unavailable, "
        "e.g. no C compiler for the exact mode, the rest printed); 2 bad input; 130 interrupted (Ctrl-C); "
        "143 terminated (SIGTERM).  Rollout files appear together or not at all (`bikesim.rollout.files`).",
    ]
    (ROOT / "docs" / "reliability.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    bad = [k for k in [*files, *options, *policies, *kwargs] if k.startswith(("bad", "escaped"))]
    return 0 if not bad else 1


def env_arguments(env_id: str) -> list[str]:
    """The constructor arguments of ``env_id``'s class (all of its ``__init__``s), plus
    ``max_episode_steps`` (gymnasium's) and an unknown one."""
    import gymnasium as gym

    import bikesim  # noqa: F401

    env: Any = gym.make(env_id).unwrapped
    return [*env.config_class.argument_names(), "max_episode_steps", "bogus"]


if __name__ == "__main__":
    sys.exit(main_())
