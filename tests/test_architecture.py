"""The layer rules of ``docs/architecture.md`` hold for every import of the package.

The rules are stated once, in ``scripts/checks/architecture.py`` (which also draws the figure and
writes the module table); this test reads every module's imports from its syntax tree and
checks them against the rules.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

import pytest

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "checks" / "architecture.py"


@pytest.fixture(scope="module")
def architecture() -> ModuleType:
    spec = importlib.util.spec_from_file_location("bikesim_architecture", SCRIPT)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def test_every_module_is_in_a_layer(architecture: ModuleType) -> None:
    for name in architecture.modules():
        architecture.layer_of(name)


def test_no_import_breaks_a_rule(architecture: ModuleType) -> None:
    assert architecture.violations() == []


@pytest.mark.parametrize(
    ("importer", "imported", "layers"),
    [
        ("bikesim.reference.linear", "bikesim.sim.simulation", "reference -> sim"),
        ("bikesim.sim.simulation", "bikesim.envs.bicycle", "sim -> envs"),
        ("bikesim.envs.bicycle", "bikesim.control.bicycle", "envs -> control"),
        ("bikesim.control.bicycle", "bikesim.envs.bicycle", "control -> envs"),
        ("bikesim.model.bicycle", "bikesim.sim.physics", "model -> sim"),
        ("bikesim.envs.tasks", "bikesim.sim.modes", "task spec -> sim"),
    ],
)
def test_a_wrong_import_is_caught(
    architecture: ModuleType, importer: str, imported: str, layers: str
) -> None:
    graph = architecture.import_graph()
    graph[importer] = graph[importer] | {imported}
    assert f"{importer} -> {imported} ({layers})" in architecture.violations(graph)


def test_no_import_circle(architecture: ModuleType) -> None:
    """No two modules import each other, directly or around (type-only imports count)."""
    assert architecture.circles() == []


def test_a_circle_is_caught(architecture: ModuleType) -> None:
    graph = architecture.import_graph()
    graph["bikesim.parameters.whipple"] = graph["bikesim.parameters.whipple"] | {"bikesim.parameters.presets"}
    found = architecture.circles(graph)
    assert any({"bikesim.parameters.whipple", "bikesim.parameters.presets"} <= set(c) for c in found)


def test_the_graph_sees_imports_in_functions_and_type_checking(architecture: ModuleType) -> None:
    graph = architecture.import_graph()
    assert "bikesim.validation.identify" in graph["bikesim.cli.linear"]  # inside a function
    assert "bikesim.envs.bicycle" in graph["bikesim.rollout.episodes"]  # under TYPE_CHECKING


def test_no_module_is_too_long(architecture: ModuleType) -> None:
    """At most ~400 lines, unless the module is one cohesive formula set and says so."""
    long = []
    for name, path in architecture.modules().items():
        text = path.read_text(encoding="utf-8")
        if len(text.splitlines()) > 420 and "one cohesive formula set" not in text.lower():
            long.append(f"{name}: {len(text.splitlines())} lines")
    assert long == []
