"""Measure the rolling-contact error sources of both contact modes (docs/rolling_contact.md).

    python scripts/studies/measure_rolling_contact.py [--quick]

Writes ``docs/results/rolling_contact.json`` and ``docs/results/rolling_contact.md`` and
rewrites the tables section of ``docs/rolling_contact.md``:

* the timestep table (0.25, 0.5, 1, 2 ms): eigenvalue error of the vector field
  and of the step map, weave and capsize speed errors, slip and energy drift of
  the 10 s kick run, for both modes;
* the fast mode's error sources, one at a time, on its vector field: friction
  time constant (contact compliance, tangential), normal time constant
  (compliance, normal), tyre half-width (wheel geometry), impratio;
* the fast mode's integrators at the default timestep;
* which eigenvalue carries the error at 10 m/s.

Eigenvalue errors are :func:`bikesim.validation.errors.max_eigenvalue_error` over
0.5–10 m/s in steps of 0.5 m/s against the linear reference.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from bikesim.model import ModelOptions
from bikesim.parameters import BENCHMARK
from bikesim.reference import critical_speeds, eigenvalues
from bikesim.reference.stability import critical_speeds_of
from bikesim.sim.modes import MODES
from bikesim.validation.errors import eigenvalue_relative_errors, max_eigenvalue_error, relative_difference
from bikesim.validation.experiments import kick_run, step_rate
from bikesim.validation.identify import Identifier

OUT = Path(__file__).resolve().parents[2] / "docs" / "results"
SPEEDS = np.arange(0.5, 10.01, 0.5)
START, END = "<!-- rolling-contact-tables:start -->", "<!-- rolling-contact-tables:end -->"
TIMESTEPS = (0.00025, 0.0005, 0.001, 0.002)


def options_for(dt: float, **kw: Any) -> ModelOptions:
    # The normal time constant must respect MuJoCo's refsafe limit (2 dt).
    kw.setdefault("solref_normal", max(ModelOptions().solref_normal, 2 * dt))
    return ModelOptions(timestep=dt, **kw)


def eig_error(mode: str, method: str, options: ModelOptions) -> float:
    ident = Identifier(BENCHMARK, mode=mode, options=options, method=method)
    identified = [ident.eigenvalues(float(v)).eigenvalues for v in SPEEDS]
    return max_eigenvalue_error(identified, eigenvalues(BENCHMARK, SPEEDS))


def speed_errors(mode: str, method: str, options: ModelOptions) -> tuple[float, float]:
    ident = Identifier(BENCHMARK, mode=mode, options=options, method=method)
    weave, capsize = critical_speeds_of(lambda v: ident.eigenvalues(v).eigenvalues, v_max=10.0, dv=0.25)
    ref_weave, ref_capsize = critical_speeds(BENCHMARK)
    return relative_difference(weave, ref_weave), relative_difference(capsize, ref_capsize)


def timestep_table(duration: float) -> list[dict[str, Any]]:
    rows = []
    for dt in TIMESTEPS:
        opts = options_for(dt)
        for mode in MODES:
            run = kick_run(
                BENCHMARK, mode=mode, options=opts, duration=duration, sample_every=1 if mode == "fast" else 4
            )
            weave, capsize = speed_errors(mode, "step", opts)
            row = {
                "timestep_ms": dt * 1e3,
                "mode": mode,
                "eig_error_vector_field": eig_error(mode, "continuous", opts),
                "eig_error_step_map": eig_error(mode, "step", opts),
                "weave_error_step_map": weave,
                "capsize_error_step_map": capsize,
                "kick_run_duration_s": run.duration,
                "max_slip_m_per_s": run.max_slip_speed,
                "energy_drift": run.energy_drift,
            }
            rows.append(row)
            print(row, flush=True)
    return rows


def source_table() -> list[dict[str, Any]]:
    """Fast mode, vector field, one setting varied from a stiff baseline at dt = 0.1 ms."""
    base: dict[str, float] = {
        "solref_friction": 0.0005,
        "solref_normal": 0.002,
        "tyre_half_width": 0.001,
        "impratio": 100.0,
    }
    sweeps: dict[str, tuple[str, list[float]]] = {
        "solref_friction": (
            "contact compliance, tangential: friction time constant [ms]",
            [0.0002, 0.0005, 0.001, 0.002, 0.004],
        ),
        "solref_normal": ("contact compliance, normal: normal time constant [ms]", [0.0005, 0.002, 0.005]),
        "tyre_half_width": ("wheel geometry: ellipsoid half-width [mm]", [0.0001, 0.001, 0.003, 0.01]),
        "impratio": ("friction/normal impedance ratio impratio", [1.0, 10.0, 100.0]),
    }
    rows = []
    for key, (label, values) in sweeps.items():
        for value in values:
            settings = dict(base, **{key: value})
            opts = ModelOptions(timestep=0.0001, **settings)  # type: ignore[arg-type]
            err = eig_error("fast", "continuous", opts)
            weave, capsize = speed_errors("fast", "continuous", opts)
            shown = value * 1e3 if key != "impratio" else value
            rows.append(
                {
                    "source": label,
                    "setting": key,
                    "value": shown,
                    "eig_error_vector_field": err,
                    "weave_error": weave,
                    "capsize_error": capsize,
                }
            )
            print(rows[-1], flush=True)
    return rows


def integrator_table(duration: float) -> list[dict[str, Any]]:
    rows = []
    for integrator in ("euler", "implicitfast", "implicit", "rk4"):
        opts = ModelOptions(integrator=integrator)
        run = kick_run(BENCHMARK, mode="fast", options=opts, duration=duration)
        weave, capsize = speed_errors("fast", "step", opts)
        rate = step_rate(BENCHMARK, mode="fast", options=opts)
        rows.append(
            {
                "integrator": integrator,
                "eig_error_step_map": eig_error("fast", "step", opts),
                "weave_error": weave,
                "capsize_error": capsize,
                "max_slip_m_per_s": run.max_slip_speed,
                "energy_drift": run.energy_drift,
                "steps_per_s": rate,
            }
        )
        print(rows[-1], flush=True)
    return rows


def per_root_at(speed: float, options: ModelOptions) -> dict[str, Any]:
    ref = eigenvalues(BENCHMARK, [speed])[0]
    out: dict[str, Any] = {"speed": speed, "reference": [[z.real, z.imag] for z in ref]}
    for mode in MODES:
        for method in ("continuous", "step"):
            ident = Identifier(BENCHMARK, mode=mode, options=options, method=method)
            got = ident.eigenvalues(speed).eigenvalues
            out[f"{mode}_{method}"] = eigenvalue_relative_errors(got, ref).tolist()
    return out


def markdown(result: dict[str, Any]) -> str:
    lines = ["<!-- generated by scripts/studies/measure_rolling_contact.py; do not edit -->", ""]
    lines += ["### Error versus timestep (benchmark bicycle, 0.5–10 m/s)", ""]
    lines += [
        "| dt [ms] | mode | eigenvalues, vector field | eigenvalues, step map | weave speed | "
        "capsize speed | max slip, 10 s kick run [m/s] | energy drift, 10 s |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in result["timestep_table"]:
        lines.append(
            f"| {r['timestep_ms']:g} | {r['mode']} | {r['eig_error_vector_field']:.2e} | "
            f"{r['eig_error_step_map']:.2e} | {r['weave_error_step_map']:.2e} | "
            f"{r['capsize_error_step_map']:.2e} | {r['max_slip_m_per_s']:.2e} | {r['energy_drift']:.2e} |"
        )
    lines += [
        "",
        "### Fast-mode error sources, one at a time (vector field, dt = 0.1 ms)",
        "",
        "Baseline: friction time constant 0.5 ms, normal 2 ms, half-width 1 mm, impratio 100.",
        "",
        "| source | value | eigenvalues | weave speed | capsize speed |",
        "|---|---|---|---|---|",
    ]
    for r in result["source_table"]:
        lines.append(
            f"| {r['source']} | {r['value']:g} | {r['eig_error_vector_field']:.2e} | "
            f"{r['weave_error']:.2e} | {r['capsize_error']:.2e} |"
        )
    lines += [
        "",
        "### Fast-mode integrators at the default timestep (0.25 ms)",
        "",
        "| integrator | eigenvalues, step map | weave speed | capsize speed | max slip [m/s] | "
        "energy drift | mj_step rate [steps/s] |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in result["integrator_table"]:
        lines.append(
            f"| {r['integrator']} | {r['eig_error_step_map']:.2e} | {r['weave_error']:.2e} | "
            f"{r['capsize_error']:.2e} | {r['max_slip_m_per_s']:.2e} | {r['energy_drift']:.2e} | "
            f"{r['steps_per_s']:.0f} |"
        )
    per = result["per_root"]
    lines += [
        "",
        f"### Relative error of each root at {per['speed']:g} m/s (default options)",
        "",
        "| root (reference) | fast, vector field | fast, step map | exact, vector field | exact, step map |",
        "|---|---|---|---|---|",
    ]
    for i, (re, im) in enumerate(per["reference"]):
        cells = " | ".join(
            f"{per[k][i]:.2e}" for k in ("fast_continuous", "fast_step", "exact_continuous", "exact_step")
        )
        lines.append(f"| {re:.6f} {im:+.6f}i | {cells} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "--quick", action="store_true", help="1 s kick runs instead of 10 s (for a smoke test)"
    )
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args(argv)
    result = {
        "timestep_table": timestep_table(1.0 if args.quick else 10.0),
        "source_table": source_table(),
        "integrator_table": integrator_table(1.0 if args.quick else 10.0),
        "per_root": per_root_at(10.0, ModelOptions()),
        "defaults": dataclasses.asdict(ModelOptions()),
    }
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "rolling_contact.json").write_text(json.dumps(result, indent=2) + "\n")
    (args.out / "rolling_contact.md").write_text(markdown(result))
    print(markdown(result))
    doc = args.out.parent / "rolling_contact.md"
    text = doc.read_text() if doc.exists() else ""
    if START in text and END in text:
        head, rest = text.split(START, 1)
        doc.write_text(f"{head}{START}\n{markdown(result)}{END}{rest.split(END, 1)[1]}")
        print(f"updated {doc}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
