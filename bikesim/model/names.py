"""Names of the MJCF elements that code looks up, and the model folder path."""

from __future__ import annotations

from pathlib import Path

# Bodies.
REAR_FRAME = "rear_frame"
REAR_WHEEL = "rear_wheel"
FRONT_FRAME = "front_frame"
FRONT_WHEEL = "front_wheel"

# Joints (the free joint is on the rear frame).
FREE_JOINT = "rear_frame"
STEER = "steer"
REAR_WHEEL_JOINT = "rear_wheel"
FRONT_WHEEL_JOINT = "front_wheel"

# Default classes.
FRAME_CLASS = "frame"
"""The geoms of the frame, fork, handlebar, rider and mechanism: group 2, meet the floor."""

# Geoms.
REAR_TYRE = "rear_tyre"
FRONT_TYRE = "front_tyre"
FLOOR = "floor"

# Actuators.
PEDAL = "pedal"
STEER_MOTOR = "steer"

# Cameras.
TRACKING_CAMERA = "track"
SIDE_CAMERA = "side"


def _assets_dir() -> Path:
    package = Path(__file__).resolve().parent.parent
    packaged = package / "assets"  # wheel installs: the folder is copied into the package
    return packaged if packaged.is_dir() else package.parent / "assets"


#: The menagerie-style model folder (``assets/`` in the repository).
ASSETS_DIR = _assets_dir()
BICYCLE_XML = ASSETS_DIR / "bicycle.xml"
SCENE_XML = ASSETS_DIR / "scene.xml"
