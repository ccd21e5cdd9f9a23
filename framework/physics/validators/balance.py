"""Balance: no fall, centre of pressure and COM inside the support polygon, no foot slip or lift.

The support polygon is the convex hull of the foot geometry of the *loaded* feet (those
carrying more than ``load_fraction`` of the robot's weight): the points of their collision
shapes that can touch the floor (box corners, sphere and capsule bottoms, cylinder rims,
mesh hull vertices: :func:`actionframes.model.contact_geometry.floor_candidates`) within
``sole_height`` of it, at the measured pose. Not a hull of PyBullet's flickering contact
points (docs/design.md §7). The feet are the robot bodies touching the floor at the start, or named.
The centre of pressure (CoP) comes from the summed normal forces of the feet's floor
contacts. Margins are signed distances to the polygon's edges [m]: positive inside. A CoP
at the edge means the robot starts to tip; dynamic motions fall where the CoP (ZMP)
leaves the support polygon, even while the static COM projection is inside. Any number of
feet: two soles, four point feet, a hand on the floor.

Fall: the root link drops more than ``max_height_drop`` below, or tilts more than
``max_tilt`` away from, its commanded pose (the controller's base; the initial pose when
nothing was commanded), or a body other than a foot rests on the floor.

Gaits: given a contact ``schedule`` (:class:`actionframes.walking.ContactSchedule`) the
feet that must stay planted are, at each instant, those the schedule means to be down;
a swing foot may lift, but must not carry load; within ``transition`` of a scheduled
lift-off or touch-down either is accepted. The support polygon is that of the loaded
feet the schedule allows. Per landing the touch-down time (the foot's first load) and
the placement (its frame's floor position and heading after ``transition``) are compared
with the plan; the CoP margin is reported per phase of the schedule. The COM margin is
recorded but not judged: a walking COM passes outside the stance sole by design (the LIPM
keeps the ZMP, not the COM, over it).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from actionframes.errors import ParameterError, UnknownNameError
from actionframes.model.contact_geometry import body_floor_candidates, floor_candidates
from actionframes.model.geometry import Collision
from actionframes.parameters import number
from actionframes.physics.simulation import FLOOR, Simulation
from actionframes.physics.urdf_copy import resolved_collisions
from actionframes.physics.validators.base import Recorder, Validator, Verdict
from actionframes.spatial import xyz_euler_to_matrix


class ContactSchedule(Protocol):
    """What the check reads of a walk's contact plan (:class:`actionframes.walking.ContactSchedule`
    is one): a protocol, so that the physics check does not depend on the walking layer above it."""

    feet: Mapping[str, str]  # side -> foot body
    intervals: Sequence[Any]  # contiguous, in time order: .t0, .t1, .down (feet), .name
    landings: Sequence[Any]  # touch-downs in time order: .index, .body, .time, .step (.x, .y, .yaw)

    def down_at(self, t: float) -> tuple[str, ...]: ...

    def interval_at(self, t: float) -> int: ...


#: What a schedule must have (the protocol's members), for the error naming what is missing.
_SCHEDULE_MEMBERS = ("feet", "intervals", "landings", "down_at", "interval_at")

#: A body this close to the floor [m] at the start touches it (a foot, by default).
TOUCHING = 0.003


def convex_hull(points: NDArray[np.float64]) -> NDArray[np.float64]:
    """Counter-clockwise convex hull of 2-d points (Andrew's monotone chain), (k, 2).

    Plain floats: for the dozen corners of a few feet this is faster than numpy calls.
    """
    pts = sorted(set(map(tuple, np.asarray(points, dtype=float)[:, :2].tolist())))
    if len(pts) <= 2:
        return np.array(pts, dtype=float).reshape(-1, 2)

    def chain(seq):
        out: list = []
        for p in seq:
            while len(out) >= 2:
                (ax, ay), (bx, by) = out[-2], out[-1]
                if (bx - ax) * (p[1] - ay) - (by - ay) * (p[0] - ax) > 1e-15:
                    break
                out.pop()
            out.append(p)
        return out

    lower, upper = chain(pts), chain(pts[::-1])
    return np.array(lower[:-1] + upper[:-1], dtype=float)


def _floor_points(collisions: list[Collision]) -> tuple[NDArray[np.float64], NDArray[np.float64], list[Collision]]:
    """A foot's floor candidates fixed in the foot (points, depths: :func:`body_floor_candidates`,
    all shapes' stacked) and the shapes whose candidates turn with it (asked anew each time)."""
    fixed, turning = [], []
    for col in collisions:
        form = body_floor_candidates(col)
        if form is None:
            turning.append(col)
        else:
            fixed.append(form)
    points = np.concatenate([f[0] for f in fixed]) if fixed else np.zeros((0, 3))
    depths = np.concatenate([f[1] for f in fixed]) if fixed else np.zeros(0)
    return points, depths, turning


def polygon_margin(polygon: NDArray[np.float64], point: ArrayLike) -> float:
    """Signed distance [m] from a point to the edges of a counter-clockwise convex polygon:
    positive inside (distance to the nearest edge), negative outside (minus the largest
    distance beyond an edge line); −inf for no polygon or a non-finite point."""
    if len(polygon) < 3:
        return -math.inf
    xy = np.asarray(point, dtype=float)
    x, y = float(xy[0]), float(xy[1])
    if not (math.isfinite(x) and math.isfinite(y)):
        return -math.inf
    best = math.inf
    pts = polygon.tolist()
    for (ax, ay), (bx, by) in zip(pts, pts[1:] + pts[:1]):
        ex, ey = bx - ax, by - ay
        d = (ex * (y - ay) - ey * (x - ax)) / math.hypot(ex, ey)  # left of the edge: inside
        best = min(best, d)
    return best


def _body_names(value: object, key: str, owner: str, empty: bool = False) -> list[str] | None:
    """A list of body names (non-empty unless ``empty``), or None (a bare string would be
    read letter by letter)."""
    if value is None:
        return None
    if isinstance(value, str) or not isinstance(value, Sequence) or not all(isinstance(v, str) for v in value):
        raise ParameterError(f"{owner}: {key} must be a list of body names, got {value!r}")
    if not value and not empty:
        raise ParameterError(f"{owner}: {key} = [] names no body; leave it out to use the bodies touching the floor")
    return list(value)


class BalanceValidator(Validator):
    """No fall; CoP and COM projection inside the support polygon; feet neither slip nor lift.

    Args:
        feet: the bodies that may stand on the floor (default: the robot bodies touching
            the floor at the start).
        planted: feet that must stay on the floor (default: the feet touching it at the start).
        min_cop_margin: least distance [m] of the CoP inside the support polygon.
        min_com_margin: least distance [m] of the COM's ground projection inside it.
        max_height_drop: fall if the root link is this much [m] below its commanded height.
        max_tilt: fall if the root link's orientation is this far [rad] from the commanded one.
        max_slip: largest horizontal motion [m] of a loaded foot since it was set down.
        max_lift: largest height [m] of a planted foot's contact centre above the floor.
        load_fraction: share of the robot's weight from which a foot counts as loaded.
        sole_height: the support polygon is the hull of the loaded feet's geometry points
            at most this high [m] above the floor.
        grace: time [s] at the start during which margins are recorded but not judged
            (the contacts settle).
        schedule: a walk's contact schedule (see the module docstring); None: standing.
        transition: time [s] around a scheduled lift-off or touch-down when a foot may be
            either up or down.
        max_placement_error: largest distance [m] between a planned and an actual footstep.
    """

    name = "balance"

    def __init__(
        self,
        *,
        feet: Sequence[str] | None = None,
        planted: Sequence[str] | None = None,
        min_cop_margin: float = 0.01,
        min_com_margin: float = 0.0,
        max_height_drop: float = 0.15,
        max_tilt: float = 0.5,
        max_slip: float = 0.01,
        max_lift: float = 0.01,
        load_fraction: float = 0.02,
        sole_height: float = 0.005,
        grace: float = 0.02,
        schedule: Any = None,
        transition: float = 0.08,
        max_placement_error: float = 0.03,
    ):
        owner = "balance validator"
        self.feet = _body_names(feet, "feet", owner)
        self.planted = _body_names(planted, "planted", owner, empty=True)  # [] : none must stay down
        self.min_cop_margin = float(min_cop_margin)
        self.min_com_margin = float(min_com_margin)
        if not (math.isfinite(self.min_cop_margin) and math.isfinite(self.min_com_margin)):
            raise ParameterError(f"{owner}: min_cop_margin and min_com_margin must be finite numbers [m]")
        self.max_height_drop = number(max_height_drop, "max_height_drop", owner, low=0.0, open_low=True)
        self.max_tilt = number(max_tilt, "max_tilt", owner, low=0.0, open_low=True)
        self.max_slip = number(max_slip, "max_slip", owner, low=0.0, open_low=True)
        self.max_lift = number(max_lift, "max_lift", owner, low=0.0, open_low=True)
        self.load_fraction = number(load_fraction, "load_fraction", owner, low=0.0, open_low=True)
        self.sole_height = number(sole_height, "sole_height", owner, low=0.0, open_low=True)
        self.grace = number(grace, "grace", owner, low=0.0)
        self.schedule = schedule
        self.transition = number(transition, "transition", owner, low=0.0)
        self.max_placement_error = number(max_placement_error, "max_placement_error", owner, low=0.0, open_low=True)
        if schedule is not None:
            missing = [m for m in _SCHEDULE_MEMBERS if not hasattr(schedule, m)]
            if missing:
                raise ParameterError(
                    f"{owner}: schedule must be a contact schedule (actionframes.walking."
                    f"ContactSchedule), got {type(schedule).__name__} without {', '.join(missing)}"
                )
            if self.feet is None:
                self.feet = list(schedule.feet.values())
        self._applicable = True

    def __repr__(self) -> str:
        return (
            f"BalanceValidator(min_cop_margin={self.min_cop_margin}, min_com_margin={self.min_com_margin}, "
            f"max_tilt={self.max_tilt}, max_slip={self.max_slip}, max_lift={self.max_lift})"
        )

    # -- start -----------------------------------------------------------------------------
    def start(self, sim: Simulation) -> None:
        self._applicable = sim.floating and sim.floor_id >= 0
        robot_bodies = sim.body_names(robot_only=True)
        self._robot_bodies = set(robot_bodies)
        for f in (self.feet or []) + (self.planted or []):
            if f not in self._robot_bodies:
                raise UnknownNameError("foot body", f, robot_bodies, where="the balance validator")
        shaped = [b for b in robot_bodies if sim.robot.body(b).collisions]
        touching = [b for b in shaped if sim.closest_distance(b, FLOOR, 0.01) <= TOUCHING] if sim.floor_id >= 0 else []
        feet = touching if self.feet is None else self.feet
        if self._applicable and not feet:
            raise ParameterError(
                "balance validator: no robot body touches the floor at the start; name the feet (feet = [...])"
            )
        bare = sorted(set(feet) - set(shaped))
        if bare:
            some = ", ".join(shaped[:8]) + (", ..." if len(shaped) > 8 else "")
            raise ParameterError(
                f"balance validator: feet {bare} have no collision shape (the support polygon "
                f"is made of the foot geometry); bodies with shapes: {some}"
            )
        self._feet = list(feet)
        self._floor_points = {f: _floor_points(resolved_collisions(sim.robot, f)) for f in self._feet}
        self._sole_local = {}
        for f in self._feet:
            R, p = sim.link_pose(f)
            pts = self._points(sim, f)
            low = pts[pts[:, 2] <= pts[:, 2].min() + self.sole_height]
            self._sole_local[f] = R.T @ (low.mean(axis=0) - p)  # the sole's centre, in the foot frame
        self._planted = set(touching if self.planted is None else self.planted) & set(self._feet)
        self._weight = sim.mass * 9.81
        self._anchor: dict[str, NDArray[np.float64] | None] = {}
        for f in self._feet:
            self._anchor[f] = self._sole(sim, f)[:2] if f in self._planted else None
        self.rec = Recorder(
            "base_height",
            "height_drop",
            "tilt",
            "cop_x",
            "cop_y",
            "com_x",
            "com_y",
            "cop_margin",
            "com_margin",
            "normal_force",
            "loaded_feet",
            "slip",
            "lift",
            "other_floor_force",
        )
        self._times: dict[str, list[float]] = {
            k: [] for k in ("fell", "cop", "com", "slip", "lift", "unsupported", "scuff")
        }
        self._worst_slip = {f: 0.0 for f in self._feet}
        self._worst_lift = {f: 0.0 for f in self._feet}
        self._t0 = sim.t
        if self.schedule is not None:
            self._gait = GaitRecord(self.schedule, self._feet, self.transition)

    def _points(self, sim: Simulation, foot: str) -> NDArray[np.float64]:
        """The foot geometry's points that can touch the floor, world [m], (k, 3)."""
        R, p = sim.link_pose(foot)
        fixed, depths, turning = self._floor_points[foot]
        points = fixed @ R.T + p
        points[:, 2] -= depths
        if turning:
            points = np.concatenate([points] + [floor_candidates(col, R, p) for col in turning])
        return points

    def _sole(self, sim: Simulation, foot: str) -> NDArray[np.float64]:
        """World position of the foot's contact centre (its lowest points' centre at the start)."""
        R, p = sim.link_pose(foot)
        return p + R @ self._sole_local[foot]

    # -- update ----------------------------------------------------------------------------
    def update(self, sim: Simulation, t: float) -> None:
        if not self._applicable:
            return
        gait = self._gait if self.schedule is not None else None
        if gait is not None:  # the feet meant to be down now, and those that may be
            self._planted, allowed = gait.meant(t)
        contacts = sim.contacts(FLOOR)
        force = {f: 0.0 for f in self._feet}
        other = 0.0
        mx = my = 0.0
        for c in contacts:
            if c.body_b in force:
                fn = c.normal_force
                force[c.body_b] += fn
                mx += fn * c.position_a[0]
                my += fn * c.position_a[1]
            elif c.body_b in self._robot_bodies:
                other += c.normal_force
        total = sum(force.values())
        loaded = [f for f in self._feet if force[f] > self.load_fraction * self._weight]
        support = []
        if gait is not None:
            scuffing = [f for f in loaded if f not in allowed]
            if scuffing and t - self._t0 >= self.grace:
                self._times["scuff"].append(t)
                gait.scuffs.append((t, scuffing[0]))
            loaded = [f for f in loaded if f in allowed]
        for f in loaded:
            pts = self._points(sim, f)
            support.append(pts[pts[:, 2] <= self.sole_height])
        polygon = convex_hull(np.concatenate(support)) if support else np.zeros((0, 2))
        cop = (mx / total, my / total) if total > 0 else (math.nan, math.nan)
        com = sim.com()
        cop_margin = polygon_margin(polygon, cop) if total > 0 else -math.inf
        com_margin = polygon_margin(polygon, com[:2])
        # fall: root link against its commanded pose
        state = sim.state()
        cmd = sim.commanded.q
        b = sim.base_dofs
        p_ref, a_ref = cmd[b[:3]], cmd[b[3:]]
        R_sim = xyz_euler_to_matrix(state.q[b[3:]])
        R_ref = xyz_euler_to_matrix(a_ref)
        tilt = math.acos(float(np.clip(R_ref[:, 2] @ R_sim[:, 2], -1.0, 1.0)))
        height = float(state.q[b[2]])
        drop = float(p_ref[2] - height)
        # feet
        slip = lift = 0.0
        for f in self._feet:
            sole = self._sole(sim, f)
            if f in loaded:
                if self._anchor[f] is None:
                    self._anchor[f] = sole[:2].copy()
                anchor = self._anchor[f]
                assert anchor is not None  # set just above
                s = float(np.hypot(*(sole[:2] - anchor)))
                self._worst_slip[f] = max(self._worst_slip[f], s)
                slip = max(slip, s)
            elif f not in self._planted:
                self._anchor[f] = None
            if gait is not None and f in force:
                gait.observe(t, f, force[f] > self.load_fraction * self._weight, sim.link_pose(f))
            if f in self._planted:
                h = float(sole[2])
                self._worst_lift[f] = max(self._worst_lift[f], h)
                lift = max(lift, h)
        self.rec.add(
            t,
            base_height=height,
            height_drop=drop,
            tilt=tilt,
            cop_x=cop[0],
            cop_y=cop[1],
            com_x=com[0],
            com_y=com[1],
            cop_margin=cop_margin,
            com_margin=com_margin,
            normal_force=total,
            loaded_feet=len(loaded),
            slip=slip,
            lift=lift,
            other_floor_force=other,
        )
        times = self._times
        if drop > self.max_height_drop or tilt > self.max_tilt or other > self.load_fraction * self._weight:
            times["fell"].append(t)
        if t - self._t0 >= self.grace:
            if total <= 0 or not loaded:
                times["unsupported"].append(t)
            if cop_margin < self.min_cop_margin:
                times["cop"].append(t)
            if com_margin < self.min_com_margin and gait is None:  # a gait's COM leaves the stance sole by design
                times["com"].append(t)
        if slip > self.max_slip:
            times["slip"].append(t)
        if lift > self.max_lift:
            times["lift"].append(t)
        if gait is not None and t - self._t0 >= self.grace:
            gait.margin(t, cop_margin)

    # -- verdict ---------------------------------------------------------------------------
    def verdict(self) -> Verdict:
        if not self._applicable:
            return Verdict(self.name, True, {"applicable": False, "note": "fixed base or no floor: nothing to balance"})
        s = self.rec.arrays()
        judged = s["t"] - self._t0 >= self.grace

        def low(key):
            v = s[key][judged]
            v = v[np.isfinite(v) | (v == -np.inf)]
            return float(v.min()) if v.size else None

        def high(key):
            v = s[key]
            return float(np.nanmax(v)) if v.size else 0.0

        first = {k: (v[0] if v else None) for k, v in self._times.items()}
        figures = {
            "fell": first["fell"] is not None,
            "fell_at": first["fell"],
            "min_cop_margin": low("cop_margin"),
            "cop_margin_failed_at": first["cop"],
            "min_com_margin": low("com_margin"),
            "com_margin_failed_at": first["com"],
            "unsupported_at": first["unsupported"],
            "max_tilt": high("tilt"),
            "max_height_drop": high("height_drop"),
            "min_base_height": float(s["base_height"].min()) if len(self.rec) else None,
            "max_slip": high("slip"),
            "slipped_at": first["slip"],
            "max_lift": high("lift"),
            "lifted_at": first["lift"],
            "feet": list(self._feet),
            "planted": sorted(self._planted),
            "max_slip_by_foot": {f: float(v) for f, v in self._worst_slip.items()},
            "max_lift_by_foot": {f: float(v) for f, v in self._worst_lift.items()},
            "thresholds": {
                "min_cop_margin": self.min_cop_margin,
                "min_com_margin": self.min_com_margin,
                "max_height_drop": self.max_height_drop,
                "max_tilt": self.max_tilt,
                "max_slip": self.max_slip,
                "max_lift": self.max_lift,
            },
        }
        failures = []

        def fmt(x):
            return "none" if x is None else f"{x:.4f}"

        if first["fell"] is not None:
            failures.append(
                f"fell at t={first['fell']:.3f} s (tilt up to {figures['max_tilt']:.2f} rad, "
                f"drop up to {figures['max_height_drop']:.3f} m)"
            )
        if first["unsupported"] is not None:
            failures.append(f"no loaded foot (of {len(self._feet)}) at t={first['unsupported']:.3f} s")
        if first["cop"] is not None:
            failures.append(
                f"CoP margin {fmt(figures['min_cop_margin'])} m < {self.min_cop_margin} m "
                f"first at t={first['cop']:.3f} s"
            )
        if first["com"] is not None:
            failures.append(
                f"COM margin {fmt(figures['min_com_margin'])} m < {self.min_com_margin} m "
                f"first at t={first['com']:.3f} s"
            )
        if first["slip"] is not None:
            worst = max(self._worst_slip, key=self._worst_slip.__getitem__)
            failures.append(
                f"foot slip {figures['max_slip']:.4f} m ({worst}) > {self.max_slip} m first at t={first['slip']:.3f} s"
            )
        if first["lift"] is not None:
            worst = max(self._worst_lift, key=self._worst_lift.__getitem__)
            failures.append(
                f"foot lift {figures['max_lift']:.4f} m ({worst}) > {self.max_lift} m first at t={first['lift']:.3f} s"
            )
        if self.schedule is not None:
            gait = self._gait.figures()
            figures["gait"] = gait
            worst = gait["max_placement_error"]
            if worst is not None and worst > self.max_placement_error:
                k = gait["worst_placement_step"]
                failures.append(
                    f"footstep {k} placed {worst * 1000:.1f} mm from the plan > "
                    f"{self.max_placement_error * 1000:.1f} mm"
                )
            missing = [g["index"] for g in gait["footsteps"] if g["touchdown"] is None]
            if missing:
                failures.append(f"footstep {missing[0]} never touched down")
            if first["scuff"] is not None:
                t, foot = self._gait.scuffs[0]
                failures.append(f"swing foot {foot} loaded at t={t:.3f} s while meant to be in the air")
        return Verdict(self.name, not failures, figures, s, tuple(failures))


class GaitRecord:
    """What a walk's feet did against its contact schedule: touch-downs, placements, margins per phase."""

    def __init__(self, schedule: ContactSchedule, feet: list[str], transition: float):
        self.schedule = schedule
        self.transition = transition
        unknown = [b for b in schedule.feet.values() if b not in feet]
        if unknown:
            raise ParameterError(f"balance validator: the schedule's foot {unknown[0]!r} is not among the feet {feet}")
        self.changes = [iv.t0 for iv in schedule.intervals[1:]]
        self._lift_offs = {g.index: self._lift_off(g) for g in schedule.landings}  # (asked every tick)
        self.scuffs: list[tuple[float, str]] = []
        self.touchdown: dict[int, float | None] = {g.index: None for g in schedule.landings}
        self.placed: dict[int, tuple[float, float, float] | None] = {g.index: None for g in schedule.landings}
        self.phase_margin = [math.inf] * len(schedule.intervals)

    def meant(self, t: float) -> tuple[set[str], set[str]]:
        """The feet that must be down at t, and those that may be (near a scheduled change)."""
        sets = [set(self.schedule.down_at(t))]
        for c in self.changes:
            if abs(t - c) <= self.transition:
                sets += [set(self.schedule.down_at(c - 1e-9)), set(self.schedule.down_at(c + 1e-9))]
        return set.intersection(*sets), set.union(*sets)

    def observe(self, t: float, foot: str, loaded: bool, pose: tuple[NDArray[np.float64], NDArray[np.float64]]) -> None:
        for g in self.schedule.landings:
            if g.body != foot:
                continue
            lift_off = self._lift_offs[g.index]
            if (
                loaded
                and self.touchdown[g.index] is None
                and t > lift_off + self.transition
                and t > g.time - 0.5 * (g.time - lift_off)
            ):
                self.touchdown[g.index] = t
            if self.placed[g.index] is None and t >= g.time + self.transition:
                R, p = pose
                self.placed[g.index] = (float(p[0]), float(p[1]), math.atan2(float(R[1, 0]), float(R[0, 0])))

    def _lift_off(self, g) -> float:
        """The start of the interval in which the landing's foot swings."""
        for iv in self.schedule.intervals:
            if iv.t1 >= g.time - 1e-9 and g.body not in iv.down:
                return iv.t0
        return g.time

    def margin(self, t: float, m: float) -> None:
        k = self.schedule.interval_at(t)
        near = any(abs(t - c) <= self.transition for c in self.changes)
        if not near:  # the margin of a phase, away from its changes of support
            self.phase_margin[k] = min(self.phase_margin[k], m)

    def figures(self) -> dict:
        """Per footstep the planned and actual pose and touch-down; per phase the least CoP margin."""
        steps: list[dict[str, Any]] = []
        delays: list[float] = []
        worst, worst_k = None, None
        for g in self.schedule.landings:
            placed, td = self.placed[g.index], self.touchdown[g.index]
            err = yaw_err = None
            if placed is not None:
                err = math.hypot(placed[0] - g.step.x, placed[1] - g.step.y)
                yaw_err = abs(math.remainder(placed[2] - g.step.yaw, 2.0 * math.pi))
                if worst is None or err > worst:
                    worst, worst_k = err, g.index
            steps.append(
                {
                    "index": g.index,
                    "foot": g.body,
                    "planned": [g.step.x, g.step.y, g.step.yaw],
                    "actual": None if placed is None else list(placed),
                    "placement_error": err,
                    "yaw_error": yaw_err,
                    "planned_touchdown": g.time,
                    "touchdown": td,
                    "touchdown_delay": None if td is None else td - g.time,
                }
            )
            if td is not None:
                delays.append(abs(td - g.time))
        phases = [
            {
                "phase": iv.label,
                "t0": iv.t0,
                "t1": iv.t1,
                "support": list(iv.down),
                "min_cop_margin": None if not math.isfinite(m) and m > 0 else m,
            }
            for iv, m in zip(self.schedule.intervals, self.phase_margin)
        ]
        return {
            "footsteps": steps,
            "phases": phases,
            "max_placement_error": worst,
            "worst_placement_step": worst_k,
            "max_touchdown_delay": max(delays) if delays else None,
        }


__all__ = ["BalanceValidator", "GaitRecord", "convex_hull", "polygon_margin"]
