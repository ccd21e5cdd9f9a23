"""The gaze frame of the head (``gaze``)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from numpy.typing import ArrayLike

from actionframes.plugin_api import Frame
from actionframes.plugins.frames.body import BodyFrame

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.plugin_api import Robot


class GazeFrame(BodyFrame):
    """The head-centred gaze frame: x along the gaze (focal) axis, y to the left, z up.

    The frame of the ``head`` body, whose x axis is the gaze direction, optionally offset
    (e.g. to one eye). An object expressed in it has (y, z) = (0, 0) exactly when it lies
    on the gaze axis (paper §4.1), and x is its distance along the gaze. Pose and
    Jacobians as for ``body``: J_T of the origin, J_R of the head, (3, dof) each.

    Args:
        robot: the kinematic tree.
        head: the body whose x axis is the gaze axis.
        position: origin of the frame (the eye) in head coordinates [m], (3,).
        rpy: orientation of the frame relative to the head, URDF roll-pitch-yaw [rad], (3,).
    """

    def __init__(
        self,
        robot: Robot,
        *,
        head: str = "head",
        position: ArrayLike = (0.0, 0.0, 0.0),
        rpy: ArrayLike = (0.0, 0.0, 0.0),
    ):
        Frame.__init__(self, robot)
        self._attach(head, position, rpy, "head")

    def __repr__(self) -> str:
        return f"GazeFrame(head={self.body!r}{self._offset_text()})"


__all__ = ["GazeFrame"]
