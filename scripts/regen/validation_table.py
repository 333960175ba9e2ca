"""The README's validation table: published numbers, bikesim's values, tolerances.

    python scripts/regen/validation_table.py [--no-readme]

Computes every row (reference against the published values of Meijaard et al. 2007;
MuJoCo against the reference), writes ``docs/results/validation.md`` and ``.json``,
and replaces the table between the ``validation-table`` markers in ``README.md``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

from bikesim.parameters import BENCHMARK
from bikesim.reference import canonical_matrices, critical_speeds, eigenvalues, published
from bikesim.reference.benchmarks import basu_mandal_accelerations, linearized_matrices
from bikesim.reference.simulate import ReferenceSimulator
from bikesim.reference.steady_turn import SteadyTurnSolver
from bikesim.states import UprightState
from bikesim.validation.errors import max_eigenvalue_error, relative_difference
from bikesim.validation.experiments import kick_run, reference_rhs_rate, steady_turn_solve_times, step_rate
from bikesim.validation.identify import identified_critical_speeds, identified_eigenvalues
from bikesim.validation.regression import (
    TRAJECTORY_CASES,
    compare_trajectory,
    compare_turn,
    reference_trajectory,
)

ROOT = Path(__file__).resolve().parents[2]
RESULTS = ROOT / "docs" / "results"
SPEEDS = np.arange(0.5, 10.01, 0.5)
M2007 = "[M2007] Table 1 → App. A"
START, END = "<!-- validation-table:start -->", "<!-- validation-table:end -->"


def matrix_rows() -> list[dict[str, Any]]:
    mats = canonical_matrices(BENCHMARK)
    rows = []
    for name in ("M", "C1", "K0", "K2"):
        pub = getattr(published, name)
        got = getattr(mats, name)
        nonzero = pub != 0.0
        rel = float(np.max(np.abs(got[nonzero] - pub[nonzero]) / np.abs(pub[nonzero])))
        exact_zeros = bool(np.all(got[~nonzero] == 0.0))
        rows.append(
            row(
                f"reference {name} (max relative error{'' if exact_zeros else ', zeros NOT exact'})",
                "14 decimals",
                rel,
                1e-12,
                "[M2007] §5 eq. (5.3)–(5.6)",
            )
        )
    return rows


def row(quantity: str, published_value: str, value: float, tolerance: float, source: str) -> dict[str, Any]:
    return {
        "quantity": quantity,
        "published": published_value,
        "bikesim": value,
        "tolerance": tolerance,
        "pass": bool(value <= tolerance),
        "source": source,
    }


def nonlinear_rows() -> list[dict[str, Any]]:
    """Issue #3: the nonlinear reference and MuJoCo against it."""
    rows = []
    bm = basu_mandal_accelerations(BENCHMARK)
    rows.append(
        row(
            "nonlinear reference: Basu-Mandal Table 1 accelerations (max abs error)",
            "13–14 digits",
            max(abs(a - b) for a, b in bm.values()),
            1e-10,
            "[BM2007] Table 1",
        )
    )
    lin = linearized_matrices(BENCHMARK)
    lin_ref = canonical_matrices(BENCHMARK)
    err = max(
        float(np.max(np.abs(getattr(lin, k) - getattr(lin_ref, k))) / np.max(np.abs(getattr(lin_ref, k))))
        for k in ("M", "C1", "K0", "K2")
    )
    rows.append(
        row(
            "nonlinear reference linearized: M, C1, K0, K2 (max relative error)",
            "App. A",
            err,
            1e-8,
            "[M2007] eq. (5.1)",
        )
    )
    traj = ReferenceSimulator(BENCHMARK).run(UprightState(speed=5.0, lean_rate=0.5), 10.0)
    rows.append(
        row(
            "nonlinear reference: energy drift, 10 s at 5 m/s after a kick",
            "0",
            traj.energy_drift,
            1e-9,
            "no dissipation",
        )
    )
    rows.append(
        row(
            "nonlinear reference: constraint residuals over that run",
            "0",
            float(max(traj.holonomic_residual.max(), traj.nonholonomic_residual.max())),
            1e-10,
            "constraints [Chen 2005] eqs. 10–27",
        )
    )
    fig4 = TRAJECTORY_CASES[0]
    ref = reference_trajectory(BENCHMARK, fig4)
    for mode, tol in (("exact", 1e-4), ("fast", 1e-3)):
        cmp = compare_trajectory(BENCHMARK, fig4, mode, reference=ref)
        rows.append(
            row(
                f"MuJoCo {mode} mode vs reference: lean over 5 s, Fig. 4 set-up (max abs) [rad]",
                "reference",
                cmp.lean_error,
                tol,
                "[M2007] Fig. 4 set-up",
            )
        )
    solver = SteadyTurnSolver(BENCHMARK)
    turns = [solver.solve(lean=math.radians(d), speed=5.0) for d in (5.0, 10.0, 20.0, 30.0)]
    for mode, tol in (("fast", 1e-2), ("exact", 1e-4)):
        errors = [
            relative_difference(compare_turn(BENCHMARK, t, mode, solver=solver).radius_rear, t.radius_rear)
            for t in turns
        ]
        rows.append(
            row(
                f"MuJoCo {mode} mode vs reference: steady-turn radius, leans 5–30° at 5 m/s (max rel.)",
                "reference",
                max(errors),
                tol,
                "[Chen 2005] §4",
            )
        )
    return rows


def build() -> list[dict[str, Any]]:
    rows = matrix_rows()
    weave, capsize = critical_speeds(BENCHMARK)
    assert weave is not None and capsize is not None
    rows.append(
        row(
            "reference weave speed v_w (relative error)",
            f"{published.WEAVE_SPEED} m/s",
            relative_difference(weave, published.WEAVE_SPEED),
            1e-10,
            "[M2007] Table 2(a)",
        )
    )
    rows.append(
        row(
            "reference capsize speed v_c (relative error)",
            f"{published.CAPSIZE_SPEED} m/s",
            relative_difference(capsize, published.CAPSIZE_SPEED),
            1e-10,
            "[M2007] Table 2(a)",
        )
    )
    table2 = np.array([published.TABLE2_EIGENVALUES[v] for v in range(11)])
    ours = eigenvalues(BENCHMARK, range(11))
    pub_sorted = np.array([sorted(r, key=lambda z: (z.real, z.imag)) for r in table2])
    rows.append(
        row(
            "reference eigenvalues v = 0…10 m/s (max abs error) [1/s]",
            "14 decimals",
            float(np.max(np.abs(ours - pub_sorted))),
            1e-12,
            "[M2007] Table 2(b,c)",
        )
    )
    ref = eigenvalues(BENCHMARK, SPEEDS)
    for mode, method, tol in (
        ("exact", "continuous", 1e-4),
        ("exact", "step", 1e-4),
        ("fast", "step", 5e-3),
        ("fast", "continuous", float("nan")),
    ):
        got = identified_eigenvalues(BENCHMARK, SPEEDS, mode=mode, method=method)
        label = "step map at default dt" if method == "step" else "vector field"
        rows.append(
            row(
                f"MuJoCo {mode} mode eigenvalues 0.5–10 m/s, {label} (max relative error)",
                "reference",
                max_eigenvalue_error(got, ref),
                tol,
                "bikesim reference (= [M2007])",
            )
        )
    for mode, tol in (("fast", 5e-3), ("exact", 1e-4)):
        w, c = identified_critical_speeds(BENCHMARK, mode=mode, method="step")
        rows.append(
            row(
                f"MuJoCo {mode} mode weave speed (relative error)",
                f"{weave:.6f} m/s",
                relative_difference(w, weave),
                tol,
                "bikesim reference",
            )
        )
        rows.append(
            row(
                f"MuJoCo {mode} mode capsize speed (relative error)",
                f"{capsize:.6f} m/s",
                relative_difference(c, capsize),
                tol,
                "bikesim reference",
            )
        )
    for mode in ("exact", "fast"):
        run = kick_run(BENCHMARK, mode=mode, duration=10.0, sample_every=1 if mode == "fast" else 4)
        rows.append(
            row(
                f"{mode} mode: max contact slip, 10 s at 5 m/s after 0.5 rad/s kick [m/s]",
                "0",
                run.max_slip_speed,
                1e-4,
                "knife-edge rolling",
            )
        )
        rows.append(
            row(
                f"{mode} mode: energy drift max ΔE / E over that run",
                "0",
                run.energy_drift,
                1e-4,
                "no dissipation in [M2007]",
            )
        )
    rows += nonlinear_rows()
    rate = reference_rhs_rate(BENCHMARK)
    rows.append(
        {
            "quantity": "nonlinear reference right-hand side evaluations, one core [1/s]",
            "published": "—",
            "bikesim": rate,
            "tolerance": 5000.0,
            "pass": bool(rate >= 5000.0),
            "source": "issue #3 floor (≥)",
        }
    )
    solve_ms = 1e3 * float(np.median(steady_turn_solve_times(BENCHMARK)))
    rows.append(
        row("one steady-turn solve, median over leans 5–30° [ms]", "—", solve_ms, 50.0, "issue #3 floor")
    )
    for mode, floor in (("fast", 100_000.0), ("exact", 10_000.0)):
        rate = step_rate(mode=mode)
        rows.append(
            {
                "quantity": f"{mode} mode mj_step rate, one thread [steps/s]",
                "published": "—",
                "bikesim": rate,
                "tolerance": floor,
                "pass": bool(rate >= floor),
                "source": "issue #2 floor (≥)",
            }
        )
    return rows


def markdown(rows: list[dict[str, Any]]) -> str:
    lines = ["| quantity | published | bikesim | tolerance | pass | source |", "|---|---|---|---|---|---|"]
    for r in rows:
        rate = "steps/s" in r["quantity"] or "[1/s]" in r["quantity"]
        value = (
            f"{r['bikesim']:.0f}"
            if rate
            else (f"{r['bikesim']:.1f}" if "[ms]" in r["quantity"] else f"{r['bikesim']:.2e}")
        )
        tol = r["tolerance"]
        if np.isnan(tol):
            tol_text = "reported"
        elif rate:
            tol_text = f"≥ {tol:.0f}"
        else:
            tol_text = f"≤ {tol:g}" if "[ms]" in r["quantity"] else f"≤ {tol:.0e}"
        verdict = "—" if np.isnan(tol) else ("yes" if r["pass"] else "**no**")
        lines.append(
            f"| {r['quantity']} | {r['published']} | {value} | {tol_text} | {verdict} | {r['source']} |"
        )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--no-readme", action="store_true", help="do not update README.md")
    args = parser.parse_args(argv)
    rows = build()
    table = markdown(rows)
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "validation.json").write_text(json.dumps(rows, indent=2) + "\n")
    (RESULTS / "validation.md").write_text(
        "<!-- generated by scripts/regen/validation_table.py -->\n\n" + table
    )
    print(table)
    readme = ROOT / "README.md"
    text = readme.read_text()
    if not args.no_readme and START in text and END in text:
        head, rest = text.split(START, 1)
        _, tail = rest.split(END, 1)
        readme.write_text(f"{head}{START}\n{table}{END}{tail}")
        print("updated README.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
