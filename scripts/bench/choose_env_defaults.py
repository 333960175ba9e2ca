"""Choose each environment's default contact mode, timestep and frame skip by measurement.

    python scripts/bench/choose_env_defaults.py [--rounds 5] [--seconds 0.25]
        [--out docs/results/env_defaults.json]

For every candidate setting (mode, timestep, frame skip) of ``bikesim/Bicycle-v0`` and
``bikesim/UnmannedBicycle-v0`` it measures, side by side:

* **accuracy** against the analytic reference at that mode and timestep — the plain
  bicycle: the largest lean error over 5 s of the Meijaard (2007) Fig. 4 set-up against the
  nonlinear reference (:func:`bikesim.validation.regression.compare_trajectory`); the
  unmanned bicycle: the largest lean error over 3 s at 5.5 m/s after a kick with the
  platform held by the sampled servo, against the 18-coordinate reference running the same
  servo (:func:`bikesim.validation.unmanned.compare_ride`, servo period the timestep, at least 1 ms);
* **speed** through the environment as a user steps it (``gymnasium.make``, zero action at
  5 m/s, reset on termination): simulated seconds per wall second, and the **env overhead**
  (env step time over frame_skip × raw ``mj_step`` time of the same model and state);
  the same for gymnasium's Hopper-v5 in the same rounds.  Rounds are interleaved; medians.

The default of an environment is the candidate with the smallest error among those that
meet its floors: simulated seconds per wall second ≥ 2 × Hopper-v5's for the plain bicycle,
≥ 1 × for the unmanned one, and env overhead ≤ 1.5 (of equally accurate candidates, the one
with the shortest control period).  Writes
``docs/results/env_defaults.{json,md}``.
"""

from __future__ import annotations

import argparse
import functools
import json
import math
import os
from pathlib import Path
from typing import Any

import gymnasium as gym

import bikesim  # noqa: F401  (registers the environments)
from bikesim.mechanism import MechanismParameters
from bikesim.model import ModelOptions
from bikesim.parameters import BENCHMARK, CRESCENDO
from bikesim.validation.regression import TRAJECTORY_CASES, compare_trajectory, reference_trajectory
from bikesim.validation.speed import idle_cores, measure_envs
from bikesim.validation.unmanned import RIDE_START, PlatformMotion, compare_ride

RESULTS = Path(__file__).resolve().parents[2] / "docs" / "results"
_EXACT = [("exact", 0.002, 10), ("exact", 0.0025, 8), ("exact", 0.005, 4), ("exact", 0.005, 5)]
_EXACT += [("exact", 0.01, 2), ("exact", 0.01, 3)]
#: (mode, timestep [s], frame skip) candidates.
CANDIDATES: dict[str, list[tuple[str, float, int]]] = {
    "bikesim/Bicycle-v0": [("fast", 0.00025, 40), ("fast", 0.001, 10), *_EXACT],
    "bikesim/UnmannedBicycle-v0": [("fast", 0.00025, 40), *_EXACT],
}
FLOORS = {"bikesim/Bicycle-v0": 2.0, "bikesim/UnmannedBicycle-v0": 1.0}
MAX_OVERHEAD = 1.5
HOPPER = "Hopper-v5"


@functools.cache
def accuracy(env_id: str, mode: str, dt: float) -> float:
    options = ModelOptions.for_timestep(dt)
    if env_id == "bikesim/Bicycle-v0":
        case = TRAJECTORY_CASES[0]  # fig4
        ref = reference_trajectory(BENCHMARK, case)
        return compare_trajectory(BENCHMARK, case, mode, options, reference=ref).lean_error
    period = max(dt, 0.001)
    mechanism, motion = MechanismParameters(), PlatformMotion()
    ride = compare_ride(CRESCENDO, mechanism, RIDE_START, motion, 3.0, mode, period=period, options=options)
    return ride.lean_error


def _make(env_id: str, setting: tuple[str, float, int] | None) -> gym.Env:
    if setting is None:
        return gym.make(env_id)
    mode, dt, fs = setting
    return gym.make(env_id, mode=mode, timestep=dt, frame_skip=fs, target_speed=5.0)


def _label(env_id: str, setting: tuple[str, float, int]) -> str:
    return f"{env_id} {setting[0]} {setting[1] * 1e3:g} ms x {setting[2]}"


def measure(rounds: int, seconds: float) -> dict[str, Any]:
    envs: dict[str, gym.Env] = {HOPPER: _make(HOPPER, None)}
    for env_id, candidates in CANDIDATES.items():
        for setting in candidates:
            envs[_label(env_id, setting)] = _make(env_id, setting)
    idle = idle_cores()
    speeds = measure_envs(envs, rounds, seconds, progress=lambda line: print(line, flush=True))
    hopper_rate = speeds[HOPPER].sim_seconds_per_wall_second.median
    rows: list[dict[str, Any]] = []
    for env_id, candidates in CANDIDATES.items():
        for setting in candidates:
            speed = speeds[_label(env_id, setting)]
            row: dict[str, Any] = {"env": env_id, "mode": setting[0], "timestep_ms": setting[1] * 1e3}
            row.update(speed.as_dict())
            row["vs_hopper"] = row["sim_s_per_wall_s"] / hopper_rate
            row["lean_error_rad"] = accuracy(env_id, setting[0], setting[1])
            row["meets_floors"] = row["vs_hopper"] >= FLOORS[env_id] and row["env_overhead"] <= MAX_OVERHEAD
            rows.append(row)
            print(row, flush=True)
    chosen: dict[str, dict[str, Any] | None] = {}
    for env_id in CANDIDATES:
        ok = [r for r in rows if r["env"] == env_id and r["meets_floors"]]
        # Ties in accuracy (the same timestep) go to the shorter control period.
        best = min(ok, key=lambda r: (r["lean_error_rad"], r["control_period_ms"])) if ok else None
        chosen[env_id] = None if best is None else {k: best[k] for k in ("mode", "timestep_ms", "frame_skip")}
    return {
        "rounds": rounds,
        "seconds_per_measurement": seconds,
        "cpus": os.cpu_count(),
        "idle_cores": idle,
        "hopper_sim_s_per_wall_s": hopper_rate,
        "floors": {"vs_hopper": FLOORS, "env_overhead": MAX_OVERHEAD},
        "rows": rows,
        "chosen": chosen,
    }


def markdown(result: dict[str, Any]) -> str:
    lines = [
        "<!-- generated by scripts/bench/choose_env_defaults.py -->",
        "",
        f"Each candidate measured through `gymnasium.make` (zero action at 5 m/s), {result['rounds']} "
        f"interleaved rounds with Hopper-v5 ({result['hopper_sim_s_per_wall_s']:.0f} simulated s per wall "
        f"s here), medians (min–max); {result['idle_cores']:.1f} of {result['cpus']} cores idle before the "
        "run. Env overhead: env step time, resets excluded, over frame skip × raw `mj_step` time. "
        "Lean error: Bicycle-v0 the Fig. 4 set-up over 5 s against the nonlinear reference; "
        "UnmannedBicycle-v0 5.5 m/s after a kick, platform held, 3 s, against the 18-coordinate "
        "reference. Floors: ≥ 2× (Bicycle-v0) or ≥ 1× (UnmannedBicycle-v0) Hopper-v5's simulated "
        "seconds per wall second, env overhead ≤ 1.5; the default is the most accurate setting that "
        "meets them (of equally accurate ones, the shortest control period).",
        "",
        "| env | mode | timestep [ms] | frame skip | control [ms] | sim s / wall s (min–max) | × Hopper-v5 "
        "| env overhead | CPU s / sim s | lean error [rad] | floors |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in result["rows"]:
        chosen = result["chosen"][r["env"]]
        mark = (
            " **default**"
            if chosen
            and (r["mode"], r["timestep_ms"], r["frame_skip"])
            == (chosen["mode"], chosen["timestep_ms"], chosen["frame_skip"])
            else ""
        )
        env = r["env"].removeprefix("bikesim/")
        lines.append(
            f"| {env} | {r['mode']} | {r['timestep_ms']:g} | {r['frame_skip']} | "
            f"{r['control_period_ms']:g} | {r['sim_s_per_wall_s']:.0f} ({r['sim_s_per_wall_s_min']:.0f}–"
            f"{r['sim_s_per_wall_s_max']:.0f}) | {r['vs_hopper']:.2f} | {r['env_overhead']:.2f} | "
            f"{r['cpu_s_per_sim_s']:.4f} | {r['lean_error_rad']:.2e} | "
            f"{'yes' if r['meets_floors'] else 'no'}{mark} |"
        )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--seconds", type=float, default=0.25, help="wall time of one measurement [s]")
    parser.add_argument("--out", type=Path, default=RESULTS / "env_defaults.json")
    args = parser.parse_args(argv)
    result = measure(args.rounds, args.seconds)
    args.out.write_text(json.dumps(result, indent=2, default=lambda x: None if math.isnan(x) else x) + "\n")
    args.out.with_suffix(".md").write_text(markdown(result), encoding="utf-8")
    print(markdown(result))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
