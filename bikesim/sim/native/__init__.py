"""The native knife-edge callback of the exact contact mode: its C source
(``knife_edge.c``) and the code that compiles, caches and installs it (:mod:`.build`)."""

from bikesim.sim.native.build import NativeBuildError, install_knife_edge_callback, knife_edge_callback

__all__ = ["NativeBuildError", "install_knife_edge_callback", "knife_edge_callback"]
