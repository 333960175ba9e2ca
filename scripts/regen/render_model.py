"""Render the benchmark bicycle for the model folder's README (headless).

    MUJOCO_GL=egl python scripts/regen/render_model.py [--out assets/bicycle.png]

Needs an offscreen OpenGL: ``MUJOCO_GL=egl`` or ``MUJOCO_GL=osmesa`` (Debian: libosmesa6).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import imageio.v3 as iio
import mujoco

from bikesim.model.names import ASSETS_DIR
from bikesim.sim import Simulation, UprightState


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--out", type=Path, default=ASSETS_DIR / "bicycle.png")
    args = parser.parse_args(argv)
    sim = Simulation(mode="exact")
    sim.set_upright(UprightState(speed=0.0, lean=0.1, steer=0.35))
    model, data = sim.model, sim.data
    height, width = 420, 720
    model.vis.global_.offwidth, model.vis.global_.offheight = width, height
    options = mujoco.MjvOption()
    options.geomgroup[:] = 1
    camera = mujoco.MjvCamera()
    camera.lookat[:] = [0.55, 0.0, 0.6]
    camera.distance, camera.azimuth, camera.elevation = 3.0, -65.0, -10.0
    with mujoco.Renderer(model, height, width) as renderer:
        renderer.update_scene(data, camera, options)
        iio.imwrite(args.out, renderer.render())
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
