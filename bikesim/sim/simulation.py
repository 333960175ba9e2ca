"""The simulated bicycle: MuJoCo model and data, two contact modes, physical accessors.

:class:`Simulation` owns one ``MjModel``/``MjData`` pair built from a parameter
set, steps it in one of the two contact modes of :mod:`bikesim.sim.modes` behind one
interface, and exposes the bicycle's physical quantities (lean, steer, speed, contact
slip, energy) in the Meijaard conventions of :mod:`bikesim.conventions`.
:meth:`Simulation.run` samples a run from the current state until a duration or a fall,
as :meth:`bikesim.reference.simulate.ReferenceSimulator.run` does for the reference.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from bikesim.conventions import (
    WHEEL_ANGLE_SIGN,
    body_rate_from_yaw_roll_pitch_rates,
    mujoco_free_joint_state,
    point_from_mujoco,
    quat_from_yaw_roll_pitch,
    yaw_roll_pitch_from_matrix,
    yaw_roll_pitch_rates,
)
from bikesim.model import ModelOptions, build_scene_spec, names
from bikesim.parameters import BENCHMARK, ParameterError, WhippleParameters
from bikesim.sim.modes import DEFAULT_MODE, check_mode
from bikesim.sim.native import install_knife_edge_callback
from bikesim.sim.physics import Physics
from bikesim.sim.rolling import KnifeEdgeConstraints
from bikesim.states import UprightState

FloatArray = NDArray[np.float64]

#: Name of the custom numeric that switches the knife-edge callback on for a model.
KNIFE_EDGE_NUMERIC = "bikesim_knife_edge"
_EXACT_INTEGRATORS = {
    "rk4": mujoco.mjtIntegrator.mjINT_RK4,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
}
#: An interval may miss a whole number of timesteps (or of control periods) by this
#: fraction of itself (round-off).
INTERVAL_TOL = 1e-9

# qvel layout: free joint (3 world-frame linear, 3 body-frame angular), then hinges.
_VX, _VY, _VZ, _WX, _WY, _WZ = range(6)


def steps_per(interval: float, unit: float, name: str, unit_name: str = "timestep") -> int:
    """How many ``unit`` [s] make up ``interval`` [s]: a whole number >= 1, else
    :class:`~bikesim.parameters.ParameterError` naming ``name``."""
    steps = round(interval / unit)
    if steps < 1 or abs(steps * unit - interval) > INTERVAL_TOL * interval:
        raise ParameterError(f"{name}: {interval!r} s is not a multiple of the {unit_name} {unit!r} s")
    return steps


#: A quantity sampled by :meth:`Simulation.run`: a function of the simulation (a number or an array).
Measure = Callable[["Simulation"], "float | ArrayLike"]
#: A controller called by :meth:`Simulation.run` at the start of every control period with
#: the simulation and the period's start time ``k × period`` [s]; it sets ``data.ctrl``.
Control = Callable[["Simulation", float], None]


@dataclass(frozen=True)
class SimulationRun:
    """A MuJoCo run sampled at ``t`` (:meth:`Simulation.run`); angles in rad, Meijaard signs."""

    t: FloatArray
    """Sample times k × sample [s] from the start of the run (index 0: the start)."""
    lean: FloatArray
    steer: FloatArray
    yaw: FloatArray
    """Heading ψ, continuous (not wrapped to (−π, π], as the reference's)."""
    speed: FloatArray
    """v = r_R × rear wheel spin rate [m/s]."""
    energy: FloatArray
    """Kinetic + gravitational potential energy [J]."""
    measured: dict[str, FloatArray] = field(default_factory=dict)
    """The ``measure=`` quantities, one row per sample."""
    stopped: str | None = None
    """Why the run ended early (the fall limit was reached), or None."""
    stopped_at: float | None = None
    """Simulation time of the sample at which it stopped [s], or None."""


class Simulation(Physics):
    """A MuJoCo bicycle built from ``params``, stepped in ``mode`` ('fast' or 'exact').

    Parameters
    ----------
    params:
        The bicycle.
    mode:
        ``"fast"`` (MuJoCo soft contacts) or ``"exact"`` (knife-edge constraints).
    options:
        Model and contact settings; defaults are the tuned fast-mode values.
    baumgarte_timeconst:
        Exact mode: time constant of the constraint drift feedback [s];
        ``None`` = max(5 ms, 4 timesteps): well separated from the lean–steer modes.
    exact_integrator:
        Exact mode: ``"rk4"`` (default) or ``"implicitfast"`` (which
        ``mjd_transitionFD`` accepts).
    spec:
        The scene to simulate; default: the bicycle's (:func:`bikesim.model.build_scene_spec`
        of ``params`` and ``options``).  Any scene with the bicycle's named bodies, joints and
        tyres will do (:class:`~bikesim.sim.unmanned.UnmannedSimulation` passes the unmanned
        bicycle's); in the exact mode its ``connect`` equalities (loop closures) are enforced
        by the same callback as the rolling constraints, and MuJoCo's soft equalities and
        joint limits are disabled.
    """

    def __init__(
        self,
        params: WhippleParameters = BENCHMARK,
        mode: str = DEFAULT_MODE,
        options: ModelOptions | None = None,
        baumgarte_timeconst: float | None = None,
        exact_integrator: str = "rk4",
        *,
        spec: mujoco.MjSpec | None = None,
    ) -> None:
        self.params = params
        self.mode = check_mode(mode)
        self.options = options or ModelOptions()
        if mode == "exact" and exact_integrator not in _EXACT_INTEGRATORS:
            raise ParameterError(
                f"exact_integrator: must be one of {', '.join(_EXACT_INTEGRATORS)}, got {exact_integrator!r}"
            )
        if spec is None:
            spec = build_scene_spec(params, self.options)
        connects = [e for e in spec.equalities if e.type == mujoco.mjtEq.mjEQ_CONNECT]
        if mode == "exact":
            spec.add_numeric(name=KNIFE_EDGE_NUMERIC, size=7 + 8 * len(connects))
        super().__init__(spec.compile())
        m = self.model
        self._free_qpos = m.jnt_qposadr[m.joint(names.FREE_JOINT).id]
        self._steer_q = m.jnt_qposadr[m.joint(names.STEER).id]
        self._steer_v = m.jnt_dofadr[m.joint(names.STEER).id]
        self._rear_v = m.jnt_dofadr[m.joint(names.REAR_WHEEL_JOINT).id]
        self._rear_q = m.jnt_qposadr[m.joint(names.REAR_WHEEL_JOINT).id]
        self._front_q = m.jnt_qposadr[m.joint(names.FRONT_WHEEL_JOINT).id]
        self._front_v = m.jnt_dofadr[m.joint(names.FRONT_WHEEL_JOINT).id]
        self._rear_frame = m.body(names.REAR_FRAME).id
        self._rear_wheel_body = m.body(names.REAR_WHEEL).id
        self._tyre_geoms = {
            m.geom(g).id: int(m.geom(g).bodyid[0]) for g in (names.REAR_TYRE, names.FRONT_TYRE)
        }
        tau = baumgarte_timeconst if baumgarte_timeconst is not None else max(0.005, 4.0 * m.opt.timestep)
        loops = [
            (int(m.eq_obj1id[i]), m.eq_data[i][0:3].copy(), int(m.eq_obj2id[i]), m.eq_data[i][3:6].copy())
            for i in range(m.neq)
            if m.eq_type[i] == mujoco.mjtEq.mjEQ_CONNECT
        ]
        self.constraints = KnifeEdgeConstraints(m, tau, loops if mode == "exact" else ())
        if mode == "exact":
            m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
            if loops:
                # The loop closures join the rolling constraints in the callback's exact
                # solve; MuJoCo's own (soft) equality and its joint-limit rows would act
                # after it and break the exact constraints, so both are off: the
                # mechanism's joint ranges are then the controller's to respect.
                m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_EQUALITY | mujoco.mjtDisableBit.mjDSBL_LIMIT
            m.opt.integrator = _EXACT_INTEGRATORS[exact_integrator]
            bodies = self.constraints.bodies
            radii = self.constraints.radii
            layout = [2, tau, bodies[0], radii[0], bodies[1], radii[1], len(loops)]
            for body_a, anchor_a, body_b, anchor_b in loops:
                layout += [body_a, body_b, *anchor_a, *anchor_b]
            m.numeric(KNIFE_EDGE_NUMERIC).data[:] = layout
            install_knife_edge_callback()
        self.forward()

    def set_state(self, state: FloatArray) -> None:
        """Restore a state from :meth:`get_state` (:meth:`restore_state`)."""
        self.restore_state(state)

    # -- initial conditions ---------------------------------------------------------

    def set_upright(self, state: UprightState) -> None:
        """Put the bicycle at the origin, heading ``state.yaw``, on the knife-edge constraint manifold.

        Pitch and height follow from the holonomic constraints (both contact
        points on the ground), and the dependent velocities from the
        nonholonomic ones, given lean, steer, their rates and the speed.
        """
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        fq = self._free_qpos
        # Newton on (pitch, height) for the two contact heights (finite-difference Jacobian).
        pitch, z = 0.0, self.params.rR
        heights = self._contact_heights(state, pitch, z)
        for _ in range(30):
            jac = np.empty((2, 2))
            for j, (dp, dz) in enumerate(((1e-7, 0.0), (0.0, 1e-7))):
                jac[:, j] = (self._contact_heights(state, pitch + dp, z + dz) - heights) / 1e-7
            dpitch, dz = np.linalg.solve(jac, -heights)
            pitch, z = pitch + dpitch, z + dz
            heights = self._contact_heights(state, pitch, z)
            if np.max(np.abs(heights)) < 1e-14 or max(abs(dpitch), abs(dz)) < 1e-16:
                break
        if not np.max(np.abs(heights)) < 1e-12:
            raise ParameterError(
                f"state: no configuration with both wheels on the ground at lean {state.lean!r}, "
                f"steer {state.steer!r}"
            )
        d.qpos[fq + 0 : fq + 2] = 0.0
        # Velocities: u = (vx, vy, vz, ψ̇, φ̇, θ̇, ω_R, δ̇, ω_F); the free joint's
        # body rate is linear in the Euler rates.  Fix φ̇, δ̇, ω_R; solve J G u = 0.
        angles = (state.yaw, state.lean, pitch)
        G = np.zeros((m.nv, 9))
        G[0:3, 0:3] = np.eye(3)
        for k in range(3):
            rates = [0.0, 0.0, 0.0]
            rates[k] = 1.0
            G[3:6, 3 + k] = body_rate_from_yaw_roll_pitch_rates(angles, (rates[0], rates[1], rates[2]))
        G[self._rear_v, 6] = G[self._steer_v, 7] = G[self._front_v, 8] = 1.0
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        d.qvel[:] = 0.0
        self.constraints.evaluate(d)
        JG = self.constraints.J[:6] @ G  # the rolling rows; a mechanism starts at rest
        known = [4, 7, 6]
        unknown = [0, 1, 2, 3, 5, 8]
        u_known = np.array([state.lean_rate, state.steer_rate, state.speed / self.params.rR])
        u = np.zeros(9)
        u[known] = u_known
        u[unknown] = np.linalg.solve(JG[:, unknown], -JG[:, known] @ u_known)
        d.qvel[:] = G @ u
        self.forward()

    def set_meijaard_state(self, coordinates: FloatArray, rates: FloatArray, time: float = 0.0) -> None:
        """Set the state from the reference model's nine coordinates and their rates.

        ``coordinates`` = (X, Y, Z, ψ, φ, θ, δ, θ_R, θ_F) in the Meijaard frame with (X, Y, Z)
        the rear wheel centre (``bikesim.reference.nonlinear.COORDINATES[:9]``), ``rates``
        their time derivatives.  No constraint is solved: give a consistent state.
        """
        m, d = self.model, self.data
        c, r = np.asarray(coordinates, dtype=float), np.asarray(rates, dtype=float)
        mujoco.mj_resetData(m, d)
        fq = self._free_qpos
        qpos, qvel = mujoco_free_joint_state(c[0:3], (c[3], c[4], c[5]), r[0:3], (r[3], r[4], r[5]))
        d.qpos[fq : fq + 7] = qpos
        d.qvel[0:6] = qvel
        d.qpos[self._steer_q], d.qvel[self._steer_v] = c[6], r[6]
        for joint_q, joint_v, k in ((self._rear_q, self._rear_v, 7), (self._front_q, self._front_v, 8)):
            d.qpos[joint_q] = WHEEL_ANGLE_SIGN * c[k]
            d.qvel[joint_v] = WHEEL_ANGLE_SIGN * r[k]
        d.time = time
        self.forward()

    def _contact_heights(self, state: UprightState, pitch: float, z: float) -> FloatArray:
        self._set_pose(state.lean, state.steer, pitch, z, state.yaw)
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_comPos(self.model, self.data)
        self.constraints.evaluate(self.data)
        return self.constraints.heights.copy()

    def _set_pose(self, lean: float, steer: float, pitch: float, z: float, yaw: float = 0.0) -> None:
        fq = self._free_qpos
        self.data.qpos[fq + 2] = z
        self.data.qpos[fq + 3 : fq + 7] = quat_from_yaw_roll_pitch(yaw, lean, pitch)
        self.data.qpos[self._steer_q] = steer

    # -- runs -------------------------------------------------------------------------

    def run(
        self,
        initial: UprightState | None,
        duration: float,
        sample: float = 0.01,
        *,
        fall_lean: float | None = math.radians(45.0),
        control: Control | None = None,
        period: float | None = None,
        measure: Mapping[str, Measure] | None = None,
    ) -> SimulationRun:
        """Step for ``duration`` s from ``initial`` (:meth:`set_upright`, which also zeroes the
        controls; ``None``: from the current state), sampling every ``sample`` s, until the
        end or a fall.

        Mirrors :meth:`bikesim.reference.simulate.ReferenceSimulator.run`: samples at
        t = 0, sample, …, n × sample with n = ⌊duration / sample⌋ (a duration a hair short of
        one more sample counts it), lean, steer, yaw, speed and energy at each, and the run
        stops at the first sample with |lean| ≥ ``fall_lean`` [rad] (``None``: never).
        ``sample`` must be a multiple of the timestep.  ``control(sim, t)`` is called at the
        start of every ``period`` s (default: every sample; a multiple of the timestep that
        divides ``sample``) and sets the controls, which are held over the period;
        ``measure`` adds named quantities to the samples (:attr:`SimulationRun.measured`).
        Raises :class:`~bikesim.sim.physics.SimulationDiverged` if the simulation diverges.
        """
        if initial is not None:
            self.set_upright(initial)
        dt = self.timestep
        steps_per(sample, dt, "sample")  # a whole number of steps (checked)
        control_period = sample if period is None else period
        per_period = steps_per(control_period, dt, "period")
        periods = steps_per(sample, control_period, "sample", "control period")
        n = math.floor(duration / sample + INTERVAL_TOL)
        grid = np.linspace(0.0, n * sample, n + 1)
        extra = dict(measure or {})
        rows: list[tuple[float, ...]] = []
        measured: dict[str, list[object]] = {name: [] for name in extra}
        stopped, stopped_at = None, None
        k_control = 0
        for k in range(n + 1):
            if k > 0:
                for _ in range(periods):
                    if control is not None:
                        control(self, k_control * control_period)
                    k_control += 1
                    self.step(per_period)
            lean = self.lean()
            rows.append((lean, self.steer(), self.yaw_roll_pitch()[0], self.forward_speed(), self.energy()))
            for name, quantity in extra.items():
                measured[name].append(quantity(self))
            if fall_lean is not None and abs(lean) >= fall_lean:
                stopped = f"lean reached {math.degrees(fall_lean):g} deg at t = {grid[k]:.6g} s"
                stopped_at = self.time
                break
        lean_s, steer_s, yaw_s, speed_s, energy_s = (np.array(column) for column in zip(*rows, strict=True))
        return SimulationRun(
            t=grid[: len(rows)],
            lean=lean_s,
            steer=steer_s,
            yaw=np.unwrap(yaw_s),
            speed=speed_s,
            energy=energy_s,
            measured={name: np.array(values) for name, values in measured.items()},
            stopped=stopped,
            stopped_at=stopped_at,
        )

    # -- physical accessors (Meijaard conventions) --------------------------------------

    def yaw_roll_pitch(self) -> tuple[float, float, float]:
        """Rear frame (ψ, φ, θ) [rad]."""
        self._sync()
        return yaw_roll_pitch_from_matrix(self.data.xmat[self._rear_frame])

    def lean(self) -> float:
        """Lean φ [rad], positive to the right."""
        return self.yaw_roll_pitch()[1]

    def steer(self) -> float:
        """Steer δ [rad], positive to the right."""
        return float(self.data.qpos[self._steer_q])

    def yaw_roll_pitch_rates(self) -> tuple[float, float, float]:
        """(ψ̇, φ̇, θ̇) [rad/s]."""
        return yaw_roll_pitch_rates(self.yaw_roll_pitch(), self.data.qvel[3:6])

    def lean_rate(self) -> float:
        return self.yaw_roll_pitch_rates()[1]

    def steer_rate(self) -> float:
        return float(self.data.qvel[self._steer_v])

    def ground_position(self) -> tuple[float, float]:
        """(x, y) of the rear wheel centre in the Meijaard ground frame (y right) [m]."""
        fq = self._free_qpos
        x, y, _ = point_from_mujoco(*self.data.qpos[fq : fq + 3])
        return float(x), float(y)

    def forward_speed(self) -> float:
        """Rear wheel spin rate × r_R [m/s] (Meijaard's v = −θ̇_R r_R)."""
        return float(self.data.qvel[self._rear_v]) * self.params.rR

    def energy(self) -> float:
        """Kinetic + gravitational potential energy [J] (zero potential at the floor)."""
        self._sync()
        mujoco.mj_energyPos(self.model, self.data)
        mujoco.mj_energyVel(self.model, self.data)
        return float(self.data.energy[0] + self.data.energy[1])

    def contact_points(self) -> FloatArray:
        """The knife-edge contact points, the lowest points of the rims (rear, front) [m],
        world axes, shape (2, 3)."""
        self._sync()
        self.constraints.evaluate(self.data)
        return self.constraints.points.copy()

    def slip_speeds(self) -> FloatArray:
        """Horizontal slip speed of each tyre at its contact [m/s], (rear, front).

        Exact mode: the material point at the knife-edge contact.  Fast mode:
        the material point at each active MuJoCo tyre–floor contact (zero for a
        wheel that is off the ground).
        """
        self._sync()
        if self.mode == "exact":
            self.constraints.evaluate(self.data)
            return self.constraints.slip_speeds()
        m, d = self.model, self.data
        out = np.zeros(2)
        vel = np.zeros(6)
        for i in range(d.ncon):
            con = d.contact[i]
            for geom in (con.geom1, con.geom2):
                if geom in self._tyre_geoms:
                    body = self._tyre_geoms[geom]
                    mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_BODY, body, vel, 0)
                    # vel = [angular, linear] at the body origin, world frame.
                    w0, w1, w2 = vel[:3].tolist()
                    r0, r1, r2 = (con.pos - d.xpos[body]).tolist()
                    v0 = vel[3] + w1 * r2 - w2 * r1
                    v1 = vel[4] + w2 * r0 - w0 * r2
                    out[0 if body == self._rear_wheel_body else 1] = math.hypot(v0, v1)
        return out
