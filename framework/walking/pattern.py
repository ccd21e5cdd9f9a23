"""A walk pattern: footsteps, timing and the COM, sampled at any instant.

``WalkPattern(plan, feet, timing, com0)`` checks the plan against the feet (geometry,
reach, pace), builds the phases and the DCM pattern of the COM, and checks that the ZMP
reference keeps ``margin`` inside every phase's support polygon. :meth:`WalkPattern.at`
gives the feet, the COM and the heading at time t: what the whole-body controller tracks.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from actionframes.parameters import number
from actionframes.physics.validators.balance import convex_hull, polygon_margin
from actionframes.walking.dcm import GRAVITY, DcmPattern
from actionframes.walking.feet import Feet
from actionframes.walking.footsteps import SIDES, Footstep, FootstepPlan, WalkPlanError, wrap_angle
from actionframes.walking.limits import StepLimits, check_plan, describe
from actionframes.walking.schedule import ContactInterval, ContactSchedule, Landing
from actionframes.walking.swing import min_jerk, peak_speed, swing_point
from actionframes.walking.timing import Phase, Timing, phases_of


@dataclass(frozen=True)
class PaceLimits:
    """How fast a walk may be for the legs.

    Attributes:
        max_swing_speed: largest floor speed [m/s] of a swing foot.
        max_com_offset: largest horizontal distance [m] between the COM and the centre of
            a sole on the floor (beyond it the stance leg cannot reach at the pendulum height).
    """

    max_swing_speed: float = 2.0
    max_com_offset: float = 0.25

    def __post_init__(self) -> None:
        number(self.max_swing_speed, "max_swing_speed", "PaceLimits", low=0.0, open_low=True, unit="m/s")
        number(self.max_com_offset, "max_com_offset", "PaceLimits", low=0.0, open_low=True, unit="m")


@dataclass(frozen=True)
class WalkSample:
    """The pattern at one instant.

    Attributes:
        t: time [s] since the walk's start.
        feet: side → (position (3,) [m], rotation (3, 3)) of the foot frame, world.
        com: the COM, world (3,) [m].
        zmp: the pattern's ZMP, world (2,) [m].
        heading: the mean heading of the feet [rad] (for the upper body).
        phase: index into the pattern's phases.
    """

    t: float
    feet: dict[str, tuple[NDArray[np.float64], NDArray[np.float64]]]
    com: NDArray[np.float64]
    zmp: NDArray[np.float64]
    heading: float
    phase: int


def _phase_name(phases: tuple[Phase, ...], i: int, plan: FootstepPlan) -> str:
    p = phases[i]
    if p.swing is not None:
        return f"the single support of {describe(p.swing, plan.steps[p.swing])}"
    if i == 0:
        return "the start (double support)"
    if i == len(phases) - 1:
        return "the settling at the end"
    prev = phases[i - 1].swing
    return f"the double support after step {prev}"


def support_polygon(feet: Feet, support: dict[str, Footstep]) -> NDArray[np.float64]:
    """The convex hull of the sole rectangles of the feet on the floor, (k, 2) [m]."""
    return convex_hull(np.concatenate([feet.soles[s].corners(f) for s, f in support.items()]))


class WalkPattern:
    """Footsteps, phases, the COM and the swing feet of one walk.

    Args:
        plan: the footsteps.
        feet: the robot's feet (:func:`~actionframes.walking.feet.feet_of`).
        timing: durations and swing height.
        com0: the standing COM, world (3,) [m].
        com_lower: how much [m] the COM is lowered during the start for walking (bent knees).
        margin: least distance [m] of the ZMP reference inside every support polygon.
        limits: bounds of each step (:class:`~actionframes.walking.limits.StepLimits`).
        pace: bounds of speed (:class:`PaceLimits`).
        check: False skips the step and pace checks (to try a plan the checks refuse in
            physics); the ZMP margin is always checked.
        deflection: how far [m] a leg yields under the robot's whole weight (a position-
            controlled leg is not rigid: its servos give a little under load). Each foot's
            height target is offset by deflection·(½ − its share of the weight), the share
            read from the ZMP reference: the loaded legs reach a little deeper, an unloaded
            swing foot lands a little higher, and the body stays where the pattern puts it.
            Without it (0) a swing foot meets the floor early, while still descending, and
            the legs then press the body up: the weight jumps onto the landing foot and back
            (see :meth:`WalkPattern.load_share`).
        gravity: [m/s²], positive.

    Raises:
        WalkPlanError: a step the feet cannot make, a pace the legs cannot keep, a ZMP
            reference closer than ``margin`` to a support edge; each names the step or phase.
    """

    def __init__(
        self,
        plan: FootstepPlan,
        feet: Feet,
        timing: Timing,
        com0: ArrayLike,
        *,
        com_lower: float = 0.0,
        margin: float = 0.01,
        limits: StepLimits | None = None,
        pace: PaceLimits | None = None,
        check: bool = True,
        deflection: float = 0.0,
        gravity: float = GRAVITY,
    ):
        owner = "WalkPattern"
        self.deflection = number(deflection, "deflection", owner, low=0.0, high=0.02, unit="m")
        self.plan, self.feet, self.timing = plan, feet, timing
        self.limits = StepLimits() if limits is None else limits
        self.pace = PaceLimits() if pace is None else pace
        self.margin = number(margin, "margin", owner, low=0.0, unit="m")
        self.com_lower = number(com_lower, "com_lower", owner, low=0.0, unit="m")
        com0 = np.asarray(com0, dtype=float).reshape(3)
        self.com0 = com0
        if check:
            check_plan(plan, feet, self.limits)
        self.phases = phases_of(plan, feet, timing)
        self.height = float(com0[2] - feet.floor - self.com_lower)
        if self.height <= 0.05:
            raise WalkPlanError(
                f"{owner}: the pendulum height {self.height:.3f} m is too low (com_lower "
                f"{self.com_lower:g} m from a COM {com0[2] - feet.floor:.3f} m above the floor)"
            )
        self.dcm = DcmPattern(self.phases, com0[:2], self.height, gravity)
        self.polygons = tuple(support_polygon(feet, p.support) for p in self.phases)
        self.zmp_margins = self._check_zmp()
        if check:
            self._check_pace()
        self.duration = self.dcm.duration
        self._share_rows: list[tuple | None] = [None] * len(self.phases)

    # -- checks ----------------------------------------------------------------------------
    def _check_zmp(self) -> tuple[float, ...]:
        """Margin of the ZMP reference in each phase (linear in a convex polygon: the worst is an end)."""
        out = []
        for i, (p, poly) in enumerate(zip(self.phases, self.polygons)):
            a = self.dcm.p0[i]
            b = a + self.dcm.slope[i] * (p.t1 - p.t0)
            m = min(polygon_margin(poly, a), polygon_margin(poly, b))
            if m < self.margin:
                raise WalkPlanError(
                    f"{_phase_name(self.phases, i, self.plan)}: the ZMP reference comes "
                    f"{m * 1000:.1f} mm from the support polygon's edge, less than the margin "
                    f"{self.margin * 1000:.1f} mm (the soles are too small or too far apart for it)"
                )
            out.append(m)
        return tuple(out)

    def _check_pace(self) -> None:
        ts = self.timing
        for k, step in enumerate(self.plan.steps):
            v = peak_speed(self.plan.previous(k), step, ts.single_support)
            if v > self.pace.max_swing_speed:
                raise WalkPlanError(
                    f"{describe(k, step)}: the swing foot would move at {v:.2f} m/s in "
                    f"{ts.single_support:g} s of single support, faster than max_swing_speed "
                    f"{self.pace.max_swing_speed:g} m/s (shorten the step or give it more time)"
                )
        for i, p in enumerate(self.phases):
            for t in np.linspace(p.t0, p.t1, 12):
                c = self.dcm.at(float(t)).com
                for side, f in p.support.items():
                    d = float(np.hypot(*(c - self.feet.soles[side].centre_at(f))))
                    if d > self.pace.max_com_offset:
                        raise WalkPlanError(
                            f"{_phase_name(self.phases, i, self.plan)}: the COM passes {d:.3f} m "
                            f"from the {side} sole at t={t:.2f} s, beyond max_com_offset "
                            f"{self.pace.max_com_offset:g} m (the step is too long for its timing)"
                        )

    # -- sampling --------------------------------------------------------------------------
    def at(self, t: float) -> WalkSample:
        """The pattern at t [s] since the walk's start (standing before 0, standing still after the end)."""
        t = float(t)
        i = self.dcm.phase_index(max(t, 0.0))
        phase = self.phases[i]
        where: dict[str, tuple[float, float, float, float]] = {}
        for side, f in phase.support.items():
            where[side] = (f.x, f.y, 0.0, f.yaw)
        if phase.swing is not None:
            k = phase.swing
            step = self.plan.steps[k]
            s = (t - phase.t0) / (phase.t1 - phase.t0)
            where[step.side] = swing_point(
                self.plan.previous(k), step, s, self.timing.swing_height, order=self.timing.swing_order
            )
        c = self.dcm.at(t)
        share = self.load_share(t) if self.deflection > 0 else {"left": 0.5, "right": 0.5}
        feet = {}
        for side in SIDES:
            x, y, z, yaw = where[side]
            z += self.deflection * (0.5 - share[side])
            feet[side] = (np.array([x, y, self.feet.floor + self.feet.height[side] + z]), self.feet.rotation(side, yaw))
        # the COM lowers over the first half of the start, and rises back over the settling
        first = self.phases[0]
        down = min_jerk(t / (0.5 * (first.t1 - first.t0)))
        last = self.phases[-1]
        up = min_jerk((t - last.t0) / max(last.t1 - last.t0, 1e-9))
        z = self.com0[2] - self.com_lower * (down - up)
        left, right = where["left"][3], where["right"][3]
        heading = right + 0.5 * wrap_angle(left - right)
        return WalkSample(t, feet, np.array([c.com[0], c.com[1], z]), c.zmp, heading, i)

    def load_share(self, t: float) -> dict[str, float]:
        """Each foot's share of the weight at t [s], as the ZMP reference sets it.

        In single support the stance foot carries it all; with both feet down the share of
        a foot is where the ZMP reference lies between the two soles' centres (projected on
        the segment joining them, clipped to [0, 1]), shifting from one foot to the other as
        the ZMP moves over in a double support. Standing it is ½ each; during the start it
        moves at a constant rate onto the first stance foot (the start's ZMP reference begins
        off the middle, set for a COM at rest: read as a share it would jump at the start).
        """
        t = max(float(t), 0.0)
        i = self.dcm.phase_index(t)
        row = self._share_rows[i]
        if row is None:
            row = self._share_rows[i] = self._share_row(i)
        if row[0] == "single":
            return {s: 1.0 if s == row[1] else 0.0 for s in SIDES}
        phase = self.phases[i]
        tau = t - phase.t0
        if row[0] == "start":  # from standing (½ each) to the first stance foot, in time
            u = 0.5 + (row[1] - 0.5) * min(tau / (phase.t1 - phase.t0), 1.0)
        else:  # the ZMP reference (linear in the phase) projected on the segment between the soles
            _, ax, ay, gx, gy, px, py, sx, sy, T = row
            tau = min(tau, T)
            u = min(max((px + sx * tau - ax) * gx + (py + sy * tau - ay) * gy, 0.0), 1.0)
        return {"left": 1.0 - u, "right": u}

    def _share_row(self, i: int) -> tuple:
        """What :meth:`load_share` needs of phase i, as plain floats."""
        phase = self.phases[i]
        if phase.swing is not None:
            return ("single", phase.stance[0])
        if i == 0:
            return ("start", 1.0 if self.plan.stance_before(0).side == "right" else 0.0)
        a = self.feet.soles["left"].centre_at(phase.support["left"])
        d = self.feet.soles["right"].centre_at(phase.support["right"]) - a
        n = float(d @ d)
        g = d / n if n > 0 else np.zeros(2)
        p0, slope = self.dcm.p0[i], self.dcm.slope[i]
        T = math.inf if i + 1 == len(self.phases) else phase.t1 - phase.t0
        return (
            "double",
            float(a[0]),
            float(a[1]),
            float(g[0]),
            float(g[1]),
            float(p0[0]),
            float(p0[1]),
            float(slope[0]),
            float(slope[1]),
            T,
        )

    def schedule(self) -> ContactSchedule:
        """Which feet are meant to be down when, and the touch-downs (for the physics check)."""
        body = self.feet.bodies
        intervals = []
        for i, p in enumerate(self.phases):
            t1 = p.t1 if i + 1 < len(self.phases) else math.inf
            intervals.append(ContactInterval(p.t0, t1, tuple(body[s] for s in p.stance), _phase_label(self.phases, i)))
        landings = tuple(
            Landing(p.swing, body[self.plan.steps[p.swing].side], p.t1, self.plan.steps[p.swing])
            for p in self.phases
            if p.swing is not None
        )
        return ContactSchedule(dict(body), tuple(intervals), landings, dict(self.feet.height))

    def __repr__(self) -> str:
        return (
            f"WalkPattern({len(self.plan.steps)} steps, {self.duration:.2f} s, pendulum {self.height:.3f} m, "
            f"single support {self.timing.single_support:g} s)"
        )


def _phase_label(phases: tuple[Phase, ...], i: int) -> str:
    p = phases[i]
    if p.swing is not None:
        return f"step {p.swing}"
    if i == 0:
        return "start"
    if i == len(phases) - 1:
        return "settle"
    if i == len(phases) - 2:
        return "end"
    return f"double support {phases[i - 1].swing}"


__all__ = ["WalkPattern", "WalkSample", "PaceLimits", "support_polygon"]
