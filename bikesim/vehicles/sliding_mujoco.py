"""The §V sliding-onset experiment on the MuJoCo vehicles: a compiled vehicle's single-track
parameters, its tyre contact forces, and the slowly accelerated circle
(``scripts/studies/sliding_onset.py`` compares it with the closed form of
:mod:`bikesim.vehicles.sliding` and the model of :mod:`bikesim.vehicles.sliding_sim`)."""

from __future__ import annotations

import math
import time

import mujoco
import numpy as np
from numpy.typing import NDArray

from bikesim.vehicles import sliding as sl
from bikesim.vehicles.kinematics import ackermann_for_steer
from bikesim.vehicles.names import CHASSIS
from bikesim.vehicles.parameters import VehicleParameters
from bikesim.vehicles.sim import VehicleSimulation

FloatArray = NDArray[np.float64]


def single_track_of(sim: VehicleSimulation) -> sl.SingleTrackParameters:
    """m, I (vertical axis through the centre of mass), a, b of the compiled MuJoCo vehicle.

    Read at the set-up state (chassis at the origin, yaw 0): world x is the chassis x.
    """
    m, d = sim.model, sim.data
    mujoco.mj_forward(m, d)
    bodies = range(1, m.nbody)
    mass = float(sum(m.body_mass[b] for b in bodies))
    com = sum(m.body_mass[b] * d.xipos[b] for b in bodies) / mass
    yaw_inertia = 0.0
    for b in bodies:
        R = d.ximat[b].reshape(3, 3)
        inertia = R @ np.diag(m.body_inertia[b]) @ R.T
        dx, dy = d.xipos[b][0] - com[0], d.xipos[b][1] - com[1]
        yaw_inertia += float(inertia[2, 2] + m.body_mass[b] * (dx * dx + dy * dy))
    x_com = float(com[0] - d.xpos[m.body(CHASSIS).id][0])  # ahead of the rear axle centre
    return sl.SingleTrackParameters(
        mass=mass,
        yaw_inertia=yaw_inertia,
        a=sim.params.wheelbase - x_com,
        b=x_com,
        friction=sim.params.friction,
        g=float(-m.opt.gravity[2]),
    )


def steer_inputs(params: VehicleParameters, steer: float) -> list[float]:
    """The steer inputs of a single-track steer angle: the three-wheeler's front wheel, or the
    car's two front wheels at the Ackermann angles of that centre-line angle."""
    if params.kind == "three-wheeler":
        return [steer]
    if params.kind == "car":
        return list(ackermann_for_steer(params.wheelbase, params.track, steer))
    raise ValueError(f"kind: the onset comparison takes 'three-wheeler' or 'car', got {params.kind!r}")


def com_height(sim: VehicleSimulation) -> float:
    """Height of the whole vehicle's centre of mass above the floor [m], at the set-up state."""
    m, d = sim.model, sim.data
    mujoco.mj_forward(m, d)
    masses = m.body_mass[1:]
    return float(masses @ d.xipos[1:, 2] / masses.sum())


def run_mujoco(
    params: VehicleParameters, steer: float, speed0: float, drive: float, t_end: float, sample_dt: float
) -> dict[str, FloatArray]:
    """Circle at ``steer`` from rolling at ``speed0``, rear drive force ``drive`` [N] (both wheels)."""
    sim = VehicleSimulation(params)
    sim.set_state(speed0, steer_inputs(params, steer))
    sim.set_drive_torque(0.5 * drive * params.wheel_radius)
    n = max(1, round(sample_dt / sim.timestep))
    names = params.wheel_names
    front = [i for i, w in enumerate(names) if w.startswith("front")]
    rear = [i for i, w in enumerate(names) if w.startswith("rear")]
    rows = []
    start = time.perf_counter()
    while sim.time < t_end:
        sim.step(n)
        vx, vy, r = sim.chassis_velocity()
        lateral = sim.wheel_slip_velocities()[:, 0]
        normal, tangential = contact_forces(sim)
        use = [
            float(tangential[k].sum() / (params.friction * normal[k].sum())) if normal[k].sum() > 0 else 1.0
            for k in (front, rear)
        ]
        height = float(sim.data.xpos[sim.model.body(CHASSIS).id][2])
        rows.append(
            (
                sim.time,
                vx,
                vy,
                r,
                lateral[front].mean(),
                lateral[rear].mean(),
                *use,
                float(np.min(normal)),
                height,
            )
        )
    a = np.array(rows)
    keys = (
        "t",
        "u",
        "v_origin",
        "r",
        "slip_front",
        "slip_rear",
        "use_front",
        "use_rear",
        "min_load",
        "height",
    )
    out = {k: a[:, i] for i, k in enumerate(keys)}
    out["wall_s"] = np.array(time.perf_counter() - start)
    return out


def contact_forces(sim: VehicleSimulation) -> tuple[FloatArray, FloatArray]:
    """Normal force and magnitude of the friction force of the ground on each wheel [N]
    (:attr:`VehicleParameters.wheel_names` order), from ``mj_contactForce``."""
    m, d = sim.model, sim.data
    sim.forward()
    tyres = {m.geom(f"{w}_tyre").id: i for i, w in enumerate(sim.params.wheel_names)}
    normal, tangential = np.zeros(len(tyres)), np.zeros(len(tyres))
    force = np.zeros(6)
    for i in range(d.ncon):
        con = d.contact[i]
        for geom in (con.geom1, con.geom2):
            if geom in tyres:
                mujoco.mj_contactForce(m, d, i, force)
                normal[tyres[geom]] += force[0]
                tangential[tyres[geom]] += math.hypot(force[1], force[2])
    return normal, tangential
