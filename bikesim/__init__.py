"""bikesim: two-wheeled vehicles in MuJoCo, proven against the Whipple–Carvallo benchmark.

The parameter set (:mod:`bikesim.parameters`, Meijaard et al. 2007 symbols) is the
single source of truth: it generates the MuJoCo model (:mod:`bikesim.model`) and
the analytic reference (:mod:`bikesim.reference`, which never imports mujoco).
``docs/architecture.md`` draws the layers.

``import bikesim`` imports neither mujoco nor gymnasium; the gymnasium environments
``bikesim/Bicycle-v0`` and ``bikesim/UnmannedBicycle-v0`` are registered as soon as
gymnasium is imported (:mod:`bikesim.envs.registration`).
"""

from bikesim.envs.registration import register_when_gymnasium_is_imported
from bikesim.parameters import BENCHMARK, ParameterError, WhippleParameters, load_parameters

__version__ = "0.1.0"

register_when_gymnasium_is_imported()

__all__ = ["BENCHMARK", "ParameterError", "WhippleParameters", "__version__", "load_parameters"]
