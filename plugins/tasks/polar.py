"""Polar (spherical) angles of a body axis in a reference frame (``polar``)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from actionframes import parameters as par
from actionframes.plugin_api import RelativeKinematics, same_rotation
from actionframes.spatial import polar_error

from ._common import EvaluatedTask, frame_text

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.plugin_api import Kinematics, Robot


class PolarTask(EvaluatedTask):
    """Direction of an effector axis in a reference frame as two spherical angles.

    The axis d (fixed in the effector) in reference coordinates, u = A_12 d =
    (sin θ cos φ, sin θ sin φ, cos θ), gives x = (θ, φ) [rad]: the polar angle
    θ ∈ [0, π] from the reference z axis and the azimuth φ ∈ (−π, π] from the reference x
    axis toward y. Rotations about d itself do not change x (2d task, paper Fig. 7).

    Basis: (b_1, b_2, u) is the reference (x, y, z) turned about (−sin φ, cos φ, 0) by θ,
    i.e. the x and y axes carried along the meridian from the north pole: orthonormal,
    perpendicular to u at every (θ, φ), and at θ = 0 equal to (x, y) whatever φ, so it is
    continuous through the pole θ = 0 (it turns with φ at θ = π).
    J (2, dof) = (b_1, b_2)ᵀ A_10 (J_R2 − J_R1): the two components of the relative
    angular velocity (paper eq. 3) perpendicular to u [rad/s per unit q̇]; the third, about
    u, leaves the axis unchanged. The error is the rotation from the current axis u(x) to
    the target axis u(x*) (about u × u*, by their angle), as (b_1, b_2) components [rad]:
    defined at the poles, where φ is not, and continuous as the axis passes through θ = 0.

    With ``expressed_in`` a frame F, the axis is written in F's axes instead: θ from F's z
    axis, φ from its x axis, J = (b_1, b_2)ᵀ A_F0 (J_R2 − J_RF). A direction has no origin,
    so only the axes of a frame matter here, and F takes the reference's place.

    Args:
        robot: the kinematic tree.
        effector: the body carrying the axis (body 2).
        axis: the axis in effector coordinates: ``"x"``, ``"-z"``, ... or a 3-vector.
        reference: the frame whose z axis is the pole (body 1): ``"world"``, a body name,
            a frame plugin name or a Frame.
        expressed_in: the frame whose axes the angles are measured in; default: the reference.
        target: desired (θ, φ) [rad].
        weight: weight of the rows, scalar or (2,).
    """

    component_names = ("theta", "phi")
    dim = 2

    def __init__(
        self,
        robot: Robot,
        *,
        effector: str,
        axis: Any = "z",
        reference: Any = "world",
        expressed_in: Any = None,
        target: ArrayLike | None = None,
        weight: ArrayLike = 1.0,
    ):
        owner = type(self).__name__
        self.effector = robot.bodies[par.body_index(robot, effector, "effector", owner)].name
        self.axis = par.axis(axis, "axis", owner)
        self.reference = self._frame(robot, reference, "reference")
        self.expressed_in = self.reference if expressed_in is None else self._frame(robot, expressed_in, "expressed_in")
        super().__init__(robot, target=target, weight=weight)
        # the angles of a direction depend on the axes only: F is the reference of the algebra
        self._rel = RelativeKinematics(robot, self.effector, self.expressed_in, effector_axis=self.axis, owner=owner)
        self._run = self._rel.evaluator("polar")
        self.algebra = (self._rel, "polar")  # for plans (actionframes.control._plan)

    def evaluate(self, kin: Kinematics) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        return self._run(kin)

    def error(self, target: NDArray[np.float64], value: NDArray[np.float64]) -> NDArray[np.float64]:
        """Rotation from the axis u(value) to u(target) in the basis (b_1, b_2) of ``value`` [rad], (2,)."""
        return polar_error(target, value)

    def __repr__(self) -> str:
        same = same_rotation(self.reference, self.expressed_in)
        return self._repr(
            effector=self.effector,
            axis=par.axis_text(self.axis),
            reference=frame_text(self.reference),
            expressed_in=None if same else frame_text(self.expressed_in),
        )


__all__ = ["PolarTask"]
