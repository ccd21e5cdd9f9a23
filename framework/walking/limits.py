"""What a step may be: the feet's geometry and reach, checked step by step.

Each placement is judged in the ground frame of the foot it is stepped from (the stance
foot): the left foot must stay to the left of the right one by at least ``min_lateral``
(no crossing, room for the swing), the soles must not overlap, and the step must not be
longer, wider or turn more than the legs allow. Every error names the step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from actionframes.parameters import number
from actionframes.walking.feet import Feet
from actionframes.walking.footsteps import Footstep, FootstepPlan, WalkPlanError

#: Rounding allowance of the bounds [m, rad]: a step of exactly the bound passes.
EPS = 1e-9


@dataclass(frozen=True)
class StepLimits:
    """Bounds on one step, in the stance foot's ground frame.

    Attributes:
        min_lateral: least sideways distance [m] between the two foot frames (left of the
            right foot for a left step); below it the feet cross or the swing foot grazes the
            stance. None: the soles side by side with 1 cm between them.
        max_lateral: largest sideways distance [m] between them.
        max_forward: largest forward (or backward) offset [m] of the new foot from the stance foot.
        max_step: largest distance [m] the swing foot travels on the floor.
        max_turn: largest heading difference [rad] between the two feet after the step.
    """

    min_lateral: float | None = None
    max_lateral: float = 0.40
    max_forward: float = 0.30
    max_step: float = 0.40
    max_turn: float = 0.6

    def __post_init__(self) -> None:
        owner = "StepLimits"
        for key in ("min_lateral", "max_lateral", "max_forward", "max_step", "max_turn"):
            if getattr(self, key) is not None:
                number(getattr(self, key), key, owner, low=0.0, open_low=key != "min_lateral")
        if self.min_lateral is not None and self.max_lateral <= self.min_lateral:
            raise WalkPlanError(
                f"{owner}: max_lateral {self.max_lateral:g} m must exceed min_lateral {self.min_lateral:g} m"
            )


def _overlap(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two convex polygons (k, 2) overlap (separating axis test)."""
    for poly in (a, b):
        for i in range(len(poly)):
            e = poly[(i + 1) % len(poly)] - poly[i]
            n = np.array([-e[1], e[0]])
            pa, pb = a @ n, b @ n
            if pa.max() <= pb.min() + 1e-12 or pb.max() <= pa.min() + 1e-12:
                return False
    return True


def describe(k: int, step: Footstep) -> str:
    return f"step {k} ({step.side} foot to x={step.x:.3f}, y={step.y:.3f} m, yaw={step.yaw:.3f} rad)"


def check_plan(plan: FootstepPlan, feet: Feet, limits: StepLimits) -> None:
    """Refuse a plan whose steps the feet cannot make.

    Raises:
        WalkPlanError: the first offending step, by index, with the figure and its bound.
    """
    min_lateral = limits.min_lateral
    if min_lateral is None:
        min_lateral = feet.soles["right"].y_max - feet.soles["left"].y_min + 0.01
    for k, step in enumerate(plan.steps):
        stance = plan.stance_before(k)
        lx, ly, lyaw = stance.to_local(step)
        sign = 1.0 if step.side == "left" else -1.0
        what = describe(k, step)
        lateral = sign * ly
        if lateral < min_lateral - EPS:
            crossing = " (the feet cross)" if lateral <= 0 else ""
            raise WalkPlanError(
                f"{what}: {lateral:.3f} m beside the {stance.side} foot{crossing}, less than "
                f"min_lateral {min_lateral:.3f} m"
            )
        if lateral > limits.max_lateral + EPS:
            raise WalkPlanError(
                f"{what}: {lateral:.3f} m beside the {stance.side} foot, more than max_lateral {limits.max_lateral:g} m"
            )
        if abs(lx) > limits.max_forward + EPS:
            raise WalkPlanError(
                f"{what}: {lx:.3f} m ahead of the {stance.side} foot, beyond max_forward {limits.max_forward:g} m"
            )
        if abs(lyaw) > limits.max_turn + EPS:
            raise WalkPlanError(
                f"{what}: turned {lyaw:.3f} rad from the {stance.side} foot, beyond max_turn {limits.max_turn:g} rad"
            )
        prev = plan.previous(k)
        travel = math.hypot(step.x - prev.x, step.y - prev.y)
        if travel > limits.max_step + EPS:
            raise WalkPlanError(f"{what}: the foot travels {travel:.3f} m, beyond max_step {limits.max_step:g} m")
        if _overlap(feet.soles[step.side].corners(step), feet.soles[stance.side].corners(stance)):
            raise WalkPlanError(f"{what}: its sole overlaps the {stance.side} sole")


__all__ = ["StepLimits", "check_plan"]
