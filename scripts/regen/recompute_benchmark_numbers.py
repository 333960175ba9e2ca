"""50-digit recomputations of the benchmark bicycle's numbers that ``bikesim.reference.published``
keeps but no paper prints, and of how far the printed ones lie from the exact values.

    python scripts/regen/recompute_benchmark_numbers.py   # needs mpmath (a dependency of sympy)

From the exact Table 1 parameters of Meijaard et al. (2007) ("values are exact"; λ = π/10)
the Appendix A formulas (``bikesim.reference.linear.canonical_entries``, evaluated with
``mpmath`` at 50 significant digits) give M, C1, K0, K2, and then:

* the capsize speed in closed form: the capsize root is 0 where det(g K0 + v² K2) = 0, linear
  in v² as K2's first column is zero;
* the incipient hands-free turn at v_c: the null vector (1, δ/φ) of g K0 + v_c² K2;
* the linear steady turns at 3 and 5 m/s: the roll row fixes δ/φ = −k₀₀/k₀₁, the steer row
  gives T_δ/φ = k₁₀ + k₁₁ δ/φ;
* the weave speed (the weave pair's real part 0, ``mpmath.findroot`` on ``mpmath.eig``) and
  frequency, the weave bifurcation speed and root (the double real root: the discriminant of
  the characteristic polynomial's real roots merging, by ``findroot`` on the gap between them);
* every Table 2 eigenvalue, and the largest deviation of the printed values from these.

Writes ``docs/results/benchmark_numbers.json`` and ``.md``; ``tests/reference/test_linear.py``
checks that ``published.py`` holds these values to its printed digits.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import mpmath as mp

from bikesim.parameters import BENCHMARK
from bikesim.reference import published
from bikesim.reference.linear import canonical_entries

OUT = Path(__file__).resolve().parents[2] / "docs" / "results"
DIGITS = 50


def exact_benchmark() -> SimpleNamespace:
    """Table 1 as exact decimals (the float64 preset's shortest reprs are those decimals), λ = π/10."""
    values = {k: mp.mpf(repr(v)) for k, v in BENCHMARK.to_dict().items()}
    values["lam"] = mp.pi / 10
    return SimpleNamespace(**values)


def matrices(p: SimpleNamespace) -> dict[str, Any]:
    return {k: mp.matrix(v) for k, v in canonical_entries(p, mp.sin, mp.cos).items()}


def stiffness(p: SimpleNamespace, m: dict[str, Any], v: Any) -> Any:
    return p.g * m["K0"] + v**2 * m["K2"]


def eigenvalues(p: SimpleNamespace, m: dict[str, Any], v: Any) -> list[Any]:
    """The four eigenvalues of A(v), sorted by real part."""
    Minv = mp.inverse(m["M"])
    A = mp.zeros(4, 4)
    A[0, 2] = A[1, 3] = 1
    lower_k, lower_c = -Minv * stiffness(p, m, v), -Minv * (v * m["C1"])
    for i in range(2):
        for j in range(2):
            A[2 + i, j], A[2 + i, 2 + j] = lower_k[i, j], lower_c[i, j]
    values = mp.eig(A, left=False, right=False)
    return sorted(values, key=lambda z: (mp.re(z), mp.im(z)))


def weave_real(p: SimpleNamespace, m: dict[str, Any], v: Any) -> Any:
    pair = [z for z in eigenvalues(p, m, v) if abs(mp.im(z)) > mp.mpf(10) ** (-30)]
    return max(mp.re(z) for z in pair)


def recompute() -> dict[str, Any]:
    mp.mp.dps = DIGITS
    p = exact_benchmark()
    m = matrices(p)
    k0, k2 = p.g * m["K0"], m["K2"]
    # det(k0 + s k2) = (k0₀₀)(k0₁₁ + s k2₁₁) − (k0₀₁ + s k2₀₁)(k0₁₀) = 0, with s = v².
    s = (k0[0, 1] * k0[1, 0] - k0[0, 0] * k0[1, 1]) / (k0[0, 0] * k2[1, 1] - k2[0, 1] * k0[1, 0])
    capsize = mp.sqrt(s)
    k = stiffness(p, m, capsize)
    hands_free = -k[0, 0] / k[0, 1]
    turns = {}
    for v in published.LINEAR_STEADY_TURN:
        kv = stiffness(p, m, mp.mpf(v))
        ratio = -kv[0, 0] / kv[0, 1]
        turns[v] = (ratio, kv[1, 0] + kv[1, 1] * ratio)
    weave = mp.findroot(lambda v: weave_real(p, m, v), mp.mpf(published.WEAVE_SPEED))
    frequency = max(abs(mp.im(z)) for z in eigenvalues(p, m, weave))

    def real_gap(v: Any) -> Any:
        # Below v_d the two positive real roots differ; the gap closes (as a square root) at v_d.
        ev = eigenvalues(p, m, v)
        tiny = mp.mpf(10) ** (-40)
        roots = sorted(mp.re(z) for z in ev if mp.re(z) > 0 and abs(mp.im(z)) < tiny)
        return (roots[-1] - roots[0]) ** 2 if len(roots) == 2 else -((2 * mp.im(ev[-1])) ** 2)

    bifurcation = mp.findroot(real_gap, (mp.mpf("0.68"), mp.mpf("0.69")), solver="illinois")
    double_root = max(mp.re(z) for z in eigenvalues(p, m, bifurcation))
    table2 = {v: eigenvalues(p, m, mp.mpf(v)) for v in published.TABLE2_EIGENVALUES}
    return {
        "capsize": capsize,
        "weave": weave,
        "frequency": frequency,
        "bifurcation": bifurcation,
        "double_root": double_root,
        "hands_free": hands_free,
        "turns": turns,
        "table2": table2,
    }


def deviations(r: dict[str, Any]) -> dict[str, float]:
    """Largest |printed − exact| of Table 2(a) and of Table 2(b, c) (castering at 7 m/s apart)."""
    part_a = {
        "weave_speed": abs(r["weave"] - mp.mpf(repr(published.WEAVE_SPEED))),
        "weave_frequency": abs(r["frequency"] - mp.mpf(repr(published.WEAVE_FREQUENCY))),
        "capsize_speed": abs(r["capsize"] - mp.mpf(repr(published.CAPSIZE_SPEED))),
        "bifurcation_speed": abs(r["bifurcation"] - mp.mpf(repr(published.WEAVE_BIFURCATION_SPEED))),
        "bifurcation_root": abs(r["double_root"] - mp.mpf(repr(published.WEAVE_BIFURCATION_ROOT))),
    }
    table2, castering_7 = mp.mpf(0), mp.mpf(0)
    for v, printed in published.TABLE2_EIGENVALUES.items():
        exact = r["table2"][v]
        for z_printed in printed:
            target = mp.mpc(repr(z_printed.real), repr(z_printed.imag))

            def distance(e: Any, t: Any = target) -> Any:
                return abs(e - t)

            z = min(exact, key=distance)
            gap = max(
                abs(mp.re(z) - mp.mpf(repr(z_printed.real))), abs(mp.im(z) - mp.mpf(repr(z_printed.imag)))
            )
            if v == 7 and z_printed == printed[0]:
                castering_7 = gap
            else:
                table2 = max(table2, gap)
    out = {k: float(x) for k, x in part_a.items()}
    out["table2a_max"] = float(max(part_a.values()))
    out["table2bc_max_castering_7_excepted"] = float(table2)
    out["table2_castering_7"] = float(castering_7)
    return out


def main() -> int:
    r = recompute()
    dev = deviations(r)
    digits = 20
    result = {
        "digits": DIGITS,
        "capsize_speed": mp.nstr(r["capsize"], digits),
        "weave_speed": mp.nstr(r["weave"], digits),
        "weave_frequency": mp.nstr(r["frequency"], digits),
        "weave_bifurcation_speed": mp.nstr(r["bifurcation"], digits),
        "weave_bifurcation_root": mp.nstr(r["double_root"], digits),
        "hands_free_turn_ratio": mp.nstr(r["hands_free"], digits),
        "linear_steady_turn": {str(v): [mp.nstr(x, digits) for x in t] for v, t in r["turns"].items()},
        "deviation_of_printed_values": dev,
    }
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "benchmark_numbers.json").write_text(json.dumps(result, indent=2) + "\n")
    lines = [
        "Benchmark bicycle (Meijaard et al. 2007, Table 1 exact), recomputed at 50 digits by",
        "`scripts/regen/recompute_benchmark_numbers.py`; shown to 20 significant digits.",
        "",
        "| quantity | value |",
        "|---|---|",
        *(f"| {k} | {v} |" for k, v in result.items() if isinstance(v, str)),
        *(
            f"| linear steady turn at {v} m/s: δ/φ, T_δ/φ [N m/rad] | {a}, {b} |"
            for v, (a, b) in result["linear_steady_turn"].items()
        ),
        "",
        "Largest deviation of the printed values from these:",
        "",
        *(f"- {k}: {v:.2g}" for k, v in dev.items()),
    ]
    (OUT / "benchmark_numbers.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
