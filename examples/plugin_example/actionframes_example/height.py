"""The ``height`` task descriptor: how high a point on a body is above a reference frame."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from actionframes import parameters
from actionframes.plugin_api import EvaluatedTask, Evaluation, ParameterError, RelativeKinematics, resolve_frame

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.plugin_api import Kinematics, Robot


class HeightTask(EvaluatedTask):
    """Height of a point on a body above the floor, or above the xy plane of any frame [m].

    With r_P the world position of the point p fixed on body B and r_1, A_10 the origin and
    rotation of the reference frame (paper eq. 1–2, from ``RelativeKinematics``)::

        x = e_zᵀ A_10 (r_P − r_1)                              (1,)      [m]
        J = e_zᵀ A_10 (J_T,P − J_T,1 + r̃_1P J_R,1)             (1, dof)  [m/rad or m/m]

    For the default reference, the world, the floor is the plane z = 0 and x the world
    z coordinate. The error is the plain difference (the base class's default).

    Args:
        body: name (or index) of the body B carrying the point.
        point: the point p in body B's coordinates [m], (3,).
        reference: the frame whose xy plane the height is measured from: ``"world"`` (the
            floor), a body name, a frame plugin name (``"support"``), a table
            ``{"frame": ..., ...}`` or a Frame.
        target: desired height x* [m], a number or (1,); default: none yet.
        weight: weight of the task row (> 0).

    Raises:
        UnknownNameError: ``body`` or ``reference`` is unknown (the message lists close names).
        ParameterError: ``point`` is not three finite numbers, or a bad target or weight.
    """

    dim = 1
    component_names = ("z",)

    def __init__(
        self,
        robot: Robot,
        *,
        body: str | int,
        point: ArrayLike = (0.0, 0.0, 0.0),
        reference: Any = "world",
        target: ArrayLike | None = None,
        weight: ArrayLike = 1.0,
    ):
        owner = type(self).__name__
        self.body = parameters.body_index(robot, body, "body", owner)  # UnknownNameError, with close names
        self.body_name = robot.body_names[self.body]
        try:
            p = np.array(point, dtype=float).reshape(-1)
        except (TypeError, ValueError) as exc:
            raise ParameterError(f"HeightTask: point must be 3 numbers [m], got {point!r}") from exc
        if p.shape != (3,) or not np.all(np.isfinite(p)):
            raise ParameterError(f"HeightTask: point must be 3 finite numbers [m], got {point!r}")
        p.flags.writeable = False
        self.point = p
        self.reference = resolve_frame(robot, reference, parameter="reference", owner=owner)
        self._world = reference in (None, "world")
        super().__init__(robot, target=target, weight=weight)
        # made once: everything q does not change is precomputed; row 2 is z
        rel = RelativeKinematics(robot, self.body, self.reference, point=p, rows=(2,), owner=owner)
        self._height = rel.evaluator("position")
        self.algebra = (rel, "position")  # x, J are exactly this: plans may evaluate it with others

    def evaluate(self, kin: Kinematics) -> Evaluation:
        """x (1,) [m] and J (1, dof) from one compiled call."""
        return self._height(kin)

    def __repr__(self) -> str:
        reference = "" if self._world else f", reference={self.reference!r}"
        return f"HeightTask(body={self.body_name!r}, point={tuple(float(c) for c in self.point)}{reference})"


__all__ = ["HeightTask"]
