"""bikesim: two-wheeled vehicles in MuJoCo, proven against the Whipple–Carvallo benchmark.

The parameter set (:mod:`bikesim.parameters`, Meijaard et al. 2007 symbols) is the
single source of truth: it generates the MuJoCo model (:mod:`bikesim.model`) and
the analytic reference (:mod:`bikesim.reference`, which never imports mujoco).
``docs/architecture.md`` draws the layers.

``import bikesim`` imports neither mujoco nor gymnasium (on a machine without a display it sets
``MUJOCO_GL=egl`` unless set, for offscreen rendering); the gymnasium environments
``bikesim/Bicycle-v0``, ``bikesim/UnmannedBicycle-v1`` (and its predecessor ``-v0``) are
registered as soon as gymnasium is imported (:mod:`bikesim.envs.registration`).
"""

import os as _os
import sys as _sys

# Headless machines (no display) render offscreen with EGL unless MUJOCO_GL says otherwise;
# MuJoCo reads the variable when it is first imported, so it is set here, before that.
if "mujoco" not in _sys.modules and not (_os.environ.get("DISPLAY") or _os.environ.get("WAYLAND_DISPLAY")):
    _os.environ.setdefault("MUJOCO_GL", "egl")

from bikesim.envs.registration import register_when_gymnasium_is_imported
from bikesim.parameters import BENCHMARK, ParameterError, WhippleParameters, load_parameters

__version__ = "0.1.0"

register_when_gymnasium_is_imported()

__all__ = ["BENCHMARK", "ParameterError", "WhippleParameters", "__version__", "load_parameters"]
