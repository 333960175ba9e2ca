"""The gymnasium ids of bikesim's environments, and their registration.

:func:`register_envs` registers ``bikesim/Bicycle-v0``, ``bikesim/UnmannedBicycle-v1`` and
``bikesim/UnmannedBicycle-v0`` (the tilt-torque version, kept for its policies) with
gymnasium (entry points as strings: nothing of the environments is imported until one is
made).  ``import bikesim`` arranges for it to run as soon as gymnasium is imported,
or at once if gymnasium already is (:func:`register_when_gymnasium_is_imported`), so
``import bikesim`` itself imports neither gymnasium nor mujoco.  Gymnasium ≥ 1.0 has no
plugin entry point (it removed ``load_plugin_envs``); its own way to make an environment
of a package not imported yet is the ``module:id`` form, which works here too:
``gymnasium.make("bikesim:bikesim/Bicycle-v0")``.
"""

from __future__ import annotations

import importlib.abc
import importlib.machinery
import importlib.util
import sys
import threading
from collections.abc import Sequence
from types import ModuleType

from bikesim.envs import defaults

#: (id, entry point, defaults) of every bikesim environment.
ENVIRONMENTS = (
    ("bikesim/Bicycle-v0", "bikesim.envs.bicycle:BicycleEnv", defaults.BICYCLE),
    ("bikesim/UnmannedBicycle-v0", "bikesim.envs.unmanned:UnmannedBicycleEnvV0", defaults.UNMANNED),
    ("bikesim/UnmannedBicycle-v1", "bikesim.envs.unmanned:UnmannedBicycleEnv", defaults.UNMANNED),
)
#: The ids alone.
ENV_IDS = tuple(env_id for env_id, _, _ in ENVIRONMENTS)


def register_envs() -> None:
    """Register the bikesim environments with gymnasium (idempotent; imports gymnasium).
    Episodes are truncated after :data:`~bikesim.envs.defaults.EPISODE_SECONDS` of simulated
    time at the default control period."""
    import gymnasium

    for env_id, entry_point, default in ENVIRONMENTS:
        if env_id not in gymnasium.registry:
            gymnasium.register(
                id=env_id, entry_point=entry_point, max_episode_steps=default.max_episode_steps
            )


class _RegisteringLoader(importlib.abc.Loader):
    """Runs gymnasium's own loader, then :func:`register_envs`."""

    def __init__(self, loader: importlib.abc.Loader) -> None:
        self._loader = loader

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType | None:
        return self._loader.create_module(spec)

    def exec_module(self, module: ModuleType) -> None:
        self._loader.exec_module(module)
        register_envs()

    def __getattr__(self, name: str) -> object:  # get_source, is_package, resource readers, ...
        return getattr(self._loader, name)


class _GymnasiumWatcher(importlib.abc.MetaPathFinder):
    """A one-shot finder: when gymnasium is first imported, wraps its loader."""

    def find_spec(
        self, fullname: str, path: Sequence[str] | None, target: ModuleType | None = None
    ) -> importlib.machinery.ModuleSpec | None:
        if fullname != "gymnasium":
            return None
        with _lock:
            if self in sys.meta_path:
                sys.meta_path.remove(self)
        spec = importlib.util.find_spec(fullname)
        if spec is not None and spec.loader is not None:
            spec.loader = _RegisteringLoader(spec.loader)
        return spec


_lock = threading.Lock()
_watcher = _GymnasiumWatcher()


def register_when_gymnasium_is_imported() -> None:
    """Register the environments now if gymnasium is imported, else right after it is."""
    if "gymnasium" in sys.modules:
        register_envs()
        return
    with _lock:
        if _watcher not in sys.meta_path:
            sys.meta_path.insert(0, _watcher)
