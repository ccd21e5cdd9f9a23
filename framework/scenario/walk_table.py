"""The ``[walk]`` table of a scenario: read it, then build the walk on the scenario's controller.

Format::

    [walk]
    left = "l_foot"              # the foot bodies (each with a collision shape on the floor)
    right = "r_foot"
    upper_body = "upper_body"    # kept upright, turned with the feet (optional)
    begin = 0.5                  # [s] of standing before the walk
    dx = 0.2                     # a repeated step: the walking frame's advance per step [m] ...
    dy = 0.0                     # ... sideways [m] (left positive)
    dyaw = 0.0                   # ... and turn [rad] (left positive)
    steps = 10                   # how many (a closing step follows)
    first = "right"              # the side that steps first (default: toward dy / dyaw, else right)
    # or instead of dx ... steps, explicit footsteps (x, y [m] world, yaw [rad], side):
    # footsteps = [{ x = 0.2, y = -0.09, yaw = 0.0, side = "right" }, ...]
    single_support = 0.6         # [s] of a swing
    double_support_ratio = 0.25  # share of a step period with both feet down
    swing_height = 0.04          # [m]
    swing_order = 2              # n of the swing height profile h·(4s(1 − s))ⁿ: 2 or 3
    start = 1.0                  # [s] of the first double support
    end = 0.6                    # [s] of the last one
    settle = 1.0                 # [s] for the COM to come to rest
    com_lower = 0.02             # [m] the COM is lowered for walking
    margin = 0.01                # [m] least ZMP-reference distance inside each support polygon
    deflection = 0.0             # [m] how far a leg yields under the whole weight (feet targets
                                 # offset by deflection·(½ − the foot's share of the weight))
    check = true                 # false: skip the step and pace limits (to try such a plan in physics)
    min_lateral = 0.13           # step limits [m, rad] (StepLimits) and pace limits (PaceLimits)
    max_lateral = 0.4
    max_forward = 0.3
    max_step = 0.4
    max_turn = 0.6
    max_swing_speed = 2.0        # [m/s]
    max_com_offset = 0.25        # [m]

The walk's tasks (feet, COM, upper body) take priority 0; the scenario's own tasks must
have priority ≥ 1 and move in their null space.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from numpy.typing import ArrayLike

from actionframes.errors import ActionFramesError, ScenarioError

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.control.controller import Controller
    from actionframes.walking.driver import Walk

KEYS = (
    "left",
    "right",
    "upper_body",
    "begin",
    "dx",
    "dy",
    "dyaw",
    "steps",
    "first",
    "footsteps",
    "single_support",
    "double_support_ratio",
    "swing_height",
    "swing_order",
    "start",
    "end",
    "settle",
    "com_lower",
    "margin",
    "deflection",
    "check",
    "min_lateral",
    "max_lateral",
    "max_forward",
    "max_step",
    "max_turn",
    "max_swing_speed",
    "max_com_offset",
)
_TIMING = ("single_support", "double_support_ratio", "swing_height", "start", "end", "settle")
_LIMITS = ("min_lateral", "max_lateral", "max_forward", "max_step", "max_turn")
_PACE = ("max_swing_speed", "max_com_offset")


@dataclass(frozen=True)
class WalkSpec:
    """A validated ``[walk]`` table (see the module docstring for the keys)."""

    left: str
    right: str
    upper_body: str | None
    begin: float
    repeated: Mapping[str, Any] | None
    footsteps: tuple[Mapping[str, Any], ...] | None
    timing: Mapping[str, Any]
    limits: Mapping[str, float]
    pace: Mapping[str, float]
    com_lower: float
    margin: float
    check: bool
    deflection: float = 0.0


def parse_walk(file: str, raw: Any) -> WalkSpec:
    """Read a ``[walk]`` table; errors name the file and the key."""
    from actionframes.scenario.table import Table

    t = Table(file, "[walk]", raw, KEYS)
    left = t.string("left", required=True)
    right = t.string("right", required=True)
    upper = t.string("upper_body")
    begin = t.number("begin", 0.0, lo=0.0)
    given = [k for k in ("dx", "dy", "dyaw", "steps") if t.has(k)]
    repeated = footsteps = None
    if t.has("footsteps"):
        if given:
            raise t.error(given[0], "give either a repeated step (dx, dy, dyaw, steps) or footsteps, not both")
        raw_steps = t.raw("footsteps")
        if not isinstance(raw_steps, list) or not raw_steps or not all(isinstance(s, dict) for s in raw_steps):
            raise t.error("footsteps", "must be a non-empty array of tables {x, y, yaw, side}")
        footsteps = tuple(raw_steps)
    else:
        if not t.has("steps"):
            raise t.error("steps", "is required (or give footsteps = [...])")
        repeated = {
            "dx": t.number("dx", 0.0),
            "dy": t.number("dy", 0.0),
            "dyaw": t.number("dyaw", 0.0),
            "steps": t.integer("steps", 1, lo=1, hi=1000),
            "first": t.string("first", choices=("left", "right")),
        }
    timing: dict[str, Any] = {k: t.number(k) for k in _TIMING if t.has(k)}
    if t.has("swing_order"):
        timing["swing_order"] = t.integer("swing_order", 2, lo=2, hi=3)
    limits = {k: t.number(k, required=True) for k in _LIMITS if t.has(k)}
    pace = {k: t.number(k, required=True) for k in _PACE if t.has(k)}
    com_lower = t.number("com_lower", 0.0, lo=0.0)
    margin = t.number("margin", 0.01, lo=0.0)
    check = t.boolean("check", True)
    deflection = t.number("deflection", 0.0, lo=0.0, hi=0.02)
    t.finish()
    return WalkSpec(
        left, right, upper, begin, repeated, footsteps, timing, limits, pace, com_lower, margin, check, deflection
    )


def _key_of(message: str, keys: tuple[str, ...]) -> str | None:
    for k in sorted(keys, key=len, reverse=True):
        if f"{k} " in message or f"{k}:" in message or f"'{k}'" in message:
            return k
    return None


def build_walk(
    spec: WalkSpec, controller: Controller, q0: ArrayLike, file: str, duration: float, tasks: Mapping[str, int]
) -> Walk:
    """The :class:`~actionframes.walking.driver.Walk` of a scenario, its tasks added to the controller.

    Args:
        tasks: the scenario's own tasks, name → priority (each must be ≥ 1).
        duration: the scenario's duration [s] (the walk must fit in it).

    Raises:
        ScenarioError: an unknown foot body, an impossible plan (naming the step), a walk
            longer than the scenario, a scenario task at priority 0.
    """
    from actionframes.model.kinematics import Kinematics
    from actionframes.walking.driver import Walk
    from actionframes.walking.feet import feet_of
    from actionframes.walking.footsteps import explicit_steps, repeated_steps
    from actionframes.walking.limits import StepLimits
    from actionframes.walking.pattern import PaceLimits, WalkPattern
    from actionframes.walking.timing import Timing

    for name, priority in tasks.items():
        if priority < 1:
            raise ScenarioError(
                f"{file}: [[tasks]] {name!r}: has priority {priority}, the walk's own level; give "
                "it priority = 1 or more (it then moves in the null space of the walk)"
            )
    robot = controller.robot

    def fail(key: str | None, exc: Exception) -> ScenarioError:
        message = "; ".join(line.strip() for line in str(exc).splitlines() if line.strip())
        at = f" key '{key}'" if key else ""
        return ScenarioError(f"{file}: [walk]{at}: {message}")

    try:
        feet = feet_of(robot, q0, spec.left, spec.right)
    except ActionFramesError as exc:
        raise fail("left" if spec.left in str(exc) else "right", exc) from None
    try:
        if spec.repeated is not None:
            r = spec.repeated
            plan = repeated_steps(
                feet.standing, dx=r["dx"], dy=r["dy"], dyaw=r["dyaw"], steps=r["steps"], first=r["first"]
            )
        else:
            assert spec.footsteps is not None  # parsing gives one of the two
            plan = explicit_steps(feet.standing, spec.footsteps)
    except ActionFramesError as exc:
        raise fail("footsteps" if spec.footsteps else _key_of(str(exc), ("dx", "dy", "dyaw", "steps")), exc) from None
    try:
        timing = Timing(**spec.timing)
        limits = StepLimits(**spec.limits)
        pace = PaceLimits(**spec.pace)
    except ActionFramesError as exc:
        raise fail(_key_of(str(exc), KEYS), exc) from None
    try:
        pattern = WalkPattern(
            plan,
            feet,
            timing,
            Kinematics(robot, q0).com(),
            com_lower=spec.com_lower,
            margin=spec.margin,
            limits=limits,
            pace=pace,
            check=spec.check,
            deflection=spec.deflection,
        )
    except ActionFramesError as exc:
        raise fail(None, exc) from None
    if spec.begin + pattern.duration > duration + 1e-9:
        raise ScenarioError(
            f"{file}: [walk]: the walk takes {spec.begin + pattern.duration:.2f} s with its start "
            f"at begin = {spec.begin:g} s; [simulation] duration is {duration:g} s"
        )
    try:
        return Walk(controller, pattern, upper_body=spec.upper_body, begin=spec.begin)
    except ActionFramesError as exc:
        raise fail("upper_body" if spec.upper_body and spec.upper_body in str(exc) else None, exc) from None


__all__ = ["WalkSpec", "parse_walk", "build_walk", "KEYS"]
