"""The exact contact mode's set-up of a bicycle scene, at the model level: what a scene needs
before it is compiled (the native callback's userdata and numerics) and what the compiled
model gets (the constraint set, MuJoCo's own equalities and limits off, the tyres' pairs
gapped, the integrator, the ``bikesim_knife_edge`` numeric).

:func:`compile_scene` applies it: the model it returns carries everything the native
callback, the Python mirror (:mod:`bikesim.sim.rolling`) and the JAX engine
(:class:`bikesim.mjx.physics.BatchedPhysics`, which reads the numeric) need, and nothing is
built or installed here — :class:`~bikesim.sim.Simulation` installs the callback.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco

from bikesim.model import names
from bikesim.parameters import ParameterError
from bikesim.sim.modes import check_mode
from bikesim.sim.native.build import USERDATA, knife_edge_layout, knife_edge_size, limited_joints
from bikesim.sim.rolling import TYRE_GAP, KnifeEdgeConstraints

#: Names of the custom numerics that switch the native callback's parts on for a model.
KNIFE_EDGE_NUMERIC = "bikesim_knife_edge"
SERVO_NUMERIC = "bikesim_servo"
#: The exact mode's integrators by name.
EXACT_INTEGRATORS = {
    "rk4": mujoco.mjtIntegrator.mjINT_RK4,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
}


@dataclass(frozen=True)
class ExactSetup:
    """The exact mode's options (:class:`~bikesim.sim.Simulation`'s arguments of that name)."""

    baumgarte_timeconst: float | None = None
    """Time constant of the constraint drift feedback [s]; ``None`` = max(5 ms, 4 timesteps)."""
    integrator: str = "rk4"
    """``"rk4"`` or ``"implicitfast"`` (which ``mjd_transitionFD`` accepts)."""
    unilateral: bool = False
    """One-sided wheel contacts (a wheel the ground would pull down is released)."""

    def __post_init__(self) -> None:
        if self.integrator not in EXACT_INTEGRATORS:
            raise ParameterError(
                f"exact_integrator: must be one of {', '.join(EXACT_INTEGRATORS)}, got {self.integrator!r}"
            )

    def tau(self, model: mujoco.MjModel) -> float:
        """The Baumgarte time constant for ``model``'s timestep [s]."""
        given = self.baumgarte_timeconst
        return given if given is not None else max(0.005, 4.0 * model.opt.timestep)


@dataclass(frozen=True)
class CompiledScene:
    """A compiled bicycle scene in its contact mode (see :func:`compile_scene`)."""

    model: mujoco.MjModel
    constraints: KnifeEdgeConstraints
    """In the exact mode: the wheels, loop closures and joint limits the callback enforces;
    in the fast mode: the wheels alone (the upright start's rolling rows)."""
    servo: bool
    """Whether the scene carries a ``bikesim_servo`` numeric (the mechanism servo)."""
    native: bool
    """Whether the native callback acts on the model (the exact mode, a mechanism servo)."""


def compile_scene(spec: mujoco.MjSpec, mode: str, setup: ExactSetup | None = None) -> CompiledScene:
    """Compile ``spec`` for ``mode`` (``"fast"`` or ``"exact"``) with ``setup`` (default
    :class:`ExactSetup`), applying the exact mode at the model level (module docstring)."""
    mode = check_mode(mode)
    setup = setup or ExactSetup()
    exact = mode == "exact"
    limited = limited_joints(spec)
    connects = [e for e in spec.equalities if e.type == mujoco.mjtEq.mjEQ_CONNECT]
    servo = any(n.name == SERVO_NUMERIC for n in spec.numerics)
    native = exact or servo
    if native:
        spec.nuserdata = max(spec.nuserdata, USERDATA)
    if exact:
        spec.add_numeric(name=KNIFE_EDGE_NUMERIC, size=knife_edge_size(len(connects), len(limited)))
    m = spec.compile()
    loops = [
        (int(m.eq_obj1id[i]), m.eq_data[i][0:3].copy(), int(m.eq_obj2id[i]), m.eq_data[i][3:6].copy())
        for i in range(m.neq)
        if m.eq_type[i] == mujoco.mjtEq.mjEQ_CONNECT
    ]
    limits = [
        (int(m.jnt_qposadr[j]), int(m.jnt_dofadr[j]), float(m.jnt_range[j][0]), float(m.jnt_range[j][1]))
        for j in (m.joint(joint.name).id for joint in limited)
    ]
    constraints = KnifeEdgeConstraints(
        m, setup.tau(m), loops if exact else (), limits if exact else (), unilateral=setup.unilateral
    )
    if exact:
        # The loop closures and joint limits join the rolling constraints in the callback's
        # solve; MuJoCo's own (soft) equalities and limit rows would act after it and break
        # the exact constraints, so both are off.  MuJoCo's contacts stay on for everything
        # but the tyres, whose pairs only take over (through a gap) when the callback has
        # released a wheel: lying flat, or lifted off the ground.
        m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_EQUALITY | mujoco.mjtDisableBit.mjDSBL_LIMIT
        tyres = {m.geom(g).id for g in (names.REAR_TYRE, names.FRONT_TYRE)}
        for pair in range(m.npair):
            if m.pair_geom1[pair] in tyres or m.pair_geom2[pair] in tyres:
                # Detected only beyond TYRE_GAP of penetration, with its force growing from
                # there: an engaged wheel's ellipsoid never sinks that deep (and even an
                # inactive contact in MuJoCo's list would change its RK4 step).
                m.pair_margin[pair] = -TYRE_GAP
        m.opt.integrator = EXACT_INTEGRATORS[setup.integrator]
        m.numeric(KNIFE_EDGE_NUMERIC).data[:] = knife_edge_layout(constraints)
    return CompiledScene(m, constraints, servo, native)
