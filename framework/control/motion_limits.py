"""Safe defaults derived from the robot: the joint acceleration bound of a scenario's controller.

A controller asked for the impossible (a target out of reach, conflicting tasks) or for a
jump (a target that steps) would otherwise command whatever the active set gives tick by
tick: at an infeasible command the limit bounds switch on and off and the joint velocities
jump, up to ~10⁴ rad/s² at 1 kHz. The default bound lets the slowest joint of the robot
reach its speed limit from rest in :data:`RAMP_TIME`: ordinary motions (which take
hundreds of milliseconds to reach their speed) never meet it, tick-to-tick jumps do.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.model.robot import Robot

#: [s] the time in which the default acceleration bound takes the slowest joint of a robot
#: from rest to its speed limit.
RAMP_TIME = 0.008


def default_acceleration_limit(robot: Robot) -> float | None:
    """The default joint acceleration bound [rad/s² or m/s²] of a robot: the smallest URDF
    speed limit of its real (not virtual) controlled joints over :data:`RAMP_TIME`; None
    when none of them has a finite, positive speed limit (no bound).

    The shipped humanoid: 4 rad/s / 0.008 s = 500 rad/s²; the Unitree G1: 2500 rad/s².
    """
    idx = [j.index for j in robot.joints if j.controlled and not j.virtual]
    v = np.asarray(robot.velocity_limits, dtype=float)[idx] if idx else np.zeros(0)
    v = v[np.isfinite(v) & (v > 0)]
    if not v.size:
        return None
    a = float(v.min()) / RAMP_TIME
    return a if math.isfinite(a) else None


__all__ = ["default_acceleration_limit", "RAMP_TIME"]
