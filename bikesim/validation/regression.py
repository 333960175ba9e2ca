"""The regression: the MuJoCo bicycle against the nonlinear reference, and tolerances.

Part of :mod:`bikesim.validation`, where simulation and reference meet.
Every quantity is computed from the MuJoCo model on one side and from the analytic
reference (:mod:`bikesim.reference`) on the other, from identical initial states.

Tolerances live in :data:`TOLERANCES`, one place, with the reason for each.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from bikesim.model import ModelOptions, names
from bikesim.parameters import WhippleParameters
from bikesim.reference import critical_speeds, eigenvalues
from bikesim.reference.simulate import ReferenceSimulator, Trajectory
from bikesim.reference.steady_turn import SteadyTurn, SteadyTurnSolver
from bikesim.reference.turn_family import TurnContinuation
from bikesim.sim.simulation import Simulation
from bikesim.states import UprightState
from bikesim.validation.errors import max_eigenvalue_error, relative_difference
from bikesim.validation.identify import identified_critical_speeds, identified_eigenvalues

FloatArray = NDArray[np.float64]

#: Regression tolerances by quantity and contact mode (issues #2 and #3 floors).
#: Trajectory errors are the largest |MuJoCo − reference| over the compared interval.
TOLERANCES: dict[str, dict[str, float]] = {
    # Lean–steer eigenvalues 0.5–10 m/s, step map at the default timestep (relative).
    "eigenvalues": {"fast": 5e-3, "exact": 1e-4},
    # Weave and capsize speeds (relative).
    "critical_speeds": {"fast": 5e-3, "exact": 1e-4},
    # Lean and steer angle over the compared interval (rad).  Issue #3 sets the Fig. 4
    # floors (1e-3 fast, 1e-4 exact over 5 s), applied to every bounded run.
    "trajectory_angle": {"fast": 1e-3, "exact": 1e-4},
    # The same for runs that fall (to 45° lean): the motion is unstable, so a small
    # difference grows like e^{λt} with λ ≈ 3 1/s; the fast mode's O(dt) contact error
    # reaches ~1e-2 rad in steer by the fall.  The exact mode keeps its bound.
    "trajectory_angle_falling": {"fast": 2e-2, "exact": 1e-4},
    # Steady turns, leans 5–30°: radius of the rear contact path (relative).
    "turn_radius": {"fast": 1e-2, "exact": 1e-4},
    # Steady turns: lean, steer (rad) and yaw rate (relative) after the transient.
    "turn_angle": {"fast": 2e-3, "exact": 1e-5},
    "turn_yaw_rate": {"fast": 1e-2, "exact": 1e-4},
}


@dataclass(frozen=True)
class TrajectoryCase:
    """An uncontrolled run from an upright-frame initial state."""

    name: str
    description: str
    initial: UprightState
    duration: float


#: The issue's trajectory set-ups.
TRAJECTORY_CASES = (
    TrajectoryCase(
        "fig4",
        "4.6 m/s, 0.5 rad/s lean-rate kick (Meijaard 2007 Fig. 4)",
        UprightState(speed=4.6, lean_rate=0.5),
        5.0,
    ),
    TrajectoryCase(
        "fall3", "3 m/s, 0.5 rad/s kick: weave-unstable, falls", UprightState(speed=3.0, lean_rate=0.5), 5.0
    ),
    TrajectoryCase(
        "capsize7", "7 m/s, 0.5 rad/s kick: slow capsize", UprightState(speed=7.0, lean_rate=0.5), 5.0
    ),
    TrajectoryCase(
        "lean30", "5 m/s released at 30° lean", UprightState(speed=5.0, lean=math.radians(30.0)), 5.0
    ),
)


@dataclass(frozen=True)
class TrajectoryComparison:
    case: str
    mode: str
    t: FloatArray
    lean_reference: FloatArray
    lean_mujoco: FloatArray
    steer_reference: FloatArray
    steer_mujoco: FloatArray
    stopped: str | None

    @property
    def lean_error(self) -> float:
        return float(np.max(np.abs(self.lean_mujoco - self.lean_reference)))

    @property
    def steer_error(self) -> float:
        return float(np.max(np.abs(self.steer_mujoco - self.steer_reference)))


def reference_trajectory(params: WhippleParameters, case: TrajectoryCase, sample: float = 0.01) -> Trajectory:
    return ReferenceSimulator(params).run(case.initial, case.duration, sample=sample)


def compare_trajectory(
    params: WhippleParameters,
    case: TrajectoryCase,
    mode: str,
    options: ModelOptions | None = None,
    sample: float = 0.01,
    reference: Trajectory | None = None,
) -> TrajectoryComparison:
    """Run MuJoCo and the reference from the same state; compare lean and steer.

    The run is compared up to the reference's end (it stops when the lean reaches 45°).
    """
    ref = reference if reference is not None else reference_trajectory(params, case, sample)
    # Compare on the sample grid only (a fall ends the reference between two samples).
    on_grid = np.abs(ref.t / sample - np.round(ref.t / sample)) < 1e-9
    n_full = int(np.count_nonzero(on_grid))
    sim = Simulation(params, mode=mode, options=options)
    run = sim.run(case.initial, (n_full - 1) * sample, sample, fall_lean=None)
    n = len(run.t)
    return TrajectoryComparison(
        case.name, mode, ref.t[:n], ref.lean[:n], run.lean, ref.steer[:n], run.steer, ref.stopped
    )


@dataclass(frozen=True)
class TurnComparison:
    mode: str
    reference: SteadyTurn
    lean: float
    steer: float
    yaw_rate: float
    radius_rear: float
    stabilized: bool


def turn_feedback(solver: SteadyTurnSolver, turn: SteadyTurn, weight: float = 100.0) -> FloatArray:
    """A weak LQR steer-torque feedback K on (φ, δ, φ̇, δ̇) − turn, for unstable turns.

    Designed on the reference model's linearization about the turn (the speed state
    dropped); zero at the turn itself, so it does no work on average once the transient
    has died.  ``weight`` is the control cost R against unit state costs: large is weak.
    """
    A, B = solver.linearization(turn.lean, turn.steer, turn.speed, turn.steer_torque)
    A, B = A[:4, :4], B[:4]
    P = scipy.linalg.solve_continuous_are(A, B, np.eye(4), np.array([[weight]]))
    return (B.T @ P / weight)[0]


def compare_turn(
    params: WhippleParameters,
    turn: SteadyTurn,
    mode: str,
    options: ModelOptions | None = None,
    settle: float = 4.0,
    average: float = 1.0,
    solver: SteadyTurnSolver | None = None,
) -> TurnComparison:
    """Start MuJoCo on the reference turn with its steer torque and measure it after ``settle`` s."""
    solver = solver or SteadyTurnSolver(params)
    q, qd = solver.state(turn.lean, turn.steer, turn.speed)
    sim = Simulation(params, mode=mode, options=options)
    sim.set_meijaard_state(q[:9], qd[:9])
    steer_motor = sim.model.actuator(names.STEER_MOTOR).id
    gain = None if turn.stable else turn_feedback(solver, turn)
    target = np.array([turn.lean, turn.steer, 0.0, 0.0])

    def hold_turn(s: Simulation, _t: float) -> None:
        torque = turn.steer_torque
        if gain is not None:
            x = np.array([s.lean(), s.steer(), s.lean_rate(), s.steer_rate()])
            torque -= float(gain @ (x - target))
        s.data.ctrl[steer_motor] = torque

    per = max(1, round(0.001 / sim.timestep))  # a 1 ms control period, in steps
    n_settle, n_total = round(settle / sim.timestep), round((settle + average) / sim.timestep)
    periods = -(-n_total // per)
    period = per * sim.timestep
    # Sample j follows the period that started at step (j − 1) × per: average those from n_settle on.
    first = -(-n_settle // per) + 1
    settled = slice(first, None)

    def contact_speed(s: Simulation) -> float:
        if s.time < (first - 0.5) * period:  # not averaged: the rolling rows cost 5x the step
            return math.nan
        s.constraints.evaluate(s.data)
        v = s.constraints.point_velocities[0]
        return math.hypot(v[0], v[1])

    run = sim.run(
        None,
        periods * period,
        period,
        fall_lean=None,
        control=hold_turn,
        period=period,
        measure={"yaw_rate": lambda s: s.yaw_roll_pitch_rates()[0], "contact_speed": contact_speed},
    )
    yaw_rates = run.measured["yaw_rate"][settled]
    samples = np.column_stack(
        [
            run.lean[settled],
            run.steer[settled],
            yaw_rates,
            run.measured["contact_speed"][settled] / np.abs(yaw_rates),
        ]
    )
    lean, steer, yaw_rate, radius = np.mean(samples, axis=0)
    return TurnComparison(
        mode, turn, float(lean), float(steer), float(yaw_rate), float(radius), gain is not None
    )


@dataclass(frozen=True)
class Row:
    quantity: str
    mujoco: float
    reference: float
    error: float
    tolerance: float

    @property
    def passed(self) -> bool:
        return bool(self.error <= self.tolerance)

    def as_dict(self) -> dict[str, Any]:
        return {
            "quantity": self.quantity,
            "mujoco": self.mujoco,
            "reference": self.reference,
            "error": self.error,
            "tolerance": self.tolerance,
            "pass": self.passed,
        }


def regression_report(
    params: WhippleParameters,
    mode: str,
    options: ModelOptions | None = None,
    leans_deg: Sequence[float] = (5.0, 10.0, 20.0, 30.0),
    turn_speed: float = 5.0,
    progress: Callable[[str], None] | None = None,
) -> list[Row]:
    """Every regression quantity for one contact mode: eigenvalues, critical speeds,
    trajectories and steady turns, each against the reference."""
    say = progress or (lambda _msg: None)
    rows: list[Row] = []
    speeds = np.arange(0.5, 10.01, 0.5)
    say("eigenvalues")
    got = identified_eigenvalues(params, speeds, mode=mode, options=options, method="step")
    ref = eigenvalues(params, speeds)
    rows.append(
        Row(
            "eigenvalues 0.5-10 m/s (max relative error)",
            float("nan"),
            float("nan"),
            max_eigenvalue_error(got, ref),
            TOLERANCES["eigenvalues"][mode],
        )
    )
    weave, capsize = identified_critical_speeds(params, mode=mode, options=options, method="step")
    ref_weave, ref_capsize = critical_speeds(params)
    for name, value, reference in (
        ("weave speed [m/s]", weave, ref_weave),
        ("capsize speed [m/s]", capsize, ref_capsize),
    ):
        rows.append(
            Row(
                name,
                _num(value),
                _num(reference),
                relative_difference(value, reference),
                TOLERANCES["critical_speeds"][mode],
            )
        )
    for case in TRAJECTORY_CASES:
        say(f"trajectory {case.name}")
        cmp = compare_trajectory(params, case, mode, options)
        tol = TOLERANCES["trajectory_angle_falling" if cmp.stopped else "trajectory_angle"][mode]
        end = f"{cmp.t[-1]:.2f} s" + (" (fell)" if cmp.stopped else "")
        rows.append(
            Row(
                f"{case.name}: lean at the end; max error over {end} [rad]",
                float(cmp.lean_mujoco[-1]),
                float(cmp.lean_reference[-1]),
                cmp.lean_error,
                tol,
            )
        )
        rows.append(
            Row(
                f"{case.name}: steer at the end; max error over {end} [rad]",
                float(cmp.steer_mujoco[-1]),
                float(cmp.steer_reference[-1]),
                cmp.steer_error,
                tol,
            )
        )
    solver = SteadyTurnSolver(params)
    for lean_deg in leans_deg:
        say(f"steady turn {lean_deg:g} deg")
        turn = solver.solve(lean=math.radians(lean_deg), speed=turn_speed)
        c = compare_turn(params, turn, mode, options, solver=solver)
        label = f"turn {lean_deg:g} deg at {turn_speed:g} m/s{' (stabilized)' if c.stabilized else ''}"
        rows += turn_rows(label, c, turn, mode)
    if mode == "exact":
        say("families of turns")
        for held in HELD_FAMILIES:
            rows += family_member_rows(params, mode, options, solver, held)
    return rows


#: The families whose middle stable member MuJoCo holds: (held quantity, its value, the
#: quantity followed, the first turn's value of it).
HELD_FAMILIES = (("lean", math.radians(10.0), "speed", 2.0), ("speed", 5.0, "lean", math.radians(0.5)))


def family_member_rows(
    params: WhippleParameters,
    mode: str,
    options: ModelOptions | None = None,
    solver: SteadyTurnSolver | None = None,
    family: tuple[str, float, str, float] = HELD_FAMILIES[0],
) -> list[Row]:
    """The turns holding one quantity (``family``: the turns at 10° of lean over speed, by
    default, or at 5 m/s over lean), followed from a first turn by continuation
    (:mod:`bikesim.reference.turn_family`, 25 turns); the middle one of its stable members
    held by MuJoCo with its steer torque and no feedback (:func:`compare_turn`): lean and
    yaw-rate rows.  No rows where the family has no stable member."""
    solver = solver or SteadyTurnSolver(params)
    fixed, value, parameter, start = family
    followed = TurnContinuation(solver, fixed, value, parameter).follow(
        solver.solve(**{fixed: value, parameter: start}), increasing=True, steps=25
    )
    stable = [t for t in followed.turns if t.stable]
    if not stable:
        return []
    turn = stable[len(stable) // 2]
    c = compare_turn(params, turn, mode, options, solver=solver)
    if fixed == "lean":
        label = f"family lean {math.degrees(value):g} deg: stable member at {turn.speed:.4g} m/s held"
    else:
        label = f"family speed {value:g} m/s: stable member at lean {math.degrees(turn.lean):.3f} deg held"
    return turn_rows(label, c, turn, mode, ("lean", "yaw_rate"))


#: The rows a held turn can give: (quantity, name and unit, relative error?, tolerance key).
_TURN_QUANTITIES = {
    "radius_rear": ("rear radius [m]", True, "turn_radius"),
    "yaw_rate": ("yaw rate [rad/s]", True, "turn_yaw_rate"),
    "lean": ("lean [rad]", False, "turn_angle"),
    "steer": ("steer [rad]", False, "turn_angle"),
}


def turn_rows(
    label: str,
    c: TurnComparison,
    turn: SteadyTurn,
    mode: str,
    quantities: Sequence[str] = ("radius_rear", "yaw_rate", "lean", "steer"),
) -> list[Row]:
    """Rows of MuJoCo's held turn ``c`` against the reference's ``turn``: radii and the yaw rate by
    relative difference, angles by absolute difference [rad]."""
    rows = []
    for name in quantities:
        title, relative, tolerance = _TURN_QUANTITIES[name]
        got, want = getattr(c, name), getattr(turn, name)
        error = relative_difference(got, want) if relative else abs(got - want)
        rows.append(Row(f"{label}: {title}", got, want, error, TOLERANCES[tolerance][mode]))
    return rows


def _num(x: float | None) -> float:
    return float("nan") if x is None else float(x)
