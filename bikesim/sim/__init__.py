"""The simulated bicycles: MuJoCo model and data in two contact modes, physical accessors, runs.

* :mod:`~bikesim.sim.modes` — the two contact modes, defined once (no mujoco);
* :mod:`~bikesim.sim.physics` — :class:`Physics`, the stepping and state skeleton that every
  simulation shares, and :class:`SimulationDiverged`;
* :mod:`~bikesim.sim.simulation` — :class:`Simulation` (the bicycle, both modes, no variant
  branch);
* :mod:`~bikesim.sim.sampling` — :meth:`Simulation.run`'s sampled runs (:class:`SimulationRun`);
* :mod:`~bikesim.sim.rolling` — the knife-edge rolling constraints (mathematics);
* :mod:`~bikesim.sim.native` — the compiled callback that enforces them inside MuJoCo;
* :mod:`~bikesim.sim.unmanned` — :class:`UnmannedSimulation`, the mechanism's joints and
  its actuation (platform-pose servo, the mechanism command's realization, steer lock).

Names are imported from their submodules on first use, so ``bikesim.sim.modes`` can be
imported without mujoco.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from bikesim._lazy import lazy_exports

_EXPORTS = {
    "DEFAULT_MODE": "modes",
    "MODES": "modes",
    "check_mode": "modes",
    "Physics": "physics",
    "SimulationDiverged": "physics",
    "integration_state": "physics",
    "set_integration_state": "physics",
    "Simulation": "simulation",
    "SimulationRun": "sampling",
    "UprightState": "simulation",
    "steps_per": "sampling",
    "KnifeEdgeConstraints": "rolling",
    "NativeBuildError": "native",
    "install_native_callback": "native",
    "MechanismJoints": "unmanned",
    "PlatformPoseController": "unmanned",
    "UnmannedSimulation": "unmanned",
    "lock_steer": "unmanned",
}
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
__all__ = [
    "DEFAULT_MODE",
    "MODES",
    "KnifeEdgeConstraints",
    "MechanismJoints",
    "NativeBuildError",
    "Physics",
    "PlatformPoseController",
    "Simulation",
    "SimulationDiverged",
    "SimulationRun",
    "UnmannedSimulation",
    "UprightState",
    "check_mode",
    "install_native_callback",
    "integration_state",
    "lock_steer",
    "set_integration_state",
    "steps_per",
]

if TYPE_CHECKING:
    from bikesim.sim.modes import DEFAULT_MODE, MODES, check_mode
    from bikesim.sim.native import NativeBuildError, install_native_callback
    from bikesim.sim.physics import Physics, SimulationDiverged, integration_state, set_integration_state
    from bikesim.sim.rolling import KnifeEdgeConstraints
    from bikesim.sim.sampling import SimulationRun, steps_per
    from bikesim.sim.simulation import Simulation, UprightState
    from bikesim.sim.unmanned import (
        MechanismJoints,
        PlatformPoseController,
        UnmannedSimulation,
        lock_steer,
    )
