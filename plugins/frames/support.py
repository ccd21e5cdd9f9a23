"""The allocentric support frame between the feet (``support``)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from actionframes import parameters as par
from actionframes.errors import ParameterError
from actionframes.frame import DerivedFrame
from actionframes.relative import RelativeKinematics

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.kinematics import Kinematics
    from actionframes.robot import Robot


def _heading_rate(R: np.ndarray) -> tuple[float, np.ndarray]:
    """Yaw ψ of a sole's x axis X (first column of its rotation R) and g with ψ̇ = g·ω:
    g = (−X_z X_x, −X_z X_y, X_x² + X_y²) / (X_x² + X_y²)."""
    x, y, z = R[0, 0], R[1, 0], R[2, 0]
    h2 = x * x + y * y
    return math.atan2(y, x), np.array([-z * x / h2, -z * y / h2, 1.0])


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
        # each sole's world pose and Jacobians, P = [R; p], G = [J_T; J_R], one call each
        self._soles = tuple(RelativeKinematics(robot, b, "world", owner=owner).evaluator("transform")
                            for b in (self._left, self._right))

    def compute_blocks(self, kin: Kinematics) -> tuple[np.ndarray, np.ndarray]:
        """P (4, 3) = [R; p] and G (6, dof) = [J_T; J_R]."""
        (Pl, Gl), (Pr, Gr) = (sole(kin) for sole in self._soles)
        yaw_l, g_l = _heading_rate(Pl)
        yaw_r, g_r = _heading_rate(Pr)
        # the mean across the wrap: ψ_r + ½·(ψ_l − ψ_r) with the difference in (−π, π]
        yaw = yaw_r + 0.5 * math.remainder(yaw_l - yaw_r, 2.0 * math.pi)
        c, s = math.cos(yaw), math.sin(yaw)
        P = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0], 0.5 * (Pl[3] + Pr[3])])
        G = np.zeros_like(Gl)
        G[:3] = 0.5 * (Gl[:3] + Gr[:3])
        G[5] = 0.5 * (g_l @ Gl[3:] + g_r @ Gr[3:])
        return P, G

    def __repr__(self) -> str:
        return f"SupportFrame(left={self.left!r}, right={self.right!r})"


__all__ = ["SupportFrame"]
