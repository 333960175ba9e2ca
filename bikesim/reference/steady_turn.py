"""Steady turns of the nonlinear reference model: the seed's equilibrium search (§4.1)
and radii of curvature (eqs. 32–38).

Only physical roots are returned (:mod:`bikesim.reference.turn_domain`: |steer| < 90°,
wheels on their lower halves, positive normal forces, the frame off the ground); otherwise
:class:`NoSteadyTurn` says why.  Lean 0 with the steer and the torque 0 (or unknown) at a
given speed is upright straight running (radii infinite).

A steady turn is a relative equilibrium: lean φ, steer δ, pitch θ and the contact
angles constant, φ̇ = δ̇ = 0, the rear wheel spinning at a constant rate, the whole
bicycle yawing at a constant rate ψ̇ about a vertical axis.  Four quantities describe it
— lean, steer, speed and the steer torque T_δ that holds it — and the two equations
φ̈ = δ̈ = 0 (the seed's eq. 31, T(Q_e + τ) = 0 with only the steering torque non-zero)
fix two of them given the other two.  (θ̈_R = 0 then holds by itself: with φ̇ = δ̇ = 0 no
force does work.)  Hands-free turns are those with T_δ = 0.

Speed is the speed of the rear contact point along its path, v = r_R × (spin rate of
the rear wheel about its axle); in straight running it is Meijaard's v = −r_R θ̇_R.

Radii of curvature are computed twice, independently:

* kinematically, |v_P| / |ψ̇| for the rear contact, the front contact and the centre of
  mass, with the three centres ``P − (v_P × ω)/|ω|²`` — which must coincide;
* geometrically (seed eqs. 32–38, reconstructed as vector geometry: the instant rotation
  centre O* is the common point of the wheels' axle lines on the ground, Feve & Huret
  1998 §IV): δ_p is the angle between the two wheels' ground lines (eq. 32), and the radii
  are the distances from O* to the two contact points and the centre of mass.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import root

from bikesim.parameters import WhippleParameters
from bikesim.reference.linear import canonical_matrices, critical_speeds
from bikesim.reference.nonlinear import (
    ALPHA_F,
    ALPHA_R,
    DELTA,
    PHI,
    PSI,
    THETA,
    THETA_F,
    THETA_R,
    Torques,
    WhippleModel,
)
from bikesim.reference.turn_domain import domain_violation

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

#: The four quantities of a steady turn; fix two of them.
QUANTITIES = ("lean", "steer", "speed", "steer_torque")


class NoSteadyTurn(RuntimeError):
    """No physical steady turn for the given quantities; ``reason`` says why (no root found,
    or only roots outside the physical domain of :mod:`bikesim.reference.turn_domain`)."""

    def __init__(self, fixed: dict[str, float], reason: str) -> None:
        given = ", ".join(f"{k} = {v:.6g}" for k, v in fixed.items())
        super().__init__(f"no steady turn with {given}: {reason}")
        self.fixed, self.reason = dict(fixed), reason


@dataclass(frozen=True)
class SteadyTurn:
    """A solved steady turn (angles in rad, SI units; signs as in Meijaard 2007)."""

    lean: float
    steer: float
    speed: float
    """Rear contact path speed [m/s]."""
    steer_torque: float
    """T_δ [N m] that holds the turn (0 for a hands-free turn)."""
    pitch: float
    yaw_rate: float
    """ψ̇ [rad/s]; positive turning right."""
    rear_wheel_rate: float
    """θ̇_R relative to the rear frame [rad/s] (negative rolling forward)."""
    front_wheel_rate: float
    contact_angle_rear: float
    contact_angle_front: float
    radius_rear: float
    """Radius of the rear contact path [m] (kinematic)."""
    radius_front: float
    radius_com: float
    """Radius of the path of the total centre of mass [m]."""
    radii_geometric: tuple[float, float, float]
    """(rear, front, centre of mass) from the instant rotation centre O* (seed eqs. 32–38)."""
    ground_steer: float
    """δ_p, the angle between the wheels' ground lines (seed eq. 32) [rad]."""
    centre_spread: float
    """Largest distance between the centres of the three circles and O* [m]."""
    eigenvalues: ComplexArray
    """Linearization about the turn, reduced state (φ, δ, φ̇, δ̇, θ̇_R) [1/s]; one root is
    ≈ 0 (the neighbouring turns of the family)."""
    stable: bool
    """All roots but the neutral one have negative real parts."""
    residual: float
    """max(|φ̈|, |δ̈|, |θ̈_R|) at the solution [rad/s²]."""
    solve_time: float = field(default=0.0, compare=False)
    """Wall-clock seconds of the solve (root finding only)."""

    def as_dict(self) -> dict[str, object]:
        return {
            "lean_deg": math.degrees(self.lean),
            "steer_deg": math.degrees(self.steer),
            "speed": self.speed,
            "steer_torque": self.steer_torque,
            "pitch_deg": math.degrees(self.pitch),
            "yaw_rate": self.yaw_rate,
            "radius_rear": self.radius_rear,
            "radius_front": self.radius_front,
            "radius_com": self.radius_com,
            "stable": self.stable,
        }


def path_centre(position: FloatArray, velocity: FloatArray, yaw_rate: float) -> FloatArray:
    """The ground-plane centre of the circle that a point at ``position`` moving at ``velocity``
    runs on while everything yaws at ``yaw_rate`` [rad/s]: P − (v × ω)/|ω|²."""
    omega = np.array([0.0, 0.0, yaw_rate])
    return np.asarray((position - np.cross(velocity, omega) / yaw_rate**2)[:2])


class SteadyTurnSolver:
    """Solves steady turns of one bicycle (seed §4.1, by Newton-type root finding)."""

    def __init__(self, p: WhippleParameters) -> None:
        self.p = p
        self.model = WhippleModel(p)
        self._linear = canonical_matrices(p)

    # -- the state of a candidate turn ---------------------------------------------

    def state(self, lean: float, steer: float, speed: float) -> tuple[FloatArray, FloatArray]:
        """(q, q̇) of the turn candidate: φ̇ = δ̇ = 0, rear contact speed ``speed``."""
        q = np.zeros(11)
        q[PHI], q[DELTA] = lean, steer
        q = self.model.complete(q)
        qd_unit = self.model.velocities(q, np.array([0.0, 0.0, -1.0]))
        scale = self._contact_speeds(q, qd_unit)[0]
        return q, qd_unit * (speed / scale)

    def _contact_speeds(self, q: FloatArray, qd: FloatArray) -> tuple[float, float, FloatArray]:
        """Speeds of the rear and front contact points and the centre-of-mass velocity."""
        points = self._points(q, qd)
        return (
            float(np.linalg.norm(points["rear"][1])),
            float(np.linalg.norm(points["front"][1])),
            points["com"][1],
        )

    def contact_point(self, q: FloatArray, qd: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Position and velocity of the rear contact point."""
        return self._points(q, qd)["rear"]

    def _points(self, q: FloatArray, qd: FloatArray) -> dict[str, tuple[FloatArray, FloatArray]]:
        """Positions and velocities of the two (geometric) contact points and the total CoM."""
        m = self.model
        pose = m.pose(q)
        motion = m.motion(pose, qd)
        out: dict[str, tuple[FloatArray, FloatArray]] = {}
        wheels = (("rear", 1, 0, self.p.rR, ALPHA_R), ("front", 3, 2, self.p.rF, ALPHA_F))
        for k, (name, wheel, carrier, r, col) in enumerate(wheels):
            e, e_t = pose.contact_dirs[k]
            centre = pose.com[wheel]
            v_centre = pose.Jv[wheel] @ qd[:9]
            e_dot = np.cross(motion.omega[carrier], e) + qd[col] * e_t
            out[name] = (centre + r * e, v_centre + r * e_dot)
        masses = m._mass_stack
        com = masses @ pose.com / masses.sum()
        v_com = masses @ (pose.Jv @ qd[:9]) / masses.sum()
        out["com"] = (com, v_com)
        return out

    def accelerations(self, lean: float, steer: float, speed: float, steer_torque: float) -> FloatArray:
        """(φ̈, δ̈, θ̈_R) of the candidate turn."""
        q, qd = self.state(lean, steer, speed)
        qdd = self.model.accelerations(q, qd, Torques(steer=steer_torque))
        return qdd[[PHI, DELTA, THETA_R]]

    # -- solving -------------------------------------------------------------------

    def solve(self, **fixed: float) -> SteadyTurn:
        """Solve for the two of ``lean, steer, speed, steer_torque`` not given.

        Examples: ``solve(lean=0.2, speed=5.0)``; ``solve(lean=0.2, steer=0.05)``;
        hands-free: ``solve(lean=0.2, steer_torque=0.0)`` (the speed is searched near the
        linear model's hands-free speed unless ``speed_guess=`` is passed).
        """
        guesses = {k[:-6]: fixed.pop(k) for k in list(fixed) if k.endswith("_guess")}
        unknown = [k for k in QUANTITIES if k not in fixed]
        bad = [k for k in fixed if k not in QUANTITIES]
        if bad or len(unknown) != 2:
            raise ValueError(
                f"steady turn: give exactly two of {', '.join(QUANTITIES)} (got {', '.join(fixed) or 'none'})"
            )
        straight = self._straight_running(fixed)
        if straight is not None:
            return straight
        guess = self._linear_guess(dict(fixed))
        guess.update(guesses)
        start = time.perf_counter()
        x, ok = self._root(fixed, unknown, np.array([guess[k] for k in unknown]))
        kinematic = self._kinematic_guess(fixed)
        if not ok and kinematic is not None and set(unknown) == {"steer", "steer_torque"}:
            x, ok = self._root(fixed, unknown, np.array([kinematic[k] for k in unknown]))
        if not ok:
            # Continuation: grow the given angles from a tenth, each solve starting from
            # the last (the linear guess is poor at large lean and low speed).
            angles = [k for k in ("lean", "steer") if k in fixed]
            x = np.array(
                [self._linear_guess({**fixed, **{k: 0.1 * fixed[k] for k in angles}})[k] for k in unknown]
            )
            for frac in np.linspace(0.1, 1.0, 10):
                x, ok = self._root({**fixed, **{k: frac * fixed[k] for k in angles}}, unknown, x)
                if not ok:
                    break
        elapsed = time.perf_counter() - start
        values = dict(fixed, **dict(zip(unknown, x, strict=True)))
        if not ok:
            raise NoSteadyTurn(fixed, "the root search did not converge")
        q, qd = self.state(values["lean"], values["steer"], values["speed"])
        reason = domain_violation(self.model, q, qd, values["steer_torque"])
        if reason is not None:
            raise NoSteadyTurn(fixed, f"the only root found is not physical: {reason}")
        turn = self.describe(values, elapsed)
        if turn.residual > 1e-9:
            raise NoSteadyTurn(fixed, f"residual {turn.residual:.2e} rad/s² at the root")
        return turn

    def _straight_running(self, fixed: dict[str, float]) -> SteadyTurn | None:
        """Lean 0 with the steer (or the torque) 0 or unknown: upright straight running, which is an
        equilibrium at every speed — returned when the speed is given, refused when it is not."""
        if (
            fixed.get("lean") != 0.0
            or fixed.get("steer", 0.0) != 0.0
            or fixed.get("steer_torque", 0.0) != 0.0
        ):
            return None
        if "speed" not in fixed:
            raise NoSteadyTurn(
                fixed, "upright straight running is an equilibrium at every speed: give the speed"
            )
        speed = fixed["speed"]
        q, qd = self.state(0.0, 0.0, speed)
        eig = self._eigenvalues({"lean": 0.0, "steer": 0.0, "speed": speed, "steer_torque": 0.0})
        others = np.delete(eig, int(np.argmin(np.abs(eig))))
        qdd = self.model.accelerations(q, qd)
        return SteadyTurn(
            lean=0.0, steer=0.0, speed=speed, steer_torque=0.0, pitch=float(q[THETA]), yaw_rate=0.0,
            rear_wheel_rate=float(qd[THETA_R]), front_wheel_rate=float(qd[THETA_F]),
            contact_angle_rear=float(q[ALPHA_R]), contact_angle_front=float(q[ALPHA_F]),
            radius_rear=math.inf, radius_front=math.inf, radius_com=math.inf,
            radii_geometric=(math.inf, math.inf, math.inf), ground_steer=0.0, centre_spread=0.0,
            eigenvalues=eig, stable=bool(np.max(others.real) < 0.0),
            residual=float(np.max(np.abs(qdd[[PHI, DELTA, THETA_R]]))),
        )  # fmt: skip

    def _root(self, fixed: dict[str, float], unknown: list[str], x0: FloatArray) -> tuple[FloatArray, bool]:
        def residual(x: FloatArray) -> FloatArray:
            values = dict(fixed, **dict(zip(unknown, x, strict=True)))
            acc = self.accelerations(values["lean"], values["steer"], values["speed"], values["steer_torque"])
            return acc[:2]

        try:
            sol = root(residual, x0, method="hybr", options={"xtol": 1e-13})
        except (ValueError, np.linalg.LinAlgError):  # e.g. the front contact lost on the way
            return x0, False
        ok = bool(np.all(np.isfinite(sol.x))) and float(np.max(np.abs(residual(sol.x)))) < 1e-9
        return sol.x, ok

    def _kinematic_guess(self, fixed: dict[str, float]) -> dict[str, float] | None:
        """Lean and speed given: the steer of a point-mass turn, R = v² / (g tan φ) and
        δ = atan(w / R) / cos λ (kept below 85°), no torque — a start where the linear
        model's is poor (large lean, low speed)."""
        lean, speed = fixed.get("lean"), fixed.get("speed")
        if lean is None or speed is None or lean == 0.0 or speed <= 0.0:
            return None
        radius = speed**2 / (self.p.g * math.tan(abs(lean)))
        steer = min(math.atan(self.p.w / radius) / math.cos(self.p.lam), math.radians(85.0))
        return {"steer": math.copysign(steer, lean), "steer_torque": 0.0}

    def _linear_guess(self, fixed: dict[str, float]) -> dict[str, float]:
        """Starting values from the linear model: roll row (g K0 + v² K2)[0]·[φ, δ] = 0,
        T_δ = (g K0 + v² K2)[1]·[φ, δ]."""
        L, g = self._linear, self.p.g
        out = dict(fixed)
        lean, steer, speed = fixed.get("lean"), fixed.get("steer"), fixed.get("speed")
        if speed is None:
            if "steer_torque" in fixed and fixed["steer_torque"] == 0.0 and (lean is None or steer is None):
                # Hands-free: start at the capsize speed, where the family leaves straight running.
                speed = critical_speeds(self.p)[1] or 5.0
            elif lean is not None and steer is not None:
                num = -(g * L.K0[0, 0] * lean + g * L.K0[0, 1] * steer)
                den = L.K2[0, 0] * lean + L.K2[0, 1] * steer
                speed = math.sqrt(num / den) if den != 0 and num / den > 0 else 5.0
            else:
                speed = 5.0
        K = g * L.K0 + speed**2 * L.K2
        if lean is None and steer is not None:
            lean = -K[0, 1] * steer / K[0, 0]
        if steer is None and lean is not None:
            steer = -K[0, 0] * lean / K[0, 1]
        if lean is None or steer is None:
            raise ValueError("steady turn: give the lean or the steer angle")
        out.setdefault("lean", lean)
        out.setdefault("steer", steer)
        out.setdefault("speed", speed)
        out.setdefault("steer_torque", float(K[1, 0] * lean + K[1, 1] * steer))
        return out

    # -- description ---------------------------------------------------------------

    def describe(self, v: dict[str, float], solve_time: float = 0.0) -> SteadyTurn:
        """The :class:`SteadyTurn` of a root ``v`` (the four quantities): radii, eigenvalues, stability."""
        q, qd = self.state(v["lean"], v["steer"], v["speed"])
        qdd = self.model.accelerations(q, qd, Torques(steer=v["steer_torque"]))
        pts = self._points(q, qd)
        radii, centres = {}, {}
        for name, (pos, vel) in pts.items():
            radii[name] = float(np.hypot(vel[0], vel[1]) / abs(qd[PSI]))
            centres[name] = path_centre(pos, vel, float(qd[PSI]))
        centre_geo, ground_steer, radii_geo = self._instant_centre(q, pts)
        spread = max(float(np.linalg.norm(c - centre_geo)) for c in centres.values())
        eig = self._eigenvalues(v)
        neutral = int(np.argmin(np.abs(eig)))
        others = np.delete(eig, neutral)
        return SteadyTurn(
            lean=v["lean"],
            steer=v["steer"],
            speed=v["speed"],
            steer_torque=v["steer_torque"],
            pitch=float(q[THETA]),
            yaw_rate=float(qd[PSI]),
            rear_wheel_rate=float(qd[THETA_R]),
            front_wheel_rate=float(qd[THETA_F]),
            contact_angle_rear=float(q[ALPHA_R]),
            contact_angle_front=float(q[ALPHA_F]),
            radius_rear=radii["rear"],
            radius_front=radii["front"],
            radius_com=radii["com"],
            radii_geometric=radii_geo,
            ground_steer=ground_steer,
            centre_spread=spread,
            eigenvalues=eig,
            stable=bool(np.max(others.real) < 0.0),
            residual=float(np.max(np.abs(qdd[[PHI, DELTA, THETA_R]]))),
            solve_time=solve_time,
        )

    def _instant_centre(
        self, q: FloatArray, pts: dict[str, tuple[FloatArray, FloatArray]]
    ) -> tuple[FloatArray, float, tuple[float, float, float]]:
        """O*: where the two wheels' axle lines meet on the ground (seed eqs. 32–38)."""
        RB, RH = self.model.rotations(q)
        rear, front = pts["rear"][0][:2], pts["front"][0][:2]
        # Ground line of a wheel plane: horizontal and perpendicular to the axle.
        lines = []
        for axle in (RB[:, 1], RH[:, 1]):
            d = np.array([-axle[1], axle[0]])
            lines.append(d / np.linalg.norm(d))
        p_r, p_f = lines
        ground_steer = math.atan2(p_r[0] * p_f[1] - p_r[1] * p_f[0], p_r @ p_f)  # eq. (32), signed
        # O* = rear + s n_r = front + t n_f with n the ground-plane normals of the lines.
        n_r, n_f = np.array([-p_r[1], p_r[0]]), np.array([-p_f[1], p_f[0]])
        s, _ = np.linalg.solve(np.column_stack([n_r, -n_f]), front - rear)
        centre = rear + s * n_r
        com = pts["com"][0][:2]
        radii = (
            float(np.linalg.norm(centre - rear)),
            float(np.linalg.norm(centre - front)),
            float(np.linalg.norm(centre - com)),
        )
        return centre, ground_steer, radii

    def linearization(
        self, lean: float, steer: float, speed: float, steer_torque: float
    ) -> tuple[FloatArray, FloatArray]:
        """A (5×5) and B (5×1, steer torque) of the reduced dynamics about a turn.

        State (φ, δ, φ̇, δ̇, θ̇_R); central differences of the nonlinear model.
        """
        m = self.model
        q0, qd0 = self.state(lean, steer, speed)
        x0 = np.array([q0[PHI], q0[DELTA], qd0[PHI], qd0[DELTA], qd0[THETA_R]])

        def f(x: FloatArray, torque: float) -> FloatArray:
            q = q0.copy()
            q[PHI], q[DELTA] = x[0], x[1]
            q = m.complete(q)
            qd, qdd = m.state_derivative(q, x[2:], Torques(steer=torque))
            return np.array([qd[PHI], qd[DELTA], qdd[PHI], qdd[DELTA], qdd[THETA_R]])

        A = np.empty((5, 5))
        for j in range(5):
            h = 1e-6 * max(1.0, abs(x0[j]))
            dx = np.zeros(5)
            dx[j] = h
            A[:, j] = (f(x0 + dx, steer_torque) - f(x0 - dx, steer_torque)) / (2 * h)
        B = ((f(x0, steer_torque + 1e-4) - f(x0, steer_torque - 1e-4)) / 2e-4)[:, None]
        return A, B

    def _eigenvalues(self, v: dict[str, float]) -> ComplexArray:
        A, _ = self.linearization(v["lean"], v["steer"], v["speed"], v["steer_torque"])
        vals = np.linalg.eigvals(A).astype(complex)
        return vals[np.lexsort((vals.imag, vals.real))]
