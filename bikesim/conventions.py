"""Frames, signs and coordinate conversions — the one place where they are written.

Two frames are used in bikesim:

* **Meijaard frame** (the parameters, the reference models): origin at the rear
  contact point, x forward, y right, z down.  Lean φ positive to the right, steer
  δ positive to the right, yaw ψ about z (down), pitch θ about y (right); the
  rear frame orientation is ``R = Rz(ψ) Rx(φ) Ry(θ)`` (yaw, then roll, then pitch).
* **MuJoCo frame** (the MJCF model, the simulation): x forward, y left, z up;
  the same physical axes turned by π about x: ``p_mujoco = T p_meijaard`` with
  ``T = diag(1, -1, -1)``.

In the MJCF model the rear frame body carries the free joint, its origin is the
rear wheel centre and its axes are the world axes in the upright, zero-steer,
zero-pitch configuration.  The signs of the joints are chosen so that

* the steer hinge axis points *down* the steer axis, so ``qpos[steer] = δ``;
* the wheel hinge axes point along +y (left), so a positive wheel rate rolls the
  bicycle forward; Meijaard's wheel angles are ``θ_R = -qpos[rear_wheel]`` and
  ``θ_F = -qpos[front_wheel]`` (he has v = -r_R θ̇_R);
* the MuJoCo roll, yaw and pitch of the rear frame are φ, -ψ and -θ.

Nothing outside this module converts between the two frames — but for one transcription:
the motion row an environment step reads is computed in C (``bikesim/sim/native/motion.c``,
:func:`yaw_roll_pitch_from_matrix`, :func:`yaw_roll_pitch_rates` and the ground position
written out operation for operation), and ``tests/sim/test_motion_row.py`` holds it equal to
these functions bit for bit.
"""

from __future__ import annotations

import math
from types import SimpleNamespace
from typing import Any

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

#: The array namespace of Python floats (``xp`` below): a few scalars are faster without numpy.
SCALAR = SimpleNamespace(sin=math.sin, cos=math.cos, stack=list)

#: Meijaard → MuJoCo axes (and back: T is its own inverse).
T_MEIJAARD_TO_MUJOCO = np.diag([1.0, -1.0, -1.0])


def point_to_mujoco(x: Any, y: Any, z: Any, xp: Any = np) -> Any:
    """A point or vector given in the Meijaard frame, in the MuJoCo frame (``T p``, written
    out: T is diagonal).  ``xp``: the array namespace of the result (numpy, or ``jax.numpy``
    for the batched engine, :mod:`bikesim.mjx`)."""
    if xp is np:
        return np.array([x, 0.0 - y, 0.0 - z], dtype=float)  # 0.0 - 0.0 is +0.0, as in T p
    return xp.stack([x, 0.0 - y, 0.0 - z])


def point_from_mujoco(x: Any, y: Any, z: Any, xp: Any = np) -> Any:
    """A point or vector given in the MuJoCo frame, in the Meijaard frame (T is an involution)."""
    return point_to_mujoco(x, y, z, xp)


def inertia_to_mujoco(ixx: float, iyy: float, izz: float, ixz: float) -> FloatArray:
    """An x–z symmetric inertia tensor (Meijaard axes) as MJCF ``fullinertia``.

    Returns ``[ixx, iyy, izz, ixy, ixz, iyz]`` in the MuJoCo axes: ``T I Tᵀ``
    flips the sign of the xz product because T flips z but not x.
    """
    tensor = np.array([[ixx, 0.0, ixz], [0.0, iyy, 0.0], [ixz, 0.0, izz]])
    t = T_MEIJAARD_TO_MUJOCO @ tensor @ T_MEIJAARD_TO_MUJOCO.T
    return np.array([t[0, 0], t[1, 1], t[2, 2], t[0, 1], t[0, 2], t[1, 2]])


def steer_axis_mujoco(lam: float) -> FloatArray:
    """Unit vector down the steer axis in the MuJoCo frame (the steer hinge axis).

    Down the axis, x grows (the axis is tilted back by λ): Meijaard
    ``(sin λ, 0, cos λ)``; positive rotation about it steers to the right.
    """
    return point_to_mujoco(math.sin(lam), 0.0, math.cos(lam))


#: Wheel spin axis in the wheel bodies' frames (MuJoCo): positive rate rolls forward.
WHEEL_AXIS_MUJOCO = np.array([0.0, 1.0, 0.0])


def quat_from_yaw_roll_pitch(psi: Any, phi: Any, theta: Any, xp: Any = np) -> Any:
    """MuJoCo quaternion (w, x, y, z) of the rear frame from Meijaard yaw, lean, pitch
    (``xp``: the array namespace, as in :func:`point_to_mujoco`)."""
    zero = 0.0 * psi
    qz = xp.stack([xp.cos(-psi / 2), zero, zero, xp.sin(-psi / 2)])
    qx = xp.stack([xp.cos(phi / 2), xp.sin(phi / 2), zero, zero])
    qy = xp.stack([xp.cos(-theta / 2), zero, xp.sin(-theta / 2), zero])
    return _qmul(_qmul(qz, qx, xp), qy, xp)


def yaw_roll_pitch_from_matrix(xmat: Any, xp: Any = math) -> tuple[Any, Any, Any]:
    """Meijaard (ψ, φ, θ) from the rear frame's MuJoCo rotation matrix (3×3, flat 9 or a list).

    With ``R = Rz(a) Rx(φ) Ry(b)`` in MuJoCo axes (a = -ψ, b = -θ):
    ``R[2,1] = sin φ``, ``R[0,1] = -sin a cos φ``, ``R[2,0] = -sin b cos φ``.
    ``xp``: ``math`` (floats, the default) or an array namespace such as ``jax.numpy``.
    """
    if xp is math:
        r = xmat if isinstance(xmat, list) else np.ravel(xmat).tolist()  # row-major: r[3 i + j] = R[i, j]
        sin_phi = max(-1.0, min(1.0, r[7]))
    else:
        r = xmat.reshape(-1)
        sin_phi = xp.clip(r[7], -1.0, 1.0)
    phi = xp.asin(sin_phi)
    a = xp.atan2(-r[1], r[4])
    b = xp.atan2(-r[6], r[8])
    return -a, phi, -b


def yaw_roll_pitch_rates(
    angles: tuple[Any, Any, Any], omega_body: Any, xp: Any = math
) -> tuple[Any, Any, Any]:
    """Meijaard (ψ̇, φ̇, θ̇) from the rear frame's body-frame angular velocity (MuJoCo axes).

    For ``R = Rz(a) Rx(φ) Ry(b)`` the body rate is
    ``ω = ȧ Ry(b)ᵀ Rx(φ)ᵀ e_z + φ̇ Ry(b)ᵀ e_x + ḃ e_y``; this inverts it (``xp`` as in
    :func:`yaw_roll_pitch_from_matrix`).
    """
    _, phi, theta = angles
    b = -theta
    sb, cb, cphi, sphi = xp.sin(b), xp.cos(b), xp.cos(phi), xp.sin(phi)
    if xp is math:
        wx, wy, wz = omega_body.tolist() if isinstance(omega_body, np.ndarray) else omega_body
    else:
        wx, wy, wz = omega_body[0], omega_body[1], omega_body[2]
    # Ry(b)ᵀ Rx(φ)ᵀ e_z = (-sin b cos φ, sin φ, cos b cos φ);  Ry(b)ᵀ e_x = (cos b, 0, sin b).
    a_dot = (wz * cb - wx * sb) / cphi
    phi_dot = wx * cb + wz * sb
    b_dot = wy - a_dot * sphi
    return -a_dot, phi_dot, -b_dot


def body_rate_from_yaw_roll_pitch_rates(
    angles: tuple[Any, Any, Any], rates: tuple[Any, Any, Any], xp: Any = np
) -> Any:
    """Inverse of :func:`yaw_roll_pitch_rates`: body-frame angular velocity (MuJoCo axes)."""
    _, phi, theta = angles
    b = -theta
    a_dot, phi_dot, b_dot = -rates[0], rates[1], -rates[2]
    sb, cb, cphi, sphi = xp.sin(b), xp.cos(b), xp.cos(phi), xp.sin(phi)
    return xp.stack(
        [
            -a_dot * sb * cphi + phi_dot * cb,
            a_dot * sphi + b_dot,
            a_dot * cb * cphi + phi_dot * sb,
        ]
    )


def _qmul(a: Any, b: Any, xp: Any = np) -> Any:
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return xp.stack(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ]
    )


def mujoco_free_joint_state(
    position: FloatArray,
    angles: tuple[float, float, float],
    velocity: FloatArray,
    angle_rates: tuple[float, float, float],
) -> tuple[FloatArray, FloatArray]:
    """The rear frame's free joint (qpos 7, qvel 6) from Meijaard-frame quantities.

    ``position``/``velocity``: rear wheel centre and its velocity in the Meijaard world
    axes; ``angles``/``angle_rates``: (ψ, φ, θ) and their rates.  MuJoCo's free joint
    takes the position and linear velocity in world axes and the angular velocity in
    the body's axes.
    """
    qpos = np.concatenate([point_to_mujoco(*position), quat_from_yaw_roll_pitch(*angles)])
    qvel = np.concatenate(
        [point_to_mujoco(*velocity), body_rate_from_yaw_roll_pitch_rates(angles, angle_rates)]
    )
    return qpos, qvel


#: MuJoCo wheel hinge angle = −(Meijaard wheel angle θ_R or θ_F); steer is the same.
WHEEL_ANGLE_SIGN = -1.0
