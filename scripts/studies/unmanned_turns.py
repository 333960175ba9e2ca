"""The unmanned bicycle's steady turns with the platform shifted and turned: the reference
(``bikesim.reference.unmanned_turn``) and MuJoCo holding them in both modes — the rows that
``bikesim compare --params unmanned`` reports.

    python scripts/studies/unmanned_turns.py   # → docs/results/unmanned_turns.{json,md}
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from bikesim.mechanism import MechanismParameters
from bikesim.parameters import CRESCENDO
from bikesim.validation.unmanned_turns import unmanned_turn_rows

OUT = Path(__file__).resolve().parents[2] / "docs" / "results"


def main() -> int:
    m = MechanismParameters()
    rows = {mode: unmanned_turn_rows(CRESCENDO, m, mode) for mode in ("exact", "fast")}
    (OUT / "unmanned_turns.json").write_text(
        json.dumps({mode: [r.as_dict() for r in rs] for mode, rs in rows.items()}, indent=2) + "\n"
    )
    lines = [
        "Steady turns of the unmanned bicycle (riderless Crescendo, default mechanism) with the platform "
        "held shifted and turned, MuJoCo against the reference "
        "(`scripts/studies/unmanned_turns.py`; MuJoCo started "
        "on the reference turn, its steer torque and platform efforts applied, averaged over 3–4 s).",
        "",
        "| mode | quantity | MuJoCo | reference | error | tolerance | pass |",
        "|---|---|---|---|---|---|---|",
    ]
    for mode, rs in rows.items():
        for r in rs:
            verdict = "yes" if r.passed else "**no**"
            lines.append(
                f"| {mode} | {r.quantity} | {r.mujoco:.9g} | {r.reference:.9g} | {r.error:.1e} "
                f"| {r.tolerance:g} | {verdict} |"
            )
    (OUT / "unmanned_turns.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
