"""Inclination of a body axis against an axis of a reference frame (``inclination``)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from actionframes import parameters as par
from actionframes.plugin_api import ParameterError, RelativeKinematics

from ._common import EvaluatedTask, frame_text

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.plugin_api import Kinematics, Robot


class InclinationTask(EvaluatedTask):
    """Angle between an effector axis and an axis of the reference frame (1d).

    With a = A_02 d_2 (the effector axis) and b = A_01 d_1 (the reference axis) in world
    coordinates, x = γ = atan2(|a × b|, a·b) ∈ [0, π] [rad] (accurate near 0 and π, where
    arccos is not). J (1, dof) = −nᵀ (J_R2 − J_R1) with n = a × b / |a × b| [rad/s per
    unit q̇]. At γ = 0 or π the angle is not differentiable (a cone) and n is undefined;
    n is then a fixed perpendicular of a, along which γ grows at unit rate, so J stays
    bounded. The error is the plain difference (γ has no wrap).

    Args:
        robot: the kinematic tree.
        effector: the body carrying the axis (body 2).
        axis: the axis in effector coordinates: ``"x"``, ``"-z"``, ... or a 3-vector.
        reference: the frame carrying the other axis (body 1): ``"world"``, a body name,
            a frame plugin name or a Frame.
        reference_axis: the axis in reference coordinates: ``"z"`` (up, for the world), ... or a 3-vector.
        target: desired angle γ in [0, π] [rad].
        weight: weight of the row (> 0).
    """

    component_names = ("angle",)
    dim = 1

    def __init__(
        self,
        robot: Robot,
        *,
        effector: str,
        axis: Any = "z",
        reference: Any = "world",
        reference_axis: Any = "z",
        target: ArrayLike | None = None,
        weight: ArrayLike = 1.0,
    ):
        owner = type(self).__name__
        self.effector = robot.bodies[par.body_index(robot, effector, "effector", owner)].name
        self.axis = par.axis(axis, "axis", owner)
        self.reference = self._frame(robot, reference, "reference")
        self.reference_axis = par.axis(reference_axis, "reference_axis", owner)
        super().__init__(robot, target=target, weight=weight)
        if self.target is not None and not 0.0 <= float(self.target[0]) <= math.pi:
            raise ParameterError(
                f"{owner}: parameter 'target' must be an angle in [0, π], got {float(self.target[0])!r}"
            )
        self._rel = RelativeKinematics(
            robot,
            self.effector,
            self.reference,
            effector_axis=self.axis,
            reference_axis=self.reference_axis,
            owner=owner,
        )
        self._run = self._rel.evaluator("inclination")
        self.algebra = (self._rel, "inclination")  # for plans (actionframes.control._plan)

    def evaluate(self, kin: Kinematics) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        return self._run(kin)

    def __repr__(self) -> str:
        return self._repr(
            effector=self.effector,
            axis=par.axis_text(self.axis),
            reference=frame_text(self.reference),
            reference_axis=par.axis_text(self.reference_axis),
        )


__all__ = ["InclinationTask"]
