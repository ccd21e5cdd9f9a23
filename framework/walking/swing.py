"""Swing-foot trajectories: lift, travel, land flat with zero velocity.

Over a single support of duration T, with s = (t − t₀)/T ∈ [0, 1]:

- height above the standing height: h·(4s(1 − s))ⁿ (peak h at mid-swing; position and
  velocity zero at lift-off and touch-down, for n = 3 the acceleration too). n = 2 (the
  default) comes down more steeply: with n = 3 the foot hovers within 2 mm of the floor
  for the last 10 % of the swing, and a position-controlled stance leg sags that much
  under the robot's weight, so on the shipped humanoid the foot met the floor ~50 ms early
  and bounced, rolling the stance foot onto its edge (PyBullet);
- floor position and heading: a minimum-jerk blend (10u³ − 15u⁴ + 6u⁵) over
  u = (s − a)/(1 − 2a) clipped to [0, 1], with ``a`` the lift share: the foot rises and
  lands vertically, and travels only while it is clear of the floor.

The foot keeps its standing tilt (it lands flat).
"""

from __future__ import annotations

import math

from actionframes.walking.footsteps import Footstep, wrap_angle

#: Share of the swing, at each end, during which the foot only rises or lands.
LIFT_SHARE = 0.15


def min_jerk(u: float) -> float:
    """The minimum-jerk blend 10u³ − 15u⁴ + 6u⁵ of u clipped to [0, 1]."""
    u = min(max(u, 0.0), 1.0)
    return u * u * u * (10.0 + u * (-15.0 + 6.0 * u))


def swing_point(
    start: Footstep, end: Footstep, s: float, height: float, lift_share: float = LIFT_SHARE, order: int = 2
) -> tuple[float, float, float, float]:
    """The swing foot at phase s ∈ [0, 1]: (x [m], y [m], height above standing [m], yaw [rad]);
    ``order`` is the n of the height profile."""
    s = min(max(s, 0.0), 1.0)
    b = min_jerk((s - lift_share) / (1.0 - 2.0 * lift_share))
    z = height * (4.0 * s * (1.0 - s)) ** order
    yaw = start.yaw + b * wrap_angle(end.yaw - start.yaw)
    return start.x + b * (end.x - start.x), start.y + b * (end.y - start.y), z, yaw


def peak_speed(start: Footstep, end: Footstep, duration: float, lift_share: float = LIFT_SHARE) -> float:
    """The swing foot's largest floor speed [m/s] (the blend's peak slope 15/8 over the travel time)."""
    travel = math.hypot(end.x - start.x, end.y - start.y)
    return 1.875 * travel / (duration * (1.0 - 2.0 * lift_share))


__all__ = ["swing_point", "min_jerk", "peak_speed", "LIFT_SHARE"]
