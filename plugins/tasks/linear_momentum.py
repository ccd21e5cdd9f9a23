"""Linear momentum of the robot or of a subtree (``linear_momentum``)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._common import MomentumTask

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.plugin_api import Kinematics, Robot


class LinearMomentumTask(MomentumTask):
    """Linear momentum of the robot (or of a subtree), a velocity-level task.

    P = Σ m_b ċ_b = J q̇ with J = A_F0 Σ m_b J_T(c_b) = A_F0 M J_c (the mass times the COM
    Jacobian), (m, dof) [kg·m/s per unit q̇]; x = J q̇ from the Kinematics' q̇ [kg·m/s],
    the selected components in the axes of ``expressed_in`` (default: the world). The
    error is the plain difference; a target of 0 damps the motion of the COM.

    Args:
        robot: the kinematic tree.
        root: None for the whole robot (objects excluded), or the body whose subtree counts.
        components: which of x, y, z to control, in order, e.g. ``"xy"``.
        expressed_in: the frame whose axes give the components (only its rotation matters).
        target: desired momentum, one entry per component [kg·m/s].
        weight: weight of the rows, scalar or one per component.
    """

    form_kind = "linear_momentum"

    def __init__(
        self,
        robot: Robot,
        *,
        root: str | None = None,
        components: str = "xyz",
        expressed_in: Any = "world",
        target: ArrayLike | None = None,
        weight: ArrayLike = 1.0,
    ):
        self._setup(robot, root, components, expressed_in)
        super().__init__(robot, target=target, weight=weight)

    def _jacobian(self, kin: Kinematics) -> NDArray[np.float64]:
        return kin.linear_momentum_jacobian(self._body_list)


__all__ = ["LinearMomentumTask"]
