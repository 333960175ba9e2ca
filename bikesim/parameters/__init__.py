"""The Whipple–Carvallo parameter set, the single source of truth, and where sets come from.

=====================  ==============================================================
module                 what it holds
=====================  ==============================================================
``whipple``            :class:`WhippleParameters` (the 26 symbols, their rules), ``ParameterError``
``inertia``            principal moments and the triangle inequality, by field name
``balance``            refusing or balancing a set that breaks the inequality
``files``              ``.toml`` / ``.json`` parameter files
``measured``           BicycleParameters' ``<Name>Benchmark.txt`` files and their uncertainties
``chen2005``           Chen, Dao & Yang (2005) Table 1 as a Whipple set
``presets``            the named sets and :func:`resolve_parameters`
=====================  ==============================================================

The modules import one another from the bottom of the table up, never back.  Everything a
user needs is importable from here (``from bikesim.parameters import BENCHMARK``).
"""

from bikesim.parameters.balance import balance_inertia, require_triangle_inequality
from bikesim.parameters.chen2005 import CHEN2005, POINT_C, TABLE1, ChenTable1
from bikesim.parameters.files import (
    load_parameters,
    read_parameter_file,
    read_parameter_text,
    save_parameters,
    write_parameter_file,
)
from bikesim.parameters.inertia import (
    TriangleExcess,
    TriangleInequalityWarning,
    body_moments,
    principal_moments,
    triangle_excesses,
)
from bikesim.parameters.measured import (
    MeasuredParameters,
    is_benchmark_spec,
    parse_benchmark_text,
    read_benchmark_file,
)
from bikesim.parameters.presets import BENCHMARK, CRESCENDO, PRESETS, resolve_parameters
from bikesim.parameters.whipple import (
    G_MAX,
    INERTIA_MAX,
    INERTIA_MIN,
    LENGTH_MAX,
    MASS_RANGE,
    RADIUS_MIN,
    SPEED_MAX,
    ParameterError,
    WhippleParameters,
    fork_offset,
    real_number,
)

__all__ = [
    "BENCHMARK",
    "CHEN2005",
    "CRESCENDO",
    "G_MAX",
    "INERTIA_MAX",
    "INERTIA_MIN",
    "LENGTH_MAX",
    "MASS_RANGE",
    "POINT_C",
    "PRESETS",
    "RADIUS_MIN",
    "SPEED_MAX",
    "TABLE1",
    "ChenTable1",
    "MeasuredParameters",
    "ParameterError",
    "TriangleExcess",
    "TriangleInequalityWarning",
    "WhippleParameters",
    "balance_inertia",
    "body_moments",
    "fork_offset",
    "is_benchmark_spec",
    "load_parameters",
    "parse_benchmark_text",
    "principal_moments",
    "read_benchmark_file",
    "read_parameter_file",
    "read_parameter_text",
    "real_number",
    "require_triangle_inequality",
    "resolve_parameters",
    "save_parameters",
    "triangle_excesses",
    "write_parameter_file",
]
