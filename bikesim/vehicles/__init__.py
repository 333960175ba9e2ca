"""Wheeled vehicles of the steering study (Fève & Huret 1998): parameters, closed-form
kinematics, MuJoCo models and simulations (issue #6).

:mod:`~bikesim.vehicles.parameters`, :mod:`~bikesim.vehicles.kinematics` and
:mod:`~bikesim.vehicles.sliding` never import mujoco (the independent side of every
comparison), :mod:`~bikesim.vehicles.sliding_sim` integrates the sliding model; the MuJoCo
side is :mod:`~bikesim.vehicles.model`, :mod:`~bikesim.vehicles.sim` and
:mod:`~bikesim.vehicles.measure`.  Names are imported from their submodules on first use, so
importing one module (the command line's parser reads :mod:`~bikesim.vehicles.parameters`)
imports neither mujoco nor scipy.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from bikesim._lazy import lazy_exports

_EXPORTS = {
    "ParallelSteeringSlip": "kinematics",
    "RotationCentre": "kinematics",
    "Wheel": "kinematics",
    "ackermann_angles": "kinematics",
    "ackermann_for_steer": "kinematics",
    "articulated": "kinematics",
    "contact_velocities": "kinematics",
    "four_wheel_steered_car": "kinematics",
    "four_wheel_steering": "kinematics",
    "front_steered_car": "kinematics",
    "instant_centre": "kinematics",
    "parallel_steering_slip": "kinematics",
    "slip_velocities": "kinematics",
    "three_wheeler": "kinematics",
    "wheel_speeds": "kinematics",
    "KINDS": "parameters",
    "STEERING_MODES": "parameters",
    "VEHICLE_PRESETS": "parameters",
    "VehicleParameters": "parameters",
    "box_inertia": "parameters",
    "cylinder_inertia": "parameters",
    "CircleOnset": "sliding",
    "SingleTrackParameters": "sliding",
    "circle_onset": "sliding",
    "SlidingRun": "sliding_sim",
    "VehicleOptions": "model",
    "add_vehicle_scene": "model",
    "build_vehicle_spec": "model",
    "VehicleSimulation": "sim",
    "measure_turn": "measure",
}
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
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

if TYPE_CHECKING:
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
    from bikesim.vehicles.measure import measure_turn
    from bikesim.vehicles.model import VehicleOptions, add_vehicle_scene, build_vehicle_spec
    from bikesim.vehicles.parameters import (
        KINDS,
        STEERING_MODES,
        VEHICLE_PRESETS,
        VehicleParameters,
        box_inertia,
        cylinder_inertia,
    )
    from bikesim.vehicles.sim import VehicleSimulation
    from bikesim.vehicles.sliding import CircleOnset, SingleTrackParameters, circle_onset
    from bikesim.vehicles.sliding_sim import SlidingRun
