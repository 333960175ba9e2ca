"""The simulated vehicles: MuJoCo model and data, planar accessors in the paper's axes.

:class:`VehicleSimulation` owns one ``MjModel``/``MjData`` pair built from a
:class:`~bikesim.vehicles.parameters.VehicleParameters` and exposes the vehicle's planar
motion in the conventions of :mod:`bikesim.vehicles.kinematics` (x forward, y right,
z down; yaw and steer positive to the right), so that every measured quantity can be
put beside its closed form.

Contact mode
------------
Only ``fast``: MuJoCo's soft contacts with the bicycle's tuned settings
(:class:`~bikesim.vehicles.model.VehicleOptions`).  The bicycle's ``exact`` mode enforces
knife-edge rolling constraints by solving ``(J M⁻¹ Jᵀ) λ = …``, which needs the 3 rows per
wheel to be independent.  A rigid chassis on more than two wheels breaks that rule: the
normal rows outnumber the chassis's three out-of-plane freedoms (4 rows for the
four-wheelers), two wheels on one axle have identical lateral rows (every kind here), and
parallel steering makes the lateral rows inconsistent.  ``mode="exact"`` therefore
computes the rank of the constraint matrix and raises
:class:`~bikesim.parameters.ParameterError` with it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import mujoco
import numpy as np
from numpy.typing import NDArray

from bikesim.conventions import (
    body_rate_from_yaw_roll_pitch_rates,
    point_from_mujoco,
    point_to_mujoco,
    quat_from_yaw_roll_pitch,
    yaw_roll_pitch_from_matrix,
    yaw_roll_pitch_rates,
)
from bikesim.parameters import ParameterError
from bikesim.sim.modes import check_mode
from bikesim.sim.physics import Physics, SimulationDiverged
from bikesim.vehicles.kinematics import (
    Wheel,
    contact_velocities,
    instant_centre,
    wheel_speeds,
)
from bikesim.vehicles.model import VehicleOptions, build_vehicle_scene_spec, build_wheel_rig_spec
from bikesim.vehicles.names import (
    CHASSIS,
    WHEEL_RIG,
    drive_motor,
    spin_joint,
    steer_actuator,
    steer_joint,
    tyre_geom,
    wheel_body,
)
from bikesim.vehicles.parameters import VehicleParameters

__all__ = [
    "SimulationDiverged",
    "VehicleSimulation",
    "WheelRig",
    "knife_edge_rank",
    "zero_velocity_point",
]

FloatArray = NDArray[np.float64]

#: Motion counts as straight when the zero-velocity point is farther than this many wheelbases
#: (round-off leaves |ψ̇| ~ 1e-16 rad/s on a straight run).
STRAIGHT = 1e9


def zero_velocity_point(
    vx: float, vy: float, yaw_rate: float, wheelbase: float
) -> tuple[float, float] | None:
    if abs(yaw_rate) * STRAIGHT * wheelbase <= math.hypot(vx, vy):
        return None
    return -vy / yaw_rate, vx / yaw_rate


class VehicleSimulation(Physics):
    """A MuJoCo vehicle built from ``params`` (fast contact mode).

    Parameters
    ----------
    params:
        The vehicle.
    mode:
        ``"fast"`` (MuJoCo soft contacts).  ``"exact"`` raises
        :class:`~bikesim.parameters.ParameterError` (see the module docstring): the
        knife-edge constraint matrix of a rigid multi-wheel chassis is rank deficient.
    options:
        Model and contact settings; defaults are the bicycle's tuned fast-mode values.
    """

    def __init__(
        self, params: VehicleParameters, mode: str = "fast", options: VehicleOptions | None = None
    ) -> None:
        self.mode = check_mode(mode)
        self.params = params
        self.options = options or VehicleOptions()
        super().__init__(build_vehicle_scene_spec(params, self.options).compile())
        m = self.model
        self._chassis = m.body(CHASSIS).id
        self._free_q = int(m.jnt_qposadr[m.joint(CHASSIS).id])
        self._free_v = int(m.jnt_dofadr[m.joint(CHASSIS).id])
        self._wheel_bodies = [m.body(wheel_body(w)).id for w in params.wheel_names]
        self._spin_q = [int(m.jnt_qposadr[m.joint(spin_joint(w)).id]) for w in params.wheel_names]
        self._spin_v = [int(m.jnt_dofadr[m.joint(spin_joint(w)).id]) for w in params.wheel_names]
        self._steer_q = [int(m.jnt_qposadr[m.joint(steer_joint(s)).id]) for s in params.steer_names]
        self._steer_v = [int(m.jnt_dofadr[m.joint(steer_joint(s)).id]) for s in params.steer_names]
        self._steer_act = [m.actuator(steer_actuator(s)).id for s in params.steer_names]
        self._drive_act = [m.actuator(drive_motor(w)).id for w in params.driven_wheels]
        self._tyres = {m.geom(tyre_geom(w)).id: i for i, w in enumerate(params.wheel_names)}
        self.set_state(0.0, None)
        if mode == "exact":
            rows, rank = 3 * len(params.wheel_names), knife_edge_rank(m, self.data)
            raise ParameterError(
                f"mode: 'exact' needs a full-rank knife-edge constraint matrix (3 independent rows per "
                f"wheel); the {params.kind} has {rows} rows of rank {rank} (a rigid chassis: more normal "
                "rows than out-of-plane freedoms, identical lateral rows on a shared axle); use mode 'fast'"
            )

    # -- inputs -------------------------------------------------------------------------

    def set_state(self, speed: float, steer_angles: Sequence[float] | None, yaw: float = 0.0) -> None:
        """Put the vehicle at the ground origin, heading ``yaw`` [rad], rolling without slip.

        ``speed`` is the forward velocity of the chassis origin (the rear axle centre)
        [m/s]; ``steer_angles`` follow :attr:`VehicleParameters.steer_names` [rad] (None:
        zero) and also become the steer servos' targets.  The chassis turns about the
        closed-form instant centre of the wheel axes (the least-squares point when the
        axes do not meet, e.g. parallel steering) and every wheel spins at the rate that
        rolls its contact point along its heading.  Drive torques are set to zero.
        """
        if not math.isfinite(speed):
            raise ParameterError(f"speed: must be finite, got {speed!r}")
        if not math.isfinite(yaw):
            raise ParameterError(f"yaw: must be finite, got {yaw!r}")
        p, m, d = self.params, self.model, self.data
        wheels = p.wheels(steer_angles)
        angles = self._steer_inputs(steer_angles)
        centre = instant_centre(wheels)
        if centre.point is None:  # all axes parallel: translate along the common heading
            heading = wheels[0].heading
            yaw_rate, v = 0.0, (speed, speed * heading[1] / heading[0])
            contacts = contact_velocities(wheels, v, 0.0)
            rolling = np.array([w.heading @ c for w, c in zip(wheels, contacts, strict=True)])
        else:
            ix, iy = (float(c) for c in centre.point)
            if abs(iy) < 1e-9 * p.wheelbase:
                raise ParameterError(
                    "steer_angles: the instant centre lies on the chassis x axis, where the forward "
                    "speed of the rear axle centre cannot set the yaw rate"
                )
            yaw_rate = speed / iy
            v = (speed, -yaw_rate * ix)
            rolling = wheel_speeds(wheels, (ix, iy), yaw_rate)
        mujoco.mj_resetData(m, d)
        fq, fv = self._free_q, self._free_v
        d.qpos[fq : fq + 3] = point_to_mujoco(0.0, 0.0, -p.wheel_radius)
        d.qpos[fq + 3 : fq + 7] = quat_from_yaw_roll_pitch(yaw, 0.0, 0.0)
        c, s = math.cos(yaw), math.sin(yaw)
        d.qvel[fv : fv + 3] = point_to_mujoco(c * v[0] - s * v[1], s * v[0] + c * v[1], 0.0)
        d.qvel[fv + 3 : fv + 6] = body_rate_from_yaw_roll_pitch_rates((yaw, 0.0, 0.0), (yaw_rate, 0.0, 0.0))
        for q, a in zip(self._steer_q, angles, strict=True):
            d.qpos[q] = a
        for act, a in zip(self._steer_act, angles, strict=True):
            d.ctrl[act] = a
        for dof, speed_i in zip(self._spin_v, rolling, strict=True):
            d.qvel[dof] = speed_i / p.wheel_radius
        self.forward()

    def _steer_inputs(self, steer_angles: Sequence[float] | None) -> tuple[float, ...]:
        n = len(self.params.steer_names)
        if steer_angles is None:
            return (0.0,) * n
        self.params.wheels(steer_angles)  # validates count and range
        return tuple(float(a) for a in steer_angles)

    def set_steer(self, angles: Sequence[float]) -> None:
        """Targets of the steer position servos [rad], :attr:`VehicleParameters.steer_names` order."""
        for act, a in zip(self._steer_act, self._steer_inputs(angles), strict=True):
            self.data.ctrl[act] = a

    def set_drive_torque(self, torque: float) -> None:
        """The same torque [N m] on every driven wheel (an open differential); positive drives forward."""
        limit = self.options.drive_torque_limit
        if not (math.isfinite(torque) and abs(torque) <= limit):
            raise ParameterError(f"torque: must be finite with |torque| <= {limit!r} N m, got {torque!r}")
        for act in self._drive_act:
            self.data.ctrl[act] = torque

    # -- planar accessors (paper axes) ----------------------------------------------------

    def chassis_pose(self) -> tuple[float, float, float]:
        """(x, y, ψ) of the chassis origin in the ground frame [m, m, rad]."""
        self._sync()
        x, y, _ = point_from_mujoco(*self.data.xpos[self._chassis])
        psi = yaw_roll_pitch_from_matrix(self.data.xmat[self._chassis])[0]
        return float(x), float(y), float(psi)

    def chassis_velocity(self) -> tuple[float, float, float]:
        """(vx, vy, ψ̇) of the chassis origin in the chassis (heading) frame [m/s, m/s, rad/s]."""
        self._sync()
        d, fv = self.data, self._free_v
        angles = yaw_roll_pitch_from_matrix(d.xmat[self._chassis])
        gx, gy, _ = point_from_mujoco(*d.qvel[fv : fv + 3])
        c, s = math.cos(angles[0]), math.sin(angles[0])
        yaw_rate = yaw_roll_pitch_rates(angles, d.qvel[fv + 3 : fv + 6])[0]
        return float(c * gx + s * gy), float(-s * gx + c * gy), float(yaw_rate)

    def instant_centre(self) -> tuple[float, float] | None:
        """The chassis's point of zero velocity (x, y) in the chassis frame [m], from
        :meth:`chassis_velocity`: ``(−vy/ψ̇, vx/ψ̇)``; None for straight motion (the point
        farther than :data:`STRAIGHT` wheelbases)."""
        return zero_velocity_point(*self.chassis_velocity(), self.params.wheelbase)

    def steer_angles(self) -> FloatArray:
        """Measured steer joint angles [rad], :attr:`VehicleParameters.steer_names` order."""
        return np.array([self.data.qpos[q] for q in self._steer_q])

    def wheels(self) -> list[Wheel]:
        """The wheel layout at the measured steer angles (for the closed-form kinematics)."""
        return self.params.wheels(self.steer_angles())

    def wheel_rolling_speeds(self) -> FloatArray:
        """Each wheel's spin rate × its rolling radius |:meth:`contact_arms`| (the wheel
        radius less half the ~4 µm tyre penetration) [m/s], :attr:`VehicleParameters.wheel_names`
        order: the speed at which the wheel would carry its contact point without slip."""
        spin = np.array([self.data.qvel[v] for v in self._spin_v])
        return spin * np.linalg.norm(self.contact_arms(), axis=1)

    def wheel_slip_velocities(self) -> FloatArray:
        """Velocity of each wheel's material point at the ground, (lateral, longitudinal) in
        the wheel's ground frame [m/s], shape (n, 2); lateral positive to the wheel's right,
        as :func:`~bikesim.vehicles.kinematics.slip_velocities`.

        The point (:meth:`contact_arms`) lies on the line from the wheel centre to its
        lowest rim point, midway between the rim and the floor: MuJoCo's contact position
        when the contact is active, and defined also in the steps where it is not (a
        sliding soft contact chatters, see ``docs/vehicles.md``).
        """
        self._sync()
        m, d = self.model, self.data
        _, _, psi = self.chassis_pose()
        c, s = math.cos(psi), math.sin(psi)
        wheels = self.wheels()
        out = np.zeros((len(wheels), 2))
        vel = np.zeros(6)
        for k, (body, arm) in enumerate(zip(self._wheel_bodies, self.contact_arms(), strict=True)):
            mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_BODY, body, vel, 0)
            # vel = [angular, linear] at the body origin, world axes (MuJoCo).
            v = vel[3:6] + np.cross(vel[0:3], arm)
            gx, gy, _ = point_from_mujoco(*v)
            local = np.array([c * gx + s * gy, -s * gx + c * gy])
            out[k] = (wheels[k].axis @ local, wheels[k].heading @ local)
        return out

    def contact_arms(self) -> FloatArray:
        """(n, 3) from each wheel centre to its contact point, world axes (MuJoCo) [m].

        Along the unit vector u from the centre to the lowest rim point, at the mean of the
        rim (distance r) and the floor (distance c_z / −u_z): MuJoCo puts an ellipsoid–plane
        contact midway through the penetration.
        """
        self._sync()
        d, r = self.data, self.params.wheel_radius
        out = np.zeros((len(self._wheel_bodies), 3))
        up = np.array([0.0, 0.0, 1.0])
        for k, body in enumerate(self._wheel_bodies):
            axle = d.xmat[body].reshape(3, 3)[:, 1]
            down = axle[2] * axle - up
            u = down / np.linalg.norm(down)
            out[k] = 0.5 * (r + d.xpos[body][2] / -u[2]) * u
        return out

    def wheel_slip_speeds(self) -> FloatArray:
        """Horizontal speed of each wheel's material point at its contact [m/s], shape (n,)."""
        slip = self.wheel_slip_velocities()
        return np.hypot(slip[:, 0], slip[:, 1])

    def wheel_loads(self) -> FloatArray:
        """Normal force of the ground on each wheel [N], shape (n,); zero without contact."""
        self._sync()
        m, d = self.model, self.data
        out = np.zeros(len(self.params.wheel_names))
        force = np.zeros(6)
        for i in range(d.ncon):
            con = d.contact[i]
            for geom in (con.geom1, con.geom2):
                if geom in self._tyres:
                    mujoco.mj_contactForce(m, d, i, force)
                    out[self._tyres[geom]] += force[0]
        return out

    def friction_power(self) -> float:
        """Power dissipated by the tyre–floor friction forces [W]: −Σ F_t · v_t over the
        active contacts, with F_t the tangential force on the wheel and v_t the velocity of
        its material point at MuJoCo's contact position (≥ 0 for Coulomb friction)."""
        self._sync()
        m, d = self.model, self.data
        force, vel = np.zeros(6), np.zeros(6)
        power = 0.0
        for i in range(d.ncon):
            con = d.contact[i]
            if con.geom2 in self._tyres:
                geom, sign = con.geom2, 1.0  # the frame's normal points from geom1 to geom2
            elif con.geom1 in self._tyres:
                geom, sign = con.geom1, -1.0
            else:
                continue
            body = self._wheel_bodies[self._tyres[geom]]
            mujoco.mj_contactForce(m, d, i, force)
            frame = con.frame.reshape(3, 3)  # rows: normal, first and second tangent
            tangential = sign * (frame[1:].T @ force[1:3])
            mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_BODY, body, vel, 0)
            v = vel[3:6] + np.cross(vel[0:3], con.pos - d.xpos[body])
            power -= float(tangential @ v)
        return power

    def kinetic_energy(self) -> float:
        """Kinetic energy of the whole vehicle [J]."""
        self._sync()
        mujoco.mj_energyVel(self.model, self.data)
        return float(self.data.energy[1])

    def potential_energy(self) -> float:
        """Gravitational potential energy [J], zero with every body at the floor's height."""
        self._sync()
        mujoco.mj_energyPos(self.model, self.data)
        return float(self.data.energy[0])


class WheelRig(Physics):
    """One vehicle wheel rolling on the floor, kept upright by an ideal guide
    (:func:`~bikesim.vehicles.model.build_wheel_rig_spec`): seed §VI.C's lone wheel."""

    def __init__(self, params: VehicleParameters, options: VehicleOptions | None = None) -> None:
        self.params = params
        self.options = options or VehicleOptions()
        super().__init__(build_wheel_rig_spec(params, self.options).compile())
        m = self.model
        self._x = int(m.jnt_dofadr[m.joint("rig_x").id])
        self._spin = int(m.jnt_dofadr[m.joint(spin_joint(WHEEL_RIG)).id])
        self._z = int(m.jnt_qposadr[m.joint("rig_z").id])

    def set_state(self, speed: float) -> None:
        """At the origin, heading +x, rolling at ``speed`` [m/s] without slip (wheel centre at height r)."""
        if not math.isfinite(speed):
            raise ParameterError(f"speed: must be finite, got {speed!r}")
        mujoco.mj_resetData(self.model, self.data)
        self.data.qvel[self._x] = speed
        self.data.qvel[self._spin] = speed / self.params.wheel_radius
        self.forward()

    def forward_speed(self) -> float:
        """Velocity of the wheel centre along x [m/s]."""
        return float(self.data.qvel[self._x])

    def kinetic_energy(self) -> float:
        """Kinetic energy [J] (translation, spin and yaw of the wheel)."""
        self.forward()
        mujoco.mj_energyVel(self.model, self.data)
        return float(self.data.energy[1])


def knife_edge_rank(model: mujoco.MjModel, data: mujoco.MjData) -> int:
    """Rank of the knife-edge rolling constraint matrix of a vehicle (3 rows per tyre:
    the point Jacobian of each wheel at the lowest point of its rim) at the current state."""
    rows = []
    jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    for g in range(model.ngeom):
        if model.geom_type[g] != mujoco.mjtGeom.mjGEOM_ELLIPSOID:
            continue
        body = int(model.geom_bodyid[g])
        point = data.xpos[body] - np.array([0.0, 0.0, float(model.geom_size[g][0])])
        mujoco.mj_jac(model, data, jacp, jacr, point, body)
        rows.append(jacp.copy())
    return int(np.linalg.matrix_rank(np.vstack(rows), tol=1e-9))
