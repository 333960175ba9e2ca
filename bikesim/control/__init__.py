"""Model-based controllers of the bicycles, designed on the analytic reference.

* :mod:`~bikesim.control.bicycle` — gain-scheduled LQR balance, heading and speed loops, and
  :class:`BicyclePolicy` on the environments' observations;
* :mod:`~bikesim.control.unmanned` — the unmanned bicycle: riding with steer and tilt
  (:class:`UnmannedRideController`), standstill balance by the tilt torque
  (:class:`StandstillTiltController`) or by shifting the load (:class:`StandstillShiftController`);
* :mod:`~bikesim.control.tilt_lqr` — the unmanned bicycle in motion by steer and tilt torque
  from one LQR (:class:`TiltLQRPolicy`);
* :mod:`~bikesim.control.discrete` — zero-order-hold sampling and discrete LQR gains;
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
from bikesim.control.evaluation import EpisodeResult, evaluate_policy, run_episode
from bikesim.control.tilt_lqr import TILT_LQR_Q, TILT_LQR_R, TiltLQRPolicy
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
    "TILT_LQR_Q",
    "TILT_LQR_R",
    "BicyclePolicy",
    "EpisodeResult",
    "HeadingController",
    "LQRController",
    "SpeedController",
    "StandstillShiftController",
    "StandstillTiltController",
    "TiltLQRPolicy",
    "UnmannedRideController",
    "ZeroPolicy",
    "evaluate_policy",
    "run_episode",
]
