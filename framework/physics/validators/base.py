"""The validator contract: record what the simulation does, then give a verdict."""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.physics.simulation import Simulation


@dataclass(frozen=True)
class Verdict:
    """The outcome of one validator over a run.

    Attributes:
        name: the validator's name (``balance``, ``collisions``, ``tracking``).
        passed: True when every check of the validator held for the whole run.
        figures: the numbers behind the verdict (margins, peaks, times of first failure), by name.
        series: time series by name, each (samples,), sampled at ``series["t"]`` [s].
        failures: one line per failed check, empty when passed.
        events: discrete findings (e.g. one record per colliding pair).
    """

    name: str
    passed: bool
    figures: Mapping[str, Any]
    series: Mapping[str, NDArray[np.float64]] = field(default_factory=dict)
    failures: tuple[str, ...] = ()
    events: tuple[Mapping[str, Any], ...] = ()

    @property
    def summary(self) -> str:
        """One line: ``pass`` or the failures."""
        return "pass" if self.passed else "; ".join(self.failures)


class Recorder:
    """Columns of floats appended sample by sample, returned as arrays."""

    def __init__(self, *names: str):
        self._columns: dict[str, list[float]] = {n: [] for n in ("t", *names)}

    def add(self, t: float, **values: float) -> None:
        self._columns["t"].append(float(t))
        for name, column in self._columns.items():
            if name != "t":
                column.append(float(values.get(name, math.nan)))

    def arrays(self) -> dict[str, NDArray[np.float64]]:
        return {n: np.array(v, dtype=float) for n, v in self._columns.items()}

    def __len__(self) -> int:
        return len(self._columns["t"])


class Validator(ABC):
    """Base class of the physics validators.

    Use: ``start(sim)`` once after the simulation is reset to the initial state, then
    ``update(sim, t)`` after each control tick's physics steps, then ``verdict()``.
    """

    #: The name used in scenarios and reports.
    name: ClassVar[str]

    def start(self, sim: Simulation) -> None:  # noqa: B027 - optional hook
        """Take what the initial state tells (e.g. which feet stand on the floor)."""

    @abstractmethod
    def update(self, sim: Simulation, t: float) -> None:
        """Record one sample of the simulation at time t [s]."""

    @abstractmethod
    def verdict(self) -> Verdict:
        """The verdict over everything recorded so far."""

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


__all__ = ["Validator", "Verdict", "Recorder"]
