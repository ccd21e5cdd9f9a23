"""Centre of gravity of the robot or of a subtree (``com``)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from actionframes import parameters as par
from actionframes.plugin_api import RelativeKinematics, same_rotation
from actionframes.plugins.frames.com import mass_bodies

from ._common import EvaluatedTask, frame_text

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.plugin_api import Kinematics, Robot


class ComTask(EvaluatedTask):
    """Centre of gravity of the whole robot, or of a subtree, relative to a reference frame.

    c = Σ m_b c_b / Σ m_b over the robot's bodies (objects excluded) or those below
    ``root``; x = A_F0 (c − r_1), the selected components [m], with F the ``expressed_in``
    frame (default: the reference). J = A_F0 (J_c − J_T1 + r̃_1c J_RF), (m, dof),
    J_c = Σ m_b J_T(c_b) / Σ m_b. The error is the plain difference. The paper's balance
    task is ``com(components="xy", reference="support", target=(0, 0))``: the horizontal
    COM over the middle of the feet.

    Args:
        robot: the kinematic tree.
        root: None for the whole robot, or the body whose subtree's COM is controlled.
        reference: the frame the COM is relative to: ``"world"``, ``"support"``, a body
            name, a frame plugin name or a Frame.
        expressed_in: the frame whose axes give the components; default: the reference.
        components: which of x, y, z to control, in order, e.g. ``"xy"``.
        target: desired value, one entry per component [m].
        weight: weight of the rows, scalar or one per component.
    """

    def __init__(
        self,
        robot: Robot,
        *,
        root: str | None = None,
        reference: Any = "world",
        expressed_in: Any = None,
        components: str = "xyz",
        target: ArrayLike | None = None,
        weight: ArrayLike = 1.0,
    ):
        owner = type(self).__name__
        bodies = mass_bodies(robot, root, "root", owner)
        self.root = None if root is None else robot.bodies[robot.body_index(root)].name
        self.reference = self._frame(robot, reference, "reference")
        self.expressed_in = self.reference if expressed_in is None else self._frame(robot, expressed_in, "expressed_in")
        self.components, rows = par.components(components, "components", owner)
        self.dim = len(rows)
        self.component_names = tuple(self.components)
        super().__init__(robot, target=target, weight=weight)
        self._rel = RelativeKinematics(
            robot, None, self.reference, self.expressed_in, com_bodies=bodies, rows=rows, owner=owner
        )
        self._run = self._rel.evaluator("position")
        self.algebra = (self._rel, "position")  # for plans (actionframes.control._plan)

    def evaluate(self, kin: Kinematics) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        return self._run(kin)

    def __repr__(self) -> str:
        same = self.expressed_in is self.reference or same_rotation(self.reference, self.expressed_in)
        return self._repr(
            root=self.root,
            reference=frame_text(self.reference),
            expressed_in=None if same else frame_text(self.expressed_in),
            components=self.components,
        )


__all__ = ["ComTask"]
