"""The ``bikesim`` command line (also ``python -m bikesim``).

* :mod:`~bikesim.cli.main` — the parser, the entry point :func:`main`, exit statuses;
* :mod:`~bikesim.cli.args` — parameter sets, the number-list mini-language, option rules;
* :mod:`~bikesim.cli.output` — JSON values and text tables;
* one module per command group: :mod:`~bikesim.cli.linear` (``linear``, ``eig``,
  ``critical-speeds``, ``table``), :mod:`~bikesim.cli.turns` (``equilibria``),
  :mod:`~bikesim.cli.simulate`, :mod:`~bikesim.cli.compare`, :mod:`~bikesim.cli.rollout`,
  :mod:`~bikesim.cli.vehicle`.

A command imports what it computes with (mujoco, gymnasium) only when it runs, so the
reference-only commands start without them.
"""

from bikesim.cli.args import LEANS, SPEEDS, NumberList, UsageError, parse_leans, parse_numbers, parse_speeds
from bikesim.cli.linear import DEFAULT_TABLE_SPEEDS
from bikesim.cli.main import build_parser, main
from bikesim.cli.output import CommandResult
from bikesim.validation.errors import max_relative_error

__all__ = [
    "DEFAULT_TABLE_SPEEDS",
    "LEANS",
    "SPEEDS",
    "CommandResult",
    "NumberList",
    "UsageError",
    "build_parser",
    "main",
    "max_relative_error",
    "parse_leans",
    "parse_numbers",
    "parse_speeds",
]
