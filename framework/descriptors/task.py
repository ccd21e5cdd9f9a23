"""The task descriptor contract (plugin group ``actionframes.tasks``).

A task descriptor maps the joint vector q to a task vector x (dimension m) with its
Jacobian J = ∂x/∂q (m × n) and a feedback error Δe = error(x_target, x) that J·Δq
approximates for small Δq. A new descriptor implements ``value`` and ``jacobian``
(and ``error`` where plain subtraction is wrong, e.g. angles); the base class does
the rest.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import TYPE_CHECKING, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from actionframes.errors import ParameterError

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.descriptors.task_form import TaskForm
    from actionframes.model.kinematics import Kinematics
    from actionframes.model.robot import Robot


class Task(ABC):
    """Base class of every task descriptor.

    Args:
        robot: the kinematic tree the task is defined on.
        target: desired task value x* of shape (dim,); default: none set yet (the
            controller then takes the current value as the target).
        weight: relative weight of the task's rows (> 0), scalar or (dim,).

    Subclasses set ``self.dim`` (and optionally ``self.component_names``) in their
    constructor before calling ``super().__init__``, or as class attributes.
    """

    #: Number of rows m of x and J.
    dim: int
    #: Name of each row, e.g. ("x", "y"); used in reports and plots.
    component_names: tuple[str, ...] = ()
    #: True for velocity-level tasks (momentum): x is J·q̇, not a function of q alone.
    velocity_level: ClassVar[bool] = False

    def __init__(self, robot: Robot, *, target: ArrayLike | None = None, weight: ArrayLike = 1.0):
        self.robot = robot
        if not getattr(self, "dim", 0) or int(self.dim) < 1:
            raise ParameterError(
                f"{type(self).__name__}: dim must be a positive integer, got {getattr(self, 'dim', None)!r}"
            )
        self.dim = int(self.dim)
        if not self.component_names:
            self.component_names = tuple(str(i) for i in range(self.dim))
        self.target = None if target is None else self.check_vector("target", target)
        w = np.asarray(weight, dtype=float)
        if w.ndim == 0:
            w = np.full(self.dim, float(w))
        w = self.check_vector("weight", w)
        if np.any(w <= 0):
            raise ParameterError(f"{type(self).__name__}: weight must be > 0, got {w.tolist()}")
        self.weight = w

    # -- the contract ------------------------------------------------------------------
    @abstractmethod
    def value(self, kin: Kinematics) -> NDArray[np.float64]:
        """Current task value x, shape (dim,)."""

    @abstractmethod
    def jacobian(self, kin: Kinematics) -> NDArray[np.float64]:
        """Task Jacobian J, shape (dim, robot.dof), such that ẋ ≈ J·q̇."""

    def error(self, target: NDArray[np.float64], value: NDArray[np.float64]) -> NDArray[np.float64]:
        """Feedback error Δe from the current value toward the target, shape (dim,).

        J·Δq ≈ error(x(q + Δq), x(q)) to first order. The default is the plain
        difference; angle tasks override it with a relative rotation measure.
        """
        return np.asarray(target, dtype=float) - np.asarray(value, dtype=float)

    def compiled_form(self) -> TaskForm | None:
        """The :class:`~actionframes.descriptors.task_form.TaskForm` the controller's compiled tick
        computes x and J from, for a task off the descriptor algebra (the built-in joint
        and momentum tasks); None (the default): the tick calls ``value`` and
        ``jacobian`` in Python (a task on the algebra declares ``algebra`` instead)."""
        return None

    # -- helpers for subclasses --------------------------------------------------------
    def check_vector(self, name: str, v: ArrayLike) -> NDArray[np.float64]:
        """Validate a parameter vector of length dim; error names the parameter."""
        try:
            a = np.array(v, dtype=float).reshape(-1)
        except (TypeError, ValueError) as exc:
            raise ParameterError(f"{type(self).__name__}: {name} must be numeric, got {v!r}") from exc
        if a.shape != (self.dim,):
            raise ParameterError(
                f"{type(self).__name__}: {name} must have {self.dim} element(s) "
                f"({', '.join(self.component_names)}), got {a.size}"
            )
        if not np.all(np.isfinite(a)):
            raise ParameterError(f"{type(self).__name__}: {name} must be finite, got {a.tolist()}")
        return a

    def __repr__(self) -> str:
        names = self.component_names
        components = "".join(names) if all(len(c) == 1 for c in names) else names
        return f"{type(self).__name__}(dim={self.dim}, components={components})"


__all__ = ["Task"]
