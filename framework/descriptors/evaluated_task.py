"""A task whose value and Jacobian come from one evaluation: :class:`EvaluatedTask`.

The controller asks a task for ``value(kin)`` and then ``jacobian(kin)``; a descriptor
built on :class:`~actionframes.descriptors.relative.RelativeKinematics` gets both from one compiled
call. Subclass :class:`EvaluatedTask`, implement :meth:`EvaluatedTask.evaluate`, and the
base class calls it once per Kinematics and serves both methods from the result.
"""

from __future__ import annotations

from abc import abstractmethod
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from actionframes.descriptors.relative import Evaluation
from actionframes.descriptors.task import Task

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.model.kinematics import Kinematics


class EvaluatedTask(Task):
    """A task whose x and J are computed together by :meth:`evaluate`, once per Kinematics
    (the latest one is remembered). See :class:`~actionframes.descriptors.task.Task` for ``target``
    and ``weight``; the arrays handed out are read-only (both calls share them)."""

    _cache: tuple | None = None
    #: ``(RelativeKinematics, flavour)`` when x and J are exactly that evaluation of the
    #: algebra: such tasks can be evaluated together by :class:`~actionframes.control._plan.DescriptorPlan`.
    algebra: tuple | None = None

    @abstractmethod
    def evaluate(self, kin: Kinematics) -> Evaluation | tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(x (dim,), J (dim, dof)) at ``kin``, fresh arrays (a plain tuple is fine)."""

    def _evaluation(self, kin: Kinematics) -> tuple:
        c = self._cache
        if c is None or c[0] is not kin:
            x, J = self.evaluate(kin)
            x.flags.writeable = False
            J.flags.writeable = False
            c = (kin, x, J)
            self._cache = c  # one assignment: safe when threads share the task
        return c

    def serve(self, kin: Kinematics, x: NDArray[np.float64], J: NDArray[np.float64]) -> None:
        """Take x (dim,) and J (dim, dof), read-only, evaluated elsewhere at ``kin`` (a
        :class:`~actionframes.control._plan.DescriptorPlan`'s one call for many tasks), as this task's
        evaluation there: :meth:`value` and :meth:`jacobian` at ``kin`` return them."""
        self._cache = (kin, x, J)  # one assignment: safe when threads share the task

    def value(self, kin: Kinematics) -> NDArray[np.float64]:
        """Current task value x, (dim,), read-only."""
        return self._evaluation(kin)[1]

    def jacobian(self, kin: Kinematics) -> NDArray[np.float64]:
        """Task Jacobian J, (dim, dof), read-only."""
        return self._evaluation(kin)[2]


__all__ = ["EvaluatedTask"]
