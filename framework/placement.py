"""Standing placement: put a floating-base robot on the floor z = 0, base level.

At given joint values, the base's roll and pitch are zeroed (yaw and x, y kept; or its
whole orientation kept, when a named home pose gives it) and its height chosen so that the
lowest point of the robot's collision geometry (every body but environment objects; meshes
by their convex hulls) lies on z = 0. The translation is exact, so the lowest point ends up at 0 to rounding (~1e-15 m).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .contact_geometry import floor_candidates
from .errors import ParameterError

if TYPE_CHECKING:
    from .robot import Robot

#: Base dofs zeroed to level the base: base_rx, base_ry (q indices of a floating base).
_ROLL_PITCH = (3, 4)
_HEIGHT = 2


@dataclass(frozen=True)
class LowestPoint:
    """The lowest point of a robot's collision geometry.

    Attributes:
        z: its height [m]; point: its world position [m], (3,); body: the body it belongs to.
    """

    z: float
    point: NDArray[np.float64]
    body: str


def lowest_point(robot: Robot, q: ArrayLike) -> LowestPoint | None:
    """The lowest collision point of the robot's own bodies at q (None without collision shapes)."""
    kin = robot.kinematics(q)
    best: LowestPoint | None = None
    for body in robot.bodies:
        if body.is_object or not body.collisions:
            continue
        R, p = kin.rotation(body.index), kin.position(body.index)
        for collision in body.collisions:
            points = floor_candidates(collision, R, p)
            k = int(np.argmin(points[:, 2]))
            if best is None or points[k, 2] < best.z:
                best = LowestPoint(float(points[k, 2]), points[k].copy(), body.name)
    return best


def standing_configuration(robot: Robot, q: ArrayLike, *, level: bool = True) -> NDArray[np.float64]:
    """q with the floating base levelled and lowered (or raised) onto the floor z = 0.

    Args:
        robot: a robot with a floating base (its first six dofs).
        q: joint values, (dof,); the base's x, y and yaw are kept.
        level: zero the base's roll and pitch (False: keep its orientation as in q).

    Returns:
        A new q, (dof,). A robot without collision geometry keeps its base height.

    Raises:
        ParameterError: the robot has no floating base, or level is not a bool.
    """
    if not robot.floating_base:
        raise ParameterError(f"robot {robot.name!r} has a fixed base: standing placement needs a floating base")
    if not isinstance(level, (bool, np.bool_)):  # "no" would level the base
        raise ParameterError(f"standing placement: level must be True or False, got {level!r}")
    out = robot.check_q(q)
    if level:
        out[list(_ROLL_PITCH)] = 0.0
    lowest = lowest_point(robot, out)
    if lowest is not None:
        out[_HEIGHT] -= lowest.z
    return out


__all__ = ["LowestPoint", "lowest_point", "standing_configuration"]
