"""The batched MJX envs against the gymnasium envs, every bicycle, mode and task (float64).

8 seeded episodes of 200 control steps per case, random torques of ±30 % of the action box,
from the gymnasium env's reset states (:func:`bikesim.mjx.equivalence.compare_envs`).

    python scripts/mjx_equivalence.py      # → docs/results/mjx_equivalence.{json,md}
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import jax

jax.config.update("jax_enable_x64", True)

from bikesim.mjx.equivalence import compare_envs  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))
from validate_vehicles import splice  # noqa: E402

CASES = [
    (b, m, t)
    for b in ("plain", "unmanned")
    for m in ("exact", "fast")
    for t in ("balance", "heading", "path")
]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "results" / "mjx_equivalence")
    args = parser.parse_args()
    rows = []
    for bicycle, mode, task in CASES:
        rows.append(compare_envs(bicycle, mode, task).as_dict())
        print(json.dumps(rows[-1]), flush=True)
    args.out.with_suffix(".json").write_text(json.dumps(rows, indent=2) + "\n")
    lines = [
        "# Batched MJX env vs gymnasium env (float64, CPU)",
        "",
        "`python scripts/mjx_equivalence.py`: 8 seeded episodes of 200 control steps per case, the same",
        "seeded random torques (±30 % of the action box) in both, from the gymnasium env's reset states.",
        "",
        "| bicycle | mode | task | max abs obs difference | max abs reward difference "
        "| episodes ended (gymnasium) | termination step differs |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['bicycle']} | {r['mode']} | {r['task']} | {r['max_obs_error']:.1e} "
            f"| {r['max_reward_error']:.1e} | {r['terminated']} | {r['termination_differs']} |"
        )
    args.out.with_suffix(".md").write_text("\n".join(lines) + "\n")
    for doc in (ROOT / "README.md", ROOT / "docs" / "mjx.md"):
        splice(doc, "mjx-equivalence", "\n".join(lines), Path(__file__).name)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
