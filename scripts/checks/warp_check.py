"""Can MuJoCo Warp load and step the bikesim bicycle models on this machine?

Tries, for the fast-mode ``Simulation`` and ``UnmannedSimulation`` models (ellipsoid tyres on a
plane, elliptic cones, Newton, implicitfast, dt = 0.00025 s):

1. ``mujoco_warp.put_model`` / ``put_data`` / ``step`` under ``wp.ScopedDevice`` on the device
   warp picks (``"cpu"`` where there is no CUDA driver), for 1 world and for batches of worlds;
2. MJX's warp backend, ``mujoco.mjx.put_model(model, impl="warp")`` with a jitted ``mjx.step``.

Each run starts from a 5 m/s upright state and is compared with C ``mujoco.mj_step`` (through
``sim.step(1)``) over the same steps: max |qpos difference| and max |lean difference| (rear-frame
roll), and steps/s.  Every failure is caught and written verbatim into the markdown report, which
is written also when ``mujoco_warp`` or ``warp`` is not importable (it then says how to install).

Run it with the interpreter that has ``mujoco-warp`` installed, e.g.::

    python -m venv --system-site-packages warpvenv
    warpvenv/bin/pip install "mujoco-warp==4.1.0" warp-lang
    warpvenv/bin/python scripts/checks/warp_check.py
"""

from __future__ import annotations

import argparse
import importlib
import importlib.metadata
import platform
import sys
import time
import traceback
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any

import mujoco
import numpy as np

from bikesim.sim.simulation import Simulation
from bikesim.sim.unmanned import UnmannedSimulation
from bikesim.states import UprightState

INSTALL = (
    "`python -m venv --system-site-packages warpvenv && "
    'warpvenv/bin/pip install "mujoco-warp==4.1.0" warp-lang`, '
    "then run this script with `warpvenv/bin/python`"
)
MODELS: dict[str, Callable[[], Simulation]] = {
    'Simulation(mode="fast")': lambda: Simulation(mode="fast"),
    'UnmannedSimulation(mode="fast")': lambda: UnmannedSimulation(mode="fast"),
}
START = UprightState(speed=5.0, lean_rate=0.5)
SAMPLE = 100
"""Compare the trajectories every this many steps (and at the end)."""


def version(dist: str) -> str:
    try:
        return importlib.metadata.version(dist)
    except importlib.metadata.PackageNotFoundError:
        return "not installed"


def try_import(name: str) -> tuple[ModuleType | None, str]:
    try:
        return importlib.import_module(name), ""
    except Exception as exc:  # ImportError, or a RuntimeError from a missing library
        return None, f"{type(exc).__name__}: {exc}"


def describe(exc: BaseException) -> str:
    """The exception verbatim, with the innermost frame of the library that raised it."""
    frames = traceback.extract_tb(exc.__traceback__)
    libs = ("mujoco_warp", "/warp/", "mjx")
    inner = [f for f in frames if any(lib in f.filename for lib in libs)]
    where = ""
    if inner or frames:
        f = (inner or frames)[-1]
        where = f" (at {f.filename}:{f.lineno}, in {f.name}: `{(f.line or '').strip()}`)"
    return f"{type(exc).__name__}: {exc}{where}"


def model_summary(m: mujoco.MjModel) -> str:
    geoms = sorted({mujoco.mjtGeom(t).name for t in m.geom_type})
    return (
        f"nq={m.nq}, nv={m.nv}, nu={m.nu}, ngeom={m.ngeom} ({', '.join(geoms)}), npair={m.npair}, "
        f"{mujoco.mjtCone(m.opt.cone).name}, {mujoco.mjtSolver(m.opt.solver).name}, "
        f"{mujoco.mjtIntegrator(m.opt.integrator).name}, {mujoco.mjtJacobian(m.opt.jacobian).name}, "
        f"timestep={m.opt.timestep}"
    )


def lean_of(sim: Simulation, qpos: np.ndarray) -> float:
    """The rear-frame roll of a configuration (``sim.lean()`` at ``qpos``)."""
    sim.data.qpos[:] = qpos
    sim.forward()
    return sim.lean()


def c_reference(sim: Simulation, state: np.ndarray, steps: int) -> dict[str, Any]:
    """C MuJoCo, ``sim.step(1)`` repeated: the sampled qpos and lean, and the step rate."""
    sim.set_state(state)
    qpos, lean = [sim.data.qpos.copy()], [sim.lean()]
    t0 = time.perf_counter()
    for k in range(1, steps + 1):
        sim.step(1)
        if k % SAMPLE == 0 or k == steps:
            qpos.append(sim.data.qpos.copy())
            lean.append(sim.lean())
    elapsed = time.perf_counter() - t0
    sim.set_state(state)
    return {"qpos": np.array(qpos), "lean": np.array(lean), "rate": steps / elapsed}


def compare(sim: Simulation, ref: dict[str, Any], qpos: np.ndarray) -> tuple[float, float]:
    """max |qpos - qpos_C| and max |lean - lean_C| over the samples (``qpos``: samples × nq)."""
    dq = float(np.max(np.abs(qpos - ref["qpos"])))
    lean = np.array([lean_of(sim, q) for q in qpos])
    return dq, float(np.max(np.abs(lean - ref["lean"])))


def run_mjwarp(
    mjw: ModuleType,
    wp: ModuleType,
    device: str,
    sim: Simulation,
    ref: dict[str, Any],
    steps: int,
    nworld: int,
) -> dict[str, Any]:
    """``mujoco_warp.step`` for ``nworld`` copies of the start state."""
    m, d0 = sim.model, sim.data
    out: dict[str, Any] = {}
    with wp.ScopedDevice(device):
        t0 = time.perf_counter()
        mw = mjw.put_model(m)
        out["put_model_s"] = time.perf_counter() - t0
        warm = mjw.put_data(m, d0, nworld=nworld)
        t0 = time.perf_counter()
        mjw.step(mw, warm)  # compiles (or loads from the kernel cache) every kernel of a step
        wp.synchronize()
        out["first_step_s"] = time.perf_counter() - t0
        for _ in range(4):
            mjw.step(mw, warm)
        wp.synchronize()
        del warm
        d = mjw.put_data(m, d0, nworld=nworld)
        samples = [d.qpos.numpy().copy()]
        elapsed = 0.0
        t0 = time.perf_counter()
        for k in range(1, steps + 1):
            mjw.step(mw, d)
            if k % SAMPLE == 0 or k == steps:
                wp.synchronize()
                elapsed += time.perf_counter() - t0
                samples.append(d.qpos.numpy().copy())
                t0 = time.perf_counter()
    qpos = np.array(samples)  # samples × nworld × nq
    out["rate"] = steps / elapsed
    out["world_rate"] = steps * nworld / elapsed
    out["finite"] = bool(np.isfinite(qpos).all())
    out["dq"], out["dlean"] = compare(sim, ref, qpos[:, 0, :])
    out["dq_all"] = float(np.max(np.abs(qpos - ref["qpos"][:, None, :])))
    out["spread"] = float(np.max(np.abs(qpos - qpos[:, :1, :])))
    return out


def run_mjx_warp(sim: Simulation, ref: dict[str, Any], steps: int) -> dict[str, Any]:
    """MJX with ``impl="warp"``: a jitted ``mjx.step`` called ``steps`` times."""
    import jax
    from mujoco import mjx

    out: dict[str, Any] = {"jax_devices": ", ".join(str(x) for x in jax.devices())}
    mx = mjx.put_model(sim.model, impl="warp")
    dx = mjx.put_data(sim.model, sim.data, impl="warp")
    step = jax.jit(mjx.step)
    t0 = time.perf_counter()
    jax.block_until_ready(step(mx, dx))
    out["first_step_s"] = time.perf_counter() - t0
    samples = [np.asarray(dx.qpos).copy()]
    elapsed = 0.0
    t0 = time.perf_counter()
    for k in range(1, steps + 1):
        dx = step(mx, dx)
        if k % SAMPLE == 0 or k == steps:
            jax.block_until_ready(dx)
            elapsed += time.perf_counter() - t0
            samples.append(np.asarray(dx.qpos).copy())
            t0 = time.perf_counter()
    qpos = np.array(samples)
    out["rate"] = steps / elapsed
    out["finite"] = bool(np.isfinite(qpos).all())
    out["dq"], out["dlean"] = compare(sim, ref, qpos)
    return out


def check_model(
    label: str,
    make: Callable[[], Simulation],
    mjw: ModuleType | None,
    wp: ModuleType | None,
    device: str | None,
    steps: int,
    nworlds: list[int],
    mjx_steps: int,
) -> list[str]:
    lines = [f"## {label}", ""]
    try:
        sim = make()
        sim.set_upright(START)
        state = sim.get_state()
        lines.append(f"- model: {model_summary(sim.model)}")
    except Exception as exc:
        return [*lines, f"- building the model failed: `{describe(exc)}`", ""]
    ref = c_reference(sim, state, steps)
    lines.append(
        f"- C `mj_step` (`sim.step(1)` × {steps}): {ref['rate']:.0f} steps/s, "
        f"lean {ref['lean'][0]:+.5f} → {ref['lean'][-1]:+.5f} rad"
    )
    if mjw is None or wp is None or device is None:
        lines += ["- mujoco_warp: not installed / not usable — nothing tried", ""]
        return lines
    lines += [
        "",
        "| backend | nworld | result | max \\|Δqpos\\| (world 0) | max \\|Δlean\\| [rad] "
        "| max \\|Δqpos\\| all worlds | world spread | steps/s | world-steps/s | first step [s] |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for n in nworlds:
        sim.set_state(state)
        try:
            r = run_mjwarp(mjw, wp, device, sim, ref, steps, n)
            ok = "ok" if r["finite"] else "NON-FINITE"
            lines.append(
                f"| mujoco_warp on `{device}` | {n} | {ok} | {r['dq']:.2e} | {r['dlean']:.2e} | "
                f"{r['dq_all']:.2e} | {r['spread']:.1e} | {r['rate']:.1f} | {r['world_rate']:.0f} | "
                f"{r['first_step_s']:.2f} |"
            )
        except Exception as exc:
            lines.append(f"| mujoco_warp on `{device}` | {n} | FAILED: `{describe(exc)}` | | | | | | | |")
    sim.set_state(state)
    if mjx_steps > 0:
        try:
            mref = ref if mjx_steps == steps else c_reference(sim, state, mjx_steps)
            r = run_mjx_warp(sim, mref, mjx_steps)
            ok = "ok" if r["finite"] else "NON-FINITE"
            lines.append(
                f'| `mjx.put_model(impl="warp")` + jit `mjx.step` (jax: {r["jax_devices"]}) | 1 | {ok} | '
                f"{r['dq']:.2e} | {r['dlean']:.2e} | | | {r['rate']:.1f} | {r['rate']:.1f} | "
                f"{r['first_step_s']:.2f} |"
            )
        except Exception as exc:
            lines.append(f'| `mjx.put_model(impl="warp")` | 1 | FAILED: `{describe(exc)}` | | | | | | | |')
    lines.append("")
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("docs/results/mujoco_warp.md"))
    parser.add_argument("--steps", type=int, default=2000, help="steps per run (default 2000)")
    parser.add_argument("--nworld", type=int, nargs="+", default=[1, 64, 1024], help="batch sizes")
    parser.add_argument("--mjx-steps", type=int, default=2000, help="steps of the MJX warp run (0: skip)")
    args = parser.parse_args(argv)

    wp, wp_err = try_import("warp")
    mjw, mjw_err = try_import("mujoco_warp") if wp is not None else (None, "warp not importable")
    devices: list[str] = []
    device: str | None = None
    init_err = ""
    if wp is not None:
        try:
            wp.config.quiet = True
            wp.init()
            devices = [f"`{d}` ({getattr(d, 'name', '')})" for d in wp.get_devices()]
            device = str(wp.get_device())
        except Exception as exc:
            init_err = describe(exc)
    cuda = "warp not initialized"
    if wp is not None and not init_err:
        cuda = f"CUDA available: {wp.is_cuda_available()}, {wp.get_cuda_device_count()} CUDA device(s)"

    lines = [
        "# MuJoCo Warp check",
        "",
        f"Written by `scripts/checks/warp_check.py` ({time.strftime('%Y-%m-%d %H:%M')}, "
        f"{'a virtual environment' if sys.prefix != sys.base_prefix else 'the system Python'}, "
        f"Python {platform.python_version()}, {platform.machine()}).",
        "",
        "Tried: `wp.init()`; `mujoco_warp.put_model` / `put_data(nworld=…)` / `step` under "
        '`wp.ScopedDevice(<default device>)`; MJX `put_model(..., impl="warp")` + `jax.jit(mjx.step)`. '
        f"Each run: {args.steps} steps from `UprightState(speed=5.0, lean_rate=0.5)`, compared every "
        f"{SAMPLE} steps with C `mj_step` (`sim.step(1)`); lean = `sim.lean()` (rear-frame roll) at the "
        "warp qpos.  Δ are warp − C (warp computes in float32, C in float64).",
        "",
        f"- mujoco {mujoco.__version__}; mujoco-warp {version('mujoco-warp')}; "
        f"warp-lang {version('warp-lang')}; jax {version('jax')}; mujoco-mjx {version('mujoco-mjx')}",
        f"- warp devices: {', '.join(devices) or 'none'}; default: {f'`{device}`' if device else 'none'}; "
        + cuda,
    ]
    if wp is None:
        lines.append(f"- warp: **not installed** (`{wp_err}`); install: {INSTALL}")
    elif mjw is None:
        lines.append(f"- mujoco_warp: **not installed** (`{mjw_err}`); install: {INSTALL}")
    if init_err:
        lines.append(f"- `wp.init()` failed: `{init_err}`")
        mjw = None
    lines += [
        "- not tried: the exact mode and the tilt torque, whose constraints run in bikesim's native "
        "`mjcb_control` callback (C, CPU), which MuJoCo Warp does not call",
        "",
    ]
    for label, make in MODELS.items():
        lines += check_model(label, make, mjw, wp, device, args.steps, args.nworld, args.mjx_steps)

    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("\n".join(lines).rstrip() + "\n")
    print("\n".join(lines))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
