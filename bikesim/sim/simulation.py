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

import mujoco
import numpy as np
from numpy.typing import NDArray

from bikesim.conventions import (
    SCALAR,
    WHEEL_ANGLE_SIGN,
    mujoco_free_joint_state,
    point_from_mujoco,
    yaw_roll_pitch_from_matrix,
    yaw_roll_pitch_rates,
)
from bikesim.model import ModelOptions, build_scene_spec, names
from bikesim.model.bicycle import FRAME_CONTYPE
from bikesim.parameters import BENCHMARK, WhippleParameters
from bikesim.sim.exact import CompiledScene, ExactSetup, compile_scene
from bikesim.sim.modes import DEFAULT_MODE, check_mode
from bikesim.sim.native import ENGAGED, SLIP, STATUS, install_native_callback
from bikesim.sim.physics import Physics, SimulationDiverged, raise_if_diverged
from bikesim.sim.rows import CHECK, FORWARD, NativeRows
from bikesim.sim.sampling import sample_run
from bikesim.sim.upright import UprightPlacer
from bikesim.states import BicycleMotion, UprightState

FloatArray = NDArray[np.float64]


# qvel layout: free joint (3 world-frame linear, 3 body-frame angular), then hinges.
_VX, _VY, _VZ, _WX, _WY, _WZ = range(6)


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
    unilateral:
        Exact mode: one-sided wheel contacts — a wheel the ground would have to pull down is
        released (:mod:`bikesim.sim.rolling`); default False, the Whipple model's bilateral
        contact (a wheel lying flat is released either way).
    spec:
        The scene to simulate; default: the bicycle's (:func:`bikesim.model.build_scene_spec`
        of ``params`` and ``options``).  Any scene with the bicycle's named bodies, joints and
        tyres will do (:class:`~bikesim.sim.unmanned.UnmannedSimulation` passes the unmanned
        bicycle's); in the exact mode its ``connect`` equalities (loop closures) are enforced
        and its joint limits by the same callback as the rolling constraints (MuJoCo's soft
        equalities and limits are then off), and a numeric ``bikesim_servo`` switches the
        callback's mechanism servo on.
    scene:
        An already compiled scene (:func:`bikesim.sim.exact.compile_scene`, e.g. what an
        environment's :meth:`~bikesim.envs.BicycleEnv.build` made): simulated as it is, its
        mode and exact-mode set-up those it was compiled with (``spec`` and the exact-mode
        arguments are then not used).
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
        unilateral: bool = False,
        scene: CompiledScene | None = None,
    ) -> None:
        self.params = params
        self.mode = check_mode(mode)
        self.options = options or ModelOptions()
        if scene is None:
            setup = ExactSetup(baumgarte_timeconst, exact_integrator, unilateral)
            if spec is None:
                spec = build_scene_spec(params, self.options)
            scene = compile_scene(spec, self.mode, setup)
        self._servo = scene.servo
        self._native = scene.native
        """Whether the native callback acts on this model (exact mode, mechanism servo)."""
        super().__init__(scene.model)
        m = self.model
        self.constraints = scene.constraints
        self._free_qpos = int(m.jnt_qposadr[m.joint(names.FREE_JOINT).id])
        self._steer_q = int(m.jnt_qposadr[m.joint(names.STEER).id])
        self._steer_v = int(m.jnt_dofadr[m.joint(names.STEER).id])
        self._rear_v = int(m.jnt_dofadr[m.joint(names.REAR_WHEEL_JOINT).id])
        self._rear_q = int(m.jnt_qposadr[m.joint(names.REAR_WHEEL_JOINT).id])
        self._front_q = int(m.jnt_qposadr[m.joint(names.FRONT_WHEEL_JOINT).id])
        self._front_v = int(m.jnt_dofadr[m.joint(names.FRONT_WHEEL_JOINT).id])
        self._rear_frame = m.body(names.REAR_FRAME).id
        self._rear_wheel_body = m.body(names.REAR_WHEEL).id
        self._frame_geoms = (m.geom_contype & FRAME_CONTYPE) != 0
        self._tyre_geoms = {
            m.geom(g).id: int(m.geom(g).bodyid[0]) for g in (names.REAR_TYRE, names.FRONT_TYRE)
        }
        self._upright = UprightPlacer(
            m,
            self.data,
            self.constraints,
            self._free_qpos,
            self._steer_q,
            (self._rear_v, self._steer_v, self._front_v),
            self.params.rR,
            self._rear_frame,
        )
        if self._native:
            install_native_callback()
        self._userdata, self._energy = self.data.userdata, self.data.energy
        self._rows = (
            NativeRows(m, self.data, self.params.rR, self._servo is not None)
            if self.mode == "exact"
            else None
        )
        self.forward()

    def step(self, nstep: int = 1) -> None:
        """Advance ``nstep`` timesteps with the current ``data.ctrl``.

        Raises :class:`~bikesim.sim.physics.SimulationDiverged` on a non-finite state, a
        MuJoCo warning, or a failure the native callback met (a singular constraint matrix,
        a singular mechanism pose).
        """
        super().step(nstep)
        if self._native and self._userdata[0]:
            self._raise_native_status()

    def _raise_native_status(self) -> None:
        status, when = int(self.data.userdata[0]), float(self.data.userdata[1])
        reason = STATUS.get(status, f"native status {status}")
        raise SimulationDiverged(f"simulation diverged at t = {when:.6g} s ({reason})")

    # -- what an environment step reads ---------------------------------------------------

    @property
    def native_rows(self) -> bool:
        """Whether :meth:`motion_row` is computed in C (``motion.c``; the exact mode), and
        :meth:`roll` is there (the batched rollouts)."""
        return self._rows is not None

    def motion_row(self) -> list[float]:
        """What an environment step reads of the current state, one row laid out as
        :data:`bikesim.sim.layout.MOTION`: :meth:`motion`, the time, :meth:`slip_speeds`,
        :meth:`energy`, :meth:`frame_on_ground` (1.0 or 0.0) and the platform pose and rates
        (the unmanned bicycle; zeros here).  In C in the exact mode (:mod:`bikesim.sim.rows`,
        equal to :meth:`motion_row_python` bit for bit), else in Python."""
        if self._rows is None:
            return self.motion_row_python()
        self._rows.row(0, FORWARD if self._stale else 0)  # what it reads, not a whole forward
        return self._native_row()

    def _native_row(self) -> list[float]:
        """The row ``motion.c`` last computed (the unmanned bicycle without its servo adds the
        platform, which C cannot compute without the servo's realization)."""
        assert self._rows is not None
        return self._rows.out.tolist()

    def motion_row_python(self) -> list[float]:
        """:meth:`motion_row` from the Python accessors (the definition of ``motion.c``)."""
        motion = self.motion()
        rear, front = self.slip_speeds().tolist()
        return [
            *motion,
            self.time,
            rear,
            front,
            self.energy(),
            float(self.frame_on_ground()),
            *self._platform_row(),
        ]

    def _platform_row(self) -> list[float]:
        """The platform slots of the motion row (zeros: no mechanism)."""
        return [0.0] * 6

    def roll(
        self, control: FloatArray, frame_skip: int, fall: tuple[float, float, float]
    ) -> tuple[FloatArray, int]:
        """Roll control steps natively (the exact mode; ``bikesim_roll`` of ``motion.c``): for
        each row of ``control`` (``data.ctrl`` of a step), ``frame_skip`` timesteps and the
        state's :meth:`motion_row`, as :meth:`advance` does step by step.  Stops after a step
        that diverged (no row) or fell by its row — |lean| beyond ``fall[0]`` [rad], a frame
        geom on the floor, the speed more than ``fall[2]`` from ``fall[1]`` [m/s].  Returns
        the rows (steps × :data:`~bikesim.sim.layout.MOTION`) and a status: 0, 1 (a MuJoCo
        warning or a non-finite state), 2 (a failure the native callback recorded) or 3 (fell).
        Releases the GIL while it runs."""
        if self._rows is None or not self.native_rows:
            raise RuntimeError("roll: this simulation's motion rows are not computed natively (native_rows)")
        self._stale = True
        return self._rows.roll(control, frame_skip, fall)

    def advance(self, nstep: int) -> list[float]:
        """:meth:`step` ``nstep`` timesteps, then :meth:`motion_row` of the new state — in the
        exact mode the steps, the divergence checks and the row in one C call.
        Raises :class:`~bikesim.sim.physics.SimulationDiverged` as :meth:`step` does."""
        if self._rows is None or nstep > 100:  # long runs: interruptible slices
            self.step(nstep)
            return self.motion_row()
        self._stale = True  # the row's computation is not a whole forward
        status = self._rows.row(nstep, CHECK | FORWARD)
        if status == 1:
            raise_if_diverged(self.data)
        if status:
            self._raise_native_status()
        return self._native_row()

    def wheels_engaged(self) -> tuple[bool, bool]:
        """Exact mode: whether the (rear, front) wheel's rolling constraints act (a wheel
        lying flat or lifted off the ground is released); always engaged in the fast mode."""
        if self.mode != "exact":
            return True, True
        self._sync()
        rear, front = (bool(x) for x in self.data.userdata[ENGAGED])
        return rear, front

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
        self._upright.place(state)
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

    # -- runs -------------------------------------------------------------------------

    #: The sampled run (:func:`bikesim.sim.sampling.sample_run`, with this simulation).
    run = sample_run

    # -- physical accessors (Meijaard conventions) --------------------------------------

    def push(self, force: float) -> None:
        """Apply a horizontal force [N] across the rear frame at its centre of mass — positive
        to the right (Meijaard's y), perpendicular to the frame's heading in the ground plane —
        held over the following steps until changed (0 removes it; a reset clears it):
        MuJoCo's ``xfrc_applied`` of the rear frame, its direction fixed at the call."""
        self._sync()
        left = self.data.xmat[self._rear_frame].reshape(3, 3)[:, 1]  # the frame's +y: left (MuJoCo)
        across = np.array([left[0], left[1], 0.0])
        norm = math.hypot(left[0], left[1])
        self.data.xfrc_applied[self._rear_frame, :3] = 0.0 if norm == 0.0 else -float(force) * across / norm
        self.data.xfrc_applied[self._rear_frame, 3:] = 0.0

    def yaw_roll_pitch(self) -> tuple[float, float, float]:
        """Rear frame (ψ, φ, θ) [rad]."""
        self._sync()
        return yaw_roll_pitch_from_matrix(self._xmat[self._rear_frame].tolist())

    def motion(self) -> BicycleMotion:
        """Lean, steer, their rates, speed, heading, yaw rate and ground position at once
        (each as its accessor gives it)."""
        self._sync()
        angles = yaw_roll_pitch_from_matrix(self._xmat[self._rear_frame].tolist())
        yaw, lean, _ = angles
        v = self._qvel.tolist()
        yaw_rate, lean_rate, _ = yaw_roll_pitch_rates(angles, v[3:6])
        x, y = self.ground_position()
        return BicycleMotion(
            lean,
            self.steer(),
            lean_rate,
            v[self._steer_v],
            v[self._rear_v] * self.params.rR,
            yaw,
            yaw_rate,
            x,
            y,
        )

    def lean(self) -> float:
        """Lean φ [rad], positive to the right."""
        return self.yaw_roll_pitch()[1]

    def steer(self) -> float:
        """Steer δ [rad], positive to the right."""
        return float(self.data.qpos[self._steer_q])

    def yaw_roll_pitch_rates(
        self, angles: tuple[float, float, float] | None = None
    ) -> tuple[float, float, float]:
        """(ψ̇, φ̇, θ̇) [rad/s] (``angles``: :meth:`yaw_roll_pitch` if the caller has them)."""
        return yaw_roll_pitch_rates(self.yaw_roll_pitch() if angles is None else angles, self.data.qvel[3:6])

    def lean_rate(self) -> float:
        return self.yaw_roll_pitch_rates()[1]

    def steer_rate(self) -> float:
        return float(self.data.qvel[self._steer_v])

    def ground_position(self) -> tuple[float, float]:
        """(x, y) of the rear wheel centre in the Meijaard ground frame (y right) [m]."""
        fq = self._free_qpos
        mx, my, mz = self._qpos[fq : fq + 3].tolist()
        x, y, _ = point_from_mujoco(mx, my, mz, SCALAR)
        return x, y

    def forward_speed(self) -> float:
        """Rear wheel spin rate × r_R [m/s] (Meijaard's v = −θ̇_R r_R)."""
        return float(self.data.qvel[self._rear_v]) * self.params.rR

    def energy(self) -> float:
        """Kinetic + gravitational potential energy [J] (zero potential at the floor)."""
        self._sync()
        mujoco.mj_energyPos(self.model, self.data)
        mujoco.mj_energyVel(self.model, self.data)
        potential, kinetic = self._energy.tolist()
        return potential + kinetic

    def unforced(self) -> bool:
        """Whether nothing does work on the bicycle now — no control, no push, no mechanism
        servo — so that its energy may only stay (exact mode) or fall (the fast mode's contacts)."""
        return not (self._servo or self.data.ctrl.any() or self.data.xfrc_applied.any())

    def frame_on_ground(self) -> bool:
        """Whether a frame, fork, rider (or mechanism) geom touches the floor — they collide
        with it and nothing else; the tyres roll on it through their own pairs or constraints."""
        self._sync()
        d = self.data
        return d.ncon > 0 and bool(np.any(self._frame_geoms[d.contact.geom[: d.ncon]]))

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
        if self.mode == "exact":  # the native callback's, at the state of the last forward
            return self.data.userdata[SLIP].copy()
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
