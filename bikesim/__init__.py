"""bikesim: two-wheeled vehicles in MuJoCo, proven against the Whipple–Carvallo benchmark.

The parameter set (:mod:`bikesim.parameters`, Meijaard et al. 2007 symbols) is the
single source of truth: it generates the MuJoCo model (:mod:`bikesim.model`) and
the analytic reference (:mod:`bikesim.reference`, which never imports mujoco).
"""

from bikesim.parameters import BENCHMARK, ParameterError, WhippleParameters, load_parameters

__version__ = "0.1.0"


def _register_envs() -> None:
    import gymnasium

    if "bikesim/Bicycle-v0" not in gymnasium.registry:
        gymnasium.register(
            id="bikesim/Bicycle-v0", entry_point="bikesim.env:BicycleEnv", max_episode_steps=1000
        )
    if "bikesim/UnmannedBicycle-v0" not in gymnasium.registry:
        gymnasium.register(
            id="bikesim/UnmannedBicycle-v0",
            entry_point="bikesim.env_unmanned:UnmannedBicycleEnv",
            max_episode_steps=1000,
        )


_register_envs()

__all__ = ["BENCHMARK", "ParameterError", "WhippleParameters", "__version__", "load_parameters"]
