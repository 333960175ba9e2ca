"""The environments are registered with gymnasium without ``import bikesim`` importing gymnasium.

Each case runs in a fresh interpreter, since registration happens once per process.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def _run(code: str) -> str:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(REPO), env.get("PYTHONPATH")]))
    result = subprocess.run(
        [sys.executable, "-c", code], env=env, cwd=REPO, capture_output=True, text=True, check=False
    )
    assert result.returncode == 0, result.stderr
    return result.stdout.strip()


def test_import_bikesim_imports_neither_gymnasium_nor_mujoco() -> None:
    assert _run("import sys, bikesim; print(sorted({'gymnasium', 'mujoco'} & set(sys.modules)))") == "[]"


@pytest.mark.parametrize(
    "imports",
    [
        "import bikesim; import gymnasium",
        "import gymnasium; import bikesim",
        "import bikesim.envs; import gymnasium",
    ],
)
def test_ids_are_registered_whatever_the_import_order(imports: str) -> None:
    code = (
        f"{imports}\n"
        "env = gymnasium.make('bikesim/Bicycle-v0')\n"
        "u = gymnasium.make('bikesim/UnmannedBicycle-v1')\n"
        "u0 = gymnasium.make('bikesim/UnmannedBicycle-v0')\n"
        "print(env.spec.id, env.spec.max_episode_steps, type(env.unwrapped).__name__,\n"
        "      type(u.unwrapped).__name__, type(u0.unwrapped).__name__)"
    )
    # 10 s of 20 ms
    assert _run(code) == "bikesim/Bicycle-v0 500 BicycleEnv UnmannedBicycleEnv UnmannedBicycleEnvV0"


def test_gymnasiums_module_form_needs_no_import() -> None:
    """``module:id``: gymnasium imports the package that registers the id (gymnasium ≥ 1.0 has
    no entry-point plugins)."""
    code = "import gymnasium\nprint(gymnasium.make('bikesim:bikesim/Bicycle-v0').spec.id)"
    assert _run(code) == "bikesim/Bicycle-v0"


def test_registration_is_idempotent_and_lists_every_env() -> None:
    code = (
        "import gymnasium, bikesim\n"
        "from bikesim.envs.registration import ENV_IDS, register_envs\n"
        "register_envs(); register_envs()\n"
        "ours = sorted(k for k in gymnasium.registry if k.startswith('bikesim/'))\n"
        "print(ours == sorted(ENV_IDS), len(ENV_IDS))"
    )
    assert _run(code) == "True 3"
