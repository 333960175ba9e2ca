"""The independent side of every comparison imports neither mujoco nor gymnasium.

Every module under ``bikesim/reference/`` and ``bikesim/mechanism/`` (found on disk, so a
new module is covered without editing this test), the package namespace and the other
mujoco-free modules are imported one after the other in a fresh interpreter, which reports
the first module after whose import mujoco or gymnasium is loaded.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
PACKAGE = REPO / "bikesim"
FORBIDDEN = ("mujoco", "gymnasium")

#: Mujoco- and gymnasium-free modules outside the two folders: the namespace, the parameter
#: layer, the task specification, the contact modes, the model's options (the model package
#: imports its MJCF builders on first use), the native build cache and the command line's parser.
OTHERS = (
    "bikesim",
    "bikesim.parameters",
    "bikesim.conventions",
    "bikesim.states",
    "bikesim.sim.modes",
    "bikesim.model",
    "bikesim.model.options",
    "bikesim.native",
    "bikesim.envs.observations",
    "bikesim.envs.tasks",
    "bikesim.envs.registration",
    "bikesim.cli",
)

_PROBE = """
import importlib, json, sys
forbidden = {forbidden!r}
for name in json.loads(sys.argv[1]):
    importlib.import_module(name)
    loaded = sorted({{m.split(".")[0] for m in sys.modules}} & set(forbidden))
    if loaded:
        print(json.dumps([name, loaded]))
        raise SystemExit(1)
print(json.dumps(None))
"""


def _modules_under(folder: str) -> list[str]:
    names = []
    for path in sorted((PACKAGE / folder).rglob("*.py")):
        parts = path.relative_to(REPO).with_suffix("").parts
        names.append(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return names


def _first_offender(modules: list[str]) -> list[object] | None:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(REPO), env.get("PYTHONPATH")]))
    result = subprocess.run(
        [sys.executable, "-c", _PROBE.format(forbidden=FORBIDDEN), json.dumps(modules)],
        env=env,
        cwd=REPO,
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode in (0, 1), result.stderr
    offender: list[object] | None = json.loads(result.stdout.strip().splitlines()[-1])
    return offender


def test_reference_and_mechanism_modules_are_found() -> None:
    found = _modules_under("reference") + _modules_under("mechanism")
    for name in (
        "bikesim.reference.linear",
        "bikesim.reference.unmanned_dynamics",
        "bikesim.mechanism.kinematics",
    ):
        assert name in found


def test_reference_mechanism_and_namespace_import_neither_mujoco_nor_gymnasium() -> None:
    modules = [*OTHERS, *_modules_under("mechanism"), *_modules_under("reference")]
    assert _first_offender(modules) is None


@pytest.mark.parametrize(
    ("module", "loaded"),
    [("bikesim.sim.simulation", ["mujoco"]), ("bikesim.envs.bicycle", ["gymnasium", "mujoco"])],
)
def test_the_probe_catches_an_offender(module: str, loaded: list[str]) -> None:
    assert _first_offender(["bikesim.parameters", module]) == [module, loaded]
