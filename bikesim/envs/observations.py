"""The observation vectors of the bicycle environments: what each entry is, its unit and bounds.

Part of the task specification (with :mod:`bikesim.envs.tasks`): the environments build
their ``observation_space`` from these tables and fill the vectors in this order, and the
controllers (:mod:`bikesim.control`) find their inputs here by name, so neither needs the
other (and nothing here imports gymnasium or mujoco).  Angles and rates follow Meijaard's
signs: lean, steer and heading positive to the right.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

from bikesim.envs.tasks import Observation, wrap_angle


class Entry(NamedTuple):
    """One observation: its key (an ASCII identifier, what code looks it up by), its display
    label (symbols and signs, for tables and plots), its unit and its bounds."""

    key: str
    label: str
    unit: str
    low: float
    high: float


#: ``bikesim/Bicycle-v0``'s observation vector, in order.  The rate and speed bounds are
#: physical limits far outside any ridden motion (twice the fastest target speed the envs
#: accept, ``bikesim.parameters.SPEED_MAX`` = 100 m/s; 100 rad/s of lean; 1000 rad/s of steer,
#: which random steer torques on the light fork can spin past 100 rad/s), not clipping values.
OBSERVATION: tuple[Entry, ...] = (
    Entry("lean", "lean φ", "rad", -math.pi / 2, math.pi / 2),
    Entry("steer", "steer δ", "rad", -math.pi, math.pi),
    Entry("lean_rate", "lean rate φ̇", "rad/s", -100.0, 100.0),
    Entry("steer_rate", "steer rate δ̇", "rad/s", -1000.0, 1000.0),
    Entry("speed", "forward speed v", "m/s", -200.0, 200.0),
    Entry("speed_error", "speed error v − v_target", "m/s", -400.0, 400.0),
    Entry("yaw_rate", "yaw rate ψ̇", "rad/s", -100.0, 100.0),
    Entry("heading_error", "heading error (target − ψ), wrapped", "rad", -math.pi, math.pi),
    Entry("waypoint_distance", "distance to the next waypoint (path task; else 0)", "m", 0.0, 1.0e4),
)

#: ``bikesim/UnmannedBicycle-v1``'s (and ``-v0``'s): the bicycle's observations, then the platform's.
UNMANNED_OBSERVATION: tuple[Entry, ...] = (
    *OBSERVATION,
    Entry("platform_shift", "platform shift u (right > 0)", "m", -1.0, 1.0),
    Entry("platform_rotation", "platform rotation B (right end down > 0)", "rad", -math.pi, math.pi),
    Entry("platform_shift_rate", "platform shift rate u̇", "m/s", -100.0, 100.0),
    Entry("platform_rotation_rate", "platform rotation rate Ḃ", "rad/s", -1000.0, 1000.0),
)


def observation_index(key: str, table: tuple[Entry, ...] = OBSERVATION) -> int:
    """The index of the observation whose key is ``key`` in ``table``; ``LookupError`` unless it
    is there exactly once (a renamed or removed entry fails loudly instead of misreading)."""
    found = [i for i, entry in enumerate(table) if entry.key == key]
    if len(found) != 1:
        raise LookupError(f"observation {key!r} is not (uniquely) in the observation table")
    return found[0]


def bicycle_observation(
    motion: Observation, target_speed: Any, heading_error: Any, target_distance: Any
) -> tuple[Any, ...]:
    """The entries of :data:`OBSERVATION`, in order, from the bicycle's motion and the task's
    errors (floats or arrays alike: both backends fill their vectors with this)."""
    return (
        motion.lean,
        wrap_angle(motion.steer),  # the fork may turn round: an angle, not a count of turns
        motion.lean_rate,
        motion.steer_rate,
        motion.speed,
        motion.speed - target_speed,
        motion.yaw_rate,
        heading_error,
        target_distance,
    )
