"""When a scenario's tasks are judged by the goals check, and on which state.

Each target a task is given (its initial ``target``, each schedule entry with a target)
starts a move; the move's goal is due at its start + its duration (the entry's
``duration``, else the trajectory's own for it: 0 for a step, 3τ for the attractor, the
minimum-jerk default, the approach's length-derived time, ruckig's profile) + the
settling time. A goal is judged at the first tick ending at or after it is due, unless
the task's next target comes first (then it is superseded and listed as such); every
watched task is judged at the end of the run against the goal then in force. A task is
judged only while its activation is above 0.
"""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING, Any

import numpy as np

from actionframes.control.trajectory import move_duration
from actionframes.physics.validators.goals import (
    TOLERANCE_KEYS,
    GoalsValidator,
    GoalTolerance,
    component_units,
    goal_error,
)
from actionframes.report.figures import record_only_tasks

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.scenario.definition import Built, Scenario


class GoalWatch:
    """Feeds a :class:`GoalsValidator` from the run: call :meth:`moved` when a target event
    was applied, :meth:`after_tick` after each tick (and its physics steps).

    Args:
        scenario: the scenario; built: what it built (before the first tick).
        goals: the validator (started).
        dt: [s] the control tick.
    """

    def __init__(self, scenario: Scenario, built: Built, goals: GoalsValidator, dt: float):
        self.goals = goals
        self.dt = dt
        self.robot = built.robot
        self._specs = {s.name: s for s in scenario.tasks}
        self._tasks: dict[str, Any] = {}
        self._units: dict[str, tuple[str, ...]] = {}
        self._tolerance: dict[str, GoalTolerance] = {}
        self._due: dict[str, tuple[float, str]] = {}  # task → (time due [s], which goal)
        self._last: dict[str, str] = {}  # task → its last move's goal
        self._schedule: dict[str, tuple] = {}  # task → its waypoints after the start, as built
        recorded = record_only_tasks(scenario)
        controller = built.controller
        for spec in scenario.tasks:
            task = built.tasks[spec.name][0]
            if spec.name in recorded:
                goals.skip(spec.name, "records a value only (activation 0, never blended in)")
            elif spec.goal is None:
                goals.skip(spec.name, "goal = false")
            elif task.velocity_level:
                goals.skip(spec.name, "a velocity-level task (its target is a rate)")
            else:
                self._tasks[spec.name] = task
                self._units[spec.name] = component_units(task)
                self._tolerance[spec.name] = dataclasses.replace(
                    goals.tolerance, **{TOLERANCE_KEYS[k]: v for k, v in spec.goal.items()}
                )
                goals.watch(spec.name)
                later = built.tasks[spec.name][1]  # the later waypoints, offsets resolved
                self._schedule[spec.name] = later
                if spec.target is not None or spec.offset is not None or len(spec.schedule) > len(later):
                    self._start(spec.name, "target", 0.0, None, controller)
                else:  # it holds its value: judged at the end
                    self._last[spec.name] = "hold"

    def _start(self, name: str, label: str, t: float, duration: float | None, controller: Any) -> None:
        from actionframes.scenario.definition import task_generator

        start, goal = controller.targets[name], controller.goals[name]
        T = move_duration(task_generator(self._specs[name], self._tasks[name]), duration, start, goal)
        self._due[name] = (t + T + self._tolerance[name].settling_time, label)
        self._last[name] = label

    def moved(self, event: tuple, t: float, controller: Any) -> None:
        """A target event was applied at ``t`` [s] (an activation alone starts no move)."""
        _, _, _, name, waypoint = event
        if name not in self._tasks or waypoint.target is None:
            return
        due = self._due.get(name)
        if due is not None and due[0] > t + 1e-9:
            self.goals.skip(f"{name} {due[1]}", f"superseded at t={t:g} s before it was due (t={due[0]:g} s)")
        later = self._schedule[name]  # numbered as in the scenario (a first entry at t=0 may be the start)
        k = later.index(waypoint) + len(self._specs[name].schedule) - len(later)
        self._start(name, f"schedule[{k}]", t, waypoint.duration, controller)

    def after_tick(self, tick: int, last: bool, controller: Any, sim: Any) -> None:
        """Judge the goals due by the end of this tick (all of them on the last tick)."""
        t = (tick + 1) * self.dt
        names = list(self._tasks) if last else [n for n, (due, _) in self._due.items() if due <= t + 1e-9]
        if not names:
            return
        kin_c = controller.kinematics
        kin_s = self.robot.kinematics(sim.state().q) if sim is not None else None
        goals = controller.goals
        for name in names:
            label = self._due.pop(name)[1] if name in self._due else self._last[name]
            if last:
                label = "final" if label in ("hold", "target") else f"final, {label}"
            if controller.activation(name) <= 0.0:
                self.goals.skip(f"{name} {label}", f"activation 0 at t={t:g} s")
                continue
            task = self._tasks[name]
            goal, half = goals[name], controller.interval(name)
            ec = _finite(goal_error(task, goal, np.asarray(task.value(kin_c), dtype=float), half))
            es = (
                ec
                if kin_s is None
                else _finite(goal_error(task, goal, np.asarray(task.value(kin_s), dtype=float), half))
            )
            self.goals.judge(name, label, t, self._units[name], self._tolerance[name], es, ec)


def _finite(e: np.ndarray) -> np.ndarray:
    """Non-finite entries as infinity: a NaN never passes."""
    return np.where(np.isfinite(e), e, math.inf)


__all__ = ["GoalWatch"]
