"""Eigenvalues versus speed, like Meijaard et al. (2007) Fig. 3: reference as lines,
MuJoCo (both contact modes, identified from the simulation) as markers.

    python scripts/regen/plot_eigenvalues.py [--params benchmark] [--out docs/figures/eigenvalues.png]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from bikesim.parameters import resolve_parameters
from bikesim.reference import critical_speeds, eigenvalues
from bikesim.validation.identify import identified_eigenvalues

OUT = Path(__file__).resolve().parents[2] / "docs" / "figures" / "eigenvalues.png"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--params", default="benchmark", help="preset name or .toml/.json file")
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args(argv)
    p = resolve_parameters(args.params)

    fine = np.linspace(0.0, 10.0, 1001)
    ref = eigenvalues(p, fine)
    markers = np.arange(0.0, 10.01, 0.5)
    sims = {mode: identified_eigenvalues(p, markers, mode=mode, method="step") for mode in ("exact", "fast")}
    weave, capsize = critical_speeds(p)

    fig, ax = plt.subplots(figsize=(7.0, 5.0))
    # The reference on a fine grid, drawn as dense dots: the sorted roots swap columns
    # where they cross, so connecting lines would jump between branches.
    ax.plot(np.repeat(fine, 4), ref.real.ravel(), ".", color="k", ms=1.2, label="Re λ, reference")
    oscillatory = np.abs(ref.imag) > 1e-9
    ax.plot(
        np.repeat(fine, 4)[oscillatory.ravel()],
        np.abs(ref.imag)[oscillatory],
        ".",
        color="0.6",
        ms=1.2,
        label="|Im λ|, reference",
    )
    styles: dict[str, dict[str, Any]] = {
        "exact": dict(marker="o", mfc="none", color="tab:blue", ms=7),
        "fast": dict(marker="x", color="tab:red", ms=6),
    }
    for mode, vals in sims.items():
        label = f"MuJoCo, {mode} mode"
        ax.plot(np.repeat(markers, 4), vals.real.ravel(), ls="none", label=f"Re λ, {label}", **styles[mode])
        osc = np.abs(vals.imag).ravel() > 1e-9
        ax.plot(
            np.repeat(markers, 4)[osc], np.abs(vals.imag).ravel()[osc], ls="none", alpha=0.5, **styles[mode]
        )
    for v, name in ((weave, "v_w"), (capsize, "v_c")):
        if v is not None:
            ax.axvline(v, color="0.8", lw=0.8, zorder=0)
            ax.text(v, 9.3, f" {name} = {v:.3f}", fontsize=8, color="0.4")
    ax.set_xlim(0.0, 10.0)
    ax.set_ylim(-10.0, 10.0)
    ax.axhline(0.0, color="0.3", lw=0.6)
    ax.set_xlabel("forward speed v [m/s]")
    ax.set_ylabel("eigenvalue λ [1/s]")
    ax.set_title(f"Lean–steer eigenvalues ({args.params}); markers identified from MuJoCo")
    ax.legend(fontsize=8, loc="lower left")
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=130)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
