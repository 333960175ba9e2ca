"""The MuJoCo models, built from parameter sets with :class:`mujoco.MjSpec`: the only MJCF code.

* :mod:`~bikesim.model.options` — :class:`ModelOptions`, the settings that are not bicycle
  parameters (no mujoco);
* :mod:`~bikesim.model.common` — what every model shares: the rolling-contact spec and
  defaults, joint motors, the floor, full-precision MJCF text;
* :mod:`~bikesim.model.bicycle` — the Whipple bicycle and its scene (``assets/bicycle.xml``,
  ``assets/scene.xml``);
* :mod:`~bikesim.model.unmanned` — the unmanned bicycle: the bicycle plus the 2-RHR tilt
  mechanism (``assets/unmanned_bicycle.xml``, ``assets/unmanned_scene.xml``);
* :mod:`~bikesim.model.names` — the names of the elements that code looks up, and the
  model folder.

Names are imported from their submodules on first use, so :class:`ModelOptions` can be read
without mujoco.  Frame conversions are delegated to :mod:`bikesim.conventions`.  The steering study's
vehicles build on :mod:`~bikesim.model.common` in :mod:`bikesim.vehicles.model`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from bikesim._lazy import lazy_exports

_EXPORTS = {
    "add_scene": "bicycle",
    "bicycle_xml": "bicycle",
    "build_bicycle_spec": "bicycle",
    "build_scene_spec": "bicycle",
    "scene_xml": "bicycle",
    "write_assets": "bicycle",
    "INTEGRATORS": "common",
    "add_floor": "common",
    "add_joint_motor": "common",
    "add_rolling_defaults": "common",
    "format_vector": "common",
    "full_precision_xml": "common",
    "new_rolling_spec": "common",
    "scene_xml_of": "common",
    "ModelOptions": "options",
}
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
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

if TYPE_CHECKING:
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
        add_floor,
        add_joint_motor,
        add_rolling_defaults,
        format_vector,
        full_precision_xml,
        new_rolling_spec,
        scene_xml_of,
    )
    from bikesim.model.options import ModelOptions
