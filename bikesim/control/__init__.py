"""Model-based controllers of the bicycles, designed on the analytic reference.

* :mod:`~bikesim.control.bicycle` — gain-scheduled LQR balance, heading and speed loops, and
  :class:`BicyclePolicy` on the environments' observations;
* :mod:`~bikesim.control.unmanned` — the unmanned bicycle: riding with steer and tilt
  (:class:`UnmannedRideController`), standstill balance by the tilt torque
  (:class:`StandstillTiltController`) or by shifting the load (:class:`StandstillShiftController`);
* :mod:`~bikesim.control.mechanism_lqr` — the unmanned bicycle by steer torque and the
  mechanism from one LQR, either alone, heading included (:class:`MechanismLQRPolicy`);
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
from bikesim.control.mechanism_lqr import MECHANISM_LQR_Q, MECHANISM_LQR_R, MechanismLQRPolicy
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
    "MECHANISM_LQR_Q",
    "MECHANISM_LQR_R",
    "STANDSTILL_Q",
    "STANDSTILL_R",
    "BicyclePolicy",
    "EpisodeResult",
    "HeadingController",
    "LQRController",
    "MechanismLQRPolicy",
    "SpeedController",
    "StandstillShiftController",
    "StandstillTiltController",
    "UnmannedRideController",
    "ZeroPolicy",
    "evaluate_policy",
    "run_episode",
]
