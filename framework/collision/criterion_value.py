"""The record a null-space criterion gives at one configuration: its cost and gradient.

A leaf of its own so that the forms evaluated inside the compiled tick (the collision
potential) give the same record as :class:`~actionframes.descriptors.criterion.Criterion` without
importing the contract.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True, slots=True)
class CriterionValue:
    """Cost and gradient of a criterion at one configuration.

    Attributes:
        cost: H(q), dimensionless, ≥ 0.
        gradient: ∂H/∂q, (dof,).
    """

    cost: float
    gradient: NDArray[np.float64]


__all__ = ["CriterionValue"]
