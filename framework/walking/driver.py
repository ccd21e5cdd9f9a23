"""The walk driver: the pattern's feet, COM and heading as the whole-body controller's targets, tick by tick.

``Walk(controller, pattern)`` adds four tasks at priority 0 (the highest): the two feet's
poses, the COM and the upper body's orientation, each following the pattern through a
target generator (:mod:`actionframes.walking.targets`): ``controller.step(dt)`` alone
walks. Everything else (a gaze, a hand) goes at priority ≥ 1: it moves in the null space
of the walk.

The COM is steered through the floating base (``com_through="base"``, the default): the
root body's position task gets the target p_root(q) + c*(t) − c(q) each tick, so the legs
carry the COM and the arms and head stay free for the tasks below; a COM task at
priority 0 (``com_through="com"``) would swing the arms to move the COM.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from actionframes.errors import ParameterError
from actionframes.parameters import number
from actionframes.spatial import rot_z
from actionframes.walking.footsteps import SIDES
from actionframes.walking.pattern import WalkPattern
from actionframes.walking.schedule import ContactSchedule
from actionframes.walking.targets import PatternTarget, PatternTargets

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.control.controller import Controller

#: The names of the tasks a walk adds, by role.
TASK_NAMES = {"left": "walk_left_foot", "right": "walk_right_foot", "com": "walk_com", "upper_body": "walk_upper_body"}


class Walk:
    """Drives a controller's feet, COM and upper-body tasks from a walk pattern.

    Args:
        controller: the whole-body controller (its robot is the pattern's).
        pattern: the walk.
        upper_body: the body kept upright and turned with the feet (None: no such task).
        begin: controller time [s] at which the walk starts (standing before).
        names: task names by role (``left``, ``right``, ``com``, ``upper_body``).
        com_through: ``"base"`` (the root body's position) or ``"com"`` (a COM task).

    Raises:
        ParameterError: a task name in use, an unknown upper body.
    """

    def __init__(
        self,
        controller: Controller,
        pattern: WalkPattern,
        *,
        upper_body: str | None = None,
        begin: float = 0.0,
        names: dict[str, str] | None = None,
        com_through: str = "base",
    ):
        from actionframes.plugins.tasks.com import ComTask
        from actionframes.plugins.tasks.euler import EulerTask
        from actionframes.plugins.tasks.pose import PoseTask
        from actionframes.plugins.tasks.position import PositionTask

        self.controller, self.pattern = controller, pattern
        self.begin = number(begin, "begin", "Walk", low=0.0, unit="s")
        self.names = dict(TASK_NAMES if names is None else names)
        if com_through not in ("base", "com"):
            raise ParameterError(f"Walk: com_through must be 'base' or 'com', got {com_through!r}")
        self.com_through = com_through
        robot = controller.robot
        for role, name in self.names.items():
            if name in controller.tasks:
                raise ParameterError(f"Walk: a task named {name!r} exists already (the walk's {role} task)")
        self.upper_body = upper_body
        tilt = None
        if upper_body is not None:
            if upper_body not in robot.body_names:
                from actionframes.errors import UnknownNameError

                raise UnknownNameError("upper body", upper_body, list(robot.body_names), where="the walk")
            R0 = np.asarray(controller.kinematics.rotation(upper_body))
            tilt = rot_z(-pattern.at(0.0).heading) @ R0  # kept; the heading follows the feet
        root = robot.bodies[0].name
        self.targets = PatternTargets(controller, pattern, self.begin, root, tilt)
        for side in SIDES:
            controller.add_task(
                self.names[side],
                PoseTask(robot, effector=pattern.feet.bodies[side]),
                priority=0,
                trajectory=PatternTarget(self.targets, side),
            )
        if com_through == "base":
            controller.add_task(
                self.names["com"],
                PositionTask(robot, effector=root),
                priority=0,
                trajectory=PatternTarget(self.targets, "base"),
            )
        else:
            controller.add_task(
                self.names["com"],
                ComTask(robot, components="xyz"),
                priority=0,
                trajectory=PatternTarget(self.targets, "com"),
            )
        if upper_body is not None:
            controller.add_task(
                self.names["upper_body"],
                EulerTask(robot, effector=upper_body),
                priority=0,
                trajectory=PatternTarget(self.targets, "upper_body"),
            )

    def targets_at(self, t: float) -> dict[str, NDArray[np.float64]]:
        """The tasks' targets at controller time t [s], by task name."""
        v = self.targets.at(t)
        out = {self.names[s]: v[s] for s in SIDES}
        out[self.names["com"]] = v["base" if self.com_through == "base" else "com"]
        if self.upper_body is not None:
            out[self.names["upper_body"]] = v["upper_body"]
        return out

    @property
    def end(self) -> float:
        """Controller time [s] at which the pattern has come to rest."""
        return self.begin + self.pattern.duration

    def schedule(self) -> ContactSchedule:
        """The contact schedule in controller time (for the balance check)."""
        return self.pattern.schedule().shifted(self.begin)

    def __repr__(self) -> str:
        return f"Walk({self.pattern!r}, begin={self.begin:g} s, upper_body={self.upper_body!r})"


__all__ = ["Walk", "TASK_NAMES"]
