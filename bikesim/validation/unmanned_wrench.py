"""The force and moment the unmanned bicycle's mechanism exerts on its frame: MuJoCo against the
reference for the same efforts (``bikesim compare --params unmanned`` rows).

MuJoCo's side is Newton and Euler over the six mechanism bodies from MuJoCo's accelerations
(:func:`mujoco_mechanism_wrench`): whatever enforces the loop closure — MuJoCo's equality in
the fast mode, the native callback in the exact one — acts inside the mechanism and drops out
of the sum, so what is left is what the rear frame supplies through the base joints.  The
reference's is :meth:`bikesim.reference.unmanned_dynamics.UnmannedBicycleModel.mechanism_wrench`
on the 18-coordinate model's accelerations for the same state and efforts.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from bikesim.conventions import point_from_mujoco
from bikesim.mechanism import MechanismParameters, Pose, inverse_kinematics
from bikesim.model import names
from bikesim.parameters import WhippleParameters
from bikesim.reference.nonlinear import Torques
from bikesim.reference.standstill import load_shift_servo
from bikesim.reference.unmanned_simulate import UnmannedReferenceSimulator
from bikesim.sim.unmanned import UnmannedSimulation
from bikesim.states import UprightState

FloatArray = NDArray[np.float64]


#: The states of the frame-wrench check: (upright state, platform pose, servo command).
FRAME_WRENCH_CASES = (
    ("at rest, load centred, command +0.1 m", UprightState(speed=0.0), Pose(0.0, 0.0, 0.0), 0.1),
    ("at rest leaning 0.05 rad, load at +0.08 m, command -0.1 m", UprightState(speed=0.0, lean=0.05),
     Pose(0.08, 0.0, 0.0), -0.1),
    ("5.5 m/s, lean 0.1 rad, rate 0.3 rad/s, platform (-0.06 m, 0, 0.1 rad), command +0.05 m",
     UprightState(speed=5.5, lean=0.1, steer=0.05, lean_rate=0.3), Pose(-0.06, 0.0, 0.1), 0.05),
)  # fmt: skip


@dataclass(frozen=True)
class FrameWrench:
    """The force [N] and moment about the mounting point [N m] that the mechanism exerts on
    the rear frame (world, paper axes), MuJoCo and reference, for the same state and efforts."""

    efforts: FloatArray
    mujoco_force: FloatArray
    mujoco_moment: FloatArray
    reference_force: FloatArray
    reference_moment: FloatArray
    lean_axis: FloatArray
    """The rear frame's forward (crossbar) axis, world paper axes: the lean moment is along it."""

    @property
    def lean_moment(self) -> tuple[float, float]:
        """(MuJoCo, reference) moment about the crossbar axis [N m]."""
        return float(self.mujoco_moment @ self.lean_axis), float(self.reference_moment @ self.lean_axis)

    @property
    def error(self) -> float:
        """max |MuJoCo − reference| over the force and moment components, relative to the
        largest reference component."""
        diff = np.concatenate(
            [self.mujoco_force - self.reference_force, self.mujoco_moment - self.reference_moment]
        )
        scale = max(float(np.max(np.abs(self.reference_force))), float(np.max(np.abs(self.reference_moment))))
        return float(np.max(np.abs(diff))) / scale


def mujoco_mechanism_wrench(sim: UnmannedSimulation) -> tuple[FloatArray, FloatArray]:
    """The force and moment (about the mounting point) that the mechanism exerts on the rear
    frame in MuJoCo's current motion (world, paper axes): Newton and Euler over the six
    mechanism bodies from MuJoCo's accelerations (``mj_rnePostConstraint``), whatever enforces
    the loop (MuJoCo's equality or the exact mode's callback: internal either way)."""
    m, d = sim.model, sim.data
    mujoco.mj_rnePostConstraint(m, d)
    rear = m.body(names.REAR_FRAME).id
    mech = sim.mechanism
    mount = d.xpos[rear] + d.xmat[rear].reshape(3, 3) @ np.array(
        [mech.mount_x, 0.0, mech.mount_height - sim.params.rR]
    )
    force, moment = np.zeros(3), np.zeros(3)
    for body in range(m.nbody):
        if not _is_mechanism(m, body, rear):
            continue
        # cvel and cacc are spatial, at the tree's centre of mass c (cacc with the world
        # accelerating up by g): the classical acceleration of the body's centre of mass p is
        # a = cacc_lin + α × (p − c) + ω × v_p, minus that g.
        r = d.xipos[body] - d.subtree_com[m.body_rootid[body]]
        omega, alpha = d.cvel[body][:3], d.cacc[body][:3]
        velocity = d.cvel[body][3:] + np.cross(omega, r)
        acc = d.cacc[body][3:] + np.cross(alpha, r) + np.cross(omega, velocity)  # a − g
        R = d.ximat[body].reshape(3, 3)
        inertia = R @ np.diag(m.body_inertia[body]) @ R.T
        pull = m.body_mass[body] * acc
        force -= pull
        moment -= np.cross(d.xipos[body] - mount, pull) + inertia @ alpha + np.cross(omega, inertia @ omega)
    return point_from_mujoco(*force), point_from_mujoco(*moment)


def _is_mechanism(m: mujoco.MjModel, body: int, rear: int) -> bool:
    """Whether ``body`` hangs from the rear frame through the mechanism (a branch's subtree)."""
    while m.body_parentid[body] != rear:
        body = int(m.body_parentid[body])
        if body == 0:
            return False
    return m.body(body).name in ("branch1_lower", "branch2_lower")


def compare_frame_wrench(
    params: WhippleParameters,
    m: MechanismParameters,
    state: UprightState,
    pose: Pose,
    command: float,
    mode: str = "exact",
) -> FrameWrench:
    """The load-position servo's efforts for ``command`` [m] at ``state`` with the platform at
    rest (relative to the frame) at ``pose``: what they make the mechanism exert on the frame in
    MuJoCo (native servo, ``mode``) and in the 18-coordinate reference given the same efforts."""
    servo = load_shift_servo(params, m)
    sim = UnmannedSimulation(params, m, mode=mode, servo=servo)
    sim.set_upright(state)
    sim.joints.set_positions(inverse_kinematics(m, pose).as_array())
    sim.command(command)
    sim.forward()  # the native servo writes the efforts for this state
    efforts = sim.joints.efforts()
    mj_force, mj_moment = mujoco_mechanism_wrench(sim)
    reference = UnmannedReferenceSimulator(params, m)
    q, qd = reference.state(reference.initial(state, pose))
    qdd = reference.model.accelerations(q, qd, Torques(), efforts)
    ref_force, ref_moment = reference.model.mechanism_wrench(q, qd, qdd)
    rear = sim.model.body(names.REAR_FRAME).id
    axis = point_from_mujoco(*sim.data.xmat[rear].reshape(3, 3)[:, 0])
    return FrameWrench(efforts, mj_force, mj_moment, ref_force, ref_moment, axis)
