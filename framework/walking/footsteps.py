"""Footstep plans: where each foot is set down, in order.

A footstep is the ground pose of a foot's frame: its origin's x, y [m] on the floor and its
heading (yaw) [rad]; the foot keeps its standing height and tilt. A plan starts from the
two feet where they stand and lists the placements one foot at a time, alternating sides.

Two ways to make one: :func:`repeated_steps` (the same step n times, then a closing step
that brings the trailing foot beside the leading one) and :func:`explicit_steps` (a list
of placements).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from actionframes.errors import ParameterError
from actionframes.parameters import number

#: The two sides a footstep can belong to.
SIDES = ("left", "right")


class WalkPlanError(ParameterError):
    """A footstep plan or its timing that the feet or the pattern cannot do."""


def wrap_angle(a: float) -> float:
    """The angle in (−π, π] [rad]."""
    r = math.remainder(a, 2.0 * math.pi)
    return math.pi if r == -math.pi else r


@dataclass(frozen=True)
class Footstep:
    """A foot's ground pose.

    Attributes:
        x, y: the foot frame's origin on the floor, world [m].
        yaw: the foot's heading about the world z axis [rad].
        side: ``"left"`` or ``"right"``.
    """

    x: float
    y: float
    yaw: float
    side: str

    def __post_init__(self) -> None:
        if self.side not in SIDES:
            raise WalkPlanError(f"Footstep: side must be one of {SIDES}, got {self.side!r}")
        for key in ("x", "y", "yaw"):
            v = getattr(self, key)
            if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
                raise WalkPlanError(f"Footstep: {key} must be a finite number, got {v!r}")

    def to_local(self, other: Footstep) -> tuple[float, float, float]:
        """``other`` in this foot's ground frame: (x [m], y [m], yaw [rad])."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        dx, dy = other.x - self.x, other.y - self.y
        return c * dx + s * dy, -s * dx + c * dy, wrap_angle(other.yaw - self.yaw)

    def moved(self, dx: float, dy: float, dyaw: float) -> Footstep:
        """This footstep moved by (dx, dy) in its own ground frame [m] and turned by dyaw [rad]."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return Footstep(self.x + c * dx - s * dy, self.y + s * dx + c * dy, self.yaw + dyaw, self.side)


@dataclass(frozen=True)
class FootstepPlan:
    """Where the feet stand at the start and where they are set down, in order.

    Attributes:
        start: the standing feet, ``{"left": Footstep, "right": Footstep}``.
        steps: the placements, one foot at a time, sides alternating.
    """

    start: Mapping[str, Footstep]
    steps: tuple[Footstep, ...]

    def __post_init__(self) -> None:
        if set(self.start) != set(SIDES) or any(self.start[s].side != s for s in SIDES):
            raise WalkPlanError("FootstepPlan: start must give the left and the right footstep, by side")
        for i, (a, b) in enumerate(zip(self.steps, self.steps[1:])):
            if a.side == b.side:
                raise WalkPlanError(
                    f"FootstepPlan: steps {i} and {i + 1} are both {a.side} steps; sides must "
                    "alternate (one foot swings while the other stands)"
                )

    def stance_before(self, k: int) -> Footstep:
        """The footstep the other foot stands on while step k swings."""
        side = self.steps[k].side
        for j in range(k - 1, -1, -1):
            if self.steps[j].side != side:
                return self.steps[j]
        return self.start["right" if side == "left" else "left"]

    def previous(self, k: int) -> Footstep:
        """The footstep step k's foot leaves."""
        side = self.steps[k].side
        for j in range(k - 1, -1, -1):
            if self.steps[j].side == side:
                return self.steps[j]
        return self.start[side]

    def final(self) -> dict[str, Footstep]:
        """Where each foot stands after the last step."""
        out = dict(self.start)
        for s in self.steps:
            out[s.side] = s
        return out

    def __repr__(self) -> str:
        return f"FootstepPlan({len(self.steps)} steps, first {self.steps[0].side if self.steps else 'none'})"


def _other(side: str) -> str:
    return "right" if side == "left" else "left"


def repeated_steps(
    start: Mapping[str, Footstep],
    *,
    dx: float = 0.0,
    dy: float = 0.0,
    dyaw: float = 0.0,
    steps: int,
    first: str | None = None,
) -> FootstepPlan:
    """The same step ``steps`` times, then one closing step that sets the trailing foot beside the leading one.

    A walking frame starts midway between the feet, heading with them; each step moves
    it by (dx, dy) [m] in its own axes and turns it by dyaw [rad], and sets one foot at
    its side of the frame (half the standing width out). ``dy > 0`` walks to the left,
    ``dyaw > 0`` turns left.

    Args:
        start: the standing feet by side.
        dx, dy: the frame's advance per step [m] (forward, leftward).
        dyaw: its turn per step [rad].
        steps: how many steps (≥ 1); the plan has ``steps + 1`` footsteps with the closing one.
        first: the side that steps first; default the side walked or turned toward
            (left for dy > 0 or dyaw > 0), else the right foot.

    Raises:
        WalkPlanError: steps < 1, a non-finite step, an unknown side.
    """
    owner = "repeated_steps"
    n = steps
    if not isinstance(n, int) or isinstance(n, bool) or n < 1:
        raise WalkPlanError(f"{owner}: steps must be an integer ≥ 1, got {steps!r}")
    dx = number(dx, "dx", owner, unit="m")
    dy = number(dy, "dy", owner, unit="m")
    dyaw = number(dyaw, "dyaw", owner, unit="rad")
    if first is None:
        first = "left" if (dy > 0 or (dy == 0 and dyaw > 0)) else "right"
    if first not in SIDES:
        raise WalkPlanError(f"{owner}: first must be one of {SIDES}, got {first!r}")
    left, right = start["left"], start["right"]
    yaw = right.yaw + 0.5 * wrap_angle(left.yaw - right.yaw)
    frame = Footstep(0.5 * (left.x + right.x), 0.5 * (left.y + right.y), yaw, "left")
    half = {s: frame.to_local(start[s])[1] for s in SIDES}  # the feet's lateral offsets in the frame
    out = []
    side = first
    for _ in range(n):
        frame = frame.moved(dx, dy, dyaw)
        f = frame.moved(0.0, half[side], 0.0)
        out.append(Footstep(f.x, f.y, f.yaw, side))
        side = _other(side)
    f = frame.moved(0.0, half[side], 0.0)
    out.append(Footstep(f.x, f.y, f.yaw, side))
    return FootstepPlan(dict(start), tuple(out))


def explicit_steps(
    start: Mapping[str, Footstep],
    placements: Iterable[Footstep | Mapping[str, Any] | Sequence[Any]],
) -> FootstepPlan:
    """A plan from a list of placements: Footsteps, ``{x, y, yaw, side}`` tables or ``(x, y, yaw, side)``.

    Raises:
        WalkPlanError: an entry that is none of these (named by its index), sides that do
            not alternate, an empty list.
    """
    out = []
    for i, p in enumerate(placements):
        if isinstance(p, Footstep):
            out.append(p)
            continue
        try:
            if isinstance(p, Mapping):
                unknown = sorted(set(p) - {"x", "y", "yaw", "side"})
                if unknown:
                    raise WalkPlanError(f"unknown key {unknown[0]!r} (valid: x, y, yaw, side)")
                out.append(Footstep(float(p["x"]), float(p["y"]), float(p.get("yaw", 0.0)), str(p["side"])))
            else:
                x, y, yaw, side = p
                out.append(Footstep(float(x), float(y), float(yaw), str(side)))
        except WalkPlanError as exc:
            raise WalkPlanError(f"footstep {i}: {exc}") from None
        except (KeyError, TypeError, ValueError) as exc:
            raise WalkPlanError(
                f"footstep {i}: {p!r} is not a footstep (give x, y [m], yaw [rad] and side, 'left' or 'right'): {exc}"
            ) from None
    if not out:
        raise WalkPlanError("explicit_steps: the list of footsteps is empty")
    return FootstepPlan(dict(start), tuple(out))


__all__ = ["Footstep", "FootstepPlan", "WalkPlanError", "SIDES", "repeated_steps", "explicit_steps", "wrap_angle"]
