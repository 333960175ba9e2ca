"""The speed loop: pedal torque from the speed error, a PI with anti-windup (no mujoco).

Task specification as much as control: the controllers' pedal (:mod:`bikesim.control`) and the
environments' ``speed_hold`` (:class:`bikesim.envs.BicycleEnv`: the pedal action replaced by
this loop, for tasks about balance at a held speed) run the same loop.
"""

from __future__ import annotations


class SpeedController:
    """Pedal torque from the speed error e = v − v_target: T = −(k_p e + k_i ∫e dt).

    Anti-windup by conditional integration: the integral does not grow while the output
    is saturated in the direction the error pushes it, and k_i ∫e is held within the
    actuator range.  Defaults: k_p = 30 N m/(m/s), k_i = 10 N m/(m s⁻¹ s); the benchmark's
    effective mass at the rear wheel (≈ 90 kg × r_R = 0.3 m) makes the proportional loop's
    time constant about 27/k_p ≈ 0.9 s.
    """

    def __init__(self, limit: float, dt: float, kp: float = 30.0, ki: float = 10.0) -> None:
        if not (limit > 0.0 and dt > 0.0 and kp >= 0.0 and ki >= 0.0):
            raise ValueError("SpeedController: limit and dt must be > 0, gains >= 0")
        self.limit, self.dt, self.kp, self.ki = float(limit), float(dt), float(kp), float(ki)
        self.integral = 0.0

    def reset(self) -> None:
        self.integral = 0.0

    def __call__(self, speed_error: float) -> float:
        """Pedal torque [N m] within ±limit, advancing the integral by one step dt."""
        unsat = -(self.kp * speed_error + self.ki * self.integral)
        saturated_same_way = (unsat > self.limit and speed_error < 0.0) or (
            unsat < -self.limit and speed_error > 0.0
        )
        if not saturated_same_way and self.ki > 0.0:
            self.integral += speed_error * self.dt
            bound = self.limit / self.ki
            self.integral = min(max(self.integral, -bound), bound)
        out = -(self.kp * speed_error + self.ki * self.integral)
        return min(max(out, -self.limit), self.limit)
