"""The MuJoCo models, built from parameter sets with :class:`mujoco.MjSpec`: the only MJCF code.

* :mod:`~bikesim.model.common` — what every model shares: :class:`ModelOptions`, the
  rolling-contact spec and defaults, joint motors, the floor, full-precision MJCF text;
* :mod:`~bikesim.model.bicycle` — the Whipple bicycle and its scene (``assets/bicycle.xml``,
  ``assets/scene.xml``);
* :mod:`~bikesim.model.unmanned` — the unmanned bicycle: the bicycle plus the 2-RHR tilt
  mechanism (``assets/unmanned_bicycle.xml``, ``assets/unmanned_scene.xml``);
* :mod:`~bikesim.model.names` — the names of the elements that code looks up, and the
  model folder.

Frame conversions are delegated to :mod:`bikesim.conventions`.  The steering study's
vehicles build on :mod:`~bikesim.model.common` in :mod:`bikesim.vehicles.model`.
"""

from bikesim.model.bicycle import (
    add_scene,
    bicycle_xml,
    build_bicycle_spec,
    build_scene_spec,
    scene_xml,
    write_assets,
)
from bikesim.model.common import (
    INTEGRATORS,
    ModelOptions,
    add_floor,
    add_joint_motor,
    add_rolling_defaults,
    format_vector,
    full_precision_xml,
    new_rolling_spec,
    scene_xml_of,
)

__all__ = [
    "INTEGRATORS",
    "ModelOptions",
    "add_floor",
    "add_joint_motor",
    "add_rolling_defaults",
    "add_scene",
    "bicycle_xml",
    "build_bicycle_spec",
    "build_scene_spec",
    "format_vector",
    "full_precision_xml",
    "new_rolling_spec",
    "scene_xml",
    "scene_xml_of",
    "write_assets",
]
