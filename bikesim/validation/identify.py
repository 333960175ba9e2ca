"""Lean–steer eigenvalues identified from the MuJoCo model, not from formulas.

The MuJoCo bicycle is linearized about straight upright running at speed v by
finite differences of the *simulation*, and the ignorable coordinates (position
on the floor, heading, wheel angles) and the contact-compliance and
constraint-drift modes are removed, leaving exactly the four lean–steer
eigenvalues.  Two linearizations are offered:

``continuous`` (default)
    Finite differences of the accelerations that MuJoCo computes (``mj_forward``)
    — the model's own vector field, free of time-integration error.

    * exact mode: the state is parametrized on the knife-edge constraint
      manifold by (φ, δ, φ̇, δ̇) at fixed rear-wheel speed, so the 4×4 Jacobian
      has exactly the four eigenvalues;
    * fast mode: the soft-contact state has extra, stiff contact modes; the
      13×13 Jacobian (ignorable coordinates removed) is computed about the
      soft-contact equilibrium and its five slow eigenvalues are kept, minus the
      forward-speed mode (λ ≈ 0, no lean or steer in its eigenvector).

``step``
    The discrete step map at the model's timestep (``mujoco.mjd_transitionFD``;
    central differences of ``mj_step`` for RK4, which ``mjd_transitionFD`` does not
    accept — the exact mode's default), mapped to continuous time by ``log(μ)/dt``.
    This adds the integrator's error, which is what a user who steps the model sees.

``manifold-step``
    Exact mode: the step map restricted to the constraint manifold — from the manifold state
    (φ, δ, φ̇, δ̇) (:meth:`Simulation.set_upright`) one ``mj_step``, then (φ, δ, φ̇, δ̇) read
    back; central differences of that 4×4 map, mapped by ``log(μ)/dt``.  The integrator's
    error as ``step`` has it, without the Baumgarte drift modes, which at big steps
    (≈ −1/τ with τ = 4 dt) come as slow as the lean–steer modes and cannot be told apart by
    magnitude.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray
from scipy.optimize import root

from bikesim.model import ModelOptions, names
from bikesim.parameters import BENCHMARK, WhippleParameters
from bikesim.reference.stability import critical_speeds_of
from bikesim.sim.simulation import Simulation
from bikesim.states import UprightState

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]

METHODS = ("continuous", "step", "manifold-step")

#: Eigenvalues faster than this [1/s] are contact or drift modes, not lean–steer.
SLOW_CUTOFF = 60.0


@dataclass(frozen=True)
class Identification:
    """Eigenvalues identified at one speed."""

    speed: float
    eigenvalues: ComplexArray
    """The four lean–steer eigenvalues [1/s], sorted by real then imaginary part."""
    discarded: ComplexArray
    """The other eigenvalues of the linearization (contact, drift, speed modes)."""


class Identifier:
    """Linearizes one MuJoCo bicycle (built once) at any speed.

    Parameters
    ----------
    params, mode, options:
        As for :class:`~bikesim.sim.Simulation`.
    method:
        ``"continuous"`` or ``"step"`` (module docstring).
    eps:
        Finite-difference step for positions [rad, m] and velocities [rad/s, m/s].
    """

    def __init__(
        self,
        params: WhippleParameters = BENCHMARK,
        mode: str = "fast",
        options: ModelOptions | None = None,
        method: str = "continuous",
        eps: float = 1e-6,
    ) -> None:
        if method not in METHODS:
            raise ValueError(f"method: must be one of {', '.join(METHODS)}, got {method!r}")
        self.sim = Simulation(params, mode=mode, options=options)
        self.method = method
        self.eps = eps
        m = self.sim.model
        self._steer_v = m.jnt_dofadr[m.joint(names.STEER).id]
        self._rear_v = m.jnt_dofadr[m.joint(names.REAR_WHEEL_JOINT).id]
        self._front_v = m.jnt_dofadr[m.joint(names.FRONT_WHEEL_JOINT).id]

    def eigenvalues(self, speed: float) -> Identification:
        if self.sim.mode == "exact" and self.method == "continuous":
            return self._exact_continuous(speed)
        if self.method == "manifold-step":
            if self.sim.mode != "exact":
                raise ValueError("method: 'manifold-step' needs the exact mode")
            return self._exact_step(speed)
        A, ignorable, lean_steer = self._full_linearization(speed)
        keep = [i for i in range(A.shape[0]) if i not in ignorable]
        vals, vecs = np.linalg.eig(A[np.ix_(keep, keep)])
        if self.method == "step":
            vals = np.log(vals.astype(complex)) / self.sim.timestep
        rows = [keep.index(i) for i in lean_steer]
        return _select_lean_steer(speed, vals, vecs, rows)

    # -- exact mode, continuous: the 4×4 reduced Jacobian -------------------------------

    def _exact_continuous(self, speed: float) -> Identification:
        vals = np.linalg.eigvals(self._reduced_jacobian(speed, self._reduced_rates)).astype(complex)
        return Identification(speed, _sorted(vals), np.zeros(0, complex))

    def _reduced_jacobian(self, speed: float, f: Callable[[float, FloatArray], FloatArray]) -> FloatArray:
        """Central differences of ``f(speed, x)`` in the manifold state x = (φ, δ, φ̇, δ̇) at 0."""
        A = np.empty((4, 4))
        for j in range(4):
            dx = np.zeros(4)
            dx[j] = self.eps
            A[:, j] = (f(speed, dx) - f(speed, -dx)) / (2 * self.eps)
        return A

    def _exact_step(self, speed: float) -> Identification:
        A = self._reduced_jacobian(speed, self._reduced_step)
        vals = np.log(np.linalg.eigvals(A).astype(complex)) / self.sim.timestep
        return Identification(speed, _sorted(vals), np.zeros(0, complex))

    def _reduced_step(self, speed: float, x: FloatArray) -> FloatArray:
        """(φ, δ, φ̇, δ̇) one step after the manifold state x = (φ, δ, φ̇, δ̇)."""
        sim = self.sim
        sim.set_upright(UprightState(speed, lean=x[0], steer=x[1], lean_rate=x[2], steer_rate=x[3]))
        sim.step()
        _, lean_rate, _ = sim.yaw_roll_pitch_rates()
        return np.array([sim.lean(), sim.steer(), lean_rate, sim.steer_rate()])

    def _reduced_rates(self, speed: float, x: FloatArray) -> FloatArray:
        """(φ̇, δ̇, φ̈, δ̈) of the simulation at the manifold state x = (φ, δ, φ̇, δ̇)."""
        sim = self.sim
        m, d = sim.model, sim.data
        sim.set_upright(UprightState(speed, lean=x[0], steer=x[1], lean_rate=x[2], steer_rate=x[3]))
        mujoco.mj_forward(m, d)
        qacc = d.qacc.copy()
        qpos, qvel = d.qpos.copy(), d.qvel.copy()
        # φ̈ = d/dt φ̇(q, q̇) along the motion, by a central difference in time.
        h = 1e-6
        lean_rates = []
        for sign in (1.0, -1.0):
            d.qpos[:] = qpos
            mujoco.mj_integratePos(m, d.qpos, qvel, sign * h)
            d.qvel[:] = qvel + sign * h * qacc
            mujoco.mj_kinematics(m, d)
            lean_rates.append(sim.lean_rate())
        d.qpos[:], d.qvel[:] = qpos, qvel
        mujoco.mj_forward(m, d)
        return np.array([x[2], x[3], (lean_rates[0] - lean_rates[1]) / (2 * h), qacc[self._steer_v]])

    # -- full-state linearizations ------------------------------------------------------

    def _full_linearization(self, speed: float) -> tuple[FloatArray, list[int], list[int]]:
        """A (continuous or discrete) in tangent coordinates, with index lists.

        Returns the matrix, the indices of the ignorable positions (x, y, yaw,
        wheel angles) and of lean, steer and their rates.
        """
        sim = self.sim
        m, d = sim.model, sim.data
        self._equilibrium(speed)
        nv = m.nv
        # Tangent coordinates: free joint [x, y, z, rot_x, rot_y, rot_z] (rotation in the
        # body frame, world-aligned at the upright zero-pitch state), then the hinges.
        ignorable = [0, 1, 5, self._rear_v, self._front_v]
        lean_steer = [3, self._steer_v, nv + 3, nv + self._steer_v]
        if self.method == "step" and m.opt.integrator != mujoco.mjtIntegrator.mjINT_RK4:
            A = np.zeros((2 * nv + m.na, 2 * nv + m.na))
            mujoco.mjd_transitionFD(m, d, self.eps, True, A, None, None, None)
        else:
            A = self._finite_difference()
        # MuJoCo's free-joint linear velocity is in the world frame, so a heading
        # perturbation at fixed qvel turns the velocity away from the heading: yaw is
        # ignorable only with the velocity in the rear frame's axes, v_b = Rᵀ v_w.
        # Linearized: δv_b = Rᵀ δv_w + v_b × δθ (δθ the body-frame rotation tangent).
        # The change of coordinates is the same at both ends of a step, so it is a
        # similarity transform for the step map as well as for the vector field.
        R = d.xmat[m.body(names.REAR_FRAME).id].reshape(3, 3)
        v_body = R.T @ d.qvel[0:3]
        T = np.eye(A.shape[0])
        T[nv : nv + 3, nv : nv + 3] = R.T
        T[nv : nv + 3, 3:6] = _skew(v_body)
        return T @ A @ np.linalg.inv(T), ignorable, lean_steer

    def _finite_difference(self) -> FloatArray:
        """Central differences of (q̇, q̈) (continuous) or of the step map (step)."""
        sim = self.sim
        m, d = sim.model, sim.data
        nv = m.nv
        qpos0, qvel0, act0 = d.qpos.copy(), d.qvel.copy(), d.act.copy()
        time0 = d.time
        warm0 = d.qacc_warmstart.copy()

        def evaluate(dq: FloatArray, dv: FloatArray) -> FloatArray:
            d.qpos[:] = qpos0
            mujoco.mj_integratePos(m, d.qpos, dq, 1.0)
            d.qvel[:] = qvel0 + dv
            d.act[:] = act0
            d.time = time0
            d.qacc_warmstart[:] = warm0
            if self.method == "continuous":
                mujoco.mj_forward(m, d)
                return np.concatenate([d.qvel, d.qacc])
            mujoco.mj_step(m, d)
            out = np.empty(2 * nv)
            mujoco.mj_differentiatePos(m, out[:nv], 1.0, qpos0, d.qpos)
            out[nv:] = d.qvel
            return out

        A = np.empty((2 * nv, 2 * nv))
        for j in range(2 * nv):
            delta = np.zeros(2 * nv)
            delta[j] = self.eps
            plus = evaluate(delta[:nv], delta[nv:])
            minus = evaluate(-delta[:nv], -delta[nv:])
            A[:, j] = (plus - minus) / (2 * self.eps)
        if self.method == "continuous":
            # d/dt of a body-frame rotation perturbation is the body rate: with the rear
            # frame not rotating at the equilibrium, the position rows are q̇ exactly.
            A[:nv, :] = 0.0
            A[:nv, nv:] = np.eye(nv)
        d.qpos[:], d.qvel[:], d.time = qpos0, qvel0, time0
        d.qacc_warmstart[:] = warm0
        mujoco.mj_forward(m, d)
        return A

    def _equilibrium(self, speed: float) -> None:
        """Straight upright running at ``speed``; in fast mode, settled on the soft contacts.

        Fast mode: height, pitch and the two wheel rates are solved so that the
        vertical, pitch and wheel accelerations vanish (the penetrations carry the
        weight, and the wheels roll about the MuJoCo contact points without slip).
        """
        sim = self.sim
        sim.set_upright(UprightState(speed))
        if sim.mode == "exact":
            return
        m, d = sim.model, sim.data
        qpos0, qvel0 = d.qpos.copy(), d.qvel.copy()
        z_adr = m.jnt_qposadr[m.joint(names.FREE_JOINT).id] + 2
        unknown_v = [self._rear_v, self._front_v]
        residual_dofs = [2, 4, self._rear_v, self._front_v]

        # Unknowns scaled to O(1): height and pitch offsets [10 µm, 10 µrad], wheel
        # rate offsets [mrad/s].  The contact force jumps at zero penetration, so the
        # search starts 10 µm deep.
        scale = np.array([1e-5, 1e-5, 1e-3, 1e-3])

        def residual(u: FloatArray) -> FloatArray:
            dz, dpitch, dw_rear, dw_front = u * scale
            d.qpos[:] = qpos0
            d.qpos[z_adr] += dz
            tangent = np.zeros(m.nv)
            tangent[4] = dpitch
            mujoco.mj_integratePos(m, d.qpos, tangent, 1.0)
            d.qvel[:] = qvel0
            d.qvel[unknown_v] += (dw_rear, dw_front)
            d.qacc_warmstart[:] = 0.0
            mujoco.mj_forward(m, d)
            return d.qacc[residual_dofs].copy()

        sol = root(residual, np.array([-1.0, 0.0, 0.0, 0.0]), method="hybr", options={"xtol": 1e-14})
        # hybr may report "no progress" once the residual is at round-off: judge by it.
        if np.max(np.abs(residual(sol.x))) > 1e-8:
            raise RuntimeError(f"no soft-contact equilibrium at v = {speed} m/s: {sol.message}")
        residual(sol.x)


def _skew(a: FloatArray) -> FloatArray:
    """Matrix of the cross product a × ·."""
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def _sorted(vals: ComplexArray) -> ComplexArray:
    vals = np.asarray(vals, dtype=complex)
    # Exact conjugate pairs: clean the round-off imaginary part of real roots.
    vals = np.where(np.abs(vals.imag) < 1e-9 * np.maximum(1.0, np.abs(vals)), vals.real + 0j, vals)
    return vals[np.lexsort((vals.imag, vals.real))]


def _select_lean_steer(
    speed: float, vals: ComplexArray, vecs: ComplexArray, rows: list[int]
) -> Identification:
    slow = np.flatnonzero(np.abs(vals) < SLOW_CUTOFF)
    if slow.size != 5:
        raise RuntimeError(
            f"identification at v = {speed} m/s found {slow.size} slow modes (|λ| < {SLOW_CUTOFF}); "
            f"expected 4 lean–steer modes and the speed mode: {np.sort_complex(vals[slow])}"
        )
    # The speed mode has (to first order) no lean or steer in its eigenvector.
    vec = vecs[:, slow]
    weight = np.linalg.norm(vec[rows, :], axis=0) / np.linalg.norm(vec, axis=0)
    speed_mode = slow[int(np.argmin(weight))]
    chosen = [i for i in slow if i != speed_mode]
    others = np.array([v for i, v in enumerate(vals) if i not in chosen])
    return Identification(speed, _sorted(vals[chosen]), others)


def identified_eigenvalues(
    params: WhippleParameters,
    speeds: list[float] | FloatArray,
    mode: str = "fast",
    options: ModelOptions | None = None,
    method: str = "continuous",
) -> ComplexArray:
    """The four lean–steer eigenvalues of the MuJoCo model at each speed; (n, 4), sorted."""
    ident = Identifier(params, mode=mode, options=options, method=method)
    return np.array([ident.eigenvalues(float(v)).eigenvalues for v in speeds])


def identified_critical_speeds(
    params: WhippleParameters,
    mode: str = "fast",
    options: ModelOptions | None = None,
    method: str = "continuous",
    v_max: float = 10.0,
    dv: float = 0.25,
) -> tuple[float | None, float | None]:
    """Weave and capsize speeds [m/s] of the MuJoCo model (same rule as the reference)."""
    ident = Identifier(params, mode=mode, options=options, method=method)
    return critical_speeds_of(lambda v: ident.eigenvalues(v).eigenvalues, v_max=v_max, dv=dv)
