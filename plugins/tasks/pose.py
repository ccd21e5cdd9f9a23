"""Position and orientation of a body together (``pose``)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from actionframes import parameters as par
from actionframes.plugin_api import RelativeKinematics
from actionframes.spatial import pose_error

from ._common import EvaluatedTask, frame_text

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.plugin_api import Kinematics, Robot


class PoseTask(EvaluatedTask):
    """6d pose of the effector relative to a reference frame: ``position`` and ``euler`` stacked.

    x = (A_10 (r_2 − r_1) [m], Euler angles (a, b, c) of A_12 [rad]), the Euler angles in
    the ``euler`` task's convention (intrinsic x-y'-z'', A_12 = Rx(a)·Ry(b)·Rz(c)).
    J (6, dof) = [A_10 (J_T2 − J_T1 + r̃_12 J_R1); A_10 (J_R2 − J_R1)], translational rows
    first. Error: the position difference [m] and the rotation vector
    log(R(x*_abc)·R(x_abc)ᵀ) in reference coordinates [rad]. Typical use: keep a sole in
    contact, ``pose(effector="l_sole")`` with the target its current pose.

    Args:
        robot: the kinematic tree.
        effector: the body whose pose is controlled (body 2).
        point: the controlled point in effector coordinates [m], (3,).
        reference: the frame the pose is relative to (body 1): ``"world"``, a body name,
            a frame plugin name or a Frame.
        target: desired (x, y, z [m], a, b, c [rad]).
        weight: weight of the rows, scalar or (6,).
    """

    component_names = ("x", "y", "z", "a", "b", "c")
    dim = 6

    def __init__(
        self,
        robot: Robot,
        *,
        effector: str,
        point: ArrayLike = (0.0, 0.0, 0.0),
        reference: Any = "world",
        target: ArrayLike | None = None,
        weight: ArrayLike = 1.0,
    ):
        owner = type(self).__name__
        self.effector = robot.bodies[par.body_index(robot, effector, "effector", owner)].name
        self.point = par.vector(point, 3, "point", owner)
        self.reference = self._frame(robot, reference, "reference")
        super().__init__(robot, target=target, weight=weight)
        self._rel = RelativeKinematics(robot, self.effector, self.reference, point=self.point, owner=owner)
        self._run = self._rel.evaluator("pose")
        self.algebra = (self._rel, "pose")  # for plans (actionframes.control._plan)

    def evaluate(self, kin: Kinematics) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        return self._run(kin)

    def error(self, target: NDArray[np.float64], value: NDArray[np.float64]) -> NDArray[np.float64]:
        """(target − value for the position [m], rotation vector from the current to the
        target orientation in reference coordinates [rad]), (6,)."""
        return pose_error(target, value)

    def __repr__(self) -> str:
        return self._repr(
            effector=self.effector,
            point=self.point if np.any(self.point) else None,
            reference=frame_text(self.reference),
        )


__all__ = ["PoseTask"]
