"""The batched MJX envs against the gymnasium envs, every bicycle, mode and task (float64).

8 seeded episodes of 200 control steps per case, random torques of ±30 % of the action box
at 5 m/s, from the gymnasium env's reset states (:func:`bikesim.mjx.equivalence.compare_envs`);
with ``--falls``, full-range random torques at 3 m/s, so that episodes end (a termination
step that differs shows there).

    python scripts/checks/mjx_equivalence.py           # → docs/results/mjx_equivalence.{json,md}
    python scripts/checks/mjx_equivalence.py --falls   # → docs/results/mjx_equivalence_falls.{json,md}
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import jax

jax.config.update("jax_enable_x64", True)

from bikesim.mjx.equivalence import compare_envs  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # scripts/: common.py
from common import splice  # noqa: E402

#: A Newton tolerance below every solver stop's round-off noise: both engines then take the
#: same iterations (at the model's 1e-10, the stiff loop closure of the unmanned bicycle's
#: fast mode makes a stop land one iteration apart in a few steps).
TIGHT_TOLERANCE = 1e-14
FALL_CASES = [("plain", "exact", "balance"), ("plain", "fast", "balance"), ("unmanned", "exact", "balance")]
CASES = (
    [
        (b, m, t, None)
        for b in ("plain", "unmanned")
        for m in ("exact", "fast")
        for t in ("balance", "heading", "path")
    ]
    + [("unmanned", "fast", t, TIGHT_TOLERANCE) for t in ("balance", "heading", "path")]
    + [
        ("unmanned-v0", "exact", "balance", None),
        ("unmanned-v0", "fast", "balance", TIGHT_TOLERANCE),
    ]
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=None)
    parser.add_argument("--falls", action="store_true", help="full-range torques at 3 m/s: episodes end")
    args = parser.parse_args()
    name = "mjx_equivalence_falls" if args.falls else "mjx_equivalence"
    out = args.out or ROOT / "docs" / "results" / name
    options: dict[str, Any] = {"amplitude": 1.0, "target_speed": 3.0} if args.falls else {}
    rows = []
    cases = [(*case, None) for case in FALL_CASES] if args.falls else CASES
    for bicycle, mode, task, tolerance in cases:
        rows.append(compare_envs(bicycle, mode, task, solver_tolerance=tolerance, **options).as_dict())
        print(json.dumps(rows[-1]), flush=True)
    out.with_suffix(".json").write_text(json.dumps(rows, indent=2) + "\n")
    lines = [
        "# Batched MJX env vs gymnasium env (float64, CPU)",
        "",
        f"`python scripts/checks/mjx_equivalence.py{' --falls' if args.falls else ''}`: 8 seeded "
        f"episodes of 200 "
        "control steps per case, the same seeded random torques "
        + ("(the whole action box, at 3 m/s)" if args.falls else "(±30 % of the action box, at 5 m/s)")
        + " in both, from the gymnasium env's reset states.",
        "",
        "| bicycle | mode | task | Newton tolerance | max abs obs difference | max abs reward difference "
        "| episodes ended (gymnasium) | termination step differs |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['bicycle']} | {r['mode']} | {r['task']} | {r['solver_tolerance']:.0e} "
            f"| {r['max_obs_error']:.1e} "
            f"| {r['max_reward_error']:.1e} | {r['terminated']} | {r['termination_differs']} |"
        )
    out.with_suffix(".md").write_text("\n".join(lines) + "\n")
    if not args.falls:
        for doc in (ROOT / "README.md", ROOT / "docs" / "mjx.md"):
            splice(doc, "mjx-equivalence", "\n".join(lines), Path(__file__))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
