"""Goals: every controlled task reaches the targets it was given.

A task is judged at each of its goal deadlines: a scheduled target by the end of its move
(the entry's ``duration``, or the trajectory's own duration for it) plus a settling time,
unless the next target comes first; and at the end of the run against the goal then in
force. Judged is the error toward the goal (for an interval component the distance
outside the interval), split by unit: the norm of the length components [m] against the
position tolerance, the norm of the angle components [rad] against the angle tolerance.
With physics the error is that of the simulated state (PyBullet's q, the task's value
measured there), and the controller's own error is reported beside it; without physics
it is the controller's. Tasks that only record a value (activation 0, never blended in),
velocity-level tasks (their target is a rate) and instants where a task's activation is
0 are not judged.

The runner knows the tasks and their schedules: it calls :meth:`GoalsValidator.judge` at
each deadline; ``update`` records nothing.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from actionframes.errors import ParameterError
from actionframes.parameters import number
from actionframes.physics.validators.base import Validator, Verdict

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.descriptors.task import Task
    from actionframes.physics.simulation import Simulation

#: Default tolerance of the length components [m] (the norm of their error).
POSITION_TOLERANCE = 0.01
#: Default tolerance of the angle components [rad] (about 1.1°).
ANGLE_TOLERANCE = 0.02
#: Default time [s] a task has after the end of its move to settle on the goal.
SETTLING_TIME = 0.5
#: The units a component can have.
UNITS = ("m", "rad")

_LENGTH_NAMES = frozenset(("x", "y", "z", "d", "distance", "height"))
_ANGLE_NAMES = frozenset(("a", "b", "c", "angle", "theta", "phi", "roll", "pitch", "yaw", "rx", "ry", "rz"))


def component_units(task: Task) -> tuple[str, ...]:
    """The unit of each component of a task: ``"m"`` or ``"rad"``.

    A task may declare them (a ``component_units`` attribute, one of :data:`UNITS` per
    component); a joint task's components take their joints' types (prismatic: m); other
    components are known by name (x y z d: m; a b c, angle, theta, phi, roll, pitch, yaw:
    rad) and any other name counts as a length.

    Raises:
        ParameterError: a declared ``component_units`` of the wrong length or with an
            unknown unit.
    """
    declared = getattr(task, "component_units", None)
    if declared is not None:
        units = tuple(declared)
        if len(units) != task.dim or any(u not in UNITS for u in units):
            raise ParameterError(
                f"{type(task).__name__}.component_units must give one of {', '.join(UNITS)} per "
                f"component ({task.dim}), got {declared!r}"
            )
        return units
    joints = getattr(task, "joints", None)
    robot = task.robot
    if isinstance(joints, tuple) and len(joints) == task.dim and all(j in robot.joint_names for j in joints):
        return tuple("m" if robot.joints[robot.joint_index(j)].type == "prismatic" else "rad" for j in joints)
    return tuple("rad" if n.lower() in _ANGLE_NAMES else "m" for n in task.component_names)


@dataclass(frozen=True)
class GoalTolerance:
    """How closely and how soon a task must reach its goals.

    Attributes:
        position: [m] largest norm of the error of its length components.
        angle: [rad] largest norm of the error of its angle components.
        settling_time: [s] after the end of a move before the goal is judged.
    """

    position: float = POSITION_TOLERANCE
    angle: float = ANGLE_TOLERANCE
    settling_time: float = SETTLING_TIME

    def of(self, unit: str) -> float:
        """The tolerance of the components of ``unit`` (``"m"`` or ``"rad"``)."""
        return self.position if unit == "m" else self.angle


#: The keys a task's ``goal`` table (and ``[validators] goals``) may give, by GoalTolerance field.
TOLERANCE_KEYS = {"position_tolerance": "position", "angle_tolerance": "angle", "settling_time": "settling_time"}


def _length(x: float, unit: str) -> str:
    return f"{x * 1000:.1f} mm" if unit == "m" else f"{x:.4f} rad"


class GoalsValidator(Validator):
    """Whether the controlled tasks reached their goals (see the module docstring).

    Args:
        position_tolerance: [m] default tolerance of length components (norm). Default 0.01.
        angle_tolerance: [rad] default tolerance of angle components (norm). Default 0.02.
        settling_time: [s] after a move's end before its goal is judged. Default 0.5.

    A task's own ``goal`` table in a scenario overrides these for that task.
    """

    name = "goals"

    def __init__(
        self,
        *,
        position_tolerance: float = POSITION_TOLERANCE,
        angle_tolerance: float = ANGLE_TOLERANCE,
        settling_time: float = SETTLING_TIME,
    ):
        owner = "goals validator"
        self.tolerance = GoalTolerance(
            number(position_tolerance, "position_tolerance", owner, low=0.0, open_low=True, unit="m"),
            number(angle_tolerance, "angle_tolerance", owner, low=0.0, open_low=True, unit="rad"),
            number(settling_time, "settling_time", owner, low=0.0, unit="s"),
        )
        self._judgements: list[dict[str, Any]] = []
        self._not_judged: dict[str, str] = {}
        self._tasks: list[str] = []
        self.physics = False

    def __repr__(self) -> str:
        t = self.tolerance
        return (
            f"GoalsValidator(position_tolerance={t.position}, angle_tolerance={t.angle}, "
            f"settling_time={t.settling_time})"
        )

    def start(self, sim: Simulation | None) -> None:
        """Judge the simulated state (a simulation) or the controller's (None)."""
        self.physics = sim is not None
        self._judgements = []
        self._not_judged = {}
        self._tasks = []

    def update(self, sim: Simulation, t: float) -> None:
        """Nothing: the runner calls :meth:`judge` at the deadlines."""

    def watch(self, task: str) -> None:
        """Name a task that is judged."""
        if task not in self._tasks:
            self._tasks.append(task)

    def skip(self, task: str, reason: str) -> None:
        """Name a task, or one of its goals, that is not judged and why (for the report)."""
        self._not_judged[task] = reason

    def judge(
        self,
        task: str,
        goal: str,
        t: float,
        units: Sequence[str],
        tolerance: GoalTolerance,
        error: NDArray[np.float64],
        controller_error: NDArray[np.float64],
    ) -> None:
        """Judge one goal of one task.

        Args:
            task: its name; goal: which target (``"target"``, ``"schedule[2]"``, ``"final"``).
            t: [s] the time judged.
            units: the unit of each component (:func:`component_units`).
            tolerance: the task's tolerances.
            error: (dim,) the error toward the goal judged (the simulation's with physics),
                interval components as their distance outside the interval.
            controller_error: (dim,) the controller's error toward the same goal.
        """
        self.watch(task)
        u = np.asarray(units)
        for unit in UNITS:
            mask = u == unit
            if not mask.any():
                continue
            e = float(np.linalg.norm(error[mask]))
            ce = float(np.linalg.norm(controller_error[mask]))
            tol = tolerance.of(unit)
            self._judgements.append(
                {
                    "task": task,
                    "goal": goal,
                    "time": float(t),
                    "unit": unit,
                    "error": e,
                    "tolerance": tol,
                    "controller_error": ce,
                    "source": "physics" if self.physics else "controller",
                    "passed": bool(e <= tol),
                }
            )

    def verdict(self) -> Verdict:
        js = self._judgements
        worst = max(js, key=lambda j: j["error"] / j["tolerance"]) if js else None
        per_task: dict[str, dict[str, Any]] = {}
        for j in js:
            held = per_task.get(j["task"])
            if held is None or j["error"] / j["tolerance"] > held["error"] / held["tolerance"]:
                per_task[j["task"]] = j
        failures = []
        for name, j in per_task.items():
            if not j["passed"]:
                extra = f"; controller {_length(j['controller_error'], j['unit'])}" if self.physics else ""
                failures.append(
                    f"task {name!r} missed its goal ({j['goal']}) at t={j['time']:.3f} s: "
                    f"{'position' if j['unit'] == 'm' else 'angle'} error "
                    f"{_length(j['error'], j['unit'])} > {_length(j['tolerance'], j['unit'])} "
                    f"({j['source']}{extra})"
                )
        figures = {
            "judged": len(js),
            "tasks": list(self._tasks),
            "source": "physics" if self.physics else "controller",
            "worst": dict(worst) if worst is not None else None,
            "worst_by_task": {n: dict(j) for n, j in per_task.items()},
            "not_judged": dict(self._not_judged),
            "failed_tasks": [n for n, j in per_task.items() if not j["passed"]],
            "thresholds": {
                "position_tolerance": self.tolerance.position,
                "angle_tolerance": self.tolerance.angle,
                "settling_time": self.tolerance.settling_time,
            },
            "judgements": [dict(j) for j in js],
        }
        return Verdict(self.name, not failures, figures, {}, tuple(failures))


def goal_error(
    task: Task, goal: NDArray[np.float64], value: NDArray[np.float64], half: NDArray[np.float64] | None
) -> NDArray[np.float64]:
    """The error (dim,) toward a goal; an interval component's distance outside it."""
    e = np.asarray(task.error(goal, value), dtype=float)
    return e if half is None else np.sign(e) * np.maximum(np.abs(e) - half, 0.0)


__all__ = [
    "GoalsValidator",
    "GoalTolerance",
    "component_units",
    "goal_error",
    "POSITION_TOLERANCE",
    "ANGLE_TOLERANCE",
    "SETTLING_TIME",
    "UNITS",
    "TOLERANCE_KEYS",
]
