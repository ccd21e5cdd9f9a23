"""The world frame (``world``)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from actionframes.parameters import read_only
from actionframes.plugin_api import Attachment, Frame, FrameJacobians, Pose

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.plugin_api import Kinematics, Robot


_POSE = Pose(read_only(np.eye(3)), read_only(np.zeros(3)))


class WorldFrame(Frame):
    """The inertial world frame: identity rotation, origin at (0, 0, 0).

    Pose: A_0F = I, r_0F = 0. Jacobians: J_T = J_R = 0 (3 × dof); the frame is ``fixed``,
    so tasks skip its Jacobian terms. It is the default reference of every task.

    Args:
        robot: the kinematic tree (the frame does not depend on it).
    """

    fixed = True

    def __init__(self, robot: Robot):
        super().__init__(robot)
        self.attachment = Attachment(None, _POSE.R, _POSE.p)

    def pose(self, kin: Kinematics) -> Pose:
        return _POSE

    def jacobians(self, kin: Kinematics) -> FrameJacobians:
        n = kin.robot.dof
        return FrameJacobians(np.zeros((3, n)), np.zeros((3, n)))

    def __repr__(self) -> str:
        return "WorldFrame()"


__all__ = ["WorldFrame"]
