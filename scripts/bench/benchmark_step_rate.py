"""Single-thread step rate of both contact modes, measured in one run.

    python scripts/bench/benchmark_step_rate.py [--steps 20000] [--repeats 7]
        [--out docs/results/step_rate.json]

Each mode steps the benchmark bicycle from an upright 5 m/s state with a
0.5 rad/s lean-rate kick; the best of ``repeats`` timings of ``steps`` steps is
reported, with the exact/fast ratio (machines here are noisy: compare the ratio).
The unmanned bicycle (riderless Crescendo with the tilt mechanism holding its load) is
timed in the same run, against the plain Crescendo bicycle.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
from pathlib import Path

import mujoco

from bikesim.mechanism import MechanismParameters
from bikesim.parameters import CRESCENDO
from bikesim.sim import Simulation
from bikesim.sim.modes import MODES
from bikesim.validation.experiments import step_rate


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--out", type=Path, default=None, help="write the results as JSON here")
    args = parser.parse_args(argv)
    rates = {mode: step_rate(mode=mode, steps=args.steps, repeats=args.repeats) for mode in MODES}
    plain, unmanned = {}, {}
    for mode in MODES:
        plain[mode] = step_rate(CRESCENDO, mode=mode, steps=args.steps, repeats=args.repeats)
        unmanned[mode] = step_rate(
            CRESCENDO, mode=mode, steps=args.steps, repeats=args.repeats, mechanism=MechanismParameters()
        )
    result = {
        "fast_steps_per_s": rates["fast"],
        "exact_steps_per_s": rates["exact"],
        "exact_over_fast": rates["exact"] / rates["fast"],
        "crescendo_steps_per_s": plain,
        "unmanned_steps_per_s": unmanned,
        "unmanned_over_crescendo": {mode: unmanned[mode] / plain[mode] for mode in plain},
        "timestep_s": Simulation().timestep,
        "mujoco": mujoco.__version__,
        "machine": platform.processor() or platform.machine(),
    }
    for mode in MODES:
        print(f"{mode:5s} mode: {rates[mode]:10.0f} steps/s (one thread)")
    print(f"exact/fast ratio: {result['exact_over_fast']:.3f}")
    for mode in MODES:
        print(
            f"unmanned {mode:5s}: {unmanned[mode]:10.0f} steps/s, "
            f"{unmanned[mode] / plain[mode]:.3f} × the plain Crescendo's {plain[mode]:.0f}"
        )
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(result, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
