"""The whole-body controller: tasks, criteria, targets and one control tick (docs/design.md §3).

One :meth:`Controller.step` computes the Kinematics of the current q **once**; every
task reads its value x, Jacobian J and error Δe = error(x_c(t + Δt), x) from it, where
x_c is the commanded target its trajectory generator produces for the end of the tick;
every criterion gives H and ∂H/∂q from it; the :class:`~actionframes.control.solver.Solver`
turns the stacked rows into a joint step Δq (paper eq. 4) that respects the joint
limits; q is integrated and the tick's record returned::

    from actionframes.plugins.tasks.pose import PoseTask
    from actionframes.plugins.tasks.position import PositionTask
    from actionframes.plugins.criteria.joint_limits import JointLimits

    robot = actionframes.load_robot("humanoid")
    ctrl = Controller(robot)
    ctrl.add_task("l_foot", PoseTask(robot, effector="l_sole"))  # hold the current pose
    ctrl.add_task("r_foot", PoseTask(robot, effector="r_sole"))
    ctrl.add_task("hand", PositionTask(robot, effector="r_hand_tip"), target=(0.3, -0.2, 0.7),
                  trajectory=LinearAttractor(tau=0.3))
    ctrl.add_criterion(JointLimits(robot), alpha=2.0)
    record = ctrl.run(3.0, 0.01)  # or: result = ctrl.step(0.01), tick by tick

Per tick and task, the requested motion is Δx = gain·Δe (gain in (0, 1]: the fraction of
the error corrected per tick); velocity-level tasks (momentum) request Δx = x_c·Δt.
Activations a ∈ [0, 1] blend tasks in and out continuously (see the solver); a task at
a = 0 costs nothing but its value and error.

Priorities: ``add_task(..., priority=k)`` (0, the default, is the highest) stacks the
rows level by level; each level moves only in the null space of the levels above (the
solver's ``levels``). Intervals: a target component ``[lo, hi]`` gives, with h the half
width and e the error toward the centre, Δe = sign(e)·max(|e| − h, 0), and a row
activation that is 1 outside and at the bounds and falls (smoothstep) to 0 over
``INTERVAL_BLEND``·h inside them (:func:`interval_error`), so the row pulls only outside
and leaves its freedom to the others inside.

All of this after the Kinematics is one compiled call (:mod:`actionframes.control._tick`): the
tasks on the descriptor algebra are computed there; the others (a third party's
``value``/``jacobian``/``error``, a velocity-level task), the frames without a compiled
form and the criteria without one are evaluated in Python and their rows and gradients
passed in, while the errors' intervals, gains, weights, activations, priority levels, the
solve, the limits and the integration stay in the call for every row
(:meth:`Controller.evaluated_in_python` lists what is evaluated in Python, and why). The
tick task by task is the reference it is tested against
(:meth:`Controller.step_task_by_task`); a solver whose class overrides the solve
gets that tick, with its own solve.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from actionframes.control._plan import DescriptorPlan
from actionframes.control._tick import INTERVAL_BLEND, IO_FINITE, CompiledTick, interval_error, weighted_gradient
from actionframes.control.min_distance import MIN_DISTANCE_TOLERANCE, keep_min_distances, stacked_rows
from actionframes.control.records import CriterionRecords, PackedSolveResult, PackedStepResult, Recording, StepResult
from actionframes.control.solver import Solver, SolveResult, level_ends
from actionframes.control.trajectory import Schedule, TargetGenerator, make_generator
from actionframes.descriptors.criterion import Criterion, CriterionValue
from actionframes.descriptors.task import Task
from actionframes.errors import ConfigurationError, ParameterError, UnknownNameError
from actionframes.model.kinematics import Kinematics
from actionframes.parameters import number, read_only
from actionframes.spatial import matrix_to_xyz_euler, rpy_to_matrix

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.model.robot import Robot

#: the dtype of float arrays (numpy's own, one object: ``a.dtype is _FLOAT`` is the cheap test)
_FLOAT = np.dtype(np.float64)


@dataclass
class _TaskSlot:
    name: str
    task: Task
    gain: float
    generator: TargetGenerator
    activation: float
    ramp: tuple[float, float, float, float] | None = None  # (a0, a1, t0, t1)
    unit_weight: bool = True
    priority: int = 0
    half: NDArray[np.float64] | None = None  # half widths of interval targets (0: a plain component)

    def activation_at(self, t: float) -> float:
        if self.ramp is None:
            return self.activation
        a0, a1, t0, t1 = self.ramp
        if t >= t1:
            self.activation = a1
            self.ramp = None
            return a1
        s = (t - t0) / (t1 - t0) if t1 > t0 else 1.0
        s = min(max(s, 0.0), 1.0)
        s = s * s * (3.0 - 2.0 * s)  # smoothstep: C¹ in time
        return a0 + (a1 - a0) * s


@dataclass
class _CriterionSlot:
    name: str
    criterion: Criterion
    alpha: float


class Controller:
    """Whole-body controller over one robot (with its objects).

    Args:
        robot: the kinematic tree.
        solver: the :class:`~actionframes.control.solver.Solver` (default: ``Solver(robot)``).
        q0: initial joint vector (dof,) inside the joint limits (default: the home pose).
    """

    def __init__(self, robot: Robot, *, solver: Solver | None = None, q0: ArrayLike | None = None):
        self.robot = robot
        self.solver = Solver(robot) if solver is None else solver
        if self.solver.robot is not robot:
            raise ParameterError("Controller: the solver was made for another robot")
        self._q = self._check_q(robot.q_home if q0 is None else q0, "q0")
        self._qd = np.zeros(robot.dof)
        self._kin: Kinematics | None = None
        # (q, its forward pass) made by the last compiled tick, for the next Kinematics
        self._forward_pass: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None
        self._t = 0.0
        self._tasks: dict[str, _TaskSlot] = {}
        self._plan: DescriptorPlan | None = None
        self._plan_stale = True  # rebuilt when the set of tasks changes
        self._compiled: CompiledTick | None = None  # the compiled tick (actionframes.control._tick), when it applies
        self._tick_stale = True  # rebuilt when the tasks, their intervals or the criteria change
        self._halves_view: Mapping[str, NDArray[np.float64]] | None = None
        self._task_view: Mapping[str, Task] = MappingProxyType({})
        self._criteria: dict[str, _CriterionSlot] = {}
        self._bounding: list[Criterion] = []  # the criteria that give minimum-distance rows
        self._order: list[_TaskSlot] = []
        self._no_rows = np.zeros((0, robot.dof))

    # -- state -------------------------------------------------------------------------------
    def _check_q(self, q: ArrayLike, name: str) -> NDArray[np.float64]:
        q = np.array(self.robot.check_q(q, name), dtype=float)
        r = self.robot
        out = (q < r.q_min - 1e-9) | (q > r.q_max + 1e-9)
        if np.any(out):
            bad = [
                f"{r.joints[i].name}={q[i]:.6g} not in [{r.q_min[i]:.6g}, {r.q_max[i]:.6g}]"
                for i in np.flatnonzero(out)[:5]
            ]
            raise ConfigurationError(f"Controller: {name} is outside the joint limits: {', '.join(bad)}")
        return np.clip(q, r.q_min, r.q_max)

    @property
    def q(self) -> NDArray[np.float64]:
        """The current joint vector (dof,), a read-only copy."""
        return read_only(self._q.copy())

    @property
    def qd(self) -> NDArray[np.float64]:
        """The joint velocities of the last tick (dof,), a read-only copy."""
        return read_only(self._qd.copy())

    @property
    def t(self) -> float:
        """Controller time [s]."""
        return self._t

    def _grow(self) -> None:
        """Objects were added to the robot: their new dofs (at the end of q) start at their
        home values, at rest."""
        r = self.robot
        old = self._q.size
        self._q = np.concatenate([self._q, r.q_home[old:]])
        self._qd = np.concatenate([self._qd, np.zeros(r.dof - old)])
        self._no_rows = np.zeros((0, r.dof))
        self._kin = None

    @property
    def kinematics(self) -> Kinematics:
        """The Kinematics of the current q (and last q̇), computed once and shared; in the
        ``base_velocity="body"`` convention (a floating body's rotational columns and q̇
        entries are its body-frame angular velocity, see :class:`Kinematics`)."""
        if self._q.size != self.robot.dof:
            self._grow()
        if self._kin is None:
            done = self._forward_pass
            if done is not None and done[0] is self._q:  # q is the last tick's (never changed in place)
                self._kin = Kinematics.of_forward_pass(self.robot, self._q, self._qd, "body", done[1])
            else:
                self._kin = Kinematics.of_checked(self.robot, self._q, self._qd, "body")
        return self._kin

    @property
    def targets(self) -> Mapping[str, NDArray[np.float64]]:
        """Task name → the current commanded target x_c (read-only copies)."""
        return MappingProxyType({n: read_only(s.generator.value.copy()) for n, s in self._tasks.items()})

    @property
    def goals(self) -> Mapping[str, NDArray[np.float64]]:
        """Task name → the goal its trajectory moves to (read-only copies)."""
        return MappingProxyType({n: read_only(s.generator.goal.copy()) for n, s in self._tasks.items()})

    @property
    def tasks(self) -> Mapping[str, Task]:
        """Task name → task, in stacking order."""
        return self._task_view

    @property
    def criteria(self) -> Mapping[str, Criterion]:
        """Criterion name → criterion."""
        return MappingProxyType({n: s.criterion for n, s in self._criteria.items()})

    @property
    def compiled(self) -> bool:
        """True when a tick runs as one compiled call (:mod:`actionframes.control._tick`): always,
        unless the solver's class overrides :meth:`Solver.solve` or its internal solve (the
        call runs :class:`Solver`'s own numerics), when the tick is evaluated task by task
        in Python (:meth:`Controller.step_task_by_task`) and the solver's own solve
        is called with the stacked rows. What the call does not compute itself is
        evaluated in Python and passed in: :meth:`evaluated_in_python` says what and why."""
        self._refresh()
        return self._compiled is not None

    def evaluated_in_python(self) -> dict[str, dict[str, str]]:
        """What each tick evaluates in Python rather than in the compiled call, and why.

        Returns:
            ``{"tasks": {name: why}, "frames": {frame: why}, "criteria": {name: why}}``. Each
            entry costs its own Python calls per tick (a task's ``value``, ``jacobian``,
            ``error``; a frame's blocks; a criterion's ``evaluate``), and any entry makes the
            tick compute the Kinematics in Python too (a few µs); everything else of the
            tick (errors, intervals, weights, stacking, priorities, the solve, the limits,
            the integration) stays compiled for every row. With a solver whose class
            overrides the solve, everything is (``"tick"``).
        """
        self._refresh()
        ct = self._compiled
        if ct is None:
            why = f"the solver's class {type(self.solver).__name__} overrides the solve: the tick is task by task"
            return {
                "tasks": {n: why for n in self._tasks},
                "frames": {},
                "criteria": {n: why for n in self._criteria},
                "tick": {"tick": why},
            }
        tasks = dict(ct.task_reasons)
        frames = {repr(f): "a derived frame without a compiled form (DerivedFrame.form)" for f in ct.frames_in_python}
        return {"tasks": tasks, "frames": frames, "criteria": dict(ct.reasons)}

    def explain(self) -> str:
        """:meth:`evaluated_in_python` as text, a line each (or a line saying that
        everything is compiled)."""
        parts = self.evaluated_in_python()
        if "tick" in parts:
            return f"the tick is evaluated task by task in Python: {parts['tick']['tick']}"
        lines = [
            f"{what[:-1]} {name!r}: in Python, {why}"
            for what in ("tasks", "frames", "criteria")
            for name, why in parts[what].items()
        ]
        return "\n".join(lines) if lines else "every task, frame and criterion is in the compiled tick"

    def activation(self, name: str) -> float:
        """The current activation of a task."""
        return self._slot(name).activation_at(self._t)

    def set_q(self, q: ArrayLike) -> None:
        """Jump to a configuration (inside the limits); q̇ is reset to zero."""
        self._q = self._check_q(q, "q")
        self._qd = np.zeros(self.robot.dof)
        self._kin = None

    # -- tasks ---------------------------------------------------------------------------------
    def _slot(self, name: str) -> _TaskSlot:
        try:
            return self._tasks[name]
        except KeyError:
            raise UnknownNameError("task", name, self._tasks, where="this controller") from None

    def add_task(
        self,
        name: str,
        task: Task,
        *,
        target: ArrayLike | None = None,
        trajectory: str | TargetGenerator | None = None,
        activation: float = 1.0,
        gain: float = 1.0,
        priority: int = 0,
    ) -> None:
        """Add a task descriptor under a unique name.

        Args:
            name: unique name (used in results).
            task: the descriptor, defined on this controller's robot.
            target: goal x* (dim,); default the task's own ``target``, else its current value.
                A component may be an interval ``[lo, hi]`` (``target=([-0.03, 0.03], 0.0,
                0.8)``, or a (dim, 2) array of bounds): it pulls only while outside it (see
                the module docstring); its trajectory moves the interval's centre.
            trajectory: how the commanded target moves to the goal: a generator, a kind
                name (``"step"``, ``"attractor"``, ``"min_jerk"``, ``"jerk"``) or None (step).
                A :class:`~actionframes.control.trajectory.Schedule` brings its own targets (its
                times count from now); ``target`` must then be None.
            activation: a ∈ [0, 1].
            gain: fraction (0, 1] of the error corrected per tick.
            priority: level of a strict hierarchy, an integer >= 0 (0, the default, is the
                highest): each level moves only in the null space of the levels above it
                (see :mod:`actionframes.control.solver`); tasks of one level share it by weight.
        """
        if not isinstance(name, str) or not name:
            raise ParameterError(f"Controller.add_task: name must be a non-empty string, got {name!r}")
        if name in self._tasks:
            raise ParameterError(f"Controller.add_task: a task named {name!r} exists already")
        if not isinstance(task, Task):
            raise ParameterError(f"Controller.add_task: task {name!r} must be a Task, got {type(task).__name__}")
        if task.robot is not self.robot:
            raise ParameterError(f"Controller.add_task: task {name!r} was made for another robot")
        a = number(activation, f"activation of task {name!r}", "Controller", low=0.0, high=1.0)
        k = number(gain, f"gain of task {name!r}", "Controller", low=0.0, high=1.0, open_low=True)
        level = _priority(priority, name)
        gen = make_generator(trajectory)
        gen.periodic = self._periodic(task)
        gen.reset(self._current_value(task))
        half = self._aim(gen, task, target, name, None)
        self._tasks[name] = _TaskSlot(
            name, task, k, gen, a, unit_weight=bool(np.all(task.weight == 1.0)), priority=level, half=half
        )
        self._restack()

    def _restack(self) -> None:
        """The tasks in stacking order: by priority (highest first), then as added."""
        self._order = sorted(self._tasks.values(), key=lambda s: s.priority)
        self._task_view = MappingProxyType({n: s.task for n, s in self._tasks.items()})
        self._plan_stale = True
        self._halves_view = None

    @property
    def _halves(self) -> Mapping[str, NDArray[np.float64]]:
        """Task name → the half widths of its interval target, for the tasks that have one
        (made again when the tasks or their targets change)."""
        if self._halves_view is None:
            self._halves_view = MappingProxyType({n: s.half for n, s in self._tasks.items() if s.half is not None})
        return self._halves_view

    def interval(self, name: str) -> NDArray[np.float64] | None:
        """The half widths (dim,) of a task's interval target (0 for plain components), or
        None when its target has no interval."""
        h = self._slot(name).half
        return None if h is None else read_only(h.copy())

    def priority(self, name: str) -> int:
        """The priority level of a task (0 is the highest)."""
        return self._slot(name).priority

    def set_priority(self, name: str, priority: int) -> None:
        """Move a task to another priority level (an integer >= 0; 0 is the highest)."""
        slot = self._slot(name)
        slot.priority = _priority(priority, name)
        self._restack()

    def remove_task(self, name: str) -> None:
        """Remove a task (to fade it out first, ramp its activation to 0)."""
        self._slot(name)
        del self._tasks[name]
        self._restack()

    def _periodic(self, task: Task) -> NDArray[np.bool_] | None:
        """The task's angle components: those whose error ignores a turn of 2π (None: none)."""
        if task.velocity_level:
            return None
        x = np.array(task.value(self.kinematics), dtype=float)
        turns = x + 2 * math.pi * np.eye(task.dim)
        p = np.array([np.all(np.abs(task.error(t, x)) < 1e-9) for t in turns])
        return p if p.any() else None

    def _current_value(self, task: Task) -> NDArray[np.float64]:
        if task.velocity_level:
            return np.zeros(task.dim) if task.target is None else np.array(task.target, dtype=float)
        return np.array(task.value(self.kinematics), dtype=float)

    def _goal(
        self, task: Task, target: ArrayLike | None, name: str
    ) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
        """The goal (the centres of interval components) and the half widths (None: no interval)."""
        if target is None:
            if task.target is not None:
                return np.array(task.target, dtype=float), None
            return self._current_value(task), None
        centre, half = _split_target(task, target, name)
        if half is not None and task.velocity_level:
            raise ParameterError(
                f"Controller: task {name!r} is a velocity-level task; its target cannot be an interval"
            )
        try:
            return task.check_vector(f"target of task {name!r}", centre), half
        except ParameterError as exc:
            raise ParameterError(f"Controller: {exc}") from None

    def set_target(
        self,
        name: str,
        target: ArrayLike | None = None,
        *,
        duration: float | None = None,
        trajectory: str | TargetGenerator | None = None,
    ) -> None:
        """Give a task a new goal (or a schedule of goals).

        Args:
            name: the task.
            target: the goal x* (dim,); None only with a ``Schedule`` trajectory.
            duration: [s] for generators that take one (minimum-jerk duration, ruckig's
                minimum duration, attractor τ = duration/3); None: the generator's default.
            trajectory: switch to another generator (kind name or instance), started from
                the current commanded target and its velocity; a
                :class:`~actionframes.control.trajectory.Schedule` starts now.
        """
        slot = self._slot(name)
        if target is None and not isinstance(trajectory, Schedule):
            raise ParameterError(f"Controller.set_target: give a target for task {name!r} (or a Schedule trajectory)")
        gen = slot.generator
        half = slot.half
        if trajectory is None:  # a new goal for the current generator (it ends a running Schedule)
            goal, slot.half = self._goal(slot.task, target, name)
            gen.set_goal(goal, duration)
        else:
            gen = make_generator(trajectory)
            gen.periodic = slot.generator.periodic
            gen.reset(slot.generator.value, slot.generator.velocity)
            slot.half = self._aim(gen, slot.task, target, name, duration)
            slot.generator = gen
        if not (half is slot.half or (half is not None and slot.half is not None and np.array_equal(half, slot.half))):
            self._tick_stale = True  # the intervals changed
            self._halves_view = None

    def _aim(
        self, gen: TargetGenerator, task: Task, target: ArrayLike | None, name: str, duration: float | None
    ) -> NDArray[np.float64] | None:
        """Aim the generator at the target; returns the half widths of its intervals (or None)."""
        if isinstance(gen, Schedule):
            if target is not None:
                raise ParameterError(
                    f"Controller: task {name!r} follows a Schedule, which brings its own targets; give target=None"
                )
            if gen.targets.shape[1] != task.dim:
                raise ParameterError(
                    f"Controller: the Schedule of task {name!r} has targets of {gen.targets.shape[1]} "
                    f"element(s); the task has {task.dim}"
                )
            return None
        goal, half = self._goal(task, target, name)
        gen.set_goal(goal, duration)
        return half

    def set_activation(self, name: str, activation: float, *, duration: float = 0.0) -> None:
        """Blend a task's activation to ``activation`` ∈ [0, 1] over ``duration`` [s]
        (smoothstep in time; 0: at once).

        A task blended in from 0 restarts its trajectory from its current value (at rest,
        toward the same goal): while it was off, its commanded target did not follow it.
        """
        slot = self._slot(name)
        a1 = number(activation, f"activation of task {name!r}", "Controller", low=0.0, high=1.0)
        d = number(duration, "duration", "Controller", low=0.0, unit="s")
        a0 = slot.activation_at(self._t)
        gen = slot.generator
        if a0 == 0.0 and a1 > 0.0 and not isinstance(gen, Schedule):
            goal = gen.goal.copy()
            gen.reset(self._current_value(slot.task))
            gen.set_goal(goal)
        slot.activation = a0
        slot.ramp = None if d == 0.0 else (a0, a1, self._t, self._t + d)
        if d == 0.0:
            slot.activation = a1

    # -- criteria --------------------------------------------------------------------------------
    def add_criterion(self, criterion: Criterion, *, alpha: float = 1.0, name: str | None = None) -> str:
        """Add a null-space criterion; returns its name.

        Args:
            criterion: the criterion, defined on this controller's robot.
            alpha: step rate α ≥ 0 [1/s] of its gradient (paper eq. 4).
            name: unique name (default: the class name, numbered when repeated).
        """
        if not isinstance(criterion, Criterion):
            raise ParameterError(f"Controller.add_criterion: expected a Criterion, got {type(criterion).__name__}")
        if criterion.robot is not self.robot:
            raise ParameterError("Controller.add_criterion: the criterion was made for another robot")
        al = number(alpha, "alpha", "Controller", low=0.0, unit="1/s")
        if name is None:
            base = type(criterion).__name__
            name, k = base, 2
            while name in self._criteria:
                name, k = f"{base}#{k}", k + 1
        elif name in self._criteria:
            raise ParameterError(f"Controller.add_criterion: a criterion named {name!r} exists already")
        self._criteria[name] = _CriterionSlot(name, criterion, al)
        self._tick_stale = True
        if criterion.has_min_distances:  # it gives hard bounds
            self._bounding.append(criterion)
        return name

    def set_alpha(self, name: str, alpha: float) -> None:
        """Change a criterion's step rate α [1/s]."""
        try:
            slot = self._criteria[name]
        except KeyError:
            raise UnknownNameError("criterion", name, self._criteria, where="this controller") from None
        slot.alpha = number(alpha, "alpha", "Controller", low=0.0, unit="1/s")

    # -- objects -------------------------------------------------------------------------------
    def set_object_pose(self, object_name: str, position: ArrayLike, rpy: ArrayLike = (0.0, 0.0, 0.0)) -> None:
        """Move a free object (its six uncontrolled dofs) to a world pose.

        Args:
            object_name: a body added with ``robot.add_object(..., free=True)``.
            position: [m] (3,).
            rpy: URDF roll, pitch, yaw [rad] (3,).
        """
        if self._q.size != self.robot.dof:
            self._grow()
        r = self.robot
        body = r.body(object_name)
        names = [f"{body.name}_{s}" for s in ("x", "y", "z", "rx", "ry", "rz")]
        idx = [r.tree.joint_by_name.get(n) for n in names]
        if (
            not body.is_object
            or any(i is None for i in idx)
            or any(r.joints[i].controlled for i in idx if i is not None)
        ):
            free = [b.name for b in r.bodies if b.is_object and f"{b.name}_x" in r.tree.joint_by_name]
            raise ParameterError(
                f"Controller.set_object_pose: {object_name!r} is not a free object "
                f"(free objects: {', '.join(free) or 'none'})"
            )
        p = np.asarray(position, dtype=float).reshape(-1)
        e = np.asarray(rpy, dtype=float).reshape(-1)
        if p.shape != (3,) or e.shape != (3,) or not (np.all(np.isfinite(p)) and np.all(np.isfinite(e))):
            raise ParameterError("Controller.set_object_pose: position and rpy must be 3 finite numbers each")
        q = self._q.copy()
        q[idx] = np.concatenate([p, matrix_to_xyz_euler(rpy_to_matrix(e))])
        self._q = self._check_q(q, f"the pose of {object_name!r}")
        self._kin = None

    # -- the tick ------------------------------------------------------------------------------
    def step(self, dt: float) -> StepResult:
        """Advance one tick of ``dt`` seconds; see the module docstring."""
        if not (type(dt) is float and 0.0 < dt < math.inf):  # the loop's case, checked in one comparison
            dt = _seconds(dt, "dt", "Controller.step")
        if self._q.size != self.robot.dof:
            self._grow()
        self._refresh()
        if self._compiled is None:  # a solver with a solve of its own: the tick task by task
            return self.step_task_by_task(dt)
        return self._step_compiled(dt, self._t + dt)

    def _refresh(self) -> None:
        """Make the plan and the compiled tick again if the tasks or criteria changed."""
        if self.solver.dof != self.robot.dof:  # objects were added to the robot
            self.solver.rebuild()
        if self._plan_stale:  # every task, those on the algebra evaluated together (actionframes.control._plan)
            self._plan = DescriptorPlan([slot.task for slot in self._order], given=True)
            self._plan_stale = False
            self._tick_stale = True
        ct = self._compiled
        if self._tick_stale or (
            ct is not None and (ct.tree is not self.robot.tree.forward or ct.solver is not self.solver)
        ):
            self._compiled = self._compiled_tick()
            self._tick_stale = False

    def _compiled_tick(self) -> CompiledTick | None:
        """The compiled tick of the current tasks and criteria; None for a solver whose class
        overrides the solve (the compiled call runs :class:`Solver`'s own)."""
        if _own_solve(type(self.solver)):
            return None
        assert self._plan is not None
        return CompiledTick(self._plan, self._order, list(self._criteria.values()), self.solver)

    def _step_compiled(self, dt: float, t1: float) -> StepResult:
        """:meth:`step` by the compiled tick: the same tick in one compiled call."""
        ct = self._compiled
        assert ct is not None
        kin = self.kinematics if ct.needs_kinematics else None
        sv = self.solver
        order = self._order
        xcs = [slot.generator.step(dt) for slot in order]
        acts = [slot.activation_at(t1) if slot.ramp is not None else slot.activation for slot in order]
        known: dict[str, CriterionValue] = {}
        for cs, into in zip(ct.python, ct.gradients):
            name = cs.name
            v = cs.criterion.evaluate(kin)
            known[name] = v
            if cs.alpha > 0.0:
                g = v.gradient
                if type(g) is not np.ndarray or g.shape != self._q.shape or g.dtype is not _FLOAT:
                    g = self._gradient(g, name)
                into[...] = g
        if ct.given:
            self._python_rows(ct, kin, xcs, acts)
        qd_last = self._qd if sv.acceleration_limit is not None else None
        fo, io = ct.run(kin, xcs, acts, self._q, qd_last, dt, self._qd)
        fo.setflags(write=False)  # the record's, q's, q̇'s and the next Kinematics' memory: never changed
        at = ct.outputs
        # (the records keep self._q, which is never changed in place)
        crit = CriterionRecords(self._q, ct.quadratic, known, self._criteria, fo, at, ct.potentials)
        if not io[IO_FINITE]:
            self._name_the_non_finite(crit)
        if sv.warm_start:
            sv.warm_side = io[at.warm_start()]
        res: SolveResult = PackedSolveResult.make(fo, io, at, sv.column_names)
        # the controller's q and q̇ share the record's memory: neither is ever changed in place
        q, qd = fo[at.q], fo[at.qd]
        fo_q = q
        record: StepResult = PackedStepResult.make(
            t1,
            fo,
            at,
            ct.rows,
            ct.names,
            xcs,
            [slot.generator.goal for slot in order],
            acts,
            crit,
            res,
            self._task_view,
            self._halves,
        )
        if self._bounding:  # the criteria's hard minimum distances (actionframes.control.min_distance)
            bounded = self._keep_min_distances(dt, xcs, crit, res, acts, qd_last)
            if bounded is not res:  # a bound was violated: the step of the bounded solve
                q = self.robot.integrate(self._q, bounded.dq)
                np.minimum(np.maximum(q, self.robot.q_min, out=q), self.robot.q_max, out=q)
                qd = bounded.dq / dt
                record = dataclasses.replace(record, q=read_only(q.copy()), qd=read_only(qd), solver=bounded)
        self._q, self._qd, self._t, self._kin = q, qd, t1, None
        # the call's forward pass at its q, for the next tick's Kinematics (not if q was bounded since)
        self._forward_pass = (
            (q, fo[at.next_kinematics]) if ct.needs_kinematics and q is fo_q and io[IO_FINITE] else None
        )
        return record

    def _python_rows(
        self, ct: CompiledTick, kin: Kinematics | None, xcs: list[NDArray[np.float64]], acts: list[float]
    ) -> None:
        """The values, Jacobians and errors of the tasks the compiled call does not compute
        (:attr:`CompiledTick.given`), each checked for its shape and written into the call's
        views; a task at activation 0 is not asked for its Jacobian (its rows are left out)."""
        assert kin is not None
        for g in ct.given:
            task = g.task
            x = task.value(kin)
            if type(x) is not np.ndarray or x.shape != g.x_shape or x.dtype is not _FLOAT:
                x = _checked_array(x, g.x_shape, g.name, "value", task)
            g.x[...] = x
            k = g.index
            if acts[k] > 0.0:
                J = task.jacobian(kin)
                if type(J) is not np.ndarray or J.shape != g.J_shape or J.dtype is not _FLOAT:
                    J = _checked_array(J, g.J_shape, g.name, "jacobian", task)
                g.J[...] = J
            if g.own_error:  # (else the compiled call takes the difference)
                e = task.error(xcs[k], x)
                if type(e) is not np.ndarray or e.shape != g.x_shape or e.dtype is not _FLOAT:
                    e = _checked_array(e, g.x_shape, g.name, "error", task)
                g.e[...] = e  # type: ignore[index]

    def _active_rows(
        self, kin: Kinematics, dt: float, xcs: list[NDArray[np.float64]], acts: list[float]
    ) -> tuple[Any, ...]:
        """The rows the tick solved, formed again in Python (the same, to rounding; the
        call's own are overwritten by its solve): J (m, dof), Δx, weights and activations
        (m,), and the rows per priority level."""
        plan = self._plan
        assert plan is not None
        order = self._order
        _, J, e = plan.evaluate_errors(kin, np.concatenate(xcs) if xcs else np.zeros(0))
        keep, dxs, ws, row_as = [], [], [], []
        plain = True  # every row of weight 1 and activation 1: the solver's plain case (None, None)
        for slot, rows, xc, a in zip(order, plan.slices, xcs, acts):
            if a <= 0.0:
                continue
            plain = plain and a == 1.0 and slot.unit_weight and slot.half is None
            ek, row_a = (e[rows], np.ones(slot.task.dim)) if slot.half is None else interval_error(e[rows], slot.half)
            keep.append(np.arange(rows.start, rows.stop))
            dxs.append(xc * dt if slot.task.velocity_level else (ek if slot.gain == 1.0 else slot.gain * ek))
            ws.append(slot.task.weight)
            row_as.append(a * row_a)
        levels = level_sizes([(slot.priority, slot.task.dim) for slot, a in zip(order, acts) if a > 0.0])
        if not keep:
            return self._no_rows, np.zeros(0), None, None, levels
        idx = np.concatenate(keep)
        if plain:
            return J[idx], np.concatenate(dxs), None, None, levels
        return J[idx], np.concatenate(dxs), np.concatenate(ws), np.concatenate(row_as), levels

    def _keep_min_distances(
        self,
        dt: float,
        xcs: list[NDArray[np.float64]],
        crit: Mapping[str, CriterionValue],
        res: SolveResult,
        acts: list[float],
        qd_last: NDArray[np.float64] | None,
    ) -> SolveResult:
        """The compiled tick's step ``res`` with the hard minimum distances kept: ``res``
        itself when no bound is violated, else :func:`keep_min_distances` on the tick's
        rows and gradient, formed again in Python (the same, to rounding)."""
        kin = self.kinematics
        Jd, b = stacked_rows(kin, self._bounding)
        if b.shape[0] == 0 or not np.any(b - Jd @ res.dq > MIN_DISTANCE_TOLERANCE):
            return res
        J, dx, w, act, levels = self._active_rows(kin, dt, xcs, acts)
        counted = [(cs.alpha, crit[name].gradient) for name, cs in self._criteria.items() if cs.alpha > 0.0]
        grad = None
        if counted:  # the call's sum, again
            grad = np.empty(self._q.size)
            weighted_gradient(np.array([a for a, _ in counted]), np.array([g for _, g in counted], dtype=float), grad)
        return keep_min_distances(self.solver, res, kin, self._bounding, J, dx, w, act, levels, dt, grad, qd_last)

    def _name_the_non_finite(self, values: Mapping[str, CriterionValue]) -> None:
        """Raise a ConfigurationError naming the tasks and criteria whose value, error,
        Jacobian or gradient at the current q is not finite (a singular frame, a plugin's
        NaN): they would make the step NaN, or the solver's factorisations fail."""
        kin = self.kinematics
        bad = []

        def fault(a: object) -> str | None:  # what the compiled tick refuses: non-finite, or beyond its range
            a = np.abs(np.asarray(a, dtype=float))
            return "not finite" if not np.all(np.isfinite(a)) else "beyond 1e150" if np.any(a > 1e150) else None

        for slot in self._order:
            task = slot.task
            x = task.value(kin)
            why = fault(x)
            part = "value"
            if why is None:
                why, part = fault(task.jacobian(kin)), "Jacobian"
            if why is None:
                why, part = fault(task.error(slot.generator.value, x)), "error"
            if why is not None:
                bad.append(f"task {slot.name!r} ({part} {why})")
        bad += [
            f"criterion {name!r} (gradient {why})"
            for name, v in values.items()
            if (why := fault(v.gradient)) is not None
        ]
        joints = ", ".join(f"{j.name}={v:.6g}" for j, v in zip(self.robot.joints, self._q))
        raise ConfigurationError(
            f"Controller.step: not finite at t={self._t:g} s: "
            f"{', '.join(bad) or 'entries of the tasks or criteria beyond 1e150'} "
            f"(q: {joints[:300]}{'...' if len(joints) > 300 else ''})"
        )

    def _gradient(self, g: object, name: str) -> NDArray[np.float64]:
        """A criterion's gradient as a float array of shape (dof,), or an error naming it."""
        n = self._q.size
        try:
            a = np.asarray(g, dtype=float)
        except (TypeError, ValueError):
            a = None
        if a is None or a.shape != (n,):
            got = "a non-numeric value" if a is None else f"shape {a.shape}"
            raise ConfigurationError(
                f"Controller.step: criterion {name!r} gave a gradient of {got}; it must have "
                f"shape ({n},), one entry per dof of robot {self.robot.name!r}"
            )
        return a

    def step_task_by_task(self, dt: float) -> StepResult:
        """:meth:`step` with the tick task by task in Python: the reference the compiled tick
        (:mod:`actionframes.control._tick`) is tested against, to 1e-12, and the tick of a
        solver whose class overrides the solve.

        Each task gives its value, Jacobian (when active) and error toward its commanded
        target by its own methods; the rows are formed, stacked and handed to the solver's
        ``solve_prepared`` in Python; the criteria are evaluated, the hard minimum distances
        kept (:func:`~actionframes.control.min_distance.keep_min_distances`) and q integrated.

        Args:
            dt: tick length [s] (> 0).
        """
        if not (type(dt) is float and 0.0 < dt < math.inf):
            dt = _seconds(dt, "dt", "Controller.step_task_by_task")
        if self._q.size != self.robot.dof:
            self._grow()
        self._refresh()
        t1 = self.t + dt
        kin = self.kinematics
        errors: dict[str, NDArray[np.float64]] = {}
        values: dict[str, NDArray[np.float64]] = {}
        targets: dict[str, NDArray[np.float64]] = {}
        goals: dict[str, NDArray[np.float64]] = {}
        acts: dict[str, float] = {}
        Js, dxs, row_as = [], [], []  # row_as: (slot, activation, row activations or None) of the active tasks
        for slot in self._order:
            name, task = slot.name, slot.task
            a = slot.activation_at(t1) if slot.ramp is not None else slot.activation
            gen = slot.generator
            xc = gen.step(dt)
            x = task.value(kin)
            e = task.error(xc, x)
            row_a = None
            if slot.half is not None:
                e, row_a = interval_error(e, slot.half)
            errors[name], values[name], targets[name], goals[name], acts[name] = e, x, xc, gen.goal, a
            if a > 0.0:
                Js.append(task.jacobian(kin))
                dxs.append(xc * dt if task.velocity_level else (e if slot.gain == 1.0 else slot.gain * e))
                row_as.append((slot, a, row_a))
        n = self.robot.dof
        J = np.concatenate(Js) if Js else np.zeros((0, n))
        dx = np.concatenate(dxs) if dxs else np.zeros(0)
        levels = level_sizes([(slot.priority, slot.task.dim) for slot, _, _ in row_as])
        w = act = None
        if not all(a == 1.0 and slot.unit_weight and ra is None for slot, a, ra in row_as):
            w = np.concatenate([slot.task.weight for slot, _, _ in row_as])
            act = np.concatenate([np.full(slot.task.dim, a) if ra is None else a * ra for slot, a, ra in row_as])
        costs: dict[str, float] = {}
        crit: dict[str, CriterionValue] = {}
        grad = None
        for name, cs in self._criteria.items():
            v = cs.criterion.evaluate(kin)
            costs[name], crit[name] = v.cost, v
            if cs.alpha > 0.0:
                g = self._gradient(v.gradient, name)
                g = g if cs.alpha == 1.0 else cs.alpha * g
                grad = g if grad is None else grad + g
        flat = J.reshape(-1)  # NaN or inf anywhere makes these squared norms non-finite
        if not math.isfinite(float(flat @ flat) + float(dx @ dx) + (0.0 if grad is None else float(grad @ grad))):
            self._name_the_non_finite(crit)
        sv = self.solver
        q0 = self.q.copy()  # (self.q is read-only and shared with the last record)
        qd_last = self.qd if sv.acceleration_limit is not None else None
        res = sv.solve_prepared(J, dx, w, act, q0, dt, grad, levels if len(levels) > 1 else None, qd_last)
        if self._bounding:
            res = keep_min_distances(sv, res, kin, self._bounding, J, dx, w, act, levels, dt, grad, qd_last)
        q = self.robot.integrate(q0, res.dq)  # a floating body turns on SO(3)
        np.minimum(np.maximum(q, self.robot.q_min, out=q), self.robot.q_max, out=q)
        qd = res.dq / dt
        self._q, self._qd, self._t, self._kin = q, qd, t1, None
        return StepResult(
            t=t1,
            q=read_only(q.copy()),
            qd=read_only(qd),
            errors=errors,
            values=values,
            targets=targets,
            goals=goals,
            activations=acts,
            costs=costs,
            criteria=crit,
            solver=res,
            tasks=self.tasks,
            half_widths=self._halves,
        )

    def run(self, duration: float, dt: float, callback: Callable[[StepResult], Any] | None = None) -> Recording:
        """Step for ``duration`` seconds and record every tick.

        Args:
            duration: [s] (≥ dt).
            dt: tick length [s].
            callback: called with each :class:`StepResult`; returning True stops early.
        """
        dt = _seconds(dt, "dt", "Controller.run")
        duration = _seconds(duration, "duration", "Controller.run")
        if callback is not None and not callable(callback):
            raise ParameterError(f"Controller.run: callback must be callable or None, got {type(callback).__name__}")
        steps = int(round(duration / dt))
        if steps < 1:
            raise ParameterError(f"Controller.run: duration {duration!r} is shorter than dt {dt!r}")
        results = []
        for _ in range(steps):
            r = self.step(dt)
            results.append(r)
            if callback is not None and callback(r) is True:
                break
        goal_errors = [r.goal_errors for r in results]  # once per tick: each is computed on access
        return Recording(
            t=np.array([r.t for r in results]),
            q=np.array([r.q for r in results]),
            qd=np.array([r.qd for r in results]),
            goal_errors={n: np.array([ge[n] for ge in goal_errors]) for n in self._tasks},
            costs={n: np.array([r.costs[n] for r in results]) for n in self._criteria},
            results=tuple(results),
        )

    def __repr__(self) -> str:
        return (
            f"Controller({self.robot.name!r}, tasks={list(self._tasks)}, criteria={list(self._criteria)}, "
            f"t={self._t:g})"
        )


def level_sizes(active: list[tuple[int, int]]) -> list[int]:
    """The rows per priority level, highest first, of the active tasks given as (priority,
    rows) in stacking order: a level per run of tasks of one priority (the compiled tick's
    :func:`~actionframes.control.solver.level_ends`)."""
    priority = np.array([p for p, _ in active], dtype=np.int64)
    row = np.cumsum([0] + [r for _, r in active], dtype=np.int64)
    ends = level_ends(read_only(np.ones(priority.shape[0])), read_only(priority), read_only(row))
    return np.diff(ends, prepend=0).tolist()


def _own_solve(cls: type[Solver]) -> bool:
    """Whether a Solver subclass overrides the solve (the compiled tick runs Solver's own)."""
    return cls.solve is not Solver.solve or cls.solve_prepared is not Solver.solve_prepared


def _checked_array(a: object, shape: tuple[int, ...], name: str, what: str, task: Task) -> NDArray[np.float64]:
    """A task's value, Jacobian or error as a float array of ``shape``, or an error naming it."""
    try:
        arr = np.asarray(a, dtype=np.float64)
    except (TypeError, ValueError):
        arr = None
    if arr is None or arr.shape != shape:
        got = "a non-numeric value" if arr is None else f"shape {arr.shape}"
        raise ConfigurationError(
            f"Controller.step: task {name!r} ({type(task).__name__}): its {what} has {got}; it must have shape {shape}"
        )
    return arr


def _split_target(task: Task, target: ArrayLike, name: str) -> tuple[list[float], NDArray[np.float64] | None]:
    """(centre, half widths) of a target whose components are numbers or [lo, hi]
    (a (dim, 2) array of bounds too); half widths None when no component is an interval."""
    where = f"Controller: target of task {name!r}"
    if isinstance(target, np.ndarray) and target.ndim == 2:
        if target.shape[1] != 2:
            raise ParameterError(f"{where}: a 2-d target must have shape (dim, 2) (bounds lo, hi), got {target.shape}")
        items: list = [tuple(row) for row in target]
    elif isinstance(target, (list, tuple)) and any(isinstance(v, (list, tuple, np.ndarray)) for v in target):
        items = list(target)
    else:
        return target, None  # type: ignore[return-value]
    comps = task.component_names
    if len(items) != task.dim:
        raise ParameterError(f"{where}: must have {task.dim} element(s) ({', '.join(comps)}), got {len(items)}")
    centre, half = [], []
    for i, v in enumerate(items):
        if isinstance(v, (list, tuple, np.ndarray)):
            try:
                lo, hi = (float(b) for b in v)
            except (TypeError, ValueError):
                raise ParameterError(
                    f"{where}: component {comps[i]!r} must be a number or an interval [lo, hi], got {v!r}"
                ) from None
            if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi:
                raise ParameterError(
                    f"{where}: interval of component {comps[i]!r} must be finite with lo <= hi, got [{lo!r}, {hi!r}]"
                )
            centre.append(0.5 * (lo + hi))
            half.append(0.5 * (hi - lo))
        else:
            centre.append(v)
            half.append(0.0)
    h = np.array(half)
    return centre, (h if np.any(h > 0) else None)


def _seconds(value: object, param: str, owner: str) -> float:
    """A finite number of seconds > 0 (not a bool), or a ParameterError naming ``param``."""
    if isinstance(value, bool):
        raise ParameterError(f"{owner}: {param} must be a number of seconds > 0, got {value!r}")
    return number(value, param, owner, low=0.0, open_low=True, unit="s")


def _priority(priority: object, name: str) -> int:
    if isinstance(priority, bool) or not isinstance(priority, (int, np.integer)) or priority < 0:
        raise ParameterError(
            f"Controller: priority of task {name!r} must be an integer >= 0 (0 is the highest), got {priority!r}"
        )
    return int(priority)


__all__ = ["Controller", "StepResult", "Recording", "INTERVAL_BLEND", "interval_error", "level_sizes"]
