"""A fingerprint of bikesim's observable behaviour, to show that a refactoring changed nothing.

    python scripts/checks/behaviour_snapshot.py --out before.json [--skip-slow]
    python scripts/checks/behaviour_snapshot.py --compare before.json after.json

Runs through the command line only — the interface that a change of the package's layout
keeps — so the same script fingerprints the tree before and after such a change
(``--root`` picks the tree: it goes first on ``PYTHONPATH`` of every command):

* every ``--json`` command on the built-in bicycles (``linear``, ``eig``, ``critical-speeds``,
  ``table``, ``equilibria``, ``simulate``, ``vehicle``; with ``--skip-slow`` off also
  ``compare`` for the benchmark and the unmanned bicycle, both contact modes), its parsed
  JSON output and exit status;
* seeded ``rollout`` runs of both environments, both contact modes, the zero, random and lqr
  policies, batched and stepped: the SHA-256 of every array of the ``.npz`` (bit identity)
  and the sidecar without its volatile entries (creation time, wall time, versions);
* bad inputs: the exit status and the one-line message.

``--compare`` reports, entry by entry, whether the two snapshots are identical, and for
numbers that differ the largest absolute difference; exit status 1 if any entry differs.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]

#: Commands whose JSON output is fingerprinted (arguments after ``bikesim``).
COMMANDS: list[list[str]] = [
    ["linear", "--params", "benchmark", "--speed", "5", "--json"],
    ["linear", "--params", "crescendo", "--json"],
    ["eig", "--params", "benchmark", "--source", "reference", "--speeds", "0,0.5,..,10", "--json"],
    ["eig", "--params", "benchmark", "--source", "mujoco", "--mode", "fast", "--speeds", "1,3,5", "--json"],
    ["eig", "--params", "benchmark", "--source", "mujoco", "--mode", "exact", "--speeds", "1,3,5", "--json"],
    ["eig", "--params", "crescendo", "--source", "mujoco", "--method", "step", "--speeds", "4.5", "--json"],
    ["critical-speeds", "--params", "benchmark", "--source", "reference", "--json"],
    ["critical-speeds", "--params", "benchmark", "--source", "mujoco", "--mode", "fast", "--json"],
    ["critical-speeds", "--params", "benchmark", "--source", "mujoco", "--mode", "exact", "--json"],
    ["table", "--params", "benchmark", "--speeds", "0,2,..,10", "--json"],
    ["equilibria", "--params", "benchmark", "--lean", "5,10,20,30", "--speed", "5", "--json"],
    ["equilibria", "--params", "crescendo", "--lean", "-30,-20,..,-10", "--steer", "-3", "--json"],
    ["simulate", "--params", "benchmark", "--source", "reference", "--speed", "4.6", "--lean-rate", "0.5",
     "--duration", "5", "--json"],
    ["simulate", "--params", "benchmark", "--source", "mujoco", "--mode", "fast", "--speed", "4.6",
     "--lean-rate", "0.5", "--duration", "5", "--json"],
    ["simulate", "--params", "benchmark", "--source", "mujoco", "--mode", "exact", "--speed", "4.6",
     "--lean-rate", "0.5", "--duration", "5", "--json"],
    ["simulate", "--params", "crescendo", "--source", "mujoco", "--speed", "2", "--lean", "5",
     "--steer-torque", "0.5", "--duration", "4", "--sample", "0.05", "--json"],
    ["vehicle", "--kind", "car", "--steering", "parallel", "--steer", "8", "--speed", "2", "--json"],
    ["vehicle", "--kind", "three-wheeler", "--steering", "ackermann", "--steer", "20", "--speed", "2",
     "--json"],
    ["vehicle", "--kind", "articulated", "--steering", "ackermann", "--steer", "5", "--speed", "2", "--json"],
    ["vehicle", "--kind", "car-4ws", "--steering", "ackermann", "--steer", "20", "--speed", "2", "--json"],
]  # fmt: skip

#: The full regressions (minutes each).
SLOW_COMMANDS: list[list[str]] = [
    ["compare", "--params", "benchmark", "--json"],
    ["compare", "--params", "unmanned", "--json"],
]

#: Seeded rollouts: (name, arguments after ``bikesim rollout``); each writes NAME.npz.
ROLLOUTS: list[tuple[str, list[str]]] = []
for _mode in ("fast", "exact"):
    for _policy in ("zero", "random", "lqr"):
        ROLLOUTS.append(
            (f"bicycle-{_mode}-{_policy}", ["--policy", _policy, "--mode", _mode, "--episodes", "3",
                                            "--steps", "300", "--seed", "7"])
        )  # fmt: skip
        ROLLOUTS.append(
            (f"unmanned-{_mode}-{_policy}", ["--params", "unmanned", "--policy", _policy, "--mode", _mode,
                                             "--episodes", "2", "--steps", "150", "--seed", "3"])
        )  # fmt: skip
    ROLLOUTS.append(
        (f"bicycle-{_mode}-random-stepped", ["--policy", "random", "--mode", _mode, "--episodes", "2",
                                             "--steps", "200", "--seed", "11", "--no-batch"])
    )  # fmt: skip
for _task in ("heading", "path"):
    ROLLOUTS.append(
        (f"bicycle-lqr-{_task}", ["--policy", "lqr", "--task", _task, "--target-speed", "4",
                                  "--episodes", "2", "--steps", "600", "--seed", "5"])
    )  # fmt: skip

#: Bad inputs: the exit status and the message must stay the same.
BAD_INPUTS: list[list[str]] = [
    ["linear", "--params", "no-such-preset"],
    ["eig", "--params", "benchmark", "--source", "reference", "--speeds", "-1"],
    ["eig", "--params", "benchmark", "--source", "reference", "--mode", "fast", "--speeds", "1"],
    ["equilibria", "--params", "benchmark", "--lean", "95", "--speed", "5"],
    ["simulate", "--params", "benchmark", "--source", "mujoco", "--speed", "5", "--duration", "1",
     "--sample", "0.0001"],
    ["linear", "--params", "unmanned"],
    ["rollout", "--policy", "bogus", "--out", "x.npz"],
    ["rollout", "--params", "unmanned", "--env", "bikesim/Bicycle-v0", "--out", "x.npz"],
    ["vehicle", "--kind", "car", "--steering", "sideways", "--steer", "8", "--speed", "2"],
]  # fmt: skip

#: Sidecar entries that change from run to run.
VOLATILE = ("created", "wall_time_s", "versions", "npz")


def _run(root: Path, args: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(root), *filter(None, [env.get("PYTHONPATH")])])
    return subprocess.run(
        [sys.executable, "-m", "bikesim", *args],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )


def _rollout_fingerprint(npz: Path) -> dict[str, Any]:
    import numpy as np

    with np.load(npz) as data:
        arrays = {name: hashlib.sha256(np.ascontiguousarray(data[name]).tobytes()).hexdigest()
                  for name in sorted(data.files)}  # fmt: skip
    sidecar = json.loads(npz.with_suffix(".json").read_text(encoding="utf-8"))
    for key in VOLATILE:
        sidecar.pop(key, None)
    return {"arrays": arrays, "sidecar": sidecar}


def snapshot(root: Path, slow: bool) -> dict[str, Any]:
    out: dict[str, Any] = {}
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        for args in COMMANDS + (SLOW_COMMANDS if slow else []):
            result = _run(root, args, work)
            print(f"[{result.returncode}] bikesim {' '.join(args)}", file=sys.stderr, flush=True)
            out[" ".join(args)] = {"status": result.returncode, "json": json.loads(result.stdout or "null")}
        for name, args in ROLLOUTS:
            path = work / f"{name}.npz"
            result = _run(root, ["rollout", *args, "--out", str(path), "--json"], work)
            print(f"[{result.returncode}] bikesim rollout {name}", file=sys.stderr, flush=True)
            entry: dict[str, Any] = {"status": result.returncode}
            if result.returncode == 0:
                entry.update(_rollout_fingerprint(path))
            out[f"rollout {name}"] = entry
        for args in BAD_INPUTS:
            result = _run(root, args, work)
            out["bad: " + " ".join(args)] = {"status": result.returncode, "stderr": result.stderr.strip()}
    return out


def _differences(a: Any, b: Any, path: str = "") -> list[tuple[str, float | None]]:
    """(where, largest absolute difference or None for a non-numeric one) of every mismatch."""
    found: list[tuple[str, float | None]] = []
    if isinstance(a, dict) and isinstance(b, dict):
        for key in sorted(set(a) | set(b)):
            if key not in a or key not in b:
                found.append((f"{path}/{key} (missing on one side)", None))
            else:
                found += _differences(a[key], b[key], f"{path}/{key}")
        return found
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [(f"{path} (length {len(a)} vs {len(b)})", None)]
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            found += _differences(x, y, f"{path}[{i}]")
        return found
    if a == b or (isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b)):
        return []
    numeric = (int, float)
    if isinstance(a, numeric) and isinstance(b, numeric) and not isinstance(a, bool):
        return [(path, abs(float(a) - float(b)))]
    return [(path, None)]


def compare(before: Path, after: Path) -> int:
    a = json.loads(before.read_text(encoding="utf-8"))
    b = json.loads(after.read_text(encoding="utf-8"))
    changed = 0
    for key in sorted(set(a) | set(b)):
        if key not in a or key not in b:
            print(f"ONLY IN ONE  {key}")
            changed += 1
            continue
        diffs = _differences(a[key], b[key])
        if not diffs:
            print(f"identical    {key}")
            continue
        changed += 1
        numeric = [d for _, d in diffs if d is not None]
        worst = f"max |diff| {max(numeric):.3g}" if numeric else ""
        print(f"DIFFERS      {key}: {len(diffs)} values {worst}; first at {diffs[0][0]}")
    print(f"{len(set(a) | set(b)) - changed} identical, {changed} different")
    return 1 if changed else 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--out", type=Path, help="write the snapshot here")
    parser.add_argument("--root", type=Path, default=ROOT, help="the source tree to run (default: this one)")
    parser.add_argument("--skip-slow", action="store_true", help="leave out the full regressions (compare)")
    parser.add_argument("--compare", nargs=2, type=Path, metavar=("BEFORE", "AFTER"))
    args = parser.parse_args(argv)
    if args.compare:
        return compare(*args.compare)
    if args.out is None:
        parser.error("give --out FILE or --compare BEFORE AFTER")
    result = snapshot(args.root.resolve(), slow=not args.skip_slow)
    args.out.write_text(json.dumps(result, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
