"""The bicycle's physics on MJX: one model, pure functions of its ``mjx.Data``.

:class:`BatchedPhysics` takes a compiled bicycle model — as :class:`bikesim.sim.Simulation`
builds it from the parameter set, in its contact mode, with its timestep and solver settings;
the exact mode's constraints read from the ``bikesim_knife_edge`` numeric the model carries,
as the native callback reads them, so nothing native is built or loaded here — puts the model
on the device (``mjx.put_model``) and steps it functionally:

* **fast** mode: MJX's forward dynamics and its ``implicitfast`` integrator, as ``mjx.step``
  (MuJoCo's soft tyre contacts; every feature of the fast model is one MJX has), with one
  term added that MuJoCo C has and MJX lacks: the J̇v of the unmanned bicycle's loop-closure
  ``connect`` (:mod:`bikesim.mjx.equality`);
* **exact** mode: MJX has no hook inside a step, so the step is composed here from MJX's
  stages — position, velocity, actuation, the unconstrained acceleration, then the
  knife-edge forces of :mod:`bikesim.mjx.rolling` added to ``qfrc_passive`` exactly where
  the native callback adds them, then acceleration and MuJoCo's own constraint solve (the
  frame's contacts, a released tyre's) — inside an RK4 step that evaluates this forward
  dynamics at each of its four stages as ``mj_RungeKutta`` does (the same tableau and the
  same Runge–Kutta–Munthe-Kaas treatment of the free joint's rotation as MJX's own
  ``rungekutta4``, which could not call our forward).

Everything is jit- and vmap-able; one :class:`BatchedPhysics` serves any batch size.
"""

from __future__ import annotations

import copy
from typing import Any

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from mujoco import mjx
from mujoco.mjx._src import math as mjx_math  # quaternion exp map and its derivative

from bikesim.conventions import (
    body_rate_from_yaw_roll_pitch_rates,
    point_from_mujoco,
    quat_from_yaw_roll_pitch,
    yaw_roll_pitch_from_matrix,
    yaw_roll_pitch_rates,
)
from bikesim.mjx.equality import ConnectBias
from bikesim.mjx.rolling import Rolling, RollingLayout, constraint_forces, lowest_rim_point
from bikesim.mjx.servo import ServoRealization
from bikesim.model import names
from bikesim.model.bicycle import FRAME_CONTYPE
from bikesim.sim.exact import SERVO_NUMERIC
from bikesim.states import BicycleMotion

#: The classical RK4 tableau, by stage: the weight of the previous stage's rate, the node,
#: and the stage's weight in the step.
_RK4_A = (0.0, 0.5, 0.5, 1.0)
_RK4_C = (0.0, 0.5, 0.5, 1.0)
_RK4_B = (1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0)


#: The Newton iterations a batched model may be given (each one is a solve for every env).
MAX_SOLVER_ITERATIONS = 1000


def check_solver_options(tolerance: object, iterations: object) -> None:
    """``solver_tolerance`` (None or a number in (0, 1)) and ``solver_iterations`` (None or an
    integer in [1, :data:`MAX_SOLVER_ITERATIONS`]); ``ValueError`` naming the option otherwise
    (0 or −1 iterations made every episode diverge at once; a NaN tolerance was accepted)."""
    if tolerance is not None and (
        isinstance(tolerance, bool) or not isinstance(tolerance, int | float) or not 0.0 < tolerance < 1.0
    ):
        raise ValueError(f"solver_tolerance: must be None or a number in (0, 1), got {tolerance!r}")
    if iterations is not None and (
        isinstance(iterations, bool)
        or not isinstance(iterations, int)
        or not 1 <= iterations <= MAX_SOLVER_ITERATIONS
    ):
        raise ValueError(
            f"solver_iterations: must be None or an integer in [1, {MAX_SOLVER_ITERATIONS}], "
            f"got {iterations!r}"
        )


class BatchedPhysics:
    """A compiled bicycle model on MJX (a C simulation's: ``BatchedPhysics(sim.model)``).

    Parameters
    ----------
    model:
        The model put on MJX: its contact mode and constraint layout are what it carries
        (the ``bikesim_knife_edge`` numeric of the exact mode, :func:`RollingLayout.from_model`).
    dtype:
        ``"float64"`` or ``"float32"``; ``None``: JAX's default, float64 where 64-bit JAX is
        on (``jax.config.update("jax_enable_x64", True)`` or ``JAX_ENABLE_X64=1``, needed for
        float64), else float32.  MJX computes in that default, so a dtype that differs from
        it is refused.
    solver_tolerance, solver_iterations:
        Override MuJoCo's ``opt.tolerance`` and ``opt.iterations`` (Newton) for MJX;
        ``None`` keeps the model's (1e-10 and 50, reachable in float64 only:
        ``docs/mjx.md`` gives the float32 settings).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        dtype: Any = None,
        solver_tolerance: float | None = None,
        solver_iterations: int | None = None,
    ) -> None:
        default = jnp.dtype(jnp.float64 if jax.config.read("jax_enable_x64") else jnp.float32)
        dtype = default if dtype is None else jnp.dtype(dtype)
        if dtype not in (jnp.float32, jnp.float64):
            raise ValueError(f"dtype: must be float32 or float64, got {dtype}")
        if dtype != default:
            raise ValueError(
                f"dtype: {dtype} needs 64-bit JAX {'on' if dtype == jnp.float64 else 'off'}: "
                + (
                    "call jax.config.update('jax_enable_x64', True) first (or set JAX_ENABLE_X64=1)"
                    if dtype == jnp.float64
                    else "run without jax_enable_x64 (a separate process)"
                )
            )
        check_solver_options(solver_tolerance, solver_iterations)
        self.layout = RollingLayout.from_model(model)
        self.mode = "exact" if self.layout.exact else "fast"
        self.dtype = dtype
        mj = copy.deepcopy(model)
        if solver_tolerance is not None:
            mj.opt.tolerance = solver_tolerance
        if solver_iterations is not None:
            mj.opt.iterations = solver_iterations
        self.mj_model = mj
        self.model = mjx.put_model(mj)
        if self.mode != "exact" and mj.opt.integrator != mujoco.mjtIntegrator.mjINT_IMPLICITFAST:
            raise ValueError(f"opt.integrator: the fast mode steps implicitfast, got {mj.opt.integrator}")
        self._connect_bias = ConnectBias(mj)
        self.timestep = float(mj.opt.timestep)
        self.rR = self.layout.wheels[0][1]  # the rear wheel's radius [m]
        m = mj
        self._rear_frame = m.body(names.REAR_FRAME).id
        self._free_q = int(m.jnt_qposadr[m.joint(names.FREE_JOINT).id])
        self._steer_q = int(m.jnt_qposadr[m.joint(names.STEER).id])
        self._steer_v = int(m.jnt_dofadr[m.joint(names.STEER).id])
        self._rear_v = int(m.jnt_dofadr[m.joint(names.REAR_WHEEL_JOINT).id])
        self._front_v = int(m.jnt_dofadr[m.joint(names.FRONT_WHEEL_JOINT).id])
        self._joint_types = tuple(int(t) for t in m.jnt_type)
        self._body_geom = np.asarray((m.geom_contype & FRAME_CONTYPE) != 0)
        self.servo = (
            ServoRealization(mj)
            if any(mj.numeric(i).name == SERVO_NUMERIC for i in range(mj.nnumeric))
            else None
        )
        """The unmanned bicycle's mechanism servo (models built with ``servo=``)."""
        self._data0 = self.put(mujoco.MjData(mj))  # the reference pose qpos0, at rest

    # -- data ----------------------------------------------------------------------------

    def put(self, data: mujoco.MjData) -> mjx.Data:
        """A C ``MjData``'s state on MJX (in :attr:`dtype`; derived quantities not yet
        computed: call :meth:`forward`)."""
        d = mjx.put_data(self.mj_model, data)
        # put_data gives int32 contact arrays where a step returns int64 (64-bit JAX): match
        # them, so that a state from here and one from a step are the same pytree type.
        return jax.tree_util.tree_map(
            lambda a, b: jnp.asarray(a, jnp.asarray(b).dtype) if hasattr(a, "dtype") else a,
            d,
            mjx.make_data(self.model),
        )

    @property
    def initial_data(self) -> mjx.Data:
        """Data at the model's reference pose, at rest (a template for :meth:`upright`)."""
        return self._data0

    # -- dynamics ------------------------------------------------------------------------

    def forward(self, d: mjx.Data) -> mjx.Data:
        """Forward dynamics of the state in ``d`` (with the rolling constraints in the exact
        mode)."""
        return self._exact_forward(d)[0] if self.mode == "exact" else self._fast_forward(d)

    def _smooth_forward(self, d: mjx.Data) -> mjx.Data:
        """Position, velocity (with C's connect J̇v) and actuation stages, and the
        unconstrained acceleration."""
        m = self.model
        d = mjx.fwd_velocity(m, mjx.fwd_position(m, d))
        d = self._connect_bias.apply(m, d)
        return mjx.fwd_acceleration(m, mjx.fwd_actuation(m, d))

    def _solve(self, d: mjx.Data) -> mjx.Data:
        """MuJoCo's constraint solve (the unconstrained acceleration where no row is)."""
        return d.replace(qacc=d.qacc_smooth) if d._impl.efc_J.size == 0 else mjx.solve(self.model, d)

    def _fast_forward(self, d: mjx.Data) -> mjx.Data:
        return self._solve(self._smooth_forward(d))

    def _exact_forward(self, d: mjx.Data) -> tuple[mjx.Data, Rolling]:
        m = self.model
        d = self._smooth_forward(d)  # qacc_smooth: the unconstrained acceleration
        force, rolling = constraint_forces(m, d, self.layout)
        d = mjx.fwd_acceleration(m, d.replace(qfrc_passive=d.qfrc_passive + force))
        return self._solve(d), rolling

    def step(self, d: mjx.Data) -> mjx.Data:
        """One physics step with the controls in ``d.ctrl`` (the unmanned bicycle's mechanism
        servo sets its mechanism actuators' from the state at the step's start)."""
        if self.servo is not None:
            d = self.servo.apply(d)[0]
        if self.mode != "exact":
            return mjx.implicit(self.model, self._fast_forward(d))
        return self._rk4(d)

    def control_step(self, d: mjx.Data, ctrl: jax.Array, nstep: int) -> mjx.Data:
        """``nstep`` physics steps with the controls ``ctrl`` held, then the position stage
        (poses and contacts) of the new state, which :meth:`motion` and
        :meth:`touches_ground` read."""
        d = d.replace(ctrl=jnp.asarray(ctrl, self.dtype))
        d = jax.lax.fori_loop(0, nstep, lambda _, x: self.step(x), d)
        return mjx.fwd_position(self.model, d)

    def _integrate_pos(self, qpos: jax.Array, qvel: jax.Array, h: float) -> jax.Array:
        parts, qi, vi = [], 0, 0
        for jtype in self._joint_types:
            if jtype == mujoco.mjtJoint.mjJNT_FREE:
                parts += [
                    qpos[qi : qi + 3] + h * qvel[vi : vi + 3],
                    mjx_math.quat_integrate(qpos[qi + 3 : qi + 7], qvel[vi + 3 : vi + 6], h),
                ]
                qi, vi = qi + 7, vi + 6
            elif jtype in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE):
                parts.append(qpos[qi : qi + 1] + h * qvel[vi : vi + 1])
                qi, vi = qi + 1, vi + 1
            else:
                raise ValueError(f"joint type {jtype}: not in a bikesim bicycle")
        return jnp.concatenate(parts)

    def _correct_vel(self, qvel: jax.Array, dqvel: jax.Array, h: float) -> jax.Array:
        """RKMK: a stage's angular velocity of the free joint as a rotation-vector rate."""
        parts, vi = [], 0
        for jtype in self._joint_types:
            if jtype == mujoco.mjtJoint.mjJNT_FREE:
                angular = mjx_math.deriv_expmap(h * dqvel[vi + 3 : vi + 6], qvel[vi + 3 : vi + 6])
                parts += [qvel[vi : vi + 3], angular]
                vi += 6
            else:
                parts.append(qvel[vi : vi + 1])
                vi += 1
        return jnp.concatenate(parts)

    def _rk4(self, d0: mjx.Data) -> mjx.Data:
        """One RK4 step from ``d0``, each of the four stages through :meth:`_exact_forward`
        (one traced forward in a scan: the first stage, with no increment, is ``d0`` itself)."""
        h = self.timestep

        def stage(carry: tuple[Any, ...], tableau: jax.Array) -> tuple[tuple[Any, ...], None]:
            kqvel, kqacc, qvel_sum, qacc_sum, _ = carry
            a, c, b = tableau[0], tableau[1], tableau[2]
            dqvel = a * kqvel
            d = d0.replace(
                qpos=self._integrate_pos(d0.qpos, dqvel, h),
                qvel=d0.qvel + a * kqacc * h,
                time=d0.time + c * h,
            )
            d = self._exact_forward(d)[0]
            kqvel = self._correct_vel(d.qvel, dqvel, h)
            return (kqvel, d.qacc, qvel_sum + b * kqvel, qacc_sum + b * d.qacc, d), None

        zero = jnp.zeros_like(d0.qvel)
        tableau = jnp.array([_RK4_A, _RK4_C, _RK4_B], self.dtype).T
        (_, _, qvel_sum, qacc_sum, d), _ = jax.lax.scan(stage, (zero, zero, zero, zero, d0), tableau)
        return d.replace(
            qpos=self._integrate_pos(d0.qpos, qvel_sum, h),
            qvel=d0.qvel + qacc_sum * h,
            time=d0.time + h,
            qacc=qacc_sum,
            qacc_warmstart=d.qacc,
        )

    # -- what the tasks see ------------------------------------------------------------

    def motion(self, d: mjx.Data) -> BicycleMotion:
        """:meth:`Simulation.motion` of the state in ``d`` (its position stage current)."""
        angles = yaw_roll_pitch_from_matrix(d.xmat[self._rear_frame], jnp)
        yaw, lean, _ = angles
        yaw_rate, lean_rate, _ = yaw_roll_pitch_rates(angles, d.qvel[3:6], jnp)
        fq = self._free_q
        x, y, _ = point_from_mujoco(d.qpos[fq], d.qpos[fq + 1], d.qpos[fq + 2], jnp)
        return BicycleMotion(
            lean,
            d.qpos[self._steer_q],
            lean_rate,
            d.qvel[self._steer_v],
            d.qvel[self._rear_v] * self.rR,
            yaw,
            yaw_rate,
            x,
            y,
        )

    def touches_ground(self, d: mjx.Data) -> jax.Array:
        """A frame, fork or rider geom in contact with the floor (C: in ``data.contact``)."""
        contact = d._impl.contact
        body = jnp.asarray(self._body_geom)[contact.geom].any(axis=1)
        return jnp.any(body & (contact.dist < contact.includemargin))

    def finite(self, d: mjx.Data) -> jax.Array:
        """Whether the state is finite (the divergence check; MJX raises no warnings)."""
        return jnp.isfinite(d.qpos).all() & jnp.isfinite(d.qvel).all()

    # -- initial conditions ---------------------------------------------------------

    def upright(
        self, speed: Any, lean: Any, steer: Any, lean_rate: Any, steer_rate: Any, yaw: Any = 0.0
    ) -> mjx.Data:
        """:meth:`Simulation.set_upright` in JAX: pitch and height from the two contact
        heights (Newton, exact Jacobian by ``jax.jacfwd``), the dependent velocities from the
        rolling rows; its position stage computed."""
        m, layout = self.model, self.layout
        d0 = self._data0.replace(qvel=jnp.zeros_like(self._data0.qvel), time=jnp.zeros((), self.dtype))
        fq = self._free_q
        lean, steer, yaw = (jnp.asarray(x, self.dtype) for x in (lean, steer, yaw))

        def pose(pz: jax.Array) -> jax.Array:
            q = d0.qpos.at[fq : fq + 2].set(0.0).at[fq + 2].set(pz[1])
            q = q.at[fq + 3 : fq + 7].set(quat_from_yaw_roll_pitch(yaw, lean, pz[0], jnp))
            return q.at[self._steer_q].set(steer)

        def heights(pz: jax.Array) -> jax.Array:
            d = mjx.kinematics(m, d0.replace(qpos=pose(pz)))
            return jnp.stack([lowest_rim_point(d, body, radius)[0][2] for body, radius in layout.wheels])

        def newton(_: int, pz: jax.Array) -> jax.Array:
            return pz - jnp.linalg.solve(jax.jacfwd(heights)(pz), heights(pz))

        pz = jax.lax.fori_loop(0, 30, newton, jnp.array([0.0, self.rR], self.dtype))
        d = mjx.com_pos(m, mjx.kinematics(m, d0.replace(qpos=pose(pz))))
        nv = d.qvel.shape[0]
        angles = (yaw, lean, pz[0])
        # u = (vx, vy, vz, ψ̇, φ̇, θ̇, ω_R, δ̇, ω_F) → qvel = G u (as Simulation.set_upright).
        G = jnp.zeros((nv, 9), self.dtype).at[0:3, 0:3].set(jnp.eye(3, dtype=self.dtype))
        for k in range(3):
            unit = jnp.eye(3, dtype=self.dtype)[k]
            G = G.at[3:6, 3 + k].set(
                body_rate_from_yaw_roll_pitch_rates(angles, (unit[0], unit[1], unit[2]), jnp)
            )
        G = G.at[self._rear_v, 6].set(1.0).at[self._steer_v, 7].set(1.0).at[self._front_v, 8].set(1.0)
        J = jnp.concatenate([mjx.jac(m, d, lowest_rim_point(d, b, r)[0], b)[0].T for b, r in layout.wheels])
        JG = J @ G
        known, unknown = [4, 7, 6], [0, 1, 2, 3, 5, 8]
        u_known = jnp.stack([lean_rate, steer_rate, speed / self.rR]).astype(self.dtype)
        u_unknown = jnp.linalg.solve(JG[:, unknown], -JG[:, known] @ u_known)
        u = jnp.zeros(9, self.dtype).at[jnp.array(known)].set(u_known).at[jnp.array(unknown)].set(u_unknown)
        return mjx.fwd_position(m, d.replace(qvel=G @ u))
