"""The unmanned bicycle's mechanism in a simulation: joint access, platform-pose control and
a riding controller.

:class:`PlatformPoseController` realizes a commanded platform pose (u, w, B) with
actuator-level feedback: the joint targets come from the closed-form inverse kinematics
(:mod:`bikesim.mechanism`), each of the four actuators runs a PD loop on its own joint,
plus a feed-forward of the efforts that hold the platform and load against gravity
(minimum-norm through the force map).  Targets from the inverse kinematics are
consistent, so the redundant loops do not fight at the target.

:class:`UnmannedRideController` balances and steers the unmanned bicycle in motion: the
steer-torque LQR, heading and speed loops of :mod:`bikesim.control`, designed on the
Whipple model with the mechanism frozen at its nominal pose
(:func:`bikesim.reference.unmanned.frozen_parameters`), plus a tilt assist that shifts
the load against the lean error (u = −k_tilt (φ − φ_ref), held by the pose controller).

:class:`StandstillTiltController` balances it at rest with the steer locked by the tilt
torque alone (an LQR on :func:`standstill_tilt_model`, the standstill lean model of
:mod:`bikesim.reference.unmanned` extended to the platform's rotation).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from bikesim import names
from bikesim.control import HeadingController, LQRController, SpeedController
from bikesim.mechanism import Joints as JointValues
from bikesim.mechanism import (
    MechanismParameters,
    Pose,
    effort_limits,
    efforts_for_wrench,
    forward_kinematics,
    inverse_kinematics,
    min_norm_efforts,
    platform_state,
    workspace_travel,
)
from bikesim.model_unmanned import DELTA_JOINTS, MECHANISM_ACTUATORS, PSI_JOINTS, joint_positions
from bikesim.parameters import WhippleParameters
from bikesim.reference.unmanned import (
    body_rotations,
    frozen_parameters,
    mechanism_masses,
    own_inertia_tensors,
    standstill_lean_model,
)
from bikesim.sim import Simulation

FloatArray = NDArray[np.float64]


class MechanismJoints:
    """Positions and rates of (ψ₁, ψ₂, δ₁, δ₂) in a simulation of the unmanned bicycle
    (:meth:`on` for a bare model and data, e.g. the welded-frame model)."""

    def __init__(self, sim: Simulation) -> None:
        if sim.mechanism is None:
            raise ValueError("sim: not an unmanned bicycle (no mechanism)")
        self._bind(sim.model, sim.data, sim.mechanism, sim.forward)

    @classmethod
    def on(
        cls, model: mujoco.MjModel, data: mujoco.MjData, mechanism: MechanismParameters
    ) -> MechanismJoints:
        """The mechanism's joints in ``model``/``data`` (built by :mod:`bikesim.model_unmanned`)."""
        joints = cls.__new__(cls)
        joints._bind(model, data, mechanism, lambda: mujoco.mj_forward(model, data))
        return joints

    def _bind(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        mechanism: MechanismParameters,
        forward: Callable[[], None],
    ) -> None:
        self.model, self.data, self._forward = model, data, forward
        self.mechanism = mechanism
        joints = PSI_JOINTS + DELTA_JOINTS
        self._q = np.array([model.joint(j).qposadr[0] for j in joints])
        self._v = np.array([model.joint(j).dofadr[0] for j in joints])
        self._actuators = np.array([model.actuator(a).id for a in MECHANISM_ACTUATORS])
        # The hinges measure ψᵢ − ψ₀ (zero at the nominal pose).
        self._offset = np.array([mechanism.nominal_angle] * 2 + [0.0, 0.0])

    def positions(self) -> FloatArray:
        return self.data.qpos[self._q] + self._offset

    def rates(self) -> FloatArray:
        return self.data.qvel[self._v].copy()

    def set_positions(self, values: FloatArray) -> None:
        """Place the mechanism at consistent (ψ₁, ψ₂, δ₁, δ₂) (at rest) and recompute the
        kinematics; the platform hinge follows from the forward kinematics' B."""
        joints = JointValues(*np.asarray(values, dtype=float))
        pose, closure = forward_kinematics(self.mechanism, joints)
        if abs(closure) > 1e-9:
            raise ValueError(f"values: the loop does not close ({closure:.3g} m); use inverse_kinematics")
        for name, value in joint_positions(self.mechanism, joints, pose.B).items():
            self.data.qpos[self.model.joint(name).qposadr[0]] = value
        self.data.qvel[self._v] = 0.0
        self._forward()

    def apply(self, efforts: FloatArray) -> None:
        """Set the four actuators' controls (τ_ψ₁, τ_ψ₂ [N m], F_δ₁, F_δ₂ [N])."""
        self.data.ctrl[self._actuators] = efforts


@dataclass
class PlatformPoseController:
    """PD on each mechanism joint towards the inverse kinematics of the commanded pose.

    Gains: ``kp_psi`` [N m/rad], ``kd_psi`` [N m s/rad], ``kp_delta`` [N/m],
    ``kd_delta`` [N s/m].  The feed-forward holds the platform and load (mass
    m_platform + m_load) against gravity g along −q.
    """

    mechanism: MechanismParameters
    g: float = 9.81
    kp_psi: float = 300.0
    kd_psi: float = 6.0
    kp_delta: float = 8000.0
    kd_delta: float = 150.0

    def efforts(self, pose: Pose, positions: FloatArray, rates: FloatArray) -> FloatArray:
        m = self.mechanism
        target = inverse_kinematics(m, pose).as_array()
        kp = np.array([self.kp_psi, self.kp_psi, self.kp_delta, self.kp_delta])
        kd = np.array([self.kd_psi, self.kd_psi, self.kd_delta, self.kd_delta])
        weight = (m.m_platform + m.m_load) * self.g
        feedforward = efforts_for_wrench(m, pose, np.array([0.0, weight, 0.0]))
        limits = effort_limits(m)
        return np.clip(feedforward + kp * (target - positions) - kd * rates, -limits, limits)


@dataclass
class TiltTorqueController:
    """Realizes a commanded tilt torque through the four mechanism actuators.

    The tilt torque T [N m] is the moment about the crossbar (forward) axis that the mechanism
    exerts on the platform, positive in the sense of B and of the lean (right side down);
    its reaction acts on the rear frame through the base joints, and nothing else pushes on
    the frame.  The efforts are the minimum-norm (limit-weighted) solution of
    Jᵀ efforts = (F_u, F_w + (m_platform + m_load) g, T) (:func:`efforts_for_wrench`),
    where F_u, F_w hold the platform's position at (u, w) = ``hold`` with a task-space PD
    (``kp`` [N/m], ``kd`` [N s/m]).  The rotation B is left to the torque, except for an
    optional centring spring and damper (``kp_rotation`` [N m/rad], ``kd_rotation``
    [N m s/rad], default 0) added to the moment, which keeps a zero command from letting
    the platform tip over; with it a constant torque turns the platform to B = T/kp_rotation
    and the frame feels the torque only while the platform turns.  Efforts beyond a limit
    are scaled down together (direction kept).
    """

    mechanism: MechanismParameters
    g: float = 9.81
    kp: float = 2000.0
    kd: float = 80.0
    hold: tuple[float, float] = (0.0, 0.0)
    kp_rotation: float = 0.0
    kd_rotation: float = 0.0

    def efforts(self, torque: float, positions: FloatArray, rates: FloatArray) -> FloatArray:
        m = self.mechanism
        pose, pose_rates, J = platform_state(m, positions, rates)
        weight = (m.m_platform + m.m_load) * self.g
        force_u = self.kp * (self.hold[0] - pose.u) - self.kd * pose_rates[0]
        force_w = self.kp * (self.hold[1] - pose.w) - self.kd * pose_rates[1] + weight
        moment = float(torque) - self.kp_rotation * pose.B - self.kd_rotation * pose_rates[2]
        efforts = min_norm_efforts(m, pose, np.array([force_u, force_w, moment]), jacobian=J)
        return np.asarray(efforts / max(1.0, float(np.max(np.abs(efforts) / effort_limits(m)))))


class UnmannedRideController:
    """Pedal, steer and tilt for the unmanned bicycle at a target speed and heading.

    ``__call__(sim)`` sets all six controls of the simulation: pedal torque (PI on speed),
    steer torque (LQR on (φ, δ, φ̇, δ̇) with the heading loop's lean reference) and the
    four mechanism efforts (:class:`PlatformPoseController` towards the platform pose
    (−k_tilt (φ − φ_ref), 0, 0), clipped to ``max_shift``).  ``tilt=False`` holds the
    platform centred.  Heading ψ and lean φ are the paper's (positive to the right).

    Parameters: ``speed`` [m/s], ``heading`` [rad], ``k_tilt`` [m/rad], ``max_shift`` [m],
    ``period`` — control period [s] (controls are held in between; a multiple of the
    simulation's timestep).
    """

    def __init__(
        self,
        sim: Simulation,
        speed: float,
        heading: float = 0.0,
        *,
        tilt: bool = True,
        k_tilt: float = 0.5,
        max_shift: float = 0.08,
        period: float = 1e-3,
    ) -> None:
        self.joints = MechanismJoints(sim)
        m = self.joints.mechanism
        self.speed, self.heading = float(speed), float(heading)
        self.tilt, self.k_tilt, self.max_shift = tilt, float(k_tilt), float(max_shift)
        self.every = max(1, round(period / sim.timestep))
        self.lqr = LQRController(frozen_parameters(sim.params, m))
        self.heading_loop = HeadingController(g=sim.params.g)
        pedal_limit = float(sim.model.actuator(names.PEDAL).ctrlrange[1])
        self.speed_loop = SpeedController(pedal_limit, self.every * sim.timestep)
        self.pose_control = PlatformPoseController(m, g=sim.params.g)
        self._steer_limit = float(sim.model.actuator(names.STEER_MOTOR).ctrlrange[1])
        self._pedal, self._steer = (
            sim.model.actuator(names.PEDAL).id,
            sim.model.actuator(names.STEER_MOTOR).id,
        )
        self._calls = 0

    def __call__(self, sim: Simulation) -> None:
        """Update the controls (every ``period``); call once before each ``sim.step()``."""
        self._calls += 1
        if (self._calls - 1) % self.every:
            return
        v = sim.forward_speed()
        yaw = sim.yaw_roll_pitch()[0]
        error = math.remainder(self.heading - yaw, math.tau)
        lean_ref = self.heading_loop.lean_reference(v, error)
        x = np.array([sim.lean(), sim.steer(), sim.lean_rate(), sim.steer_rate()])
        steer = self.lqr.steer_torque(v, x, lean_ref)
        sim.data.ctrl[self._steer] = min(max(steer, -self._steer_limit), self._steer_limit)
        sim.data.ctrl[self._pedal] = self.speed_loop(v - self.speed)
        shift = -self.k_tilt * (x[0] - lean_ref) if self.tilt else 0.0
        shift = min(max(shift, -self.max_shift), self.max_shift)
        self.joints.apply(
            self.pose_control.efforts(Pose(shift, 0.0, 0.0), self.joints.positions(), self.joints.rates())
        )


# -- standstill balance by the tilt torque alone -----------------------------------------------


@dataclass(frozen=True)
class StandstillTiltModel:
    """Linearized lean of the unmanned bicycle at rest, steer locked, with the platform free to
    shift (u) and rotate (B) and its height held (w = 0): q = (φ, u, B) about the upright
    nominal pose, at rest,

        M q̈ = K q + (0, F_u, M_B),

    with F_u, M_B the mechanism's generalized forces along u and B (the platform wrench; by
    virtual work, :func:`bikesim.mechanism.wrench_from_efforts`).  Paper axes (x forward, y
    right, z down); a body i at (yᵢ, zᵢ) in the frame, turned by αᵢ in the sense of the lean:

    * M₀₀ the inertia about the contact line; M₀ⱼ = Σ m (y ∂z/∂qⱼ − z ∂y/∂qⱼ) + I ∂α/∂qⱼ;
      Mᵢⱼ = Σ m ∂r/∂qᵢ · ∂r/∂qⱼ + I ∂α/∂qᵢ ∂α/∂qⱼ (i, j ∈ {u, B});
    * K₀₀ = g Σmh; K₀ⱼ = g ∂(Σ m y)/∂qⱼ; Kᵢⱼ = g Σ m ∂²z/∂qᵢ∂qⱼ (the load above the platform
      makes K_BB > 0: it tips the platform over unless the mechanism holds it).

    The (φ, u) block is :func:`bikesim.reference.unmanned.standstill_lean_model`'s (whose
    coupling omits the y ∂z/∂u term of the branch bars, 4e-4 relative); the B row and column
    extend it to the platform rotation, which is what the tilt torque of
    ``UnmannedBicycle-v0`` drives (the environment holds u with a task-space PD).  As there,
    with e = Σⱼ M₀ⱼ qⱼ, ë = λ² e + g Σⱼ βⱼ qⱼ (j = u, B) with βⱼ = K₀ⱼ/g − Σmh M₀ⱼ / M₀₀, so
    with u held at zero no tilt command recovers, from rest, a lean above
    |β_B| B_max / Σmh (:meth:`recoverable_lean`).
    """

    mass: FloatArray
    """M (3×3): the mass matrix of (φ, u, B), SI units (kg m² for φ and B, kg for u)."""
    stiffness: FloatArray
    """K (3×3): the gravity stiffness of (φ, u, B) (generalized force per unit coordinate)."""
    g: float

    @property
    def mass_height(self) -> float:
        """Σmh [kg m]."""
        return float(self.stiffness[0, 0] / self.g)

    @property
    def growth_rate(self) -> float:
        """λ [1/s]: the lean's growth rate with the platform held still."""
        return math.sqrt(self.stiffness[0, 0] / self.mass[0, 0])

    @property
    def beta(self) -> FloatArray:
        """(β_u [kg], β_B [kg m/rad]): how strongly a platform shift or rotation turns the
        unstable mode (sign included)."""
        return np.asarray(
            self.stiffness[0, 1:] / self.g - self.mass_height * self.mass[0, 1:] / self.mass[0, 0]
        )

    def recoverable_lean(self, rotation_travel: float) -> float:
        """The largest initial lean [rad] from which a platform rotation |B| ≤ ``rotation_travel``
        [rad] (u held at zero) can bring the bicycle back (at rest, steer locked)."""
        return float(abs(self.beta[1]) * rotation_travel / self.mass_height)

    def system(
        self,
        hold_stiffness: float,
        hold_damping: float,
        rotation_stiffness: float,
        rotation_damping: float,
    ) -> tuple[FloatArray, FloatArray]:
        """(A 6×6, b 6) of ẋ = A x + b T on x = (φ, u, B, φ̇, u̇, Ḃ) with the platform driven as
        :class:`TiltTorqueController` does: F_u = −k u − c u̇ (``hold_*`` [N/m], [N s/m]) and
        M_B = T − k_B B − c_B Ḃ (``rotation_*`` [N m/rad], [N m s/rad]) for a tilt torque T [N m]."""
        stiffness = self.stiffness - np.diag([0.0, hold_stiffness, rotation_stiffness])
        damping = -np.diag([0.0, hold_damping, rotation_damping])
        inverse = np.linalg.inv(self.mass)
        A = np.block([[np.zeros((3, 3)), np.eye(3)], [inverse @ stiffness, inverse @ damping]])
        b = np.concatenate([np.zeros(3), inverse @ np.array([0.0, 0.0, 1.0])])
        return A, b


def standstill_tilt_model(
    p: WhippleParameters, m: MechanismParameters, step: float = 1e-4
) -> StandstillTiltModel:
    """:class:`StandstillTiltModel` about the nominal pose: the lean inertia and Σmh of
    :func:`bikesim.reference.unmanned.standstill_lean_model`, the mechanism terms by central
    differences (``step`` [m, rad]) of its closed-form body positions and rotations."""
    base = standstill_lean_model(p, m)
    nominal = Pose(0.0, 0.0, 0.0)
    own = {name: float(tensor[0, 0]) for name, tensor in own_inertia_tensors(m, nominal).items()}
    directions = (np.array([step, 0.0]), np.array([0.0, step]))  # along (u, B)

    def bodies(d: FloatArray) -> tuple[dict[str, FloatArray], dict[str, float]]:
        pose = Pose(float(d[0]), 0.0, float(d[1]))
        return {b.name: b.com for b in mechanism_masses(m, pose)}, body_rotations(m, pose)

    masses = {b.name: (b.mass, b.com) for b in mechanism_masses(m, nominal)}
    slopes = []  # per coordinate: body → (∂r/∂q, ∂α/∂q)
    for d in directions:
        (r_plus, a_plus), (r_minus, a_minus) = bodies(d), bodies(-d)
        slopes.append(
            {
                n: ((r_plus[n] - r_minus[n]) / (2 * step), (a_plus[n] - a_minus[n]) / (2 * step))
                for n in masses
            }
        )
    mass, stiffness = np.zeros((3, 3)), np.zeros((3, 3))
    mass[0, 0], stiffness[0, 0] = base.inertia, base.mass_height
    for i in range(2):
        for name, (mb, com) in masses.items():
            dr, da = slopes[i][name]
            mass[0, i + 1] += mb * (com[1] * dr[2] - com[2] * dr[1]) + own[name] * da
            stiffness[0, i + 1] += mb * dr[1]
            for j in range(2):
                dr_j, da_j = slopes[j][name]
                mass[i + 1, j + 1] += mb * float(dr @ dr_j) + own[name] * da * da_j

    def moment_z(d: FloatArray) -> float:
        return sum(mb * com[2] for (mb, _), com in zip(masses.values(), bodies(d)[0].values(), strict=True))

    for i, di in enumerate(directions):
        for j, dj in enumerate(directions):
            stiffness[i + 1, j + 1] = (
                moment_z(di + dj) - moment_z(di - dj) - moment_z(-di + dj) + moment_z(-di - dj)
            ) / (4 * step * step)
    mass[1:, 0], stiffness[1:, 0] = mass[0, 1:], stiffness[0, 1:]
    return StandstillTiltModel(mass=mass, stiffness=p.g * stiffness, g=p.g)


#: Default state weights of :class:`StandstillTiltController` on (φ, u, B, φ̇, u̇, Ḃ), Bryson's
#: rule on the positions (10 mrad of lean, 5 cm of shift, 0.7 rad of platform rotation), rates
#: unweighted; units 1/rad², 1/m², 1/rad².
STANDSTILL_Q = (1.0 / 0.01**2, 1.0 / 0.05**2, 1.0 / 0.7**2, 0.0, 0.0, 0.0)
#: Default tilt-torque weight, 1 / (1 N m)² [1/(N m)²].  The tilt torque moves the lean so weakly
#: that the gain is then already near the minimum-energy stabilizing one (a larger r barely
#: lowers it); a much smaller r (e.g. 1 / (34 N m)²) saturates the torque from a few mrad and
#: ends in a limit cycle of ±0.01 rad instead of settling.
STANDSTILL_R = 1.0


class StandstillTiltController:
    """Balance at standstill by the tilt torque alone, for ``UnmannedBicycle-v0`` with
    ``target_speed=0`` and ``lock_steer=True``: pedal and steer torque zero, tilt torque
    T = −G x on x = (φ, u, B, φ̇, u̇, Ḃ) from the observation, clipped to the action range.

    G is the discrete-time LQR gain (cost Σ xᵀQx + r T²) of :func:`standstill_tilt_model`
    closed with the environment's own realization of the tilt torque (its
    :class:`TiltTorqueController`: u held by the task-space PD, B centred), sampled with a zero-
    order hold at the control period ``env.dt``: the platform's own modes (time constants down
    to ≈ 5 ms) are not slow against the 10 ms period.  Units: G in N m per (rad, m, rad, rad/s,
    m/s, rad/s).  From rest the bicycle is recoverable only below
    :meth:`StandstillTiltModel.recoverable_lean` (≈ 4.0 mrad for the default mechanism).

    Parameters
    ----------
    env
        The environment (wrapped or not): parameters, mechanism, tilt realization, control
        period, action range and observation layout come from it.
    q
        Diagonal state weights (:data:`STANDSTILL_Q`) or a 6×6 matrix.
    r
        Tilt-torque weight [1/(N m)²] (:data:`STANDSTILL_R`).
    """

    #: Observation names of x = (φ, u, B, φ̇, u̇, Ḃ) in ``env.observation_spec``.
    STATE = (
        "lean φ",
        "platform shift u (right > 0)",
        "platform rotation B (right end down > 0)",
        "lean rate φ̇",
        "platform shift rate u̇",
        "platform rotation rate Ḃ",
    )

    def __init__(
        self, env: Any, q: Sequence[float] | ArrayLike = STANDSTILL_Q, r: float = STANDSTILL_R
    ) -> None:
        base = getattr(env, "unwrapped", env)
        names_ = [entry[0] for entry in base.observation_spec]
        self.index = [names_.index(name) for name in self.STATE]
        self.low = np.asarray(base.action_space.low, dtype=float)
        self.high = np.asarray(base.action_space.high, dtype=float)
        tilt = base.tilt
        self.model = standstill_tilt_model(base.params, base.mechanism)
        A, b = self.model.system(tilt.kp, tilt.kd, tilt.kp_rotation, tilt.kd_rotation)
        Q = np.asarray(q, dtype=float)
        Q = np.diag(Q) if Q.ndim == 1 else Q
        weight = float(r)
        # Zero-order hold over one control period: exp([[A, b], [0, 0]] dt).
        augmented = np.zeros((7, 7))
        augmented[:6, :6], augmented[:6, 6] = A, b
        transition = scipy.linalg.expm(augmented * float(base.dt))
        Ad, bd = transition[:6, :6], transition[:6, 6:]
        P = scipy.linalg.solve_discrete_are(Ad, bd, Q, np.array([[weight]]))
        self.Q, self.r = Q, weight
        self.gain = np.linalg.solve(weight + bd.T @ P @ bd, bd.T @ P @ Ad).ravel()
        self.closed_loop = Ad - bd @ self.gain[None, :]

    def reset(self) -> None:
        pass

    def __call__(self, obs: ArrayLike) -> NDArray[np.float32]:
        x = np.asarray(obs, dtype=float)[self.index]
        action = np.zeros(len(self.low))
        action[2] = -float(self.gain @ x)
        return np.clip(action, self.low, self.high).astype(np.float32)


# -- standstill balance by shifting the load ---------------------------------------------------

#: The steer lock of :func:`lock_steer` [N m/rad], [N m s/rad]: ≈ 45 Hz and overdamped on the
#: front assembly's ≈ 0.25 kg m² about the steer axis.
STEER_LOCK_STIFFNESS = 2.0e4
STEER_LOCK_DAMPING = 200.0


def lock_steer(
    sim: Simulation, stiffness: float = STEER_LOCK_STIFFNESS, damping: float = STEER_LOCK_DAMPING
) -> None:
    """Lock the steer at δ = 0 with a stiff spring and damper on its joint (MuJoCo joint
    stiffness and damping: passive forces, the damper integrated implicitly), as a
    mechanical steering lock would; the steer motor is left to the caller (zero torque)."""
    m = sim.model
    steer = m.joint(names.STEER)
    m.jnt_stiffness[steer.id] = stiffness
    m.qpos_spring[steer.qposadr[0]] = 0.0
    m.dof_damping[steer.dofadr[0]] = damping


@dataclass
class StandstillShiftController:
    """Balance at rest with the steer locked by shifting the load sideways: an LQR designed on
    the linearized standstill lean model (:func:`~bikesim.reference.unmanned.standstill_lean_model`)
    with the platform shift u as a kinematic input.

    With u imposed, the model's first row reads φ̈ = (g Σmh φ + g m_y u − k ü) / M, a linear
    system in x = (φ, φ̇, u, u̇) driven by a = ü.  The gain K (continuous LQR, weights
    ``q`` on x and ``r`` on a) gives a = −K x from the measured lean, platform shift and
    their rates; a is integrated into the commanded shift (clipped to ± ``travel`` [m]),
    which :class:`PlatformPoseController` holds through the four actuators.  Called every
    ``period`` [s]; units of K: m/s² per (rad, rad/s, m, m/s).  ``travel`` defaults to 95 % of
    the mechanism's :func:`~bikesim.mechanism.workspace_travel` along u.
    """

    mechanism: MechanismParameters
    params: WhippleParameters
    q: tuple[float, float, float, float] = (1000.0, 0.0, 1.0, 0.0)
    r: float = 0.01
    period: float = 0.001
    travel: float | None = None

    def __post_init__(self) -> None:
        self.limit = (
            0.95 * workspace_travel(self.mechanism, "u") if self.travel is None else float(self.travel)
        )
        """The shift command's bound [m]."""
        model = standstill_lean_model(self.params, self.mechanism)
        M, k, g = model.inertia, model.coupling, model.g
        A = np.array(
            [
                [0.0, 1.0, 0.0, 0.0],
                [g * model.mass_height / M, 0.0, g * model.shift_moment / M, 0.0],
                [0.0, 0.0, 0.0, 1.0],
                [0.0, 0.0, 0.0, 0.0],
            ]
        )
        b = np.array([[0.0], [-k / M], [0.0], [1.0]])
        P = scipy.linalg.solve_continuous_are(A, b, np.diag(self.q), np.array([[self.r]]))
        self.gain = (b.T @ P).ravel() / self.r
        self.closed_loop = A - b @ self.gain[None, :]
        self.servo = PlatformPoseController(self.mechanism, g=self.params.g)
        self.reset()

    def reset(self) -> None:
        self.shift, self.shift_rate = 0.0, 0.0

    def efforts(self, lean: float, lean_rate: float, positions: FloatArray, rates: FloatArray) -> FloatArray:
        """The actuator efforts for one control period, from the measured lean [rad], lean rate
        [rad/s] and joint state (ψ₁, ψ₂, δ₁, δ₂ and rates)."""
        pose, pose_rates, _ = platform_state(self.mechanism, positions, rates)
        a = -float(self.gain @ np.array([lean, lean_rate, pose.u, pose_rates[0]]))
        self.shift_rate += a * self.period
        self.shift = min(self.limit, max(-self.limit, self.shift + self.shift_rate * self.period))
        return self.servo.efforts(Pose(self.shift, 0.0, 0.0), positions, rates)
