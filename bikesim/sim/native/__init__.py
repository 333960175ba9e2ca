"""bikesim's native control callback: its C source (``callback.c``: the exact mode's
constraints and the unmanned bicycle's mechanism servo) and the code that compiles, caches and
installs it (:mod:`.build`)."""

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
]
