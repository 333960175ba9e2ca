"""bikesim's native code: its C sources (``callback.c``: the exact mode's constraints and the
unmanned bicycle's mechanism servo; ``upright.c``: the upright start of a reset; ``motion.c``:
the motion row of a step) and the code that compiles, caches, loads and installs them
(:mod:`.build`)."""

from bikesim.sim.native.build import (
    ENGAGED,
    PLATFORM,
    SLIP,
    STATUS,
    USERDATA,
    NativeBuildError,
    install_native_callback,
    knife_edge_layout,
    knife_edge_size,
    limited_joints,
    native_callback,
    native_motion,
    native_upright,
)

__all__ = [
    "ENGAGED",
    "PLATFORM",
    "SLIP",
    "STATUS",
    "USERDATA",
    "NativeBuildError",
    "install_native_callback",
    "knife_edge_layout",
    "knife_edge_size",
    "limited_joints",
    "native_callback",
    "native_motion",
    "native_upright",
]
