"""Parameter files: ``.toml`` and ``.json`` tables of the 26 symbols, read and written so that
they round-trip exactly (errors name the file and the rule)."""

from __future__ import annotations

import json
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from bikesim.inputfiles import InputFileError, read_small_text
from bikesim.parameters.whipple import ParameterError, WhippleParameters


def load_parameters(path: str | Path) -> WhippleParameters:
    """Read a ``.toml`` or ``.json`` file whose keys are exactly the 26 symbols."""
    return WhippleParameters.from_dict(read_parameter_file(path), source=Path(path).name)


def read_parameter_text(path: Path) -> str:
    """The UTF-8 text of a parameter file: a regular file of at most 1 MiB
    (:func:`~bikesim.inputfiles.read_small_text`; errors name the file and the cause)."""
    try:
        return read_small_text(path, "parameter file")
    except InputFileError as exc:
        raise ParameterError(str(exc)) from None


def read_parameter_file(path: str | Path) -> dict[str, Any]:
    """The table of a ``.toml`` or ``.json`` parameter file (errors name the file and the rule)."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".toml", ".json"):
        raise ParameterError(f"{path.name}: parameter file must end in .toml or .json")
    text = read_parameter_text(path)
    try:
        if suffix == ".toml":
            values = tomllib.loads(text)
        else:
            values = json.loads(text, object_pairs_hook=_unique_keys)
    except (tomllib.TOMLDecodeError, json.JSONDecodeError) as exc:
        raise ParameterError(f"{path.name}: not valid {suffix[1:].upper()} ({exc})") from None
    except RecursionError:
        raise ParameterError(f"{path.name}: nested too deeply to be a parameter table") from None
    except ParameterError:
        raise
    except ValueError as exc:  # e.g. Python's limit on the digits of an integer
        raise ParameterError(f"{path.name}: a value cannot be read as a number ({exc})") from None
    if not isinstance(values, dict):
        raise ParameterError(f"{path.name}: must be a table of symbol = value, got {type(values).__name__}")
    return values


def _unique_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    """JSON object hook: a repeated key is an error (TOML forbids it too)."""
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise ParameterError(f"{key}: key appears more than once")
        out[key] = value
    return out


def save_parameters(params: WhippleParameters, path: str | Path) -> None:
    """Write a ``.toml`` or ``.json`` file with the 26 symbols (round-trips exactly)."""
    write_parameter_file(params.to_dict(), path)


def write_parameter_file(values: Mapping[str, Any], path: str | Path) -> None:
    """Write a table of numbers — flat, or of named sub-tables of numbers — as ``.toml`` or
    ``.json`` (floats as their shortest round-tripping ``repr``, valid in both)."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".json":
        text = json.dumps(values, indent=2) + "\n"
    elif suffix == ".toml":
        flat = "".join(f"{k} = {v!r}\n" for k, v in values.items() if not isinstance(v, Mapping))
        tables = [
            f"[{name}]\n" + "".join(f"{k} = {v!r}\n" for k, v in table.items())
            for name, table in values.items()
            if isinstance(table, Mapping)
        ]
        text = "\n".join([flat, *tables] if flat else tables)
    else:
        raise ParameterError(f"{path.name}: parameter file must end in .toml or .json")
    path.write_text(text, encoding="utf-8")
