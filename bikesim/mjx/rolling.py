"""The exact mode's knife-edge rolling constraints in JAX, for MJX.

The same formulas as the native callback (``bikesim/sim/native/callback.c``) and its
Python cross-check :class:`bikesim.sim.rolling.KnifeEdgeConstraints`, whose docstring
derives them: per wheel the lowest rim point ``p = c + r u``, ``u = unit(−n + (n·a) a)``,
its point Jacobian J (3 rows), the bias ``J̇_mat q̇ + ω × (ṗ − J q̇)``; per loop closure the
relative point Jacobian in body a's axes; per joint at a limit a one-sided unit row.  The
multipliers solve ``(J M⁻¹ Jᵀ) λ = −J a_free − bias − Baumgarte feedback``, the force
``Jᵀ λ`` is added to ``qfrc_passive`` (as the callback does before MuJoCo's acceleration
stage).  The thresholds are those of :mod:`bikesim.sim.rolling`.

JAX needs fixed shapes, so every row is always computed and an inactive one (a wheel lying
flat or off the ground, a joint inside its range, a released row) is masked: a zero row
with a unit pivot and no multiplier, which leaves the active rows' solution as the callback's
reduced solve gives it.  The active set is settled in ``nwheel + nlimit + 1`` rounds (each
round only releases rows, as in the callback).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import jax
import jax.numpy as jnp
import mujoco
from mujoco import mjx
from mujoco.mjx._src import support  # jac_dot: mj_jacDot's MJX counterpart (pinned version)

from bikesim.sim.exact import KNIFE_EDGE_NUMERIC, ExactSetup
from bikesim.sim.layout import EMPTY_ROW, RowKind
from bikesim.sim.native.build import read_knife_edge_layout
from bikesim.sim.rolling import ENGAGE_HEIGHT, FLAT, KnifeEdgeConstraints


@dataclass(frozen=True)
class RollingLayout:
    """The static layout of the constraints (Python numbers: part of the compiled program)."""

    wheels: tuple[tuple[int, float], ...]
    """(body id, radius [m]) of each wheel."""
    connects: tuple[tuple[int, tuple[float, ...], int, tuple[float, ...]], ...]
    """(body a, anchor in a, body b, anchor in b) of each loop closure."""
    limits: tuple[tuple[int, int, float, float], ...]
    """(qpos address, dof address, lower, upper) of each limited joint."""
    tau: float
    """Baumgarte time constant [s]."""
    unilateral: bool
    exact: bool = True
    """Whether the model carries the exact mode's constraints (else the fast mode's wheels,
    for the upright start)."""

    @classmethod
    def from_model(cls, m: mujoco.MjModel) -> RollingLayout:
        """The layout a compiled model carries: its ``bikesim_knife_edge`` numeric, read as the
        native callback reads it (:func:`~bikesim.sim.native.build.read_knife_edge_layout`);
        without one (the fast mode), its wheels (:class:`~bikesim.sim.rolling.KnifeEdgeConstraints`
        of the model, no loop closures or limits), for the upright start."""
        names = [m.numeric(i).name for i in range(m.nnumeric)]
        if KNIFE_EDGE_NUMERIC not in names:
            wheels = KnifeEdgeConstraints(m, ExactSetup().tau(m))  # a fast-mode model's: no loops, limits
            return dataclasses.replace(cls.from_constraints(wheels), exact=False)
        f = read_knife_edge_layout(m.numeric(KNIFE_EDGE_NUMERIC).data)
        if (f.flat, f.engage_height) != (FLAT, ENGAGE_HEIGHT):
            raise ValueError(
                f"bikesim_knife_edge: flat {f.flat} and engage height {f.engage_height} differ from this "
                f"version's {FLAT} and {ENGAGE_HEIGHT}"
            )
        return cls(f.wheels, f.connects, f.limits, f.tau, f.unilateral)

    @classmethod
    def from_constraints(cls, c: KnifeEdgeConstraints) -> RollingLayout:
        """The layout of the C simulation's constraints (the same numbers the callback reads)."""
        return cls(
            wheels=tuple((int(b), float(r)) for b, r in zip(c.bodies, c.radii, strict=True)),
            connects=tuple(
                (a, tuple(float(x) for x in pa), b, tuple(float(x) for x in pb))
                for a, pa, b, pb in c.connects
            ),
            limits=tuple(c.limits),
            tau=c.tau,
            unilateral=c.unilateral,
        )


class Rolling(dict[str, Any]):
    """What :func:`constraint_forces` found besides the force (a pytree: a dict)."""


def _point_rows(m: mjx.Model, d: mjx.Data, point: jax.Array, body: int) -> tuple[jax.Array, ...]:
    jacp, jacr = mjx.jac(m, d, point, body)
    jdot, _ = support.jac_dot(m, d, point, body)
    return jacp.T, jacr.T, jdot.T


def lowest_rim_point(d: mjx.Data, body: int, radius: float) -> tuple[jax.Array, jax.Array, jax.Array]:
    """A wheel's knife-edge contact point p = c + r u, u = unit(−n + (n·a) a), with u and
    |−n + (n·a) a| (its flatness; below :data:`FLAT` u is kept finite, the wheel released)."""
    axle = d.xmat[body][:, 1]
    down = axle[2] * axle - jnp.array([0.0, 0.0, 1.0], dtype=axle.dtype)
    norm = jnp.sqrt(down @ down)
    u = down / jnp.maximum(norm, FLAT)
    return d.xpos[body] + radius * u, u, norm


def _wheel_rows(m: mjx.Model, d: mjx.Data, body: int, radius: float) -> tuple[jax.Array, ...]:
    """Rows, bias, velocity, height, flatness of one wheel (the callback's wheel_rows)."""
    c = d.xpos[body]
    axle = d.xmat[body][:, 1]
    p, u, norm = lowest_rim_point(d, body, radius)
    safe = jnp.maximum(norm, FLAT)
    J, jacr, jdot = _point_rows(m, d, p, body)
    omega = jacr @ d.qvel
    v = J @ d.qvel
    adot = jnp.cross(omega, axle)
    ddot = adot[2] * axle + axle[2] * adot
    udot = (ddot - (u @ ddot) * u) / safe
    pdot = v - jnp.cross(omega, p - c) + radius * udot
    bias = jdot @ d.qvel + jnp.cross(omega, pdot - v)
    return J, bias, v, p[2], norm


def constraint_forces(m: mjx.Model, d: mjx.Data, layout: RollingLayout) -> tuple[jax.Array, Rolling]:
    """The constraint force (nv,) for the state in ``d`` (position, velocity and actuation
    stages current, ``qacc_smooth`` the unconstrained acceleration), and a :class:`Rolling`
    with ``engaged`` (per wheel), ``slip`` (per wheel: horizontal speed of the material
    contact point [m/s]) and ``ok`` (the solve was regular)."""
    nv = d.qvel.shape[0]
    dtype = d.qvel.dtype
    rows, bias, vel, pos, kind, active = [], [], [], [], [], []
    slips = []
    for body, radius in layout.wheels:
        J, b, v, height, flatness = _wheel_rows(m, d, body, radius)
        engaged = (flatness >= FLAT) & (jnp.abs(height) <= ENGAGE_HEIGHT)
        rows.append(J)
        bias.append(b)
        vel.append(v)
        pos.append(jnp.stack([0.0 * height, 0.0 * height, height]))
        kind += [RowKind.WHEEL_TANGENT, RowKind.WHEEL_TANGENT, RowKind.WHEEL_NORMAL]
        active += [engaged] * 3
        slips.append(jnp.where(flatness >= FLAT, jnp.hypot(v[0], v[1]), 0.0))
    for body_a, anchor_a, body_b, anchor_b in layout.connects:
        R = d.xmat[body_a]
        p_a = d.xpos[body_a] + R @ jnp.asarray(anchor_a, dtype)
        p_b = d.xpos[body_b] + d.xmat[body_b] @ jnp.asarray(anchor_b, dtype)
        J_a, _, jdot_a = _point_rows(m, d, p_a, body_a)
        J_b, _, jdot_b = _point_rows(m, d, p_b, body_b)
        J = R.T @ (J_a - J_b)  # in body a's axes (see the callback's connect_rows)
        rows.append(J)
        bias.append(R.T @ ((jdot_a - jdot_b) @ d.qvel))
        vel.append(J @ d.qvel)
        pos.append(R.T @ (p_a - p_b))
        kind += [RowKind.CONNECT] * 3
        active += [jnp.bool_(True)] * 3
    lower_rows = []
    for qadr, dof, lower, upper in layout.limits:
        q = d.qpos[qadr]
        at_lower = q <= lower
        rows.append(jnp.zeros((1, nv), dtype).at[0, dof].set(1.0))
        bias.append(jnp.zeros(1, dtype))
        vel.append(d.qvel[dof][None])
        pos.append(jnp.where(at_lower, q - lower, q - upper)[None])
        kind.append(RowKind.LOWER)  # or UPPER: the side is traced (lower_rows)
        active.append(at_lower | (q >= upper))
        lower_rows.append(at_lower)
    J_all = jnp.concatenate(rows)
    bias_all, vel_all, pos_all = (jnp.concatenate(x) for x in (bias, vel, pos))
    mask = jnp.stack(active)
    tau = layout.tau
    holonomic = jnp.array([k != RowKind.WHEEL_TANGENT for k in kind])
    feedback = jnp.where(holonomic, 2.0, 1.0) * vel_all / tau + jnp.where(holonomic, pos_all, 0.0) / tau**2
    base_rhs = -J_all @ d.qacc_smooth - bias_all - feedback
    M = mjx.full_m(m, d)
    nwheel, nlimit = len(layout.wheels), len(layout.limits)
    first_limit = J_all.shape[0] - nlimit
    lam = jnp.zeros(J_all.shape[0], dtype)
    ok = jnp.bool_(True)
    X = jnp.zeros((nv, J_all.shape[0]), dtype)
    J = J_all
    for _ in range(nwheel * layout.unilateral + nlimit + 1):
        J = J_all * mask[:, None]
        X = jnp.linalg.solve(M, J.T)  # M⁻¹ Jᵀ
        A = J @ X
        diag = jnp.diagonal(A)
        empty = diag < EMPTY_ROW * jnp.max(diag)  # masked rows and vanishing ones
        keep = ~empty
        A = A * (keep[:, None] & keep[None, :]) + jnp.diag(empty.astype(dtype))
        rhs = jnp.where(keep, base_rhs, 0.0)
        factor = jax.scipy.linalg.cho_factor(A)
        lam = jax.scipy.linalg.cho_solve(factor, rhs)
        ok = jnp.all(jnp.isfinite(lam))
        release = jnp.zeros_like(mask)
        if layout.unilateral:
            for i in range(nwheel):
                pulls = mask[3 * i + 2] & (lam[3 * i + 2] < 0)
                release = release.at[3 * i : 3 * i + 3].set(pulls)
        for j, at_lower in enumerate(lower_rows):
            k = first_limit + j
            release = release.at[k].set(mask[k] & jnp.where(at_lower, lam[k] < 0, lam[k] > 0))
        mask = mask & ~release
    force = J.T @ jnp.where(mask, lam, 0.0)
    engaged = jnp.stack([mask[3 * i] for i in range(nwheel)])
    return force, Rolling(engaged=engaged, slip=jnp.stack(slips), ok=ok)
