"""Collisions: every contact that is not allowed is a violation; distances of chosen pairs.

Allowed by default: the feet (robot bodies touching the floor at the start) with the floor,
a held object with the link that holds it, and the pairs of robot links the simulation
excludes (:mod:`actionframes.physics.self_collision`: adjacent, fixed to the same body, in
the robot's SRDF, or overlapping at the start pose); the verdict lists them with their
reasons (``excluded_pairs``, ``excluded_by_reason``). A monitored pair (``pairs``) is asked
for explicitly: it collides even where it would be excluded, and the verdict lists it under
``kept_pairs`` with the reason it would have been excluded. More pairs come from
``allowed``; a name ``"*"`` matches any body. Each violating pair is reported once with
its two bodies, the first and last time, and the deepest penetration.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from actionframes.errors import ParameterError, UnknownNameError
from actionframes.parameters import number
from actionframes.physics.simulation import FLOOR, Simulation
from actionframes.physics.validators.base import Recorder, Validator, Verdict


def _pair(a: str, b: str) -> tuple[str, str]:
    return (a, b) if a <= b else (b, a)


def _check_pairs(pairs, key: str) -> list[tuple[str, str]]:
    out = []
    for p in pairs or ():
        if isinstance(p, str) or len(p) != 2 or not all(isinstance(n, str) for n in p):
            raise ParameterError(f"collisions validator: {key} must be a list of [body, body] pairs, got {p!r}")
        if p[0] == p[1]:  # a body is always in contact with itself: a certain, meaningless violation
            raise ParameterError(f"collisions validator: {key} pair {list(p)!r} names the same body twice")
        out.append((str(p[0]), str(p[1])))
    return out


def _count(reasons) -> dict[str, int]:
    out: dict[str, int] = {}
    for r in reasons:
        out[r] = out.get(r, 0) + 1
    return dict(sorted(out.items()))


class CollisionValidator(Validator):
    """No contact outside the allowed pairs; minimum distances of the monitored pairs.

    Args:
        allowed: extra pairs of body names that may touch (``"floor"`` is the ground,
            ``"*"`` any body).
        pairs: pairs whose minimum distance is recorded (collision shapes, PyBullet's
            ``getClosestPoints``; negative is penetration).
        min_distance: the monitored pairs fail when closer than this [m].
        tolerance: a contact is a violation when its signed distance is below this [m]
            (0: touching or penetrating; PyBullet also reports near points with distance > 0).
        max_distance: distances beyond this [m] are not resolved (reported as this value).
    """

    name = "collisions"

    def __init__(
        self,
        *,
        allowed: Sequence[Sequence[str]] = (),
        pairs: Sequence[Sequence[str]] = (),
        min_distance: float = 0.0,
        tolerance: float = 0.0,
        max_distance: float = 0.5,
    ):
        self.allowed = _check_pairs(allowed, "allowed")
        self.pairs = _check_pairs(pairs, "pairs")
        self.min_distance = float(min_distance)
        self.tolerance = float(tolerance)
        if not (math.isfinite(self.min_distance) and math.isfinite(self.tolerance)):
            raise ParameterError("collisions validator: min_distance and tolerance must be finite numbers [m]")
        self.max_distance = number(max_distance, "max_distance", "collisions validator", low=0.0, open_low=True)

    def __repr__(self) -> str:
        return f"CollisionValidator(allowed={self.allowed}, pairs={self.pairs}, min_distance={self.min_distance})"

    def start(self, sim: Simulation) -> None:
        names = sim.body_names() + ([FLOOR] if sim.floor_id >= 0 else [])
        for a, b in self.allowed + self.pairs:
            for n in (a, b):
                if n != "*" and n not in names:
                    raise UnknownNameError("body", n, names, where="the collisions validator")
        for a, b in self.pairs:
            if "*" in (a, b):
                raise ParameterError("collisions validator: monitored pairs name two bodies, not '*'")
        exact = set()
        wild = set()
        for a, b in self.allowed:
            if a == "*" and b == "*":
                wild.add("*")
            elif "*" in (a, b):
                wild.add(b if a == "*" else a)
            else:
                exact.add(_pair(a, b))
        self.default_allowed: list[tuple[str, str]] = []
        if sim.floor_id >= 0:
            for body in sim.body_names(robot_only=True):
                if sim.robot.body(body).collisions:
                    if sim.closest_distance(body, FLOOR, 0.01) <= 0.003:
                        self.default_allowed.append(_pair(body, FLOOR))
        for obj, holder in sim.held.items():
            self.default_allowed.append(_pair(obj, holder))
            parent = sim.robot.body(holder).parent
            while parent >= 0 and not sim.robot.bodies[parent].collisions:
                parent = sim.robot.bodies[parent].parent
            if parent >= 0:
                self.default_allowed.append(_pair(obj, sim.robot.bodies[parent].name))
        # a monitored pair is asked for explicitly: it collides even where it would be excluded
        robot_links = set(sim.body_names(robot_only=True))
        sim.keep_colliding([p for p in self.pairs if p[0] in robot_links and p[1] in robot_links])
        self.excluded = dict(sim.exclusions)
        self.kept = dict(sim.kept_pairs)
        self.default_allowed += list(self.excluded)
        self._exact = exact | set(self.default_allowed)
        self._wild = wild
        self._violations: dict[tuple[str, str], dict] = {}
        self.rec = Recorder("violations", "max_depth", *(f"distance:{a}|{b}" for a, b in self.pairs))
        self._closest = {p: math.inf for p in self.pairs}
        self._closest_at: dict[tuple[str, str], float | None] = {p: None for p in self.pairs}

    def _is_allowed(self, a: str, b: str) -> bool:
        return "*" in self._wild or a in self._wild or b in self._wild or _pair(a, b) in self._exact

    def update(self, sim: Simulation, t: float) -> None:
        count = 0
        deepest = 0.0
        for c in sim.contacts():
            if c.distance >= self.tolerance or self._is_allowed(c.body_a, c.body_b):
                continue
            count += 1
            depth = c.depth
            deepest = max(deepest, depth)
            key = _pair(c.body_a, c.body_b)
            v = self._violations.get(key)
            if v is None:
                self._violations[key] = {
                    "bodies": list(key),
                    "first_time": t,
                    "last_time": t,
                    "max_depth": depth,
                    "time_of_max_depth": t,
                    "samples": 1,
                    "_last": t,
                }
            else:
                if v["_last"] != t:
                    v["samples"] += 1
                    v["_last"] = t
                v["last_time"] = t
                if depth > v["max_depth"]:
                    v["max_depth"], v["time_of_max_depth"] = depth, t
        distances = {}
        for a, b in self.pairs:
            d = min(sim.closest_distance(a, b, self.max_distance), self.max_distance)
            distances[f"distance:{a}|{b}"] = d
            if d < self._closest[(a, b)]:
                self._closest[(a, b)], self._closest_at[(a, b)] = d, t
        self.rec.add(t, violations=count, max_depth=deepest, **distances)

    def verdict(self) -> Verdict:
        events = tuple(
            {k: v for k, v in rec.items() if not k.startswith("_")}
            for _, rec in sorted(self._violations.items(), key=lambda kv: (kv[1]["first_time"], kv[0]))
        )
        min_distances = {f"{a}|{b}": float(d) for (a, b), d in self._closest.items()}
        failures = [
            f"{' / '.join(e['bodies'])} in contact from t={e['first_time']:.3f} s, "
            f"depth up to {e['max_depth'] * 1000:.1f} mm"
            for e in events
        ]
        for (a, b), d in self._closest.items():
            if d < self.min_distance:
                failures.append(
                    f"{a} / {b} came {d * 1000:.1f} mm close (< {self.min_distance * 1000:.1f} mm) "
                    f"at t={self._closest_at[(a, b)]:.3f} s"
                )
        figures = {
            "violating_pairs": len(events),
            "first_violation_at": min((e["first_time"] for e in events), default=None),
            "max_depth": max((e["max_depth"] for e in events), default=0.0),
            "min_distances": min_distances,
            "allowed": [list(p) for p in sorted(self._exact - set(self.default_allowed))]
            + [[w, "*"] for w in sorted(self._wild)],
            "allowed_by_default": [list(p) for p in sorted(set(self.default_allowed))],
            "excluded_pairs": {f"{a}|{b}": reason for (a, b), reason in sorted(self.excluded.items())},
            "excluded_by_reason": _count(self.excluded.values()),
            "kept_pairs": {f"{a}|{b}": reason for (a, b), reason in sorted(self.kept.items())},
        }
        return Verdict(self.name, not failures, figures, self.rec.arrays(), tuple(failures), events)


__all__ = ["CollisionValidator"]
