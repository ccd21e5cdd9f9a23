"""Physics validators: each records the simulation tick by tick and gives a :class:`Verdict`.

=============  ==========================================================================
name           checks
=============  ==========================================================================
``balance``    no fall; centre of pressure and COM projection inside the support polygon
               of the loaded feet (margins in m); no foot slip or lift
``collisions`` no contact outside the allowed pairs; minimum distances of chosen pairs
``tracking``   simulated against commanded joints and base
``goals``      every controlled task reaches its targets, within a tolerance per unit
               (m, rad) by the end of each move plus a settling time, and at the end
=============  ==========================================================================
"""

from __future__ import annotations

from actionframes.physics.validators.balance import BalanceValidator
from actionframes.physics.validators.base import Recorder, Validator, Verdict
from actionframes.physics.validators.collisions import CollisionValidator
from actionframes.physics.validators.goals import GoalsValidator
from actionframes.physics.validators.tracking import TrackingValidator

#: The physics validators' classes by the name a scenario uses (``goals`` is
#: :class:`GoalsValidator`, see :func:`validator_class`).
VALIDATORS: dict[str, type[Validator]] = {
    BalanceValidator.name: BalanceValidator,
    CollisionValidator.name: CollisionValidator,
    TrackingValidator.name: TrackingValidator,
}


def validator_class(name: str) -> type[Validator]:
    """The class of a validator a scenario names: a physics validator, or ``goals`` (which
    the runner feeds from the controller and the simulation, not from the simulation alone)."""
    return GoalsValidator if name == GoalsValidator.name else VALIDATORS[name]


__all__ = [
    "Validator",
    "Verdict",
    "Recorder",
    "BalanceValidator",
    "CollisionValidator",
    "TrackingValidator",
    "GoalsValidator",
    "VALIDATORS",
    "validator_class",
]
