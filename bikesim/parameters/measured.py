"""Measured bicycles as BicycleParameters keeps them, and what their uncertainties do to the
critical speeds.

BicycleParameters (J. K. Moore, https://github.com/moorepants/BicycleParameters) stores each
bicycle's benchmark parameters in ``<data>/bicycles/<Name>/Parameters/<Name>Benchmark.txt``,
one symbol per line, the measured ones with their standard uncertainty::

    IBxx = 0.5296+/-0.00247550148476
    g = 9.81

:func:`read_benchmark_file` reads such a file (or a bicycle folder laid out that way) into a
:class:`MeasuredParameters`: the nominal :class:`~bikesim.parameters.WhippleParameters`
(the same 26 symbols and axes) and the uncertainties, kept by symbol.

:func:`bikesim.reference.uncertainty.critical_speed_uncertainty` propagates the
uncertainties to the weave and capsize speeds.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

from bikesim.parameters.files import read_parameter_text
from bikesim.parameters.whipple import ParameterError, WhippleParameters

#: Suffix of a BicycleParameters benchmark file after the bicycle's name.
BENCHMARK_SUFFIX = "Benchmark.txt"

#: Entries some files add that the 26 symbols imply: a wheel's I_zz (= I_xx) and the frames'
#: lateral centres (= 0); accepted when they say just that.
REDUNDANT: dict[str, str | None] = {"IRzz": "IRxx", "IFzz": "IFxx", "yB": None, "yH": None}

_LINE = re.compile(r"^\s*(?P<name>[A-Za-z_]\w*)\s*=\s*(?P<value>.+?)\s*$")


@dataclass(frozen=True)
class MeasuredParameters:
    """A measured parameter set: nominal values and standard uncertainties [SI units]."""

    nominal: WhippleParameters
    uncertainty: dict[str, float] = field(default_factory=dict)
    """σ of each symbol given as ``value+/-σ`` (symbols without one are exact)."""
    source: str = ""


def _number(text: str, name: str, where: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise ParameterError(f"{name}: not a number in {where}: {text!r}") from None
    if not math.isfinite(value):
        raise ParameterError(f"{name}: must be finite in {where}, got {text!r}")
    return value


def parse_benchmark_text(text: str, where: str = "benchmark file") -> MeasuredParameters:
    """Parse the lines ``symbol = value`` or ``symbol = value+/-σ`` (blank lines and lines
    starting with ``#`` are skipped); exactly the 26 symbols, each once, σ ≥ 0, plus the
    :data:`REDUNDANT` entries when they agree with them.  Other symbols (a set with more bodies
    than the Whipple model's four) are refused, named."""
    values: dict[str, float] = {}
    sigma: dict[str, float] = {}
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        match = _LINE.match(line)
        if match is None:
            raise ParameterError(
                f"{where}, line {number}: expected 'symbol = value[+/-uncertainty]', got {line!r}"
            )
        name, value = match["name"], match["value"]
        if name in values:
            raise ParameterError(f"{name}: appears more than once in {where}")
        nominal, _, spread = value.partition("+/-")
        values[name] = _number(nominal.strip(), name, where)
        if spread:
            s = _number(spread.strip(), name, where)
            if s < 0:
                raise ParameterError(
                    f"{name}: the uncertainty must be >= 0 in {where}, got {spread.strip()!r}"
                )
            sigma[name] = s
    for key, rule in REDUNDANT.items():
        if key in values:
            value = values.pop(key)
            sigma.pop(key, None)
            expected = values.get(rule) if rule is not None else 0.0
            if expected is not None and value != expected:
                must = (
                    "0 (the Whipple bicycle is symmetric)"
                    if rule is None
                    else f"{rule} = {expected!r} (a wheel)"
                )
                raise ParameterError(f"{key}: must equal {must} in {where}, got {value!r}")
    nominal_set = WhippleParameters.from_dict(values, source=where)
    return MeasuredParameters(nominal_set, sigma, where)


def benchmark_file(path: str | Path) -> Path:
    """The benchmark file of ``path``: itself if it is a file, else ``path/Parameters/<Name>Benchmark.txt``
    of a bicycle folder ``<Name>`` as BicycleParameters lays out its data."""
    path = Path(path)
    if path.is_dir():
        candidate = path / "Parameters" / f"{path.name}{BENCHMARK_SUFFIX}"
        if not candidate.is_file():
            raise ParameterError(
                f"params: {str(path)!r} is a folder without Parameters/{path.name}{BENCHMARK_SUFFIX} "
                "(BicycleParameters' layout: <data>/bicycles/<Name>/Parameters/<Name>Benchmark.txt)"
            )
        return candidate
    return path


def read_benchmark_file(path: str | Path) -> MeasuredParameters:
    """:func:`parse_benchmark_text` of a ``.txt`` file or a bicycle folder (:func:`benchmark_file`)."""
    file = benchmark_file(path)
    return parse_benchmark_text(read_parameter_text(file), file.name)


def is_benchmark_spec(spec: str | Path) -> bool:
    """Whether ``spec`` names a BicycleParameters file or bicycle folder."""
    path = Path(spec)
    return path.suffix.lower() == ".txt" or path.is_dir()
