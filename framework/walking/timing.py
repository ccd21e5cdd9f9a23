"""The timing of a walk, and its phases: who stands, who swings, where the ZMP goes.

A walk is a sequence of phases: a start in double support (the ZMP moves from under the
standing COM to the first stance foot), then per step a single support (one foot swings,
the ZMP rests at the stance sole's centre) and a double support (the ZMP moves on to the
foot just set down), and an end in double support (the ZMP moves to the middle of the
feet, where the COM comes to rest).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from actionframes.parameters import number
from actionframes.walking.feet import Feet
from actionframes.walking.footsteps import Footstep, FootstepPlan, WalkPlanError


@dataclass(frozen=True)
class Timing:
    """How long each part of a walk takes.

    Attributes:
        single_support: duration [s] of a swing.
        double_support_ratio: the share of each step period (single + double support)
            with both feet down, in [0, 1).
        swing_height: how high [m] the swing foot's sole rises.
        start: duration [s] of the first double support (the weight moves onto the first stance foot).
        end: duration [s] of the last double support (the weight moves back to the middle).
        settle: time [s] after the end during which the COM comes to rest (the plan's duration counts it).
        swing_order: n of the swing height profile h·(4s(1 − s))ⁿ, 2 or 3
            (:mod:`actionframes.walking.swing`).
    """

    single_support: float = 0.6
    double_support_ratio: float = 0.25
    swing_height: float = 0.04
    start: float = 1.0
    end: float = 0.6
    settle: float = 1.0
    swing_order: int = 2

    def __post_init__(self) -> None:
        owner = "Timing"
        number(self.single_support, "single_support", owner, low=0.05, unit="s")
        number(self.double_support_ratio, "double_support_ratio", owner, low=0.0, high=0.95)
        number(self.swing_height, "swing_height", owner, low=0.0, open_low=True, high=0.5, unit="m")
        number(self.start, "start", owner, low=0.1, unit="s")
        number(self.end, "end", owner, low=0.1, unit="s")
        number(self.settle, "settle", owner, low=0.0, unit="s")
        if self.swing_order not in (2, 3) or isinstance(self.swing_order, bool):
            raise WalkPlanError(f"{owner}: swing_order must be 2 or 3, got {self.swing_order!r}")

    @property
    def double_support(self) -> float:
        """Duration [s] of a double support between two swings."""
        r = self.double_support_ratio
        return self.single_support * r / (1.0 - r)


@dataclass(frozen=True)
class Phase:
    """One phase of a walk.

    Attributes:
        t0, t1: its start and end [s].
        stance: the sides standing on the floor (one or both).
        swing: the swinging side's step index into the plan's steps, or None in double support.
        zmp0, zmp1: the ZMP reference at its start and end, world (2,) [m]; it moves linearly between.
        support: the feet on the floor, side → footstep.
    """

    t0: float
    t1: float
    stance: tuple[str, ...]
    swing: int | None
    zmp0: NDArray[np.float64]
    zmp1: NDArray[np.float64]
    support: dict[str, Footstep]

    @property
    def kind(self) -> str:
        return "double" if self.swing is None else "single"


def phases_of(plan: FootstepPlan, feet: Feet, timing: Timing) -> tuple[Phase, ...]:
    """The phases of a plan; the start ZMP is the middle of the feet (the pattern may move it).

    Raises:
        WalkPlanError: a plan without steps.
    """
    if not plan.steps:
        raise WalkPlanError("a walk needs at least one step")
    where = dict(plan.start)

    def centre(step: Footstep) -> NDArray[np.float64]:
        return feet.soles[step.side].centre_at(step)

    def middle() -> NDArray[np.float64]:
        return 0.5 * (centre(where["left"]) + centre(where["right"]))

    out = []
    t = 0.0
    first_stance = plan.stance_before(0)
    out.append(Phase(t, t + timing.start, ("left", "right"), None, middle(), centre(first_stance), dict(where)))
    t += timing.start
    ss, ds = timing.single_support, timing.double_support
    for k, step in enumerate(plan.steps):
        stance = plan.stance_before(k)
        c = centre(stance)
        out.append(Phase(t, t + ss, (stance.side,), k, c, c, {stance.side: stance}))
        t += ss
        where[step.side] = step
        last = k == len(plan.steps) - 1
        T = timing.end if last else ds
        target = middle() if last else centre(step)
        if T > 0:
            out.append(Phase(t, t + T, ("left", "right"), None, c, target, dict(where)))
            t += T
    out.append(Phase(t, t + timing.settle, ("left", "right"), None, middle(), middle(), dict(where)))
    return tuple(out)


__all__ = ["Timing", "Phase", "phases_of"]
