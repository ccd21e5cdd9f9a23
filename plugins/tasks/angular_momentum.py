"""Angular momentum about the centre of mass (``angular_momentum``)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._common import MomentumTask

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.plugin_api import Kinematics, Robot


class AngularMomentumTask(MomentumTask):
    """Angular momentum of the robot (or a subtree) about its centre of mass, velocity level.

    L = Σ_b (m_b (c_b − c) × ċ_b + I_b ω_b) = J q̇ with c the COM of the same bodies and
    I_b the world-axes inertia of body b about its COM; J = A_F0 Σ_b (m_b (c̃_b − c̃) J_T(c_b)
    + I_b J_R,b), (m, dof) [kg·m²/s per unit q̇]; x = J q̇ from the Kinematics' q̇
    [kg·m²/s], the selected components in the axes of ``expressed_in`` (default: the world).
    The error is the plain difference; a target of 0 keeps the motion from spinning the body.

    Args:
        robot: the kinematic tree.
        root: None for the whole robot (objects excluded), or the body whose subtree counts.
        components: which of x, y, z to control, in order, e.g. ``"z"``.
        expressed_in: the frame whose axes give the components (only its rotation matters).
        target: desired angular momentum, one entry per component [kg·m²/s].
        weight: weight of the rows, scalar or one per component.
    """

    form_kind = "angular_momentum"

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
        return kin.angular_momentum_jacobian(self._body_list)


__all__ = ["AngularMomentumTask"]
