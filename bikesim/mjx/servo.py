"""The unmanned bicycle's mechanism servo in JAX, for MJX.

The native callback's ``mechanism_servo`` (``bikesim/sim/native/callback.c``; in Python
:meth:`bikesim.mechanism.servo.PlatformServo.efforts` with :mod:`bikesim.mechanism.kinematics`)
on JAX arrays, reading the same numbers (the model's ``bikesim_servo`` numeric, by the field
names of :data:`bikesim.sim.layout.SERVO`): the platform pose (u, w, B) from the
closed-form forward kinematics of the 2-RHR mechanism, its rates from the least-squares
inverse of the velocity Jacobian, the servo law per pose coordinate, and the minimum-norm
limit-weighted efforts, scaled down together beyond a limit — written to the four mechanism
actuators' controls.  As in C, the efforts are computed from the state at the start of each
physics step and held over it.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from mujoco import mjx

from bikesim.sim.exact import SERVO_NUMERIC
from bikesim.sim.layout import SERVO


class ServoRealization:
    """The realization for a compiled unmanned model ``mj`` built with ``servo=``."""

    def __init__(self, mj: mujoco.MjModel) -> None:
        prm = [float(x) for x in mj.numeric(SERVO_NUMERIC).data]

        def field(name: str) -> list[float]:
            return SERVO.read(prm, name)

        self.command = int(field("command_actuator")[0])
        self.actuators = np.array(field("actuators"), dtype=int)
        self.qpos = np.array(field("qposadr"), dtype=int)
        self.dofs = np.array(field("dofadr"), dtype=int)
        self.psi0, self.b, self.a, self.L, self.h0 = (field(n)[0] for n in ("psi0", "b", "a", "L", "h0"))
        self.limits = np.array(field("limits"))
        self.stiffness, self.damping, self.hold, self.target, self.force = (
            np.array(field(n)) for n in ("stiffness", "damping", "hold", "command_target", "command_force")
        )
        self.weight = field("weight")[0]
        self.command_range = (
            tuple(float(x) for x in mj.actuator_ctrlrange[self.command])
            if mj.actuator_ctrllimited[self.command]
            else (-np.inf, np.inf)
        )

    def platform(self, d: mjx.Data) -> tuple[jax.Array, jax.Array, jax.Array]:
        """(pose (u, w, B), its rates, the velocity Jacobian (4×3)) of the joint state in ``d``."""
        q = d.qpos[self.qpos] + jnp.array([self.psi0, self.psi0, 0.0, 0.0])
        qd = d.qvel[self.dofs]
        b, a = self.b, self.a
        l1, l2 = self.L + q[2], self.L + q[3]
        p1 = jnp.stack([-b / 2 + l1 * jnp.cos(q[0]), l1 * jnp.sin(q[0])])
        p2 = jnp.stack([b / 2 - l2 * jnp.cos(q[1]), l2 * jnp.sin(q[1])])
        u, w = 0.5 * (p1[0] + p2[0]), 0.5 * (p1[1] + p2[1]) - self.h0
        B = jnp.atan2(-(p2[1] - p1[1]), p2[0] - p1[0])
        c, s = jnp.cos(B), jnp.sin(B)
        e, de = jnp.stack([c, -s]), jnp.stack([-s, -c])
        centre = jnp.stack([u, self.h0 + w])
        tangents, radials = [], []
        for i, (sign, base, turn) in enumerate(((-1.0, -b / 2, 1.0), (1.0, b / 2, -1.0))):
            del i
            P = centre + sign * 0.5 * a * e
            dv = P - jnp.stack([jnp.asarray(base), jnp.zeros_like(u)])
            length2 = dv @ dv
            tang = jnp.stack([-dv[1], dv[0]]) / length2 * turn
            rad = dv / jnp.sqrt(length2)
            dPB = sign * 0.5 * a * de
            tangents.append(jnp.stack([tang[0], tang[1], tang @ dPB]))
            radials.append(jnp.stack([rad[0], rad[1], rad @ dPB]))
        J = jnp.stack([*tangents, *radials])  # rows: ψ₁, ψ₂, δ₁, δ₂
        rates = jnp.linalg.solve(J.T @ J, J.T @ qd)
        return jnp.stack([u, w, B]), rates, J

    def apply(self, d: mjx.Data) -> tuple[mjx.Data, jax.Array]:
        """``d`` with the mechanism actuators' controls for its command, and whether the
        pose was regular (finite efforts)."""
        pose, rates, J = self.platform(d)
        command = jnp.clip(d.ctrl[self.command], *self.command_range)
        feed = jnp.array([0.0, self.weight, 0.0])
        # Bracketed as PlatformServo.wrench (and the C callback).
        wrench = (
            (self.force * command + self.stiffness * ((self.hold + self.target * command) - pose))
            - self.damping * rates
        ) + feed
        W2 = jnp.asarray(self.limits**2)
        S = J.T @ (W2[:, None] * J)
        efforts = W2 * (J @ jnp.linalg.solve(S, wrench))
        scale = jnp.maximum(1.0, jnp.max(jnp.abs(efforts) / self.limits))
        ok = jnp.all(jnp.isfinite(efforts))
        return d.replace(ctrl=d.ctrl.at[self.actuators].set(efforts / scale)), ok
