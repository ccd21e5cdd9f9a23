"""The contact schedule of a walk: which feet are meant to be down when, and where they land.

This is what the physics check is given to judge a gait (the support it should see at
each instant), independent of how the pattern was made.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace

from actionframes.walking.footsteps import Footstep


@dataclass(frozen=True)
class ContactInterval:
    """From t0 to t1 [s] exactly these foot bodies are meant to be on the floor."""

    t0: float
    t1: float
    down: tuple[str, ...]
    label: str


@dataclass(frozen=True)
class Landing:
    """A planned touch-down: step ``index`` sets ``body`` on ``step`` at ``time`` [s]."""

    index: int
    body: str
    time: float
    step: Footstep


@dataclass(frozen=True)
class ContactSchedule:
    """The contact plan of a walk.

    Attributes:
        feet: side → foot body.
        intervals: contiguous, in time order; the last one lasts to the end of the run.
        landings: the touch-downs in time order.
        height: side → the foot frame's height above the floor when down [m].
    """

    feet: Mapping[str, str]
    intervals: tuple[ContactInterval, ...]
    landings: tuple[Landing, ...]
    height: Mapping[str, float]

    def shifted(self, dt: float) -> ContactSchedule:
        """The same schedule starting dt [s] later (standing before)."""
        if dt == 0:
            return self
        both = tuple(self.feet.values())
        first = (ContactInterval(0.0, dt, both, "standing"),)
        return replace(
            self,
            intervals=first + tuple(replace(i, t0=i.t0 + dt, t1=i.t1 + dt) for i in self.intervals),
            landings=tuple(replace(g, time=g.time + dt) for g in self.landings),
        )

    def down_at(self, t: float) -> tuple[str, ...]:
        """The feet meant to be down at t (the last interval after the end)."""
        for i in self.intervals:
            if t < i.t1:
                return i.down
        return self.intervals[-1].down

    def interval_at(self, t: float) -> int:
        for k, i in enumerate(self.intervals):
            if t < i.t1:
                return k
        return len(self.intervals) - 1


__all__ = ["ContactSchedule", "ContactInterval", "Landing"]
