"""The unmanned bicycle's parameter set: a riderless Whipple bicycle and its tilt mechanism.

A file holds two tables: ``bicycle`` with exactly the 26 Meijaard symbols and
``mechanism`` with any of the :class:`~bikesim.mechanism.MechanismParameters` fields
(the others keep their documented defaults), e.g. in TOML::

    [bicycle]
    w = 1.101
    ...
    [mechanism]
    m_load = 6.0
    stroke = 0.08

The preset ``unmanned`` is the riderless ``crescendo`` bicycle with the default mechanism.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bikesim.mechanism import MechanismParameters
from bikesim.parameters import (
    CRESCENDO,
    PRESETS,
    ParameterError,
    WhippleParameters,
    read_parameter_file,
    write_parameter_file,
)


@dataclass(frozen=True)
class UnmannedParameters:
    """The riderless bicycle under the mechanism, and the mechanism."""

    bicycle: WhippleParameters
    mechanism: MechanismParameters

    def to_dict(self) -> dict[str, dict[str, float]]:
        return {"bicycle": self.bicycle.to_dict(), "mechanism": dataclasses.asdict(self.mechanism)}

    @classmethod
    def from_dict(cls, values: Mapping[str, Any], *, source: str = "parameters") -> UnmannedParameters:
        """Build from ``{"bicycle": {...}, "mechanism": {...}}``."""
        unknown = sorted(k for k in values if k not in ("bicycle", "mechanism"))
        if unknown:
            raise ParameterError(
                f"{unknown[0]}: unknown key in {source}; an unmanned bicycle file has the tables "
                "bicycle (the 26 symbols) and mechanism"
            )
        for table in ("bicycle", "mechanism"):
            if not isinstance(values.get(table), Mapping):
                raise ParameterError(f"{table}: missing table in {source} (a table of name = value)")
        bicycle = WhippleParameters.from_dict(values["bicycle"], source=f"{source} [bicycle]")
        fields = [f.name for f in dataclasses.fields(MechanismParameters)]
        extra = sorted(k for k in values["mechanism"] if k not in fields)
        if extra:
            raise ParameterError(
                f"mechanism.{extra[0]}: unknown key in {source}; the mechanism's keys are {', '.join(fields)}"
            )
        try:
            mechanism = MechanismParameters(**values["mechanism"])
        except ParameterError as exc:
            raise ParameterError(f"mechanism.{exc}") from None
        return cls(bicycle, mechanism)


#: Named unmanned parameter sets that the CLI accepts in place of a file path.
UNMANNED_PRESETS: dict[str, UnmannedParameters] = {
    "unmanned": UnmannedParameters(CRESCENDO, MechanismParameters())
}


def save_unmanned_parameters(params: UnmannedParameters, path: str | Path) -> None:
    """Write a ``.toml`` or ``.json`` file (round-trips exactly)."""
    write_parameter_file(params.to_dict(), path)


def resolve_any_parameters(spec: str | Path) -> WhippleParameters | UnmannedParameters:
    """A preset name (``benchmark``, ``crescendo``, ``unmanned``) or a ``.toml``/``.json``
    file: a plain bicycle (the 26 symbols) or, with a ``mechanism`` table, an unmanned one."""
    if isinstance(spec, str) and spec in PRESETS:
        return PRESETS[spec]
    if isinstance(spec, str) and spec in UNMANNED_PRESETS:
        return UNMANNED_PRESETS[spec]
    path = Path(spec)
    if path.suffix.lower() not in (".toml", ".json"):
        names = ", ".join([*PRESETS, *UNMANNED_PRESETS])
        raise ParameterError(f"params: {str(spec)!r} is neither a preset ({names}) nor a .toml/.json file")
    values = read_parameter_file(path)
    if "mechanism" in values or "bicycle" in values:
        return UnmannedParameters.from_dict(values, source=path.name)
    return WhippleParameters.from_dict(values, source=path.name)
