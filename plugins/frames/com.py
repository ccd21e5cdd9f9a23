"""The centre-of-mass frame (``com``)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from actionframes import parameters as par
from actionframes.plugin_api import DerivedFrame, FrameForm, ParameterError

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.plugin_api import Robot


def mass_bodies(robot: Robot, root: str | None, param: str, owner: str) -> np.ndarray:
    """Indices of the robot bodies (objects excluded) with mass in the subtree of ``root``
    (the whole robot when None), read-only int64."""
    if root is None:
        bodies = [b.index for b in robot.bodies if not b.is_object]
    else:
        subtree = robot.subtree(par.body_index(robot, root, param, owner))
        bodies = [b for b in subtree if not robot.bodies[b].is_object]
    bodies = [b for b in bodies if robot.bodies[b].mass > 0.0]
    if not bodies:
        raise ParameterError(f"{owner}: parameter {param!r} = {root!r}: no body with mass below it")
    out = np.array(bodies, dtype=np.int64)
    out.flags.writeable = False
    return out


class ComFrame(DerivedFrame):
    """The centre-of-mass frame: origin at the robot's COM, axes parallel to the world's.

    Origin r_0F = Σ m_b c_b / Σ m_b over the robot's bodies (objects excluded), or over
    the subtree below ``root``; A_0F = I. Jacobians: J_T = the COM Jacobian
    Σ m_b J_T(c_b) / Σ m_b [m/s per unit q̇], J_R = 0, (3, dof) each.

    Args:
        robot: the kinematic tree.
        root: None for the whole robot, or a body whose subtree's COM is the origin.
    """

    def __init__(self, robot: Robot, *, root: str | None = None):
        super().__init__(robot)
        bodies = mass_bodies(robot, root, "root", type(self).__name__)
        self.root = None if root is None else robot.bodies[robot.body_index(root)].name
        masses = np.array([robot.bodies[b].mass for b in bodies])
        self._form = FrameForm(
            bodies=bodies, points=np.array([robot.bodies[b].com for b in bodies]), weights=masses / masses.sum()
        )

    def form(self) -> FrameForm:
        """The mass-weighted mean of the bodies' centres of mass, world axes: the
        controller's compiled tick computes it."""
        return self._form

    def __repr__(self) -> str:
        return "ComFrame()" if self.root is None else f"ComFrame(root={self.root!r})"


__all__ = ["ComFrame", "mass_bodies"]
