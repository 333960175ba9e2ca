"""Random bounded actions, 10⁵ environment steps per environment and contact mode (issue #13
items 4 and 5): observations outside the declared space, divergences, MuJoCo warnings.

    python scripts/checks/stress_random_actions.py [--steps 100000]   # → docs/results/stress.{json,md}
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from bikesim.envs.registration import ENV_IDS
from bikesim.validation.stress import random_action_stress

OUT = Path(__file__).resolve().parents[2] / "docs" / "results"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--steps", type=int, default=100_000)
    args = parser.parse_args(argv)
    results = [
        random_action_stress(env_id, mode, args.steps) for env_id in ENV_IDS for mode in ("exact", "fast")
    ]
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "stress.json").write_text(
        json.dumps({"cpus": os.cpu_count(), "runs": [r.as_dict() for r in results]}, indent=2) + "\n"
    )
    lines = [
        f"Uniform random actions, {args.steps} env steps per environment and mode at the defaults "
        "(20 ms per step), reset on termination or truncation; `scripts/checks/stress_random_actions.py`.",
        "",
        "| env | mode | steps | episodes | falls | outside the space | diverged | MuJoCo warnings "
        "| largest |obs|/bound (which) | wall [s] |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in results:
        name, ratio = max(r.largest_ratio.items(), key=lambda kv: kv[1])
        lines.append(
            f"| {r.env_id} | {r.mode} | {r.steps} | {r.episodes} | {r.falls} | {r.outside_space} "
            f"| {r.diverged} | {r.mujoco_warnings} | {ratio:.3f} ({name}) | {r.wall_seconds:.0f} |"
        )
    (OUT / "stress.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
