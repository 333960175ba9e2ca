"""How one command drives the 2-RHR mechanism: the platform servo (no mujoco).

The mechanism has four actuators (τ_ψ₁, τ_ψ₂, F_δ₁, F_δ₂) for a platform of three degrees of
freedom (u, w, B; :mod:`bikesim.mechanism.kinematics`).  A :class:`PlatformServo` turns one
scalar command c into the four efforts, as the environments' mechanism action does, in three
steps that every realization (Python here, the native callback, the JAX twin) evaluates in
this order:

1. the platform pose p = (u, w, B) and its rates ṗ from the joint state (closed-form forward
   kinematics, least-squares inverse of the velocity Jacobian);
2. the platform wrench (F_u [N], F_w [N], M_B [N m]) of the servo law, per coordinate i,

       wrenchᵢ = ((fᵢ c + kᵢ ((hᵢ + tᵢ c) − pᵢ)) − dᵢ ṗᵢ) + gᵢ

   with stiffness k, damping d, held pose h, command-to-target gains t, command-to-force
   gains f and the feed-forward g = (0, (m_platform + m_load) g, 0) that carries the platform
   and load;
3. the minimum-norm limit-weighted efforts of that wrench (:func:`min_norm_efforts`), scaled
   down together when one exceeds its limit (direction kept).

Two servos are named (:data:`KINDS`):

* ``"shift"`` — c is the commanded **lateral position of the load**, the platform shift u
  [m]: t = (1, 0, 0), f = 0; u, w and B each held by a critically damped servo of natural
  frequency ω (gains from the coordinate's own inertia and gravity stiffness at the nominal
  pose, :func:`shift_servo`).  The load moves where it is told; the frame feels the servo's
  reaction at the base joints while the load accelerates, and the load's weight displaced by u.
* ``"rotation"`` — c is the **tilt torque** on the platform about the crossbar axis [N m]
  (``UnmannedBicycle-v0``'s action): t = 0, f = (0, 0, 1); u, w held by a task-space PD, B
  centred by a soft spring and damper (:func:`rotation_servo`), so the frame feels the
  torque only while the platform turns.

Why the load's *position*: it is what moves the centre of gravity (the static lean it holds
is (m_platform + m_load) u / Σm h, the design study's static bound), a zero command is the
rigid, centred load of the frozen-mechanism bicycle (so ``zero_mechanism`` is a clean
ablation), and the command is bounded by the workspace.  A lateral *force* would leave the
load free to slide at zero command; the platform's *rotation* moves the load's centre of
gravity only by its height above the platform times B, and a held tilt torque ends with the
platform at rest, so the frame feels it only while the platform turns (v0's finding).

The bracketing of step 2 is part of the definition: with it the rotation servo's wrench is
bit for bit the one of version 0 (``command − k_B B − d_B Ḃ`` and ``k (h − u) − d u̇``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from bikesim.mechanism.kinematics import (
    Pose,
    available_tilt_torque,
    effort_limits,
    min_norm_efforts,
    platform_state,
    workspace_travel,
)
from bikesim.mechanism.parameters import MechanismParameters

FloatArray = NDArray[np.float64]

#: The named servos, in the order the environments document them.
KINDS = ("shift", "rotation")
#: The shift servo's default natural frequency ω [rad/s] and damping ratio: a load step settles
#: in ≈ 0.25 s, four times faster than the unmanned bicycle's fastest falling mode (λ ≈ 4 1/s).
SHIFT_FREQUENCY = 25.0
SHIFT_DAMPING_RATIO = 1.0
#: The shift command's range as a fraction of the workspace travel along u: the last 5 % are
#: left to the servo's overshoot and the joint limits.
SHIFT_RANGE_FRACTION = 0.95


@dataclass(frozen=True)
class PlatformServo:
    """The servo law of step 2 (module docstring); per coordinate (u, w, B)."""

    kind: str
    """``"shift"`` or ``"rotation"`` (what the command is)."""
    stiffness: tuple[float, float, float]
    """k [N/m, N/m, N m/rad]."""
    damping: tuple[float, float, float]
    """d [N s/m, N s/m, N m s/rad]."""
    hold: tuple[float, float, float]
    """h: the pose held at zero command [m, m, rad]."""
    command_target: tuple[float, float, float]
    """t: pose target per unit command."""
    command_force: tuple[float, float, float]
    """f: wrench per unit command."""
    weight: float
    """(m_platform + m_load) g [N], carried along w."""
    command_range: float
    """The command's bound ± [m for shift, N m for rotation]: what the actuators deliver."""

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"kind: must be one of {', '.join(KINDS)}, got {self.kind!r}")
        for name in ("stiffness", "damping", "hold", "command_target", "command_force"):
            values = getattr(self, name)
            if len(values) != 3 or not all(math.isfinite(v) for v in values):
                raise ValueError(f"{name}: must be three finite numbers, got {values!r}")
        if not (math.isfinite(self.command_range) and self.command_range > 0):
            raise ValueError(f"command_range: must be a positive number, got {self.command_range!r}")

    @property
    def unit(self) -> str:
        """The command's unit."""
        return "m" if self.kind == "shift" else "N m"

    def wrench(self, pose: Pose, rates: FloatArray, command: float) -> FloatArray:
        """(F_u, F_w, M_B) of the servo law at ``pose`` and pose ``rates`` for ``command``."""
        p = (pose.u, pose.w, pose.B)
        feed = (0.0, self.weight, 0.0)
        c = float(command)
        k, d, h, t, f = self.stiffness, self.damping, self.hold, self.command_target, self.command_force
        r = [float(x) for x in rates]
        return np.array(
            [((f[i] * c + k[i] * ((h[i] + t[i] * c) - p[i])) - d[i] * r[i]) + feed[i] for i in range(3)]
        )

    def efforts(
        self, m: MechanismParameters, command: float, positions: FloatArray, rates: FloatArray
    ) -> FloatArray:
        """The four efforts (τ_ψ₁, τ_ψ₂ [N m], F_δ₁, F_δ₂ [N]) for ``command`` (clipped to
        ± :attr:`command_range`) at the joint state (ψ₁, ψ₂, δ₁, δ₂) and rates: steps 1–3."""
        pose, pose_rates, J = platform_state(m, positions, rates)
        c = min(max(float(command), -self.command_range), self.command_range)
        efforts = min_norm_efforts(m, pose, self.wrench(pose, pose_rates, c), jacobian=J)
        return np.asarray(efforts / max(1.0, float(np.max(np.abs(efforts) / effort_limits(m)))))

    def as_numbers(self) -> list[float]:
        """k, d, h, t, f (three each) and the weight: the 16 numbers the native and JAX
        realizations read (``bikesim.sim.layout.SERVO``)."""
        return [
            *self.stiffness,
            *self.damping,
            *self.hold,
            *self.command_target,
            *self.command_force,
            self.weight,
        ]


def carried_weight(m: MechanismParameters, g: float) -> float:
    """(m_platform + m_load) g [N]: what the servos carry along w."""
    return (m.m_platform + m.m_load) * g


def rotation_servo(
    m: MechanismParameters,
    g: float,
    *,
    kp: float = 2000.0,
    kd: float = 80.0,
    kp_rotation: float = 30.0,
    kd_rotation: float = 3.0,
) -> PlatformServo:
    """The tilt-torque servo of ``UnmannedBicycle-v0``: the command is the moment about the
    crossbar axis on the platform [N m]; (u, w) held at zero by ``kp`` [N/m], ``kd``
    [N s/m]; B centred by ``kp_rotation`` [N m/rad] and ``kd_rotation`` [N m s/rad] (a held
    torque T ends with the platform at rest at B = T / kp_rotation); the range is what the
    actuators deliver at the nominal pose while holding the load (:func:`available_tilt_torque`)."""
    weight = carried_weight(m, g)
    return PlatformServo(
        kind="rotation",
        stiffness=(kp, kp, kp_rotation),
        damping=(kd, kd, kd_rotation),
        hold=(0.0, 0.0, 0.0),
        command_target=(0.0, 0.0, 0.0),
        command_force=(0.0, 0.0, 1.0),
        weight=weight,
        command_range=available_tilt_torque(m, Pose(0.0, 0.0, 0.0), weight),
    )


def shift_servo(
    m: MechanismParameters,
    g: float,
    inertia: tuple[float, float, float],
    rotation_stiffness: float,
    *,
    frequency: float = SHIFT_FREQUENCY,
    damping_ratio: float = SHIFT_DAMPING_RATIO,
) -> PlatformServo:
    """The load-position servo: the command is the platform shift u [m], within
    ± :data:`SHIFT_RANGE_FRACTION` of the workspace travel along u.

    Each coordinate i of (u, w, B) is a mass–spring–damper of natural frequency ``frequency``
    ω [rad/s] and damping ratio ``damping_ratio`` ζ on its own inertia Mᵢ (``inertia``: the
    diagonal of the standstill mass matrix, kg for u and w, kg m² for B;
    :func:`bikesim.reference.standstill.standstill_tilt_model` computes it):
    kᵢ = Mᵢ ω², dᵢ = 2 ζ Mᵢ ω; the rotation's stiffness adds the load's own tipping stiffness
    ``rotation_stiffness`` [N m/rad] (the load above the platform tips it over unless held).
    """
    if not (frequency > 0 and damping_ratio > 0):
        raise ValueError(f"frequency, damping_ratio: must be > 0, got {frequency!r}, {damping_ratio!r}")
    k = [float(mass * frequency**2) for mass in inertia]
    d = [float(2.0 * damping_ratio * mass * frequency) for mass in inertia]
    return PlatformServo(
        kind="shift",
        stiffness=(k[0], k[1], k[2] + max(0.0, float(rotation_stiffness))),
        damping=(d[0], d[1], d[2]),
        hold=(0.0, 0.0, 0.0),
        command_target=(1.0, 0.0, 0.0),
        command_force=(0.0, 0.0, 0.0),
        weight=carried_weight(m, g),
        command_range=SHIFT_RANGE_FRACTION * workspace_travel(m, "u"),
    )
