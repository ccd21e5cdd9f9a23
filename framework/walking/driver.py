"""The walk driver: the pattern's feet, COM and heading as the whole-body controller's targets, tick by tick.

``Walk(controller, pattern)`` adds four tasks at priority 0 (the highest): the two feet's
poses, the COM and the upper body's orientation; before each
``controller.step(dt)`` call ``walk.update(t + dt)`` with the time the tick ends at (the
controller tracks the commanded target of the tick's end). Everything else (a gaze, a
hand) goes at priority ≥ 1: it moves in the null space of the walk.

The COM is steered through the floating base (``com_through="base"``, the default): the
root body's position task gets the target p_root(q) + c*(t) − c(q) each tick, so the legs
carry the COM and the arms and head stay free for the tasks below; a COM task at
priority 0 (``com_through="com"``) would swing the arms to move the COM.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..errors import ParameterError
from ..parameters import number
from ..spatial import matrix_to_xyz_euler, rot_z
from .footsteps import SIDES
from .pattern import WalkPattern
from .schedule import ContactSchedule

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

    def __init__(self, controller, pattern: WalkPattern, *, upper_body: str | None = None, begin: float = 0.0,
                 names: dict[str, str] | None = None, com_through: str = "base"):
        from ..plugins.tasks.com import ComTask
        from ..plugins.tasks.euler import EulerTask
        from ..plugins.tasks.pose import PoseTask
        from ..plugins.tasks.position import PositionTask

        self.controller, self.pattern = controller, pattern
        self.begin = number(begin, "begin", "Walk", low=0.0, unit="s")
        self.names = dict(TASK_NAMES if names is None else names)
        robot = controller.robot
        for role, name in self.names.items():
            if name in controller.tasks:
                raise ParameterError(f"Walk: a task named {name!r} exists already (the walk's {role} task)")
        for side in SIDES:
            controller.add_task(self.names[side], PoseTask(robot, effector=pattern.feet.bodies[side]), priority=0)
        if com_through not in ("base", "com"):
            raise ParameterError(f"Walk: com_through must be 'base' or 'com', got {com_through!r}")
        self.com_through = com_through
        self._root = robot.bodies[0].name
        if com_through == "base":
            controller.add_task(self.names["com"], PositionTask(robot, effector=self._root), priority=0)
        else:
            controller.add_task(self.names["com"], ComTask(robot, components="xyz"), priority=0)
        self.upper_body = upper_body
        if upper_body is not None:
            controller.add_task(self.names["upper_body"], EulerTask(robot, effector=upper_body), priority=0)
            R0 = np.asarray(controller.kinematics.rotation(upper_body))
            self._heading0 = pattern.at(0.0).heading
            self._upper_tilt = rot_z(-self._heading0) @ R0  # kept; the heading follows the feet
        self._pose = np.zeros(6)
        self.update(controller.t)

    def targets_at(self, t: float) -> dict[str, NDArray[np.float64]]:
        """The tasks' targets at controller time t [s], by task name."""
        s = self.pattern.at(t - self.begin)
        out = {}
        for side in SIDES:
            p, R = s.feet[side]
            out[self.names[side]] = np.concatenate([p, matrix_to_xyz_euler(R)])
        if self.com_through == "base":
            kin = self.controller.kinematics
            out[self.names["com"]] = np.asarray(kin.position(self._root)) + s.com - np.asarray(kin.com())
        else:
            out[self.names["com"]] = s.com
        if self.upper_body is not None:
            out[self.names["upper_body"]] = matrix_to_xyz_euler(rot_z(s.heading) @ self._upper_tilt)
        return out

    def update(self, t: float) -> None:
        """Set the targets for controller time t [s] (the end of the coming tick)."""
        for name, target in self.targets_at(t).items():
            self.controller.set_target(name, target)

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
