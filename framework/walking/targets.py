"""The walk's targets as target generators: each task's commanded target read from the pattern.

One :class:`PatternTargets` samples the pattern once per tick, at the time the tick ends
(the controller's time plus dt, which is what the controller tracks); a
:class:`PatternTarget` per task returns its part. No ``set_target`` call per tick: the
controller steps these generators itself like any other.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from actionframes.control.trajectory import TargetGenerator
from actionframes.spatial import matrix_to_xyz_euler, rot_z
from actionframes.walking.pattern import WalkPattern

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.control.controller import Controller

#: The roles a generator can play.
ROLES = ("left", "right", "com", "base", "upper_body")


class PatternTargets:
    """The pattern's targets of one tick, shared by the walk's generators.

    Args:
        controller: the controller whose time (and, for the ``base`` role, kinematics) it reads.
        pattern: the walk.
        begin: controller time [s] at which the walk starts.
        root: the root body (for the ``base`` role: the COM steered through the floating base).
        upper_tilt: the upper body's rotation without its heading, (3, 3) (for ``upper_body``).
    """

    def __init__(
        self,
        controller: Controller,
        pattern: WalkPattern,
        begin: float,
        root: str,
        upper_tilt: NDArray[np.float64] | None = None,
    ):
        self.controller, self.pattern, self.begin, self.root = controller, pattern, begin, root
        self.upper_tilt = upper_tilt
        self._t: float | None = None
        self._values: dict[str, NDArray[np.float64]] = {}

    def at(self, t: float) -> dict[str, NDArray[np.float64]]:
        """Every role's target at controller time t [s] (sampled once per t)."""
        if t != self._t:
            s = self.pattern.at(t - self.begin)
            v = {}
            for side in ("left", "right"):
                p, R = s.feet[side]
                v[side] = np.concatenate([p, matrix_to_xyz_euler(R)])
            v["com"] = s.com
            kin = self.controller.kinematics
            v["base"] = np.asarray(kin.position(self.root)) + s.com - np.asarray(kin.com())
            if self.upper_tilt is not None:
                v["upper_body"] = matrix_to_xyz_euler(rot_z(s.heading) @ self.upper_tilt)
            self._t, self._values = t, v
        return self._values


class PatternTarget(TargetGenerator):
    """A task's commanded target from the walk pattern (one role of :class:`PatternTargets`)."""

    def __init__(self, targets: PatternTargets, role: str):
        super().__init__()
        if role not in ROLES:
            raise ValueError(f"PatternTarget: role must be one of {ROLES}, got {role!r}")
        self.targets, self.role = targets, role

    def _set_goal(self, duration: float | None) -> None:
        pass  # the pattern is the goal

    def _reset(self) -> None:
        self._rest = np.zeros(self.dim)

    def step(self, dt: float) -> NDArray[np.float64]:
        value = self.targets.at(self.targets.controller.t + dt)[self.role]
        self.velocity = (value - self.value) / dt if self.value.shape == value.shape and dt > 0 else self._rest
        self.value = value
        self.goal = value
        return value

    def __repr__(self) -> str:
        return f"PatternTarget({self.role!r})"


__all__ = ["PatternTarget", "PatternTargets", "ROLES"]
