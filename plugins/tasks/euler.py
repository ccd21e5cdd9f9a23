"""Euler angles of a body relative to a reference frame (``euler``)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from actionframes import parameters as par
from actionframes.plugin_api import RelativeKinematics, same_rotation
from actionframes.spatial import euler_error

from ._common import EvaluatedTask, frame_text

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.plugin_api import Kinematics, Robot


class EulerTask(EvaluatedTask):
    """Orientation of the effector relative to a reference frame as three Euler angles.

    Convention: intrinsic x-y'-z'' (Cardan) angles x = (a, b, c) [rad] of the relative
    rotation A_12 = R_1ᵀ R_2 = Rx(a)·Ry(b)·Rz(c), with b ∈ [−π/2, π/2] and a, c ∈ (−π, π] —
    the order of the floating base's virtual joints, so the Euler angles of the root body
    in the world are its ``base_rx``, ``base_ry``, ``base_rz``. At b = ±π/2 (gimbal lock)
    only a ± c is defined; the value then has c = 0 and stays an exact description of A_12.

    J = A_10 (J_R2 − J_R1) (3, dof): the relative angular velocity in reference coordinates
    (paper eq. 3) [rad/s per unit q̇], not the Euler-angle rates (which are singular at the
    lock). The error is the matching relative measure, the rotation vector
    Δe = log(R(x*)·R(x)ᵀ) in reference coordinates [rad]: it never subtracts angles, so a
    target moving across ±π gives no jump, and J·Δq ≈ Δe.

    With ``expressed_in`` a frame F whose rotation differs from the reference's, the
    angles describe the same relative rotation written in F's axes, M = A_F1 A_12 A_1F
    (as a position task writes r_12 in F's axes), and J, Δe are in F's axes:
    J = A_F0 (J_R2 − J_R1 + (I − R_2 R_1ᵀ)(J_R1 − J_RF)), the exact Jacobian of M.

    Args:
        robot: the kinematic tree.
        effector: the body whose orientation is controlled (body 2).
        reference: the frame the orientation is relative to (body 1): ``"world"``, a body
            name, a frame plugin name or a Frame.
        expressed_in: the frame whose axes the rotation is written in (F); default: the reference.
        target: desired Euler angles (a, b, c) [rad].
        weight: weight of the rows, scalar or (3,).
    """

    component_names = ("a", "b", "c")
    dim = 3

    def __init__(
        self,
        robot: Robot,
        *,
        effector: str,
        reference: Any = "world",
        expressed_in: Any = None,
        target: ArrayLike | None = None,
        weight: ArrayLike = 1.0,
    ):
        owner = type(self).__name__
        self.effector = robot.bodies[par.body_index(robot, effector, "effector", owner)].name
        self.reference = self._frame(robot, reference, "reference")
        self.expressed_in = self.reference if expressed_in is None else self._frame(robot, expressed_in, "expressed_in")
        super().__init__(robot, target=target, weight=weight)
        self._rel = RelativeKinematics(robot, self.effector, self.reference, self.expressed_in, owner=owner)
        self._run = self._rel.evaluator("euler")
        self.algebra = (self._rel, "euler")  # for plans (actionframes.control._plan)

    def evaluate(self, kin: Kinematics) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        return self._run(kin)

    def error(self, target: NDArray[np.float64], value: NDArray[np.float64]) -> NDArray[np.float64]:
        """log(R(target)·R(value)ᵀ): rotation vector from the current to the target
        orientation, in the axes of ``expressed_in`` [rad], (3,)."""
        return euler_error(target, value)

    def __repr__(self) -> str:
        same = same_rotation(self.reference, self.expressed_in)
        return self._repr(
            effector=self.effector,
            reference=frame_text(self.reference),
            expressed_in=None if same else frame_text(self.expressed_in),
        )


__all__ = ["EulerTask"]
