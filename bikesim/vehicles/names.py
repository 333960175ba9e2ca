"""Names of the vehicles' MJCF elements that code looks up, and their model folder."""

from __future__ import annotations

from pathlib import Path

from bikesim.model.names import ASSETS_DIR

#: The committed model folder of the vehicles.
VEHICLE_ASSETS_DIR = ASSETS_DIR / "vehicles"

# Names of the MJCF elements that code looks up.
CHASSIS = "chassis"
"""The chassis body and its free joint (articulated: the rear unit)."""
FRONT_UNIT = "front_unit"
ARTICULATION = "articulation"
"""The articulated vehicle's hinge and its position actuator."""
FLOOR = "floor"
TRACKING_CAMERA = "track"
TOP_CAMERA = "top"
WHEEL_RIG = "rig"
"""The lone wheel of :func:`build_wheel_rig_spec` (its body, spin joint and tyre names)."""


def wheel_body(wheel: str) -> str:
    return f"{wheel}_wheel"


def spin_joint(wheel: str) -> str:
    """The wheel's hinge about its axle; a positive rate rolls forward."""
    return f"{wheel}_spin"


def steer_joint(steer: str) -> str:
    """The hinge of a steer input of :attr:`VehicleParameters.steer_names`."""
    return ARTICULATION if steer == ARTICULATION else f"{steer}_steer"


def steer_actuator(steer: str) -> str:
    """The position actuator of a steer input (the same name as its joint)."""
    return steer_joint(steer)


def drive_motor(wheel: str) -> str:
    """The torque motor of a driven wheel."""
    return f"{wheel}_drive"


def tyre_geom(wheel: str) -> str:
    return f"{wheel}_tyre"


def vehicle_file(kind: str) -> Path:
    """The committed MJCF of a kind, ``assets/vehicles/<kind>.xml``."""
    return VEHICLE_ASSETS_DIR / f"{kind}.xml"


def scene_file(kind: str) -> Path:
    """The committed scene of a kind, ``assets/vehicles/scene_<kind>.xml``."""
    return VEHICLE_ASSETS_DIR / f"scene_{kind}.xml"
