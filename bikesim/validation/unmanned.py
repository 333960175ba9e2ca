"""The unmanned bicycle in MuJoCo against its reference models (issue #4, item 5).

Where simulation and reference meet for the mechanism:

* **statics** — the lean at which a lateral load offset holds the bicycle at rest
  (:func:`static_balance_residual`);
* **mechanism on a welded frame** — the platform trajectory under a joint servo, MuJoCo vs
  the constrained Lagrange equations (:class:`~bikesim.reference.mechanism_dynamics.FixedBaseMechanism`);
* **the whole bicycle** — lean and steer of the unmanned bicycle with the platform held or
  driven along a prescribed motion, MuJoCo vs the 18-coordinate reference
  (:class:`~bikesim.reference.unmanned_simulate.UnmannedReferenceSimulator`);
* **the mechanism's wrench on the frame** — the force and moment the mechanism exerts on the
  rear frame for the efforts of the native load-position servo, MuJoCo (Newton–Euler over its
  bodies from MuJoCo's accelerations) vs the reference
  (:meth:`~bikesim.reference.unmanned_dynamics.UnmannedBicycleModel.mechanism_wrench`) given the
  same efforts (:mod:`bikesim.validation.unmanned_wrench`).

A platform motion is *prescribed* through the actuators, as a real one is: the
actuator-level servo :class:`~bikesim.sim.unmanned.PlatformPoseController` tracks the commanded
pose, sampled every ``period`` s and held in between, and the reference runs exactly the
same sampled servo law on its own state.  Both models then solve the same closed-loop
problem, so their difference is the modelling error alone.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from bikesim.mechanism import Joints as JointValues
from bikesim.mechanism import MechanismParameters, Pose, forward_kinematics, inverse_kinematics
from bikesim.model import ModelOptions, names
from bikesim.model.unmanned import LOOP_CLOSURE, PLATFORM, build_unmanned_spec
from bikesim.parameters import WhippleParameters
from bikesim.reference.mechanism_dynamics import FixedBaseMechanism
from bikesim.reference.nonlinear import Torques
from bikesim.reference.unmanned import static_balance_lean
from bikesim.reference.unmanned_dynamics import MECHANISM
from bikesim.reference.unmanned_simulate import UnmannedReferenceSimulator, UnmannedTrajectory
from bikesim.sim.physics import SimulationDiverged
from bikesim.sim.simulation import Simulation
from bikesim.sim.unmanned import MechanismJoints, PlatformPoseController, UnmannedSimulation
from bikesim.states import UprightState
from bikesim.validation.regression import Row
from bikesim.validation.unmanned_turns import unmanned_turn_rows
from bikesim.validation.unmanned_wrench import FRAME_WRENCH_CASES, compare_frame_wrench

FloatArray = NDArray[np.float64]


def lateral_com_offset(sim: Simulation) -> float:
    """Horizontal distance [m] of the total centre of mass to the right of the line through
    the two wheel contacts: zero where gravity exerts no moment about that line."""
    rear, front = sim.contact_points()
    forward = (front - rear)[:2] / np.linalg.norm((front - rear)[:2])
    right = np.array([forward[1], -forward[0]])  # MuJoCo's y points left
    return float(right @ (sim.data.subtree_com[0][:2] - rear[:2]))


def placed_unmanned(
    params: WhippleParameters, mechanism: MechanismParameters, lean: float, pose: Pose
) -> Simulation:
    """The unmanned bicycle at rest, steer zero, leaning ``lean`` [rad], platform at ``pose``."""
    sim = UnmannedSimulation(params, mechanism, mode="exact")
    sim.set_upright(UprightState(speed=0.0, lean=lean))
    sim.joints.set_positions(inverse_kinematics(mechanism, pose).as_array())
    return sim


def static_balance_residual(
    params: WhippleParameters, mechanism: MechanismParameters, pose: Pose
) -> tuple[float, float]:
    """The reference's balance lean φ* [rad] for a platform pose, and MuJoCo's lateral
    centre-of-mass offset [m] at that lean (zero if the two agree)."""
    lean = static_balance_lean(params, mechanism, pose)
    return lean, lateral_com_offset(placed_unmanned(params, mechanism, lean, pose))


@dataclass(frozen=True)
class PlatformMotion:
    """A prescribed platform motion: ``centre + amplitude · sin(2π f t)`` per component
    (u [m], w [m], B [rad]; frequencies [Hz])."""

    amplitude: tuple[float, float, float] = (0.0, 0.0, 0.0)
    frequency: tuple[float, float, float] = (1.0, 1.0, 1.0)
    centre: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __call__(self, t: float) -> Pose:
        u, w, B = (
            c + a * math.sin(2 * math.pi * f * t)
            for c, a, f in zip(self.centre, self.amplitude, self.frequency, strict=True)
        )
        return Pose(u, w, B)


#: The welded-frame check's platform motion: sideways, up and down and turning at once.
WELDED_MOTION = PlatformMotion(amplitude=(0.03, 0.01, 0.15), frequency=(1.0, 1.5, 0.8))
#: The whole-bicycle check's platform motion: the load swung sideways at 0.5 Hz.
RIDING_MOTION = PlatformMotion(amplitude=(0.03, 0.0, 0.1), frequency=(0.5, 0.5, 0.5))


def _servo(
    m: MechanismParameters, g: float, motion: PlatformMotion
) -> Callable[[float, FloatArray, FloatArray], FloatArray]:
    controller = PlatformPoseController(m, g=g)
    return lambda t, positions, rates: controller.efforts(motion(t), positions, rates)


def platform_pose_of(
    model: mujoco.MjModel, data: mujoco.MjData, params: WhippleParameters, m: MechanismParameters
) -> Pose:
    """The platform pose (u, w, B) of MuJoCo's platform body, in its rear frame."""
    rear, plat = model.body(names.REAR_FRAME).id, model.body(PLATFORM).id
    R_rear = data.xmat[rear].reshape(3, 3)
    R = R_rear.T @ data.xmat[plat].reshape(3, 3)
    left = R_rear.T @ (data.xpos[plat] - data.xpos[rear])  # P₁, rear frame (MuJoCo) axes
    centre = left + R @ np.array([0.0, -m.a / 2, 0.0])
    rel = centre - np.array([m.mount_x, 0.0, m.mount_height - params.rR])
    # MuJoCo's y is left: p = −y, q = z; B turns the platform line (−y) towards −z.
    return Pose(u=float(-rel[1]), w=float(rel[2] - m.nominal_height), B=math.atan2(R[2, 1], R[1, 1]))


def loop_closure_residual(model: mujoco.MjModel, data: mujoco.MjData) -> float:
    """Distance [m] between the two anchors of the ``loop_closure`` connect (platform joint P₂
    on the platform and on branch 2), from ``data``'s body poses."""
    eq = model.eq(LOOP_CLOSURE).id
    b1, b2 = model.eq_obj1id[eq], model.eq_obj2id[eq]
    a1 = data.xpos[b1] + data.xmat[b1].reshape(3, 3) @ model.eq_data[eq][0:3]
    a2 = data.xpos[b2] + data.xmat[b2].reshape(3, 3) @ model.eq_data[eq][3:6]
    return float(np.linalg.norm(a1 - a2))


def _welded(
    params: WhippleParameters, m: MechanismParameters, pose: Pose, options: ModelOptions | None = None
) -> tuple[mujoco.MjModel, mujoco.MjData, MechanismJoints]:
    """The unmanned model on a welded rear frame, its mechanism at rest at ``pose``."""
    model = build_unmanned_spec(params, m, options, fixed_frame=True).compile()
    data = mujoco.MjData(model)
    joints = MechanismJoints.on(model, data, m)
    joints.set_positions(inverse_kinematics(m, pose).as_array())
    return model, data, joints


def static_pose_check(params: WhippleParameters, m: MechanismParameters, pose: Pose) -> tuple[float, float]:
    """The mechanism placed at ``pose`` by the inverse kinematics on the welded frame: (max
    |MuJoCo platform pose − pose| over u, w, B, loop-closure residual [m])."""
    model, data, _ = _welded(params, m, pose)
    got = platform_pose_of(model, data, params, m)
    error = max(abs(got.u - pose.u), abs(got.w - pose.w), abs(got.B - pose.B))
    return error, loop_closure_residual(model, data)


@dataclass(frozen=True)
class WeldedComparison:
    """Platform trajectories on a welded frame, sampled at ``t``; poses (n, 3) = (u, w, B)."""

    t: FloatArray
    mujoco: FloatArray
    reference: FloatArray
    loop_residual: float
    """max MuJoCo loop-closure residual over the run [m]."""

    @property
    def relative_error(self) -> FloatArray:
        """Per component, max |MuJoCo − reference| / max |reference − start|."""
        ref = self.reference
        return np.max(np.abs(self.mujoco - ref), axis=0) / np.max(np.abs(ref - ref[0]), axis=0)


def compare_welded(
    params: WhippleParameters,
    m: MechanismParameters,
    motion: PlatformMotion = WELDED_MOTION,
    duration: float = 2.0,
    period: float = 0.001,
    sample: float = 0.01,
    integrator: str = "rk4",
    options: ModelOptions | None = None,
) -> WeldedComparison:
    """The mechanism on the welded rear frame, servoed along ``motion``: MuJoCo (its own
    loop-closure equality, ``integrator``) vs the reference (eq. 47)."""
    start = motion(0.0)
    model, data, joints = _welded(params, m, start, options or ModelOptions(integrator=integrator))
    servo = _servo(m, params.g, motion)
    per = round(period / model.opt.timestep)
    every = round(sample / period)
    poses, loop = [platform_pose_of(model, data, params, m)], 0.0
    for n in range(round(duration / period)):
        joints.apply(servo(n * period, joints.positions(), joints.rates()))
        mujoco.mj_step(model, data, per)
        if not np.all(np.isfinite(data.qpos)):
            raise SimulationDiverged(f"welded mechanism diverged at t = {data.time:.6g} s")
        if (n + 1) % every == 0:
            mujoco.mj_forward(model, data)
            poses.append(platform_pose_of(model, data, params, m))
            loop = max(loop, loop_closure_residual(model, data))
    reference = FixedBaseMechanism(m, params.g).simulate(
        start, lambda t, q, qd: servo(t, q[:4], qd[:4]), duration, sample=sample, period=period
    )
    return WeldedComparison(
        t=reference.t,
        mujoco=np.array([[p.u, p.w, p.B] for p in poses]),
        reference=reference.q[:, 4:7],
        loop_residual=loop,
    )


@dataclass(frozen=True)
class RideComparison:
    """Lean and steer [rad] of the unmanned bicycle, MuJoCo vs reference, sampled at ``t``."""

    t: FloatArray
    lean_mujoco: FloatArray
    steer_mujoco: FloatArray
    platform_mujoco: FloatArray
    reference: UnmannedTrajectory
    loop_residual: float
    """max MuJoCo loop-closure residual over the run [m]."""

    @property
    def lean_error(self) -> float:
        return float(np.max(np.abs(self.lean_mujoco - self.reference.lean)))

    @property
    def steer_error(self) -> float:
        return float(np.max(np.abs(self.steer_mujoco - self.reference.steer)))

    @property
    def platform_error(self) -> FloatArray:
        """max |MuJoCo − reference| of (u, w, B)."""
        return np.max(np.abs(self.platform_mujoco - self.reference.platform), axis=0)


def compare_ride(
    params: WhippleParameters,
    m: MechanismParameters,
    initial: UprightState,
    motion: PlatformMotion = PlatformMotion(),
    duration: float = 3.0,
    mode: str = "exact",
    period: float = 0.001,
    sample: float = 0.01,
    options: ModelOptions | None = None,
) -> RideComparison:
    """The unmanned bicycle from ``initial``, no steer or pedal torque, the platform servoed
    along ``motion`` (the default holds it at the nominal pose): MuJoCo in ``mode`` vs
    the 18-coordinate reference running the same sampled servo."""
    sim = UnmannedSimulation(params, m, mode=mode, options=options)
    sim.set_upright(initial)
    joints = sim.joints
    start = motion(0.0)
    joints.set_positions(inverse_kinematics(m, start).as_array())
    servo = _servo(m, params.g, motion)

    def drive(_: Simulation, t: float) -> None:
        joints.apply(servo(t, joints.positions(), joints.rates()))

    run = sim.run(
        None,
        duration,
        sample,
        fall_lean=None,
        control=drive,
        period=period,
        measure={
            "platform": lambda s: _joint_pose(m, joints),
            "loop": lambda s: loop_closure_residual(s.model, s.data),
        },
    )

    def control(t: float, q: FloatArray, qd: FloatArray) -> tuple[Torques, FloatArray]:
        return Torques(), servo(t, q[MECHANISM][:4], qd[MECHANISM][:4])

    reference = UnmannedReferenceSimulator(params, m).run(initial, start, control, duration, period, sample)
    return RideComparison(
        t=reference.t,
        lean_mujoco=run.lean,
        steer_mujoco=run.steer,
        platform_mujoco=run.measured["platform"],
        reference=reference,
        loop_residual=float(np.max(run.measured["loop"])),
    )


def _joint_pose(m: MechanismParameters, joints: MechanismJoints) -> FloatArray:
    pose, _ = forward_kinematics(m, JointValues(*joints.positions()))
    return np.array([pose.u, pose.w, pose.B])


#: Tolerances of the unmanned regression (issue #4 item 5 floors).  The welded-frame check
#: runs MuJoCo's RK4 with the exact mode and its implicitfast with the fast mode; the
#: floor 1e-4 holds for RK4, implicitfast is first order in the timestep (at 0.25 ms 6.7e-4
#: measured with the light 4 kg set, docs/results/unmanned_crosscheck.md, and 1.5e-3 with the
#: 15 kg prototype, 7.4e-4 at 0.125 ms), so the fast mode's row allows 2e-3.
UNMANNED_TOLERANCES = {
    "welded_relative": {"exact": 1e-4, "fast": 2e-3},
    "ride_angle": {"exact": 1e-4, "fast": 5e-3},
    "static_offset": {"exact": 1e-12, "fast": 1e-12},
    # The mechanism's wrench on the frame for the load-position servo's efforts, relative to
    # the largest component: the exact mode's loop closure is exact (1e-13 measured); the fast
    # mode's soft connect and tyres let 2.5e-2 through at a saturated command step.
    "frame_wrench": {"exact": 1e-10, "fast": 5e-2},
}
_WELDED_INTEGRATOR = {"exact": "rk4", "fast": "implicitfast"}
#: The whole-bicycle runs of the regression: 5.5 m/s after a 0.3 rad/s lean-rate kick, 3 s.
RIDE_START = UprightState(speed=5.5, lean_rate=0.3)


def unmanned_regression_report(
    params: WhippleParameters,
    m: MechanismParameters,
    mode: str,
    progress: Callable[[str], None] | None = None,
) -> list[Row]:
    """The unmanned bicycle's regression quantities for one contact mode: the welded-frame
    platform trajectory, lean and steer of the whole bicycle with the platform held and
    driven, steady turns with the platform shifted and turned
    (:mod:`bikesim.validation.unmanned_turns`), the force and moment the mechanism exerts on the
    frame for the load-position servo's efforts (:func:`compare_frame_wrench`), and the static
    balance lean."""
    say = progress or (lambda _message: None)
    rows = []
    say("mechanism on a welded frame, 2 s")
    welded = compare_welded(params, m, duration=2.0, integrator=_WELDED_INTEGRATOR[mode])
    for name, unit, k in (("u", "m", 0), ("w", "m", 1), ("B", "rad", 2)):
        rows.append(
            Row(
                f"welded frame: platform {name} at the end; max error / motion range [{unit}]",
                float(welded.mujoco[-1, k]),
                float(welded.reference[-1, k]),
                float(welded.relative_error[k]),
                UNMANNED_TOLERANCES["welded_relative"][mode],
            )
        )
    for case, motion in (("held", PlatformMotion()), ("driven", RIDING_MOTION)):
        say(f"whole bicycle, platform {case}, 3 s")
        ride = compare_ride(params, m, RIDE_START, motion, duration=3.0, mode=mode)
        for name, got, ref, err in (
            ("lean", ride.lean_mujoco, ride.reference.lean, ride.lean_error),
            ("steer", ride.steer_mujoco, ride.reference.steer, ride.steer_error),
        ):
            rows.append(
                Row(
                    f"5.5 m/s, platform {case}: {name} at the end; max error over 3 s [rad]",
                    float(got[-1]),
                    float(ref[-1]),
                    err,
                    UNMANNED_TOLERANCES["ride_angle"][mode],
                )
            )
    say("steady turns, platform shifted and turned")
    rows += unmanned_turn_rows(params, m, mode)
    say("the load-position servo's wrench on the frame")
    for case, state, pose, command in FRAME_WRENCH_CASES:
        wrench = compare_frame_wrench(params, m, state, pose, command, mode)
        simulated, predicted = wrench.lean_moment
        rows.append(
            Row(
                f"load-position servo, {case}: mechanism's moment on the frame about the crossbar; "
                "wrench error / largest [N m]",
                simulated,
                predicted,
                wrench.error,
                UNMANNED_TOLERANCES["frame_wrench"][mode],
            )
        )
    say("static balance")
    for u in (-0.06, 0.06):
        lean, offset = static_balance_residual(params, m, Pose(u, 0.0, 0.0))
        rows.append(
            Row(
                f"static balance, load at u = {u:+g} m: lateral CoM offset at the reference lean "
                f"{lean:+.6f} rad [m]",
                offset,
                0.0,
                abs(offset),
                UNMANNED_TOLERANCES["static_offset"][mode],
            )
        )
    return rows
