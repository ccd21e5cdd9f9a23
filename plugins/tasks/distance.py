"""Distance task: the signed closest distance between two bodies' collision shapes."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from actionframes.plugin_api import (
    BodyPairs,
    CollisionPotential,
    ParameterError,
    Task,
    TaskForm,
    UnknownNameError,
    collision_bodies,
)

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.plugin_api import Kinematics, Robot


class DistanceTask(Task):
    r"""Signed closest distance between the collision shapes of two bodies (1d) [m].

    x = d, the signed distance between the closest points p_1 on the reference body and
    p_2 on the effector body, over the two bodies' collision shapes (primitives, and meshes
    as their convex hulls; the minimum over the shapes of each body; negative when they
    penetrate), and, paper eq. (11) with the signed distance::

        J = nᵀ (J_p2 − J_p1)        (1, dof)

    with n the unit normal from the reference toward the effector (n = (p_2 − p_1)/d when
    the points differ), J_p the translational Jacobians of the closest points as points
    of their bodies. Either body may be an environment object: a fixed one contributes
    nothing, a held one moves with the hand. Useful to keep a hand at a given clearance from an obstacle, or to
    bring two bodies into contact (target 0). The error is the plain difference; the
    value is continuous, its Jacobian jumps where the closest pair of shapes changes.

    Args:
        robot: the robot (objects are bodies of its tree).
        effector: the body whose distance is controlled (body 2; needs collision geometry).
        reference: the body it is measured from (body 1; a body with collision geometry,
            e.g. an obstacle object).
        target: desired distance [m], a number or a 1-element vector; default: none set.
        weight: relative weight of the row (> 0).
    """

    dim = 1
    component_names = ("d",)

    def __init__(
        self, robot: Robot, *, effector: str, reference: str, target: ArrayLike | None = None, weight: ArrayLike = 1.0
    ):
        names = []
        for param, value in (("reference", reference), ("effector", effector)):
            try:
                names.append(robot.body(value).name)
            except UnknownNameError:
                raise UnknownNameError(
                    "body", value, robot.body_names, where=f"parameter {param!r} of DistanceTask"
                ) from None
            except TypeError:
                raise ParameterError(f"DistanceTask: parameter {param!r} must be a body name, got {value!r}") from None
        if names[0] == names[1]:
            raise ParameterError(f"DistanceTask: effector and reference are the same body {names[0]!r}")
        with_shapes = collision_bodies(robot)
        for param, name in zip(("reference", "effector"), names):
            if name not in with_shapes:
                raise ParameterError(
                    f"DistanceTask: body {name!r} of parameter {param!r} has no collision geometry "
                    f"(bodies with some: {', '.join(with_shapes)})"
                )
        self.reference, self.effector = names
        self._pairs = BodyPairs(robot, [tuple(names)], what="DistanceTask")
        self._bodies = np.array([robot.body_index(n) for n in names], dtype=np.int64)
        self._cache: tuple[Any, ...] | None = None
        self._form: TaskForm | None = None
        super().__init__(robot, target=target, weight=weight)

    def compiled_form(self) -> TaskForm:
        """The pair's distance, computed in the compiled tick from the pair's geometry
        packed as a collision potential packs it (its weight unused)."""
        if self._form is None:
            geometry = CollisionPotential(self._pairs, np.zeros(1)).geometry
            self._form = TaskForm("distance", bodies=self._bodies, geometry=geometry)
        return self._form

    def _evaluate(self, kin: Kinematics) -> tuple[Any, ...]:
        c = self._cache
        if c is None or c[0] is not kin:
            r = self._pairs.compute(kin)
            x = np.array([r.distances[0]])
            Jp = kin.points_jacobians(self._bodies, np.stack([r.points_a[0], r.points_b[0]]))
            J = (r.normals[0] @ (Jp[1] - Jp[0]))[None, :]
            x.flags.writeable = False
            J.flags.writeable = False
            c = (kin, x, J, r)
            self._cache = c
        return c

    def value(self, kin: Kinematics) -> NDArray[np.float64]:
        """The signed distance d [m], (1,), read-only."""
        return self._evaluate(kin)[1]

    def jacobian(self, kin: Kinematics) -> NDArray[np.float64]:
        """nᵀ(J_p2 − J_p1), (1, dof), read-only."""
        return self._evaluate(kin)[2]

    def closest_points(self, kin: Kinematics) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The closest points (p_1 on the reference, p_2 on the effector) [m], world, each (3,)."""
        r = self._evaluate(kin)[3]
        return r.points_a[0], r.points_b[0]

    def __repr__(self) -> str:
        t = "" if self.target is None else f", target={float(self.target[0]):g}"
        return f"DistanceTask(effector={self.effector!r}, reference={self.reference!r}{t})"


__all__ = ["DistanceTask"]
