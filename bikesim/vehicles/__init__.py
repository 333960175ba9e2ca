"""Wheeled vehicles of the steering study (Fève & Huret 1998): parameters, closed-form
kinematics, MuJoCo models and simulations (issue #6).

:mod:`~bikesim.vehicles.parameters`, :mod:`~bikesim.vehicles.kinematics` and
:mod:`~bikesim.vehicles.sliding` never import mujoco (the independent side of every
comparison); the names of :mod:`~bikesim.vehicles.model` and :mod:`~bikesim.vehicles.sim`
are exported too, but their modules (and mujoco) are imported on first use of a name.
"""

from __future__ import annotations

import importlib
from typing import Any

from bikesim.vehicles.kinematics import (
    ParallelSteeringSlip,
    RotationCentre,
    Wheel,
    ackermann_angles,
    ackermann_for_steer,
    articulated,
    contact_velocities,
    four_wheel_steered_car,
    four_wheel_steering,
    front_steered_car,
    instant_centre,
    parallel_steering_slip,
    slip_velocities,
    three_wheeler,
    wheel_speeds,
)
from bikesim.vehicles.parameters import (
    KINDS,
    STEERING_MODES,
    VEHICLE_PRESETS,
    VehicleParameters,
    box_inertia,
    cylinder_inertia,
)
from bikesim.vehicles.sliding import CircleOnset, SingleTrackParameters, SlidingRun, circle_onset

#: Names of the mujoco-importing modules, loaded on first access (PEP 562).
_LAZY = {
    "VehicleOptions": "bikesim.vehicles.model",
    "add_vehicle_scene": "bikesim.vehicles.model",
    "build_vehicle_spec": "bikesim.vehicles.model",
    "VehicleSimulation": "bikesim.vehicles.sim",
    "measure_turn": "bikesim.vehicles.measure",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "KINDS",
    "STEERING_MODES",
    "VEHICLE_PRESETS",
    "CircleOnset",
    "ParallelSteeringSlip",
    "RotationCentre",
    "SingleTrackParameters",
    "SlidingRun",
    "VehicleOptions",
    "VehicleParameters",
    "VehicleSimulation",
    "Wheel",
    "ackermann_angles",
    "ackermann_for_steer",
    "add_vehicle_scene",
    "articulated",
    "box_inertia",
    "build_vehicle_spec",
    "circle_onset",
    "contact_velocities",
    "cylinder_inertia",
    "four_wheel_steered_car",
    "four_wheel_steering",
    "front_steered_car",
    "instant_centre",
    "measure_turn",
    "parallel_steering_slip",
    "slip_velocities",
    "three_wheeler",
    "wheel_speeds",
]
