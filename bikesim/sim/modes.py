"""The two contact modes of bikesim's simulations, defined once (no mujoco import here).

``fast``
    MuJoCo's own soft contacts between the ellipsoid tyres and the floor, tuned for pure
    rolling (``docs/rolling_contact.md``); plain ``mj_step``.  Uses nothing that MJX or
    MuJoCo Warp lack (no noslip, no callbacks).
``exact``
    The tyre–floor contacts are disabled and bikesim enforces the knife-edge rolling
    constraints itself: a compiled ``mjcb_control`` callback (:mod:`bikesim.sim.native`,
    mathematics in :mod:`bikesim.sim.rolling`) adds the constraint forces inside MuJoCo's
    pipeline, and MuJoCo's RK4 integrates.  For validation.

The simulations (:class:`bikesim.sim.Simulation`, the vehicles'
:class:`bikesim.vehicles.VehicleSimulation`), the environments and the command line all
take their ``mode`` from :data:`MODES` and check it with :func:`check_mode`.
"""

from __future__ import annotations

from bikesim.parameters import ParameterError

#: The contact modes, the default first.
MODES = ("fast", "exact")
DEFAULT_MODE = MODES[0]


def check_mode(mode: object) -> str:
    """``mode`` if it is one of :data:`MODES`; else :class:`~bikesim.parameters.ParameterError`
    (a ``ValueError``) naming the field and the choices."""
    if not isinstance(mode, str) or mode not in MODES:
        raise ParameterError(f"mode: must be one of {', '.join(MODES)}, got {mode!r}")
    return mode
