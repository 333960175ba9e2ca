"""Model-based controllers of the benchmark bicycle: gain-scheduled LQR balance, a heading
outer loop and a speed PI loop, combined into a policy for the bicycle environments (:mod:`bikesim.envs`).

* :class:`LQRController` — steer torque T_δ from the lean–steer state x = (φ, δ, φ̇, δ̇),
  designed on the linear reference model of Meijaard et al. (2007) eq. (5.1)
  (:func:`bikesim.reference.linear.state_space`, steer-torque column of B only: the lean
  torque T_φ is not actuated), with gains computed on a speed grid and interpolated
  linearly in speed.  A lean reference φ_ref is tracked with the linear model's steady-turn
  feedforward, ``T_δ = T_ref − K(v) (x − x_ref)``.
* :class:`SpeedController` — pedal torque from the speed error, PI with anti-windup.
* :class:`HeadingController` — heading error → desired yaw rate → lean reference.
* :class:`BicyclePolicy` — all three on the environment's observation vector
  (:mod:`bikesim.envs.observations`), ``action = policy(obs)``; :class:`ZeroPolicy` — the
  zero-action baseline.

Signs are Meijaard's: lean φ, steer δ and the steer torque positive to the right, heading
ψ positive turning right; a positive heading error (target − ψ) is corrected by turning
right, i.e. by leaning right.  Units are SI (rad, rad/s, m/s, N m).

Examples
--------
>>> import numpy as np
>>> lqr = LQRController()
>>> gains = lqr.gains(5.0)   # T_δ = −K x; a lean to the right steers to the right
>>> bool(gains[0] < 0.0)
True
>>> A, B = lqr.linear_system(5.0)
>>> bool(np.all(np.linalg.eigvals(A - np.outer(B, gains)).real < 0.0))
True
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from bikesim.envs.observations import observation_index
from bikesim.envs.speed_loop import SpeedController
from bikesim.envs.tasks import TASKS
from bikesim.model import ModelOptions
from bikesim.parameters import BENCHMARK, WhippleParameters, resolve_parameters
from bikesim.reference.linear import canonical_matrices, state_space

FloatArray = NDArray[np.float64]

__all__ = [
    "DEFAULT_Q",
    "DEFAULT_R",
    "BicyclePolicy",
    "HeadingController",
    "LQRController",
    "SpeedController",
    "ZeroPolicy",
]


# Indices into the environments' observation vector, looked up by their names in the task
# specification (bikesim.envs.observations documents meaning and units); a renamed or
# removed entry fails here at import rather than misreading the vector.
OBS_LEAN = observation_index("lean")
OBS_STEER = observation_index("steer")
OBS_LEAN_RATE = observation_index("lean_rate")
OBS_STEER_RATE = observation_index("steer_rate")
OBS_SPEED = observation_index("speed")
OBS_SPEED_ERROR = observation_index("speed_error")
OBS_YAW_RATE = observation_index("yaw_rate")
OBS_HEADING_ERROR = observation_index("heading_error")
#: The lean–steer state (φ, δ, φ̇, δ̇) of the linear model, in the observation vector.
OBS_STATE = (OBS_LEAN, OBS_STEER, OBS_LEAN_RATE, OBS_STEER_RATE)

#: Default LQR state weights on (φ, δ, φ̇, δ̇), Bryson's rule: 1 / (largest acceptable
#: deviation)² with 0.02 rad of lean, 0.2 rad of steer, 0.5 rad/s of lean rate and
#: 2 rad/s of steer rate; units 1/rad², 1/rad², s²/rad², s²/rad².
DEFAULT_Q = (1.0 / 0.02**2, 1.0 / 0.2**2, 1.0 / 0.5**2, 1.0 / 2.0**2)
#: Default LQR input weight on the steer torque: 1 / (1 N m)², unit 1/(N m)².
DEFAULT_R = 1.0


class LQRController:
    """Gain-scheduled LQR steer-torque controller from the linear reference model.

    At each grid speed v_i the continuous-time Riccati equation of ẋ = A(v) x + b(v) T_δ
    (``A, B = state_space(params, v)``, b = B[:, 1]) with cost ∫ xᵀQx + r T_δ² dt is solved
    by :func:`scipy.linalg.solve_continuous_are`; K_i = bᵀP/r (1×4, units N m/rad,
    N m/rad, N m s/rad, N m s/rad).  Between grid speeds K(v) is interpolated linearly;
    outside the grid it is held at the end values, so below ``speeds[0]`` (default 0.5 m/s,
    where the upright bicycle is violently unstable and the linear model's steady turns
    degenerate) the 0.5 m/s gains are used — the schedule is clamped, not extrapolated.

    Parameters
    ----------
    params
        Bicycle parameters of the design model.
    q
        Diagonal state weights on (φ, δ, φ̇, δ̇) (:data:`DEFAULT_Q`), or a 4×4 matrix.
    r
        Steer-torque weight [1/(N m)²] (:data:`DEFAULT_R`).
    speeds
        Design speed grid [m/s], increasing.
    turn_min_speed
        Lowest speed [m/s] (default 1.5) at which a lean reference is tracked.  The steady-turn steer
        ratio δ/φ of the linear model is singular near 0.58 m/s for the benchmark (the
        roll-row stiffness g K0[0,1] + v² K2[0,1] changes sign) and huge below ~1 m/s, so
        below this speed the reference is ignored (φ_ref = 0, pure balance).
    """

    def __init__(
        self,
        params: WhippleParameters = BENCHMARK,
        q: Sequence[float] | ArrayLike = DEFAULT_Q,
        r: float = DEFAULT_R,
        speeds: ArrayLike | None = None,
        turn_min_speed: float = 1.5,
    ) -> None:
        self.params = params
        grid = np.linspace(0.5, 12.0, 47) if speeds is None else np.asarray(speeds, dtype=float)
        if grid.ndim != 1 or grid.size < 1 or np.any(np.diff(grid) <= 0.0):
            raise ValueError("speeds: must be a non-empty increasing 1-D grid")
        Q = np.asarray(q, dtype=float)
        self.Q = np.diag(Q) if Q.ndim == 1 else Q
        if self.Q.shape != (4, 4):
            raise ValueError(f"q: must be 4 weights or a 4×4 matrix, got shape {Q.shape}")
        if not (math.isfinite(r) and r > 0.0):
            raise ValueError(f"r: must be a positive number, got {r!r}")
        self.r = float(r)
        self.speeds = grid
        self.turn_min_speed = float(turn_min_speed)
        self._matrices = canonical_matrices(params)
        self.K = np.array([self._design(v) for v in grid])  # (n, 4)

    def linear_system(self, v: float) -> tuple[FloatArray, FloatArray]:
        """A (4×4) and the steer-torque input column b (4,) of the reference model at v."""
        A, B = state_space(self.params, v, self._matrices)
        return A, B[:, 1]

    def _design(self, v: float) -> FloatArray:
        A, b = self.linear_system(v)
        b2 = b.reshape(4, 1)
        P = scipy.linalg.solve_continuous_are(A, b2, self.Q, np.array([[self.r]]))
        return np.asarray((b2.T @ P).ravel() / self.r, dtype=float)

    def gains(self, v: float) -> FloatArray:
        """K(v), the (4,) gains on (φ, δ, φ̇, δ̇) at speed v: T_δ = −K x (clamped to the grid)."""
        return np.array([np.interp(v, self.speeds, self.K[:, j]) for j in range(4)])

    def steady_turn(self, v: float, lean: float) -> tuple[float, float]:
        """(δ_ref [rad], T_ref [N m]): the linear model's steady turn at lean φ_ref = ``lean``.

        With q̇ = q̈ = 0, eq. (5.1) is (g K0 + v² K2) q = [0, T_δ]: the roll row gives
        δ_ref = −K[0,0]/K[0,1] φ_ref and the steer row the holding torque T_ref."""
        m, g = self._matrices, self.params.g
        stiffness = g * m.K0 + v**2 * m.K2
        steer = -stiffness[0, 0] / stiffness[0, 1] * lean
        torque = float(stiffness[1] @ np.array([lean, steer]))
        return float(steer), torque

    def reference(self, v: float, lean_ref: float) -> tuple[FloatArray, float]:
        """(x_ref, T_ref) for a lean reference at speed v; zero below ``turn_min_speed``."""
        if lean_ref == 0.0 or v < self.turn_min_speed:
            return np.zeros(4), 0.0
        steer, torque = self.steady_turn(v, lean_ref)
        return np.array([lean_ref, steer, 0.0, 0.0]), torque

    def steer_torque(self, v: float, x: ArrayLike, lean_ref: float = 0.0) -> float:
        """T_δ = T_ref − K(v)(x − x_ref) [N m] for the state x = (φ, δ, φ̇, δ̇), unsaturated."""
        state = np.asarray(x, dtype=float).reshape(4)
        x_ref, t_ref = self.reference(v, lean_ref)
        return float(t_ref - self.gains(v) @ (state - x_ref))


class HeadingController:
    """Outer loop: heading error e_ψ (target − ψ) [rad] → lean reference φ_ref [rad].

    ψ̇_ref = sat(k_ψ e_ψ, ±yaw_rate_max) and φ_ref = sat(atan(v ψ̇_ref / g), ±lean_max): the
    lean of a steady turn at yaw rate ψ̇_ref (tan φ = v ψ̇ / g).  Defaults: k_ψ = 0.8 1/s (a
    heading time constant of 1.25 s behind the lean loop; in the fast-mode environment a
    0.5 rad step settles without overshoot at 3–10 m/s, while k_ψ ≳ 1 overshoots at
    3–5 m/s), yaw_rate_max = 1.0 rad/s, lean_max = 0.35 rad (20°).  For the ``path`` task
    the same loop steers to the bearing of the next waypoint, which is what the environment
    reports as the heading error.
    """

    def __init__(
        self,
        k_psi: float = 0.8,
        yaw_rate_max: float = 1.0,
        lean_max: float = 0.35,
        g: float = BENCHMARK.g,
    ) -> None:
        self.k_psi, self.yaw_rate_max, self.lean_max, self.g = k_psi, yaw_rate_max, lean_max, g

    def lean_reference(self, v: float, heading_error: float) -> float:
        yaw_rate = min(max(self.k_psi * heading_error, -self.yaw_rate_max), self.yaw_rate_max)
        lean = math.atan(v * yaw_rate / self.g)
        return min(max(lean, -self.lean_max), self.lean_max)


def _unwrapped(env: Any) -> Any:
    return getattr(env, "unwrapped", env)


class BicyclePolicy:
    """LQR balance + heading loop + speed PI on the bicycle environments' observations.

    ``BicyclePolicy(env, task)`` takes the parameters, control step and actuator ranges from
    the environment (wrapped or not); ``BicyclePolicy(params, task, dt=..., ...)`` from a
    parameter set (name, path or :class:`WhippleParameters`) with the default actuator
    ranges of :class:`bikesim.model.ModelOptions`.  ``task`` defaults to the environment's
    task (else ``"balance"``): ``balance`` holds φ_ref = 0, ``heading`` and ``path`` feed
    the observed heading error through :class:`HeadingController`.  Call :meth:`reset`
    at the start of each episode (it clears the speed integrator).  The returned action
    [pedal torque, steer torque] (N m, float32) is clipped to the action range; on the
    unmanned bicycle the mechanism command is zero (the load centred, or no tilt torque) and
    the LQR is designed on the frozen-mechanism parameters.
    """

    def __init__(
        self,
        env_or_params: Any = BENCHMARK,
        task: str | None = None,
        *,
        lqr: LQRController | None = None,
        heading: HeadingController | None = None,
        speed: SpeedController | None = None,
        dt: float = 0.01,
    ) -> None:
        env = _unwrapped(env_or_params)
        if hasattr(env, "action_space") and hasattr(env, "params"):
            # The unmanned bicycle's design model has its mechanism frozen (``design_params``).
            params = getattr(env, "design_params", env.params)
            low = np.asarray(env.action_space.low, dtype=float)
            high = np.asarray(env.action_space.high, dtype=float)
            dt = float(env.dt)
            task = env.task.name if task is None else task
        else:
            params = resolve_parameters(env_or_params)
            o = ModelOptions()
            high = np.array([o.pedal_torque_limit, o.steer_torque_limit])
            low = -high
        self.task = "balance" if task is None else task
        if self.task not in TASKS:
            raise ValueError(f"task: must be one of {', '.join(TASKS)}, got {self.task!r}")
        self.low, self.high = low, high
        self.lqr = lqr if lqr is not None else LQRController(params)
        self.heading = heading if heading is not None else HeadingController(g=params.g)
        self.speed = speed if speed is not None else SpeedController(float(high[0]), dt)
        self.lean_ref = 0.0

    def reset(self) -> None:
        self.speed.reset()
        self.lean_ref = 0.0

    def __call__(self, obs: ArrayLike) -> NDArray[np.float32]:
        o = np.asarray(obs, dtype=float)
        v = float(o[OBS_SPEED])
        if self.task == "balance":
            self.lean_ref = 0.0
        else:
            self.lean_ref = self.heading.lean_reference(v, float(o[OBS_HEADING_ERROR]))
        steer = self.lqr.steer_torque(v, o[list(OBS_STATE)], self.lean_ref)
        pedal = self.speed(float(o[OBS_SPEED_ERROR]))
        action = np.zeros(len(self.low))  # further actions (the mechanism's) stay zero
        action[:2] = pedal, steer
        return np.clip(action, self.low, self.high).astype(np.float32)


class ZeroPolicy:
    """The zero-action baseline: no pedal and no steer torque (nor mechanism command: ``size`` 3)."""

    def __init__(self, size: int = 2) -> None:
        self.size = size

    def reset(self) -> None:
        pass

    def __call__(self, obs: ArrayLike) -> NDArray[np.float32]:
        del obs
        return np.zeros(self.size, dtype=np.float32)
