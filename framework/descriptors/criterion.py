"""The null-space criterion contract (plugin group ``actionframes.criteria``).

A criterion is a scalar cost H(q) ≥ 0 and its gradient ∂H/∂q (n,). The solver moves
down the gradient inside the null space of the tasks (paper eq. 4). A criterion may also
give hard minimum distances (:meth:`Criterion.min_distance_rows`), which the controller
keeps besides the cost (:func:`actionframes.control.min_distance.keep_min_distances`), and may
declare itself a quadratic in the joint coordinates (:meth:`Criterion.joint_quadratic`) or
a collision potential over body pairs (:meth:`Criterion.collision_potential`), which the
controller's compiled tick then evaluates with the solve (:mod:`actionframes.control._tick`)
instead of calling :meth:`Criterion.evaluate`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from actionframes.collision.criterion_value import CriterionValue
from actionframes.errors import ParameterError

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.collision.potential import CollisionPotential
    from actionframes.model.kinematics import Kinematics
    from actionframes.model.robot import Robot


@dataclass(frozen=True, slots=True)
class MinDistanceRows:
    """Linearised hard minimum distances: the inequalities J Δq ≥ b on a tick's step.

    Attributes:
        J: (r, dof) the rows, ∂d/∂q of each bounded distance d.
        b: (r,) the bounds d_min − d [m] (> 0: the pair is already closer than d_min).
    """

    J: NDArray[np.float64]
    b: NDArray[np.float64]

    @classmethod
    def none(cls, dof: int) -> MinDistanceRows:
        """No rows, (0, dof) and (0,) (read-only, one record per dof: asked for every tick)."""
        rows = _NO_ROWS.get(dof)
        if rows is None:
            J, b = np.zeros((0, dof)), np.zeros(0)
            J.flags.writeable = b.flags.writeable = False
            rows = _NO_ROWS.setdefault(dof, cls(J, b))
        return rows


_NO_ROWS: dict[int, MinDistanceRows] = {}


@dataclass(frozen=True, slots=True)
class JointQuadratic:
    """A criterion that is a quadratic in joint coordinates::

        H(q) = ½ Σ_i k_i (q_{j_i} − c_i)²,    ∂H/∂q_{j_i} = k_i (q_{j_i} − c_i)

    (0 for the dofs not listed), weight included in k.

    Attributes:
        joints: (m,) int64, the dof indices j_i, each at most once.
        centre: (m,) c_i [rad or m].
        stiffness: (m,) k_i ≥ 0 [1/rad² or 1/m²].
    """

    joints: NDArray[np.int64]
    centre: NDArray[np.float64]
    stiffness: NDArray[np.float64]

    def __post_init__(self) -> None:
        """Read-only arrays of the right kinds, or a ParameterError naming the field."""
        try:
            j = np.array(self.joints).reshape(-1)
            c = np.array(self.centre, dtype=float).reshape(-1)
            k = np.array(self.stiffness, dtype=float).reshape(-1)
        except (TypeError, ValueError) as exc:
            raise ParameterError(f"JointQuadratic: joints, centre and stiffness must be numbers: {exc}") from None
        if j.size and j.dtype.kind not in "iu":
            raise ParameterError(f"JointQuadratic: joints must be dof indices (integers), got {j.tolist()[:5]}")
        j = j.astype(np.int64)
        if c.shape != j.shape or k.shape != j.shape:
            raise ParameterError(
                f"JointQuadratic: joints, centre and stiffness must have one length, got "
                f"{j.size}, {c.size} and {k.size}"
            )
        if np.unique(j).size != j.size or (j.size and j.min() < 0):
            raise ParameterError(f"JointQuadratic: joints must be distinct dof indices >= 0, got {j.tolist()}")
        if not (np.all(np.isfinite(c)) and np.all(np.isfinite(k)) and np.all(k >= 0)):
            raise ParameterError("JointQuadratic: centre must be finite, stiffness finite and >= 0")
        for name, a in (("joints", j), ("centre", c), ("stiffness", k)):
            a.flags.writeable = False
            object.__setattr__(self, name, a)


class Criterion(ABC):
    """Base class of every null-space criterion.

    Args:
        robot: the kinematic tree the criterion is defined on.
        weight: factor on cost and gradient (> 0).
    """

    def __init__(self, robot: Robot, *, weight: float = 1.0):
        self.robot = robot
        weight = float(weight)
        if not np.isfinite(weight) or weight <= 0:
            raise ParameterError(f"{type(self).__name__}: weight must be a finite number > 0, got {weight!r}")
        self.weight = weight

    @abstractmethod
    def evaluate(self, kin: Kinematics) -> CriterionValue:
        """Cost H and gradient ∂H/∂q at the configuration of ``kin`` (weight applied)."""

    def cost(self, kin: Kinematics) -> float:
        """H(q) at ``kin``."""
        return self.evaluate(kin).cost

    def gradient(self, kin: Kinematics) -> NDArray[np.float64]:
        """∂H/∂q at ``kin``, (dof,)."""
        return self.evaluate(kin).gradient

    def min_distance_rows(self, kin: Kinematics) -> MinDistanceRows:
        """The hard minimum distances this criterion asks the controller to keep at ``kin``
        (see :class:`MinDistanceRows`); none by default: a criterion is only a cost."""
        return MinDistanceRows.none(kin.q.shape[0])

    @property
    def has_min_distances(self) -> bool:
        """Whether :meth:`min_distance_rows` can give rows (the controller asks for them each
        tick only then); by default, when the class overrides it."""
        return type(self).min_distance_rows is not Criterion.min_distance_rows

    def joint_quadratic(self) -> JointQuadratic | None:
        """The criterion as a :class:`JointQuadratic`, or None (the default) when it is not
        one. A criterion that gives one is evaluated inside the controller's compiled tick
        (no Python call per tick); :meth:`evaluate` must then give the same cost and
        gradient at every q (the conformance check compares them), in the controller's
        body-rate convention too: return None when a floating body's angles are among the
        joints. The form is read when the criterion is added: it must not change after."""
        return None

    def collision_potential(self) -> CollisionPotential | None:
        """The criterion as a :class:`~actionframes.collision.potential.CollisionPotential`
        (paper eq. 7–15 over body pairs), or None (the default) when it is not one. A
        criterion that gives one, and has no minimum distances (:attr:`has_min_distances`),
        is evaluated inside the controller's compiled tick, from the forward pass made there
        (no Kinematics made in Python, no Python call per tick); its record in
        ``StepResult.criteria`` is then the form's
        :class:`~actionframes.collision.potential.CollisionValue`. :meth:`evaluate` must give
        the same cost and gradient (the conformance check compares them): the simplest is to
        return the form's own ``evaluate``. The form is read when the criterion is added: it
        must not change after."""
        return None

    def __repr__(self) -> str:
        return f"{type(self).__name__}(weight={self.weight:g})"


__all__ = ["Criterion", "CriterionValue", "JointQuadratic", "MinDistanceRows"]
