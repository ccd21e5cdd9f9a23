"""The feet of a walking robot: which bodies, where they stand, and their sole rectangles.

A sole rectangle is the bounding rectangle, in the foot frame's ground axes, of the foot's
collision geometry that touches the floor when standing (box corners, sphere bottoms,
mesh hull vertices within ``sole_height`` of the lowest point). The support polygon of a
stance is the convex hull of its feet's rectangles placed at their footsteps.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from actionframes.errors import UnknownNameError
from actionframes.model.contact_geometry import floor_candidates
from actionframes.model.kinematics import Kinematics
from actionframes.model.robot import Robot
from actionframes.physics.urdf_copy import resolved_collisions
from actionframes.spatial import rot_z
from actionframes.walking.footsteps import SIDES, Footstep, WalkPlanError


@dataclass(frozen=True)
class SoleRectangle:
    """A sole's extent in its foot's ground frame (x forward, y left) [m]."""

    x_min: float
    x_max: float
    y_min: float
    y_max: float

    @property
    def centre(self) -> tuple[float, float]:
        return 0.5 * (self.x_min + self.x_max), 0.5 * (self.y_min + self.y_max)

    @property
    def half_width(self) -> float:
        return 0.5 * (self.y_max - self.y_min)

    @property
    def half_length(self) -> float:
        return 0.5 * (self.x_max - self.x_min)

    def corners(self, step: Footstep) -> NDArray[np.float64]:
        """The rectangle placed at a footstep: world corners, counter-clockwise, (4, 2) [m]."""
        local = np.array(
            [[self.x_min, self.y_min], [self.x_max, self.y_min], [self.x_max, self.y_max], [self.x_min, self.y_max]]
        )
        c, s = math.cos(step.yaw), math.sin(step.yaw)
        return local @ np.array([[c, s], [-s, c]]) + np.array([step.x, step.y])

    def centre_at(self, step: Footstep) -> NDArray[np.float64]:
        """The rectangle's centre placed at a footstep, world (2,) [m]."""
        cx, cy = self.centre
        c, s = math.cos(step.yaw), math.sin(step.yaw)
        return np.array([step.x + c * cx - s * cy, step.y + s * cx + c * cy])


@dataclass(frozen=True)
class Feet:
    """The two feet of a robot at its standing configuration.

    Attributes:
        bodies: side → the foot body (its frame is what footsteps place).
        soles: side → its sole rectangle in the foot's ground frame.
        height: side → the foot frame's height above the floor when standing [m].
        tilt: side → the foot's rotation without its heading, Rz(−yaw)·R (3, 3): kept while walking.
        standing: side → the footstep it stands on.
        floor: the floor's height under the feet [m] (their lowest geometry point).
    """

    bodies: Mapping[str, str]
    soles: Mapping[str, SoleRectangle]
    height: Mapping[str, float]
    tilt: Mapping[str, NDArray[np.float64]]
    standing: Mapping[str, Footstep]
    floor: float

    def rotation(self, side: str, yaw: float) -> NDArray[np.float64]:
        """The foot's world rotation at a heading, (3, 3)."""
        return rot_z(yaw) @ self.tilt[side]

    def side_of(self, body: str) -> str:
        for s, b in self.bodies.items():
            if b == body:
                return s
        raise UnknownNameError("foot body", body, list(self.bodies.values()), where="the walking feet")


def _yaw(R: NDArray[np.float64]) -> float:
    return math.atan2(float(R[1, 0]), float(R[0, 0]))


def feet_of(robot: Robot, q: ArrayLike, left: str, right: str, *, sole_height: float = 0.005) -> Feet:
    """The feet of a robot standing at q.

    Args:
        robot: the robot (floating base, feet on the floor at q).
        q: its standing configuration (dof,).
        left, right: the foot bodies (each with a collision shape that touches the floor).
        sole_height: geometry points at most this high [m] above a foot's lowest point form its sole.

    Raises:
        UnknownNameError: a body the robot does not have.
        WalkPlanError: a foot without collision geometry, or both names the same body.
    """
    if left == right:
        raise WalkPlanError(f"the left and right foot are the same body {left!r}")
    kin = Kinematics(robot, q)
    bodies, soles, height, tilt, standing = {}, {}, {}, {}, {}
    floor = math.inf
    for side, body in zip(SIDES, (left, right)):
        if body not in robot.body_names:
            raise UnknownNameError(f"{side} foot body", body, list(robot.body_names), where="the walk")
        cols = robot.body(body).collisions
        if not cols:
            raise WalkPlanError(f"the {side} foot {body!r} has no collision shape (its sole is made of it)")
        R, p = np.asarray(kin.rotation(body)), np.asarray(kin.position(body))
        pts = np.concatenate([floor_candidates(c, R, p) for c in resolved_collisions(robot, body)])
        low = pts[pts[:, 2] <= pts[:, 2].min() + sole_height]
        yaw = _yaw(R)
        local = (low[:, :2] - p[:2]) @ rot_z(yaw)[:2, :2]  # into the ground frame: Rzᵀ·d, row-wise d·Rz
        soles[side] = SoleRectangle(
            float(local[:, 0].min()), float(local[:, 0].max()), float(local[:, 1].min()), float(local[:, 1].max())
        )
        bodies[side] = body
        height[side] = float(p[2] - pts[:, 2].min())  # above the sole, the floor when standing
        tilt[side] = rot_z(-yaw) @ R
        standing[side] = Footstep(float(p[0]), float(p[1]), yaw, side)
        floor = min(floor, float(pts[:, 2].min()))
    return Feet(bodies, soles, height, tilt, standing, floor)


__all__ = ["Feet", "SoleRectangle", "feet_of"]
