"""The allocentric support frame between the feet (``support``)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from actionframes import parameters as par
from actionframes.errors import ParameterError
from actionframes.frame import DerivedFrame, FrameForm

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.robot import Robot


class SupportFrame(DerivedFrame):
    """The allocentric support frame: midway between the soles, heading with the feet, z up.

    Origin r_0F = (r_left + r_right) / 2 (the midpoint of the two sole frames). Rotation
    A_0F = Rz(ψ) with the heading ψ = ψ_r + ½·wrap(ψ_l − ψ_r), ψ_i = atan2(X_i,y, X_i,x) the
    yaw of sole i's x axis X_i, the difference wrapped into (−π, π] so that the mean is the
    bisector of the two headings even across ±π. Jacobians: J_T = (J_T,l + J_T,r) / 2;
    J_R = (0, 0, ψ̇) with ψ̇_i = ω_i,z − X_i,z (X_i,x ω_i,x + X_i,y ω_i,y) / (X_i,x² + X_i,y²),
    the exact derivative of ψ [rad/s per unit q̇]. Undefined when a sole's x axis is vertical.

    Args:
        robot: the kinematic tree.
        left: the body of the left sole (x forward, z up out of the sole).
        right: the body of the right sole.
    """

    def __init__(self, robot: Robot, *, left: str = "l_sole", right: str = "r_sole"):
        super().__init__(robot)
        owner = type(self).__name__
        self._left = par.body_index(robot, left, "left", owner)
        self._right = par.body_index(robot, right, "right", owner)
        if self._left == self._right:
            raise ParameterError(f"{owner}: parameters 'left' and 'right' name the same body {left!r}")
        self.left, self.right = robot.bodies[self._left].name, robot.bodies[self._right].name

    def form(self) -> FrameForm:
        """The soles' mean, heading with them: the controller's compiled tick computes it."""
        return FrameForm(bodies=np.array([self._left, self._right]), points=np.zeros((2, 3)),
                         weights=np.array([0.5, 0.5]), axes="heading")

    def __repr__(self) -> str:
        return f"SupportFrame(left={self.left!r}, right={self.right!r})"


__all__ = ["SupportFrame"]
