"""Physics validators: each records the simulation tick by tick and gives a :class:`Verdict`.

=============  ==========================================================================
name           checks
=============  ==========================================================================
``balance``    no fall; centre of pressure and COM projection inside the support polygon
               of the loaded feet (margins in m); no foot slip or lift
``collisions`` no contact outside the allowed pairs; minimum distances of chosen pairs
``tracking``   simulated against commanded joints and base
=============  ==========================================================================
"""

from __future__ import annotations

from .balance import BalanceValidator
from .base import Recorder, Validator, Verdict
from .collisions import CollisionValidator
from .tracking import TrackingValidator

#: Validator classes by the name a scenario uses.
VALIDATORS: dict[str, type[Validator]] = {
    BalanceValidator.name: BalanceValidator,
    CollisionValidator.name: CollisionValidator,
    TrackingValidator.name: TrackingValidator,
}

__all__ = ["Validator", "Verdict", "Recorder", "BalanceValidator", "CollisionValidator", "TrackingValidator",
           "VALIDATORS"]
