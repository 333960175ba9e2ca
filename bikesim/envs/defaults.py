"""Each environment's default contact mode, control period and timesteps (no mujoco).

Chosen by measurement: ``scripts/bench/choose_env_defaults.py`` measures accuracy against the
reference and simulated seconds per wall second side by side for candidate settings and
picks the most accurate one that meets the speed floors (``docs/results/env_defaults.md``).
The control period belongs to the task and stays when the contact mode changes; the
timestep belongs to the mode (the fast mode needs its 0.25 ms, the exact mode is exact to
~1e-9 rad at 5 ms), and the default frame skip is the control period over the timestep (a
timestep that does not divide it needs an explicit frame skip).
"""

from __future__ import annotations

from dataclasses import dataclass, field

#: Episode length [s]: ``max_episode_steps`` is this over the default control period.
EPISODE_SECONDS = 10.0
#: Scale of each initial-state noise (speed [m/s], lean, steer [rad], lean rate, steer rate
#: [rad/s]): a reset draws uniformly in ± reset_noise_scale × these.
RESET_NOISE = (0.1, 0.02, 0.02, 0.1, 0.1)
#: Simulated time over which a reset schedules the lateral pushes [s] (ten default episodes).
PUSH_HORIZON = 100.0


@dataclass(frozen=True)
class EnvDefaults:
    """An environment's defaults."""

    mode: str
    """Contact mode ("fast" or "exact")."""
    control_period: float
    """Simulated seconds per env step [s]."""
    timesteps: dict[str, float] = field(default_factory=lambda: {"fast": 0.00025, "exact": 0.005})
    """Physics timestep of each contact mode [s]."""

    def timestep(self, mode: str | None = None) -> float:
        """The timestep of ``mode`` (a mode of :mod:`bikesim.sim.modes`; default: the default's)."""
        return self.timesteps[self.mode if mode is None else mode]

    @property
    def max_episode_steps(self) -> int:
        return round(EPISODE_SECONDS / self.control_period)


#: ``bikesim/Bicycle-v0``: exact mode at 5 ms, 4 steps per action (20 ms, 50 Hz).
BICYCLE = EnvDefaults(mode="exact", control_period=0.02)
#: ``bikesim/UnmannedBicycle-v1`` and ``-v0``: exact mode at 5 ms, 4 steps per action (20 ms, 50 Hz).
UNMANNED = EnvDefaults(mode="exact", control_period=0.02)
