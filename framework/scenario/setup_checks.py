"""Checks of a controller's set-up that find trouble before a run: priority levels with more
task rows than the robot has dofs (the tasks cannot all be met), task components no joint
can move at the start (a straight finger asked to move sideways), a floating robot
starting on tilted soles (it starts on its heels or toes) or facing away from +x (its world
targets and offsets then point elsewhere than the user reads them).

Each finding is a :class:`SetupWarning` (a ``UserWarning``); :func:`warn_setup` issues them,
the scenario set-up calls it.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.control.controller import Controller
    from actionframes.model.robot import Robot

#: A sole tilted more than this [rad] at the start is warned about (1 mm over a 10 cm sole).
MAX_SOLE_TILT = 0.01
#: A task row whose Jacobian's norm is below this [task unit per rad or m] cannot move.
STUCK_ROW = 1e-9
#: Soles whose mean forward (their bodies' x axes) is turned more than this [rad] from +x.
MAX_HEADING = np.pi / 4


class SetupWarning(UserWarning):
    """A set-up that is likely to fail, found before the run."""


@dataclass(frozen=True)
class OverconstrainedLevel:
    """A priority level whose tasks have more rows than the robot has controlled dofs.

    Attributes:
        priority: the level (0 the highest).
        rows: the number of task rows at that level.
        rank: the rank of their stacked Jacobian at the start (≤ dofs).
        dofs: the robot's controlled dofs.
        tasks: (name, rows) of the level's tasks, in stacking order.
    """

    priority: int
    rows: int
    rank: int
    dofs: int
    tasks: tuple[tuple[str, int], ...]

    def message(self) -> str:
        """One line naming the level's tasks and their rows."""
        names = ", ".join(f"{n} {r}" for n, r in self.tasks)
        return (
            f"priority level {self.priority} is over-constrained: {self.rows} task rows for {self.dofs} "
            f"controlled dofs (rank {self.rank}; rows: {names}): the tasks cannot all be met and fight each "
            f"other; drop rows (e.g. 'position' instead of 'pose' for point feet, 'components') or move tasks "
            f"to a lower priority"
        )


def overconstrained_levels(controller: Controller) -> tuple[OverconstrainedLevel, ...]:
    """The controller's priority levels whose active tasks (activation > 0 at the start) have
    more rows than the robot's controlled dofs, with the rank of their Jacobian at the
    controller's current q."""
    robot = controller.robot
    controlled = np.asarray(getattr(robot, "controlled", np.ones(robot.dof, dtype=bool)), dtype=bool)
    dofs = int(controlled.sum())
    kin = controller.kinematics
    levels: dict[int, list[str]] = {}
    for name in controller.tasks:
        if controller.activation(name) > 0.0:
            levels.setdefault(controller.priority(name), []).append(name)
    out = []
    for level in sorted(levels):
        names = levels[level]
        rows = [(n, int(controller.tasks[n].dim)) for n in names]
        total = sum(r for _, r in rows)
        if total <= dofs:
            continue
        J = np.vstack([np.asarray(controller.tasks[n].jacobian(kin), dtype=float)[:, controlled] for n in names])
        out.append(OverconstrainedLevel(level, total, int(np.linalg.matrix_rank(J)), dofs, tuple(rows)))
    return tuple(out)


def stuck_components(
    controller: Controller, targets: Mapping[str, Sequence[ArrayLike]] | None = None
) -> tuple[str, ...]:
    """One message per active task with components that no controlled joint moves at the
    controller's current q (their Jacobian rows are zero: a singular pose).

    Args:
        controller: the controller at its start q.
        targets: task name → the targets it will be given (its initial one and its
            schedule's, (dim,) each); given, only components some target moves from the
            start value are named (a straight arm asked to hold its tip is fine).
    """
    robot = controller.robot
    controlled = np.asarray(getattr(robot, "controlled", np.ones(robot.dof, dtype=bool)), dtype=bool)
    kin = controller.kinematics
    out = []
    for name, task in controller.tasks.items():
        if controller.activation(name) <= 0.0:
            continue
        J = np.asarray(task.jacobian(kin), dtype=float)[:, controlled]
        zero = np.array([np.linalg.norm(row) < STUCK_ROW for row in J])
        if targets is not None and zero.any():
            value = np.asarray(task.value(kin), dtype=float)
            moved = np.zeros(len(zero), dtype=bool)
            for target in targets.get(name, ()):
                moved |= np.abs(np.asarray(task.error(np.asarray(target, dtype=float), value), dtype=float)) > 1e-9
            zero &= moved
        stuck = [c for c, z in zip(task.component_names, zero) if z]
        if stuck:
            out.append(
                f"task {name!r} cannot move along {', '.join(map(str, stuck))} at the start: no joint moves "
                f"those components there (a singular pose, e.g. a straight arm or finger); bend its joints "
                f"in [robot.initial], or leave those components out ('components')"
            )
    return tuple(out)


def facing_away(robot: Robot, q: ArrayLike, limit: float = MAX_HEADING) -> str | None:
    """A message when the soles of a floating robot at q point their x axes (a foot's usual
    forward) more than ``limit`` [rad] away from the world's +x, or None."""
    if not robot.floating_base:
        return None
    from actionframes.model.placement import sole_tilts

    soles = [t.body for t in sole_tilts(robot, q)]
    if not soles:
        return None
    kin = robot.kinematics(q)
    forward = np.sum([kin.rotation(robot.body_index(b))[:2, 0] for b in soles], axis=0)
    if np.linalg.norm(forward) < 1e-9:
        return None
    heading = float(np.arctan2(forward[1], forward[0]))
    if abs(heading) <= limit:
        return None
    return (
        f"the robot faces {np.degrees(heading):.0f}° from +x at the start: its soles ({', '.join(soles)}) point "
        f"their x axes along ({np.cos(heading):.2f}, {np.sin(heading):.2f}); targets and offsets are in the world "
        f"frame, so +x is not its forward; turn it (an SRDF pose that turns its root, or [robot.initial] base_rz = "
        f"{-heading:.4f}) or give them in its direction"
    )


def tilted_soles(robot: Robot, q: ArrayLike, limit: float = MAX_SOLE_TILT) -> str | None:
    """A message naming the soles tilted more than ``limit`` [rad] at q (a floating robot
    on the floor), or None."""
    if not robot.floating_base:
        return None
    from actionframes.model.placement import sole_tilts

    tilted = [t for t in sole_tilts(robot, q) if t.tilt > limit]
    if not tilted:
        return None
    soles = ", ".join(f"{t.body} {t.tilt:.3f} rad" for t in tilted)
    return (
        f"the soles are not flat at the start ({soles}): the robot starts on an edge of its feet; level them "
        f"in the home pose (the ankles, e.g. [robot.initial]) or leave the base orientation to the placement"
    )


def warn_setup(
    controller: Controller,
    q0: ArrayLike | None = None,
    where: str = "",
    targets: Mapping[str, Sequence[ArrayLike]] | None = None,
) -> list[str]:
    """Issue a :class:`SetupWarning` for every finding of the checks above (the sole checks at
    ``q0`` when given, the stuck components when ``targets`` are, see
    :func:`stuck_components`); returns their messages."""
    messages = [lv.message() for lv in overconstrained_levels(controller)]
    if targets is not None:
        messages.extend(stuck_components(controller, targets))
    if q0 is not None:
        for found in (tilted_soles(controller.robot, q0), facing_away(controller.robot, q0)):
            if found is not None:
                messages.append(found)
    for m in messages:
        warnings.warn(SetupWarning(f"{where}: {m}" if where else m), stacklevel=2)
    return messages


__all__ = [
    "SetupWarning",
    "OverconstrainedLevel",
    "overconstrained_levels",
    "stuck_components",
    "facing_away",
    "tilted_soles",
    "warn_setup",
    "MAX_SOLE_TILT",
    "STUCK_ROW",
    "MAX_HEADING",
]
