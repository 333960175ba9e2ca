"""Model-based controllers of the bicycles, designed on the analytic reference.

* :mod:`~bikesim.control.bicycle` — gain-scheduled LQR balance, heading and speed loops, and
  :class:`BicyclePolicy` on the environments' observations;
* :mod:`~bikesim.control.unmanned` — the unmanned bicycle: riding with steer and tilt
  (:class:`UnmannedRideController`), standstill balance by the tilt torque
  (:class:`StandstillTiltController`) or by shifting the load (:class:`StandstillShiftController`);
* :mod:`~bikesim.control.evaluation` — seeded episodes of a policy, summarized.

Controllers read the task specification (:mod:`bikesim.envs.observations`), never an
environment class.
"""

from bikesim.control.bicycle import (
    DEFAULT_Q,
    DEFAULT_R,
    BicyclePolicy,
    HeadingController,
    LQRController,
    SpeedController,
    ZeroPolicy,
)
from bikesim.control.evaluation import EpisodeResult, run_episode
from bikesim.control.unmanned import (
    STANDSTILL_Q,
    STANDSTILL_R,
    StandstillShiftController,
    StandstillTiltController,
    UnmannedRideController,
)

__all__ = [
    "DEFAULT_Q",
    "DEFAULT_R",
    "STANDSTILL_Q",
    "STANDSTILL_R",
    "BicyclePolicy",
    "EpisodeResult",
    "HeadingController",
    "LQRController",
    "SpeedController",
    "StandstillShiftController",
    "StandstillTiltController",
    "UnmannedRideController",
    "ZeroPolicy",
    "run_episode",
]
