"""The frame of a body, with an optional fixed offset (``body``)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from actionframes import parameters as par
from actionframes.plugin_api import Attachment, Frame, FrameJacobians, Pose
from actionframes.spatial import rpy_to_matrix

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.plugin_api import Kinematics, Robot


class BodyFrame(Frame):
    """The frame of one body of the tree, optionally offset by a constant transform.

    Pose: A_0F = A_0b·R_off, r_0F = r_0b + A_0b·p_off, with R_off = Rz(yaw)·Ry(pitch)·Rx(roll)
    (URDF rpy). Jacobians: J_T of the offset point, J_R of the body [m/s, rad/s per unit
    q̇], (3, dof) each. A body that no dof moves (an object fixed in the world) gives a
    ``fixed`` frame.

    Args:
        robot: the kinematic tree.
        body: name of the body (a robot link or an object added with ``add_object``).
        position: origin of the frame in body coordinates [m], (3,).
        rpy: orientation of the frame relative to the body, URDF roll-pitch-yaw [rad], (3,).
    """

    def __init__(
        self, robot: Robot, *, body: str, position: ArrayLike = (0.0, 0.0, 0.0), rpy: ArrayLike = (0.0, 0.0, 0.0)
    ):
        super().__init__(robot)
        self._attach(body, position, rpy, "body")

    def _attach(self, body: str, position: ArrayLike, rpy: ArrayLike, body_param: str) -> None:
        robot, owner = self.robot, type(self).__name__
        self._index = par.body_index(robot, body, body_param, owner)
        self.body = robot.bodies[self._index].name
        self.position = par.vector(position, 3, "position", owner)
        self.rpy = par.vector(rpy, 3, "rpy", owner)
        R = rpy_to_matrix(self.rpy)
        R.flags.writeable = False
        self._R_off = None if np.array_equal(R, np.eye(3)) else R
        self.fixed = not robot.ancestor_dofs(self._index)
        self.attachment = Attachment(self._index, R, self.position)

    def pose(self, kin: Kinematics) -> Pose:
        R = kin.rotation(self._index)
        return Pose(R if self._R_off is None else R @ self._R_off, kin.position(self._index, self.position))

    def jacobians(self, kin: Kinematics) -> FrameJacobians:
        J = kin.jacobian(self._index, self.position)
        return FrameJacobians(J[:3], J[3:])

    def _offset_text(self) -> str:
        text = ""
        if np.any(self.position):
            text += f", position={tuple(float(v) for v in self.position)}"
        if np.any(self.rpy):
            text += f", rpy={tuple(float(v) for v in self.rpy)}"
        return text

    def __repr__(self) -> str:
        return f"BodyFrame({self.body!r}{self._offset_text()})"


__all__ = ["BodyFrame"]
