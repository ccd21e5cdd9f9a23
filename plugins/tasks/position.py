"""Position of a point on a body relative to a reference frame (``position``)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from actionframes import parameters as par
from actionframes.plugin_api import RelativeKinematics, same_rotation

from ._common import EvaluatedTask, frame_text

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.plugin_api import Kinematics, Robot


class PositionTask(EvaluatedTask):
    """Position of a point on the effector relative to a reference frame (paper eq. 1–2).

    x = A_F0 (r_2 − r_1), the selected components [m], where r_2 is the effector point,
    r_1 the reference frame's origin and F the frame the result is expressed in (default:
    the reference). J = A_F0 (J_T2 − J_T1 + r̃_12 J_RF), (m, dof), m = len(components),
    [m per rad or m]. The error is the plain difference. Relative to the head (or the
    ``gaze`` frame) with components ``"yz"`` and target (0, 0), an object's position is the
    gaze task: the object lies on the gaze axis (paper §4.1).

    Args:
        robot: the kinematic tree.
        effector: the body whose point is controlled (body 2), e.g. ``"l_hand_tip"``.
        point: the controlled point in effector coordinates [m], (3,).
        reference: the frame the position is relative to (body 1): ``"world"``, a body
            name, a frame plugin name (``"support"``, ``"gaze"``, ``"com"``) or a Frame.
        expressed_in: the frame whose axes give the components (F); default: the reference.
        components: which of x, y, z to control, in order, e.g. ``"xz"``.
        target: desired value, one entry per component [m].
        weight: weight of the rows, scalar or one per component.
    """

    def __init__(
        self,
        robot: Robot,
        *,
        effector: str,
        point: ArrayLike = (0.0, 0.0, 0.0),
        reference: Any = "world",
        expressed_in: Any = None,
        components: str = "xyz",
        target: ArrayLike | None = None,
        weight: ArrayLike = 1.0,
    ):
        owner = type(self).__name__
        self.effector = robot.bodies[par.body_index(robot, effector, "effector", owner)].name
        self.point = par.vector(point, 3, "point", owner)
        self.reference = self._frame(robot, reference, "reference")
        self.expressed_in = self.reference if expressed_in is None else self._frame(robot, expressed_in, "expressed_in")
        self.components, rows = par.components(components, "components", owner)
        self.dim = len(rows)
        self.component_names = tuple(self.components)
        super().__init__(robot, target=target, weight=weight)
        self._rel = RelativeKinematics(
            robot, self.effector, self.reference, self.expressed_in, point=self.point, rows=rows, owner=owner
        )
        self._run = self._rel.evaluator("position")
        self.algebra = (self._rel, "position")  # for plans (actionframes.control._plan)

    def evaluate(self, kin: Kinematics) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        return self._run(kin)

    def __repr__(self) -> str:
        same = self.expressed_in is self.reference or same_rotation(self.reference, self.expressed_in)
        return self._repr(
            effector=self.effector,
            point=self.point if np.any(self.point) else None,
            reference=frame_text(self.reference),
            expressed_in=None if same else frame_text(self.expressed_in),
            components=self.components,
        )


__all__ = ["PositionTask"]
