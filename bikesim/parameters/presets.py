"""The named parameter sets (the benchmark bicycle, the Crescendo, Chen's vehicle) and
:func:`resolve_parameters`, which turns a name, a file or a set into parameters."""

from __future__ import annotations

import math
from pathlib import Path

from bikesim.parameters.chen2005 import CHEN2005
from bikesim.parameters.files import load_parameters
from bikesim.parameters.measured import is_benchmark_spec, read_benchmark_file
from bikesim.parameters.whipple import ParameterError, WhippleParameters

BENCHMARK = WhippleParameters(
    w=1.02, c=0.08, lam=math.pi / 10.0, g=9.81,
    rR=0.3, mR=2.0, IRxx=0.0603, IRyy=0.12,
    xB=0.3, zB=-0.9, mB=85.0, IBxx=9.2, IByy=11.0, IBzz=2.8, IBxz=2.4,
    xH=0.9, zH=-0.7, mH=4.0, IHxx=0.05892, IHyy=0.06, IHzz=0.00708, IHxz=-0.00756,
    rF=0.35, mF=3.0, IFxx=0.1405, IFyy=0.28,
)  # fmt: skip
"""The benchmark bicycle of Meijaard et al. (2007), Table 1 ("values are exact").

Meijaard, Papadopoulos, Ruina & Schwab, Proc. R. Soc. A 463 (2007) 1955–1982,
doi:10.1098/rspa.2007.1857.
"""

CRESCENDO = WhippleParameters(
    w=1.101, c=0.0832912572138, lam=0.366519142919, g=9.81,
    rR=0.339954958444, mR=3.96, IRxx=0.0966455697105, IRyy=0.143776919744,
    xB=0.312073833522, zB=-0.525854751698, mB=9.18,
    IBxx=0.499733285449, IByy=1.11746960046, IBzz=0.73927170227, IBxz=-0.0148407505732,
    xH=0.906569561251, zH=-0.802835004591, mH=4.57,
    IHxx=0.3840330428, IHyy=0.363142461888, IHzz=0.166357442859, IHxz=-0.0777986089409,
    rF=0.342550408285, mF=3.545, IFxx=0.0954028662773, IFyy=0.165623459942,
)  # fmt: skip
"""A riderless bicycle: the Batavus Crescendo Deluxe measured by J. K. Moore, "Human
Control of a Bicycle", PhD dissertation, University of California, Davis, 2012 (the
``bicycleparameters`` package data ``data/bicycles/Crescendo/Parameters/
CrescendoBenchmark.txt``; mean values, the ± measurement uncertainties dropped).  The
base of the unmanned bicycle (issue #4)."""

#: Named parameter sets that the CLI accepts in place of a file path.
PRESETS: dict[str, WhippleParameters] = {"benchmark": BENCHMARK, "crescendo": CRESCENDO, "chen2005": CHEN2005}


def resolve_parameters(spec: str | Path | WhippleParameters) -> WhippleParameters:
    """A preset name (``benchmark``), a path to a ``.toml``/``.json`` file, a BicycleParameters
    ``<Name>Benchmark.txt`` file or bicycle folder (nominal values; :mod:`bikesim.parameters.measured`),
    or parameters."""
    if isinstance(spec, WhippleParameters):
        return spec
    if not isinstance(spec, str | Path):
        raise ParameterError(
            f"params: must be a preset name ({', '.join(PRESETS)}), a path or WhippleParameters, "
            f"got {type(spec).__name__}"
        )
    if isinstance(spec, str) and spec in PRESETS:
        return PRESETS[spec]
    if is_benchmark_spec(spec):
        return read_benchmark_file(spec).nominal
    path = Path(spec)
    if path.suffix.lower() not in (".toml", ".json"):
        raise ParameterError(
            f"params: {str(spec)!r} is neither a preset ({', '.join(PRESETS)}) nor a .toml/.json file, "
            "a BicycleParameters <Name>Benchmark.txt or a bicycle folder"
        )
    return load_parameters(path)
