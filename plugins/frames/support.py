"""The allocentric support frame between the feet (``support``)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numba import njit

from actionframes import parameters as par
from actionframes.errors import ParameterError
from actionframes.frame import DerivedFrame
from actionframes.relative import RelativeKinematics, kernel_arrays, transform_kernel

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.kinematics import Kinematics
    from actionframes.robot import Robot


@njit(cache=True, nogil=True)
def _support(axes, anchors, Rn, pn, Hl, Il, Hr, Ir, P, G):
    """The support frame's P (4, 3) = [R; p] and G (6, n) = [J_T; J_R] from both soles'
    world blocks (the algebra's transform kernel); G zero on entry.

    Heading of sole i: the yaw ψ_i of its x axis X_i, with ψ̇_i = g_i·ω_i,
    g_i = (−X_z X_x, −X_z X_y, X_x² + X_y²) / (X_x² + X_y²)."""
    n = G.shape[1]
    Pl, Pr = np.empty((4, 3)), np.empty((4, 3))
    Gl, Gr = np.empty((6, n)), np.empty((6, n))
    transform_kernel(axes, anchors, Rn, pn, Hl, Il, Pl, Gl)
    transform_kernel(axes, anchors, Rn, pn, Hr, Ir, Pr, Gr)
    xl, yl, zl = Pl[0, 0], Pl[1, 0], Pl[2, 0]
    xr, yr, zr = Pr[0, 0], Pr[1, 0], Pr[2, 0]
    h2l = xl * xl + yl * yl
    h2r = xr * xr + yr * yr
    # the mean across the wrap: ψ_r + ½·(ψ_l − ψ_r) with the difference in (−π, π]
    yaw = math.atan2(yr, xr) + 0.5 * math.atan2(xr * yl - yr * xl, xr * xl + yr * yl)
    c, s = math.cos(yaw), math.sin(yaw)
    P[0, 0], P[0, 1], P[0, 2] = c, -s, 0.0
    P[1, 0], P[1, 1], P[1, 2] = s, c, 0.0
    P[2, 0], P[2, 1], P[2, 2] = 0.0, 0.0, 1.0
    for r in range(3):
        P[3, r] = 0.5 * (Pl[3, r] + Pr[3, r])
    gl0, gl1 = -zl * xl / h2l, -zl * yl / h2l
    gr0, gr1 = -zr * xr / h2r, -zr * yr / h2r
    for j in range(n):
        for r in range(3):
            G[r, j] = 0.5 * (Gl[r, j] + Gr[r, j])
        G[5, j] = 0.5 * (gl0 * Gl[3, j] + gl1 * Gl[4, j] + Gl[5, j] + gr0 * Gr[3, j] + gr1 * Gr[4, j] + Gr[5, j])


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
        # each sole's world pose and Jacobians, evaluated inside one compiled call
        self._packs = tuple(RelativeKinematics(robot, b, "world", owner=owner).packs for b in (self._left, self._right))

    def compute_blocks(self, kin: Kinematics) -> tuple[np.ndarray, np.ndarray]:
        """P (4, 3) = [R; p] and G (6, dof) = [J_T; J_R]."""
        (Hl, Il), (Hr, Ir) = self._packs
        axes, anchors, R, p = kernel_arrays(kin)
        P = np.empty((4, 3))
        G = np.zeros((6, axes.shape[0]))
        _support(axes, anchors, R, p, Hl, Il, Hr, Ir, P, G)
        return P, G

    def __repr__(self) -> str:
        return f"SupportFrame(left={self.left!r}, right={self.right!r})"


__all__ = ["SupportFrame"]
