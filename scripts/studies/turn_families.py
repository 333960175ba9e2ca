"""Families of steady turns of the benchmark bicycle (issue #24 item 1) → docs/results/turn_families.md
and docs/results/turn_families.png.

    python scripts/studies/turn_families.py

Followed by pseudo-arclength continuation in the reference (:mod:`bikesim.reference.turn_family`):

* the hands-free turns (T_δ = 0) from a lean of 1° near the capsize speed, the lean growing —
  Basu-Mandal, Chatterjee & Papadopoulos (2007) describe a handlebar-forward family that starts
  at the capsize bifurcation and ends in an unstable static equilibrium, frame upright and the
  front wheel almost perpendicular;
* the hands-free turns through the one at a lean of 50°, both ways: with the lean growing to
  flat spinning, and with it shrinking through a pivot about a still rear wheel into the
  handlebar-reversed turns (Basu-Mandal et al.'s third family);
* Basu-Mandal et al.'s handlebar-reversed hands-free family, from the capsize bifurcation of
  straight running with the handlebar turned round (δ = π) — they describe it ending with the
  front wheel steered straight and the bicycle spinning infinitely fast while lying flat;
* the turns held by a steer torque at 5 m/s (inside the benchmark's self-stable speed range)
  over the lean, and at a lean of 10° over the speed.

For each: where it ends and why, its folds (in its plotting parameter), its changes of
stability and its stable stretches.  No many-digit published steady turns exist for this
bicycle (``shared/reference/benchmark_numbers.md`` §6); the checks against the linear limits
are tests (``tests/reference/test_turn_family.py``).
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from bikesim.parameters import BENCHMARK
from bikesim.reference.steady_turn import SteadyTurn, SteadyTurnSolver
from bikesim.reference.turn_family import (
    TurnContinuation,
    TurnFamily,
    capsize_speed,
    crossing_hands_free_family,
    reversed_hands_free_family,
)

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "docs" / "results"


#: The family that crosses from the handlebar forward to reversed.
CROSSING = "hands-free through lean 50°, lean shrinking, the handlebar free to cross 90°"
#: The handlebar-reversed family's name (its steer is drawn less 180°).
REVERSED = "hands-free, handlebar reversed, from its capsize bifurcation (lean 1°, growing)"


def _pivot(family: TurnFamily) -> dict[str, float]:
    """Where the rear wheel stands still (v = 0) along a family: steer and lean [deg], yaw
    rate [rad/s], linearly between the two turns that bracket it."""
    for a, b in zip(family.turns[:-1], family.turns[1:], strict=True):
        if a.speed * b.speed <= 0.0:
            w = a.speed / (a.speed - b.speed)
            return {
                "steer": math.degrees(a.steer + w * (b.steer - a.steer)),
                "lean": math.degrees(a.lean + w * (b.lean - a.lean)),
                "yaw": a.yaw_rate + w * (b.yaw_rate - a.yaw_rate),
            }
    raise ValueError("the family has no pivot (the rear wheel never stands still)")


def _describe(turn: SteadyTurn) -> str:
    return (
        f"lean {math.degrees(turn.lean):.2f}°, steer {math.degrees(turn.steer):.2f}°, "
        f"v {turn.speed:.3f} m/s, T_δ {turn.steer_torque:.3f} N m, R {turn.radius_rear:.3g} m"
    )


def families(solver: SteadyTurnSolver) -> dict[str, TurnFamily]:
    hands_free = TurnContinuation(solver, "steer_torque", 0.0, "speed")
    out = {}
    first = solver.solve(lean=math.radians(1.0), steer_torque=0.0)
    out["hands-free from the capsize bifurcation (lean 1°, growing)"] = hands_free.follow(
        first, increasing=True, steps=300, along="lean"
    )
    at50 = solver.solve(lean=math.radians(50.0), steer_torque=0.0)
    out["hands-free through lean 50°, lean growing"] = hands_free.follow(at50, True, steps=300, along="lean")
    out[CROSSING] = crossing_hands_free_family(solver, math.radians(50.0), steps=300)
    out[REVERSED] = reversed_hands_free_family(solver, start_lean=math.radians(1.0), steps=300)
    at5 = solver.solve(speed=5.0, lean=math.radians(0.5))
    out["held at 5 m/s, over the lean"] = TurnContinuation(solver, "speed", 5.0, "lean").follow(
        at5, increasing=True, steps=300
    )
    at10 = solver.solve(lean=math.radians(10.0), speed=2.0)
    out["held at lean 10°, over the speed"] = TurnContinuation(
        solver, "lean", math.radians(10.0), "speed"
    ).follow(at10, increasing=True, steps=300)
    return out


def plot(found: dict[str, TurnFamily], path: Path) -> None:
    fig, axes = plt.subplots(1, 3, figsize=(14, 5.0))
    for (name, family), colour in zip(found.items(), ("C0", "C1", "C1", "C4", "C2", "C3"), strict=True):
        lean = [math.degrees(x) for x in family.values("lean")]
        turned = 180.0 if name == REVERSED else 0.0
        steer = [math.degrees(x) - turned for x in family.values("steer")]
        name = name + " (steer − 180°)" if turned else name
        speed = [float(x) for x in family.values("speed")]
        label = name if name != CROSSING else None
        pairs: tuple[tuple[list[float], list[float]], ...] = ((speed, lean), (speed, steer), (lean, steer))
        for ax, (x, y) in zip(axes, pairs, strict=True):
            ax.plot(x, y, "-", color=colour, lw=1.2, label=label)
            stable = [i for i, t in enumerate(family.turns) if t.stable]
            ax.plot([x[i] for i in stable], [y[i] for i in stable], "o", color=colour, ms=3)
    for ax, (xl, yl) in zip(axes, (("v [m/s]", "lean [deg]"), ("v [m/s]", "steer [deg]"),
                                   ("lean [deg]", "steer [deg]")), strict=True):  # fmt: skip
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.grid(alpha=0.3)
    axes[0].set_xlim(-5, 20)  # v < 0: the rear wheel rolling backwards past the pivot
    axes[1].set_xlim(-5, 20)
    fig.legend(*axes[0].get_legend_handles_labels(), loc="lower center", ncol=3, fontsize=7)
    fig.suptitle("Steady turns of the benchmark bicycle (reference, continuation; dots: stable)", fontsize=10)
    fig.tight_layout(rect=(0, 0.12, 1, 1))
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main() -> int:
    solver = SteadyTurnSolver(BENCHMARK)
    start = time.perf_counter()
    found = families(solver)
    elapsed = time.perf_counter() - start
    plot(found, OUT / "turn_families.png")
    lines = [
        "# Families of steady turns of the benchmark bicycle",
        "",
        "<!-- generated by scripts/studies/turn_families.py; do not edit -->",
        "",
        f"`python scripts/studies/turn_families.py` ({elapsed:.0f} s): pseudo-arclength continuation of the "
        "nonlinear reference's steady turns (`bikesim.reference.turn_family`, `bikesim family`). "
        "Stability: every root of the linearization about the turn (state φ, δ, φ̇, δ̇, θ̇_R; the "
        "steer torque held) but the neutral one in the left half-plane.",
        "",
        "![families](turn_families.png)",
        "",
        "| family | turns | first | last | ended | folds | stability changes | stable stretches |",
        "|---|---:|---|---|---|---|---|---|",
    ]
    for name, family in found.items():
        unit = "m/s" if family.parameter == "speed" else "rad"
        stretches = ", ".join(f"{a:.4g}–{b:.4g} {unit}" for a, b in family.stable_ranges()) or "none"
        folds = ", ".join(f"{family.parameter} {getattr(family.turns[i + 1], family.parameter):.4g}"
                          for i in family.folds) or "none"  # fmt: skip
        lines.append(
            f"| {name} | {len(family.turns)} | {_describe(family.turns[0])} | "
            f"{_describe(family.turns[-1])} | {family.ended} | {folds} | {len(family.stability_changes)} | "
            f"{stretches} |"
        )
    hands_free = next(iter(found.values()))
    end = hands_free.turns[-1]
    held5 = found["held at 5 m/s, over the lean"].stable_ranges()
    held10 = found["held at lean 10°, over the speed"].stable_ranges()
    stable5 = " and ".join(f"{math.degrees(a):.2f}°–{math.degrees(b):.2f}°" for a, b in held5) or "nowhere"
    stable10 = " and ".join(f"{a:.3g}–{b:.3g} m/s" for a, b in held10) or "nowhere"
    rev = found[REVERSED]
    rev_stable = " and ".join(f"{a:.3g}–{b:.3g} m/s" for a, b in rev.stable_ranges()) or "no speed"
    forward_speed, _ = capsize_speed(solver, "forward")
    cross = found[CROSSING]
    beyond = crossing_hands_free_family(solver, math.radians(50.0), steps=300, bilateral=True)
    pivot = _pivot(beyond)
    reversed_speed, reversed_ratio = capsize_speed(solver, "reversed")
    lines += [
        "",
        "The first family is Basu-Mandal et al. (2007)'s handlebar-forward family as their abstract "
        "describes it: it leaves straight running at the capsize speed (the linear limit, "
        "6.02426 m/s with δ/φ = 0.28831: `tests/reference/test_turn_family.py`), reaches its largest "
        f"lean, {max(math.degrees(x) for x in hands_free.values('lean')):.1f}°, and ends at rest "
        f"(v {end.speed:.3g} m/s) with the frame upright (lean {math.degrees(end.lean):.2f}°) and the front "
        f"wheel steered {math.degrees(end.steer):.1f}°, unstable throughout. The family through 50° runs "
        "from lying flat at ever higher speed on a circle of ≈ 3.3 m, the lean shrinking, to a "
        "pivot with the front wheel across the frame (below). Neither hands-free family with the "
        "handlebar forward has a stable stretch here. Held by "
        f"a steer torque, the turns at 5 m/s are stable for leans of {stable5}, those at a lean of 10° "
        f"for speeds of {stable10}.",
        "",
        "MuJoCo's exact mode holds the middle stable member of the lean-10° family and of the 5 m/s "
        'family with its steer torque and no feedback: `bikesim compare` rows "family lean 10 deg" '
        'and "family speed 5 m/s" (`bikesim.validation.regression.family_member_rows`).',
        "",
        "**The handlebar-reversed family.** Straight running with the handlebar turned round (δ = π) "
        f"has its own capsize bifurcation, at {reversed_speed:.6f} m/s with dδ/dφ = {reversed_ratio:.5f} "
        "(`bikesim.reference.turn_family.capsize_speed`, where the static lean–steer Jacobian is "
        f"singular; the same search gives {forward_speed:.11f} m/s for the handlebar forward, the "
        "published 6.02426201538836). Its hands-free family, followed from a lean of 1°: "
        + ", ".join(f"{rev.turns[i + 1].speed:.3f} m/s" for i in rev.folds)
        + f" are its folds in speed, it is stable for {rev_stable}, and it ends with the lean at the "
        f"{math.degrees(rev.turns[-1].lean):.0f}° bound, the front wheel steered "
        f"{math.degrees(rev.turns[-1].steer) - 180:.2f}° from straight (reversed), at "
        f"{rev.turns[-1].speed:.1f} m/s and still speeding up, on a circle of "
        f"{rev.turns[-1].radius_rear:.2f} m — as Basu-Mandal et al. describe it: the front wheel "
        "steered straight and the bicycle spinning infinitely fast while lying flat. They report "
        "small stable sections in two of their three families; here this family has one and the "
        "handlebar-forward hands-free turns none among the turns sampled.",
        "",
        "**The family that crosses.** The hands-free turns through 50° of lean, followed with the "
        "lean shrinking and the handlebar free to cross 90° (`crossing_hands_free_family`), are "
        "Basu-Mandal et al.'s third family: from flat spinning (the lean-growing side above) they "
        f"reach a pivot about a still rear wheel (v = 0) at a steer of {pivot['steer']:.2f}°, lean "
        f"{pivot['lean']:.2f}° and yaw rate {pivot['yaw']:.3f} rad/s, go on with the rear wheel rolling "
        f"backwards and the handlebar reversed, fold twice, and end where {cross.ended} "
        f"(steer {math.degrees(cross.turns[-1].steer):.1f}°). Past that, with the ground allowed to "
        "pull a wheel down (the Whipple equations without the normal-force rule, `bilateral=True`), "
        f"the family runs to Basu-Mandal's limit — frame near upright (lean "
        f"{math.degrees(beyond.turns[-1].lean):.2f}°), front wheel almost perpendicular (steer "
        f"{math.degrees(beyond.turns[-1].steer):.2f}°), circling ever faster ("
        f"{beyond.turns[-1].yaw_rate:.0f} rad/s at the last turn followed): the last stretch of their "
        "family asks a ground that holds the rear wheel down.",
    ]
    (OUT / "turn_families.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
