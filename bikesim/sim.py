"""The simulated bicycle: MuJoCo model and data, two contact modes, physical accessors.

:class:`Simulation` owns one ``MjModel``/``MjData`` pair built from a parameter
set, steps it in one of two contact modes behind one interface, and exposes the
bicycle's physical quantities (lean, steer, speed, contact slip, energy) in the
Meijaard conventions of :mod:`bikesim.conventions`.

Contact modes
-------------
``fast``
    MuJoCo's own soft contacts between the ellipsoid tyres and the floor, tuned
    for pure rolling (``docs/rolling_contact.md``); plain ``mj_step``.  Uses
    nothing that MJX or MuJoCo Warp lack (no noslip, no callbacks).
``exact``
    The tyre–floor contacts are disabled and bikesim enforces the knife-edge
    rolling constraints itself: a compiled ``mjcb_control`` callback
    (:mod:`bikesim.native_build`, mathematics in :mod:`bikesim.rolling`) adds the
    constraint forces inside MuJoCo's pipeline, and MuJoCo's RK4 integrates.
    For validation.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
from numpy.typing import NDArray

from bikesim import names
from bikesim.conventions import (
    WHEEL_ANGLE_SIGN,
    body_rate_from_yaw_roll_pitch_rates,
    mujoco_free_joint_state,
    point_from_mujoco,
    quat_from_yaw_roll_pitch,
    yaw_roll_pitch_from_matrix,
    yaw_roll_pitch_rates,
)
from bikesim.mechanism import MechanismParameters
from bikesim.model import ModelOptions, add_scene, build_scene_spec
from bikesim.model_unmanned import build_unmanned_spec
from bikesim.native_build import install_knife_edge_callback
from bikesim.parameters import BENCHMARK, ParameterError, WhippleParameters
from bikesim.rolling import KnifeEdgeConstraints
from bikesim.states import UprightState

FloatArray = NDArray[np.float64]

MODES = ("fast", "exact")
#: Name of the custom numeric that switches the knife-edge callback on for a model.
KNIFE_EDGE_NUMERIC = "bikesim_knife_edge"
_EXACT_INTEGRATORS = {
    "rk4": mujoco.mjtIntegrator.mjINT_RK4,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
}

# qvel layout: free joint (3 world-frame linear, 3 body-frame angular), then hinges.
_VX, _VY, _VZ, _WX, _WY, _WZ = range(6)


def integration_state(model: mujoco.MjModel, data: mujoco.MjData) -> FloatArray:
    """The complete integration state (``mjSTATE_INTEGRATION``) of ``data``."""
    spec = mujoco.mjtState.mjSTATE_INTEGRATION
    state = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, state, spec)
    return state


def set_integration_state(model: mujoco.MjModel, data: mujoco.MjData, state: FloatArray) -> None:
    """Restore an :func:`integration_state` (bit for bit)."""
    mujoco.mj_setState(model, data, np.asarray(state, dtype=float), mujoco.mjtState.mjSTATE_INTEGRATION)


class SimulationDiverged(RuntimeError):
    """The simulation produced a non-finite state or MuJoCo raised a warning."""


class Simulation:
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
    mechanism:
        With a :class:`~bikesim.mechanism.MechanismParameters`, the unmanned bicycle
        (:mod:`bikesim.model_unmanned`); in exact mode its loop closure is enforced by the
        same callback as the rolling constraints, and MuJoCo's soft equality is disabled.
    """

    def __init__(
        self,
        params: WhippleParameters = BENCHMARK,
        mode: str = "fast",
        options: ModelOptions | None = None,
        baumgarte_timeconst: float | None = None,
        exact_integrator: str = "rk4",
        mechanism: MechanismParameters | None = None,
    ) -> None:
        if mode not in MODES:
            raise ParameterError(f"mode: must be one of {', '.join(MODES)}, got {mode!r}")
        self.params = params
        self.mode = mode
        self.options = options or ModelOptions()
        self.mechanism = mechanism
        if mechanism is None:
            spec = build_scene_spec(params, self.options)
        else:
            spec = build_unmanned_spec(params, mechanism, self.options)
            add_scene(spec, params, self.options)
        connects = [e for e in spec.equalities if e.type == mujoco.mjtEq.mjEQ_CONNECT]
        if mode == "exact":
            spec.add_numeric(name=KNIFE_EDGE_NUMERIC, size=7 + 8 * len(connects))
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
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
            if exact_integrator not in _EXACT_INTEGRATORS:
                raise ParameterError(
                    f"exact_integrator: must be one of {', '.join(_EXACT_INTEGRATORS)}, "
                    f"got {exact_integrator!r}"
                )
            m.opt.integrator = _EXACT_INTEGRATORS[exact_integrator]
            bodies = self.constraints.bodies
            radii = self.constraints.radii
            layout = [2, tau, bodies[0], radii[0], bodies[1], radii[1], len(loops)]
            for body_a, anchor_a, body_b, anchor_b in loops:
                layout += [body_a, body_b, *anchor_a, *anchor_b]
            m.numeric(KNIFE_EDGE_NUMERIC).data[:] = layout
            install_knife_edge_callback()
        self._stale = True
        self.forward()

    # -- stepping -----------------------------------------------------------------------

    @property
    def timestep(self) -> float:
        return float(self.model.opt.timestep)

    @property
    def time(self) -> float:
        return float(self.data.time)

    def step(self, nstep: int = 1) -> None:
        """Advance ``nstep`` timesteps with the current ``data.ctrl``.

        Raises :class:`SimulationDiverged` on a non-finite state or a MuJoCo warning.
        """
        mujoco.mj_step(self.model, self.data, nstep)
        self._stale = True
        self._check()

    def forward(self) -> None:
        """Recompute the derived quantities (poses, contacts, energy) of the current state.

        ``mj_step`` leaves them at the start of the last step; the accessors below
        call this when needed.  It does not change the trajectory (bit for bit).
        """
        mujoco.mj_forward(self.model, self.data)
        self._stale = False

    def _sync(self) -> None:
        if self._stale:
            self.forward()

    def _check(self) -> None:
        d = self.data
        counts = d.warning.number
        warned = [mujoco.mjtWarning(i).name for i in np.flatnonzero(counts)] if counts.any() else []
        if warned or not (np.all(np.isfinite(d.qpos)) and np.all(np.isfinite(d.qvel))):
            raise SimulationDiverged(
                f"simulation diverged at t = {d.time:.6g} s"
                + (f" (MuJoCo warnings: {', '.join(warned)})" if warned else " (non-finite state)")
            )

    def get_state(self) -> FloatArray:
        """The complete integration state (``mjSTATE_INTEGRATION``: time, qpos, qvel, act,
        warm start, controls, applied forces) — restoring it continues bit for bit."""
        return integration_state(self.model, self.data)

    def set_state(self, state: FloatArray) -> None:
        """Restore a state from :meth:`get_state`."""
        set_integration_state(self.model, self.data, state)
        self.forward()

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
