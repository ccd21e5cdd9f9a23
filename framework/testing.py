"""Conformance helpers for plugin authors (and the actionframes test suite).

Each check evaluates a plugin at seeded random configurations inside the joint limits
and compares its analytic derivatives with central finite differences:

- :func:`check_task_jacobian`: ``task.jacobian`` against differences of the task's *own*
  error function, column i = (error(x(q+δe_i), x(q)) − error(x(q−δe_i), x(q))) / 2δ, so
  angle tasks that override ``error`` are tested the way the controller uses them.
  Velocity-level tasks (``task.velocity_level``) are checked for x = J·q̇ instead.
- :func:`check_criterion_gradient`: ``evaluate(kin).gradient`` against differences of
  ``evaluate(kin).cost``.
- :func:`check_frame`: ``jacobians(kin).JT`` against differences of ``pose(kin).p``,
  ``JR`` against the angular velocity from R(q+δ)R(q−δ)ᵀ, ``pose(kin).R`` orthonormal, and
  a derived frame's form against its own ``compute_blocks``.
- :func:`check_plugin_class`: the class-level contract (base class, no abstract method
  left, keyword parameters each described in the docstring's ``Args:`` section).

Only controlled dofs (``robot.controlled``) are perturbed. An entry passes when
``|analytic − numeric| ≤ atol + rtol·|numeric|``. Every check returns a
:class:`ConformanceReport` and raises :class:`ConformanceError` (an ``AssertionError``,
so pytest shows it as a plain test failure) naming the worst entry, the configuration
and both values::

    from actionframes.testing import check_task_jacobian

    def test_height_jacobian():
        robot = actionframes.load_robot("humanoid")
        check_task_jacobian(HeightTask(robot, body="head"), robot)
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from actionframes import registry
from actionframes.collision.potential import CollisionPotential
from actionframes.control.solver import Solver, SolveResult
from actionframes.descriptors.criterion import Criterion, CriterionValue, JointQuadratic
from actionframes.descriptors.frame import DerivedFrame, Frame, FrameJacobians, Pose
from actionframes.descriptors.frame_form import FrameForm, form_arrays, form_blocks
from actionframes.descriptors.task import Task
from actionframes.errors import PluginError
from actionframes.spatial import rotation_vector

if TYPE_CHECKING:  # pragma: no cover
    from importlib.metadata import PathDistribution

    from actionframes.control.controller import Controller, StepResult
    from actionframes.model.kinematics import Kinematics
    from actionframes.model.robot import Robot

#: Configurations to test: how many random ones, or explicit joint vectors.
Configurations = int | Iterable[ArrayLike]


class ConformanceError(AssertionError):
    """A plugin does not fulfil its contract; ``.report`` holds the details."""

    def __init__(self, message: str, report: ConformanceReport | None = None):
        super().__init__(message)
        self.report = report


@dataclass(frozen=True, slots=True)
class Discrepancy:
    """The worst entry of a check.

    Attributes:
        quantity: what was compared, e.g. ``"J"``, ``"gradient"``, ``"JT"``, ``"JR"``.
        row: row of the compared matrix (task component, xyz axis; 0 for a gradient).
        row_name: its name (task component name, ``x``/``y``/``z``, ...).
        column: dof index (column of the Jacobian).
        joint: that dof's name.
        configuration: index of the configuration among those tested.
        q: the configuration, (dof,).
        analytic: the plugin's value.
        numeric: the finite-difference (or reference) value.
        error: |analytic − numeric|.
        allowed: atol + rtol·|numeric|.
    """

    quantity: str
    row: int
    row_name: str
    column: int
    joint: str
    configuration: int
    q: NDArray[np.float64]
    analytic: float
    numeric: float
    error: float
    allowed: float

    @property
    def ratio(self) -> float:
        """error / allowed; > 1 fails."""
        return self.error / self.allowed if self.allowed > 0 else (np.inf if self.error > 0 else 0.0)


@dataclass(frozen=True, slots=True)
class ConformanceReport:
    """Outcome of one check.

    Attributes:
        check: which check (``"task jacobian"``, ``"task velocity"``, ``"criterion gradient"``,
            ``"frame"``, ``"plugin class"``).
        subject: repr of the checked object (or qualified name of the class).
        configurations: number of configurations evaluated.
        entries: number of compared scalar entries.
        max_error: largest |analytic − numeric| seen.
        worst: the entry closest to (or furthest beyond) its tolerance; ``None`` when
            nothing numeric was compared.
        problems: contract violations found (empty when the check passed).
    """

    check: str
    subject: str
    configurations: int
    entries: int
    max_error: float
    worst: Discrepancy | None
    problems: tuple[str, ...] = ()

    @property
    def passed(self) -> bool:
        return not self.problems

    def __str__(self) -> str:
        state = "passed" if self.passed else "FAILED"
        text = (
            f"{self.check} check of {self.subject} {state}: {self.configurations} configuration(s), "
            f"{self.entries} entries, max error {self.max_error:.3g}"
        )
        return text if self.passed else text + "\n" + "\n".join(self.problems)


# ----------------------------------------------------------------------------------------
# helpers
# ----------------------------------------------------------------------------------------
def _configurations(robot: Robot, configurations: Configurations, seed: int | None) -> list[NDArray[np.float64]]:
    if isinstance(configurations, (int, np.integer)):
        if configurations < 1:
            raise ValueError(f"configurations must be >= 1, got {configurations}")
        rng = np.random.default_rng(seed)
        out = []
        for _ in range(int(configurations)):
            if hasattr(robot, "random_configuration"):
                out.append(np.asarray(robot.random_configuration(rng), dtype=float))
            else:
                lo = np.where(np.isfinite(robot.q_min), robot.q_min, -np.pi)
                hi = np.where(np.isfinite(robot.q_max), robot.q_max, np.pi)
                out.append(rng.uniform(lo, hi))
        return out
    return [np.array(q, dtype=float).reshape(-1) for q in configurations]


def _controlled(robot: Robot) -> NDArray[np.int64]:
    mask = getattr(robot, "controlled", None)
    if mask is None:
        return np.arange(robot.dof)
    return np.flatnonzero(np.asarray(mask, dtype=bool))


def _joint_name(robot: Robot, i: int) -> str:
    if i < 0:
        return "all dofs"
    names = getattr(robot, "joint_names", None)
    return str(names[i]) if names is not None and i < len(names) else f"dof {i}"


def _fmt_q(q: NDArray[np.float64]) -> str:
    return np.array2string(np.asarray(q), precision=6, separator=", ", max_line_width=100, threshold=200)


class _Tracker:
    """Keeps the worst entry over all comparisons of one check."""

    def __init__(self, robot: Robot, rtol: float, atol: float):
        self.robot, self.rtol, self.atol = robot, rtol, atol
        self.worst: Discrepancy | None = None
        self.max_error = 0.0
        self.entries = 0

    def compare(
        self,
        quantity: str,
        analytic: NDArray,
        numeric: NDArray,
        columns: Sequence[int] | NDArray[np.intp],
        row_names: Sequence[str],
        k: int,
        q: NDArray,
    ) -> None:
        """analytic, numeric: (rows, len(columns))."""
        analytic = np.asarray(analytic, dtype=float)
        numeric = np.asarray(numeric, dtype=float)
        if analytic.size == 0:
            return
        err = np.abs(analytic - numeric)
        err = np.where(np.isfinite(err), err, np.inf)
        allowed = self.atol + self.rtol * np.abs(numeric)
        ratio = err / allowed
        self.entries += err.size
        self.max_error = max(self.max_error, float(err.max()))
        r, c = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
        if self.worst is None or ratio[r, c] > self.worst.ratio:
            col = int(columns[int(c)])
            self.worst = Discrepancy(
                quantity=quantity,
                row=int(r),
                row_name=str(row_names[int(r)]) if r < len(row_names) else str(r),
                column=col,
                joint=_joint_name(self.robot, col),
                configuration=k,
                q=np.array(q),
                analytic=float(analytic[r, c]),
                numeric=float(numeric[r, c]),
                error=float(err[r, c]),
                allowed=float(allowed[r, c]),
            )

    def failed(self) -> bool:
        return self.worst is not None and self.worst.ratio > 1.0


def _describe_worst(d: Discrepancy, what_numeric: str, n_conf: int, seed: int | None, rtol: float, atol: float) -> str:
    where = f"configuration {d.configuration + 1} of {n_conf}" + (f" (seed {seed})" if seed is not None else "")
    return (
        f"worst entry {d.quantity}[{d.row} ({d.row_name}), {d.column} ({d.joint})]: "
        f"analytic {d.analytic:.9g}, {what_numeric} {d.numeric:.9g}, "
        f"|difference| {d.error:.3g} > allowed {d.allowed:.3g} (atol {atol:g} + rtol {rtol:g}·|{what_numeric}|), "
        f"at {where}: q = {_fmt_q(d.q)}"
    )


def _finish(
    check: str,
    subject: str,
    tracker: _Tracker,
    n_conf: int,
    problems: list[str],
    what: str,
    what_numeric: str,
    seed: int | None,
) -> ConformanceReport:
    if tracker.failed():
        assert tracker.worst is not None
        problems.append(
            f"{what}; " + _describe_worst(tracker.worst, what_numeric, n_conf, seed, tracker.rtol, tracker.atol)
        )
    report = ConformanceReport(
        check=check,
        subject=subject,
        configurations=n_conf,
        entries=tracker.entries,
        max_error=tracker.max_error,
        worst=tracker.worst,
        problems=tuple(problems),
    )
    if problems:
        raise ConformanceError(f"{subject}: " + "\n".join(problems), report)
    return report


def _shape_problem(name: str, a: Any, shape: tuple[int, ...]) -> str | None:
    arr = np.asarray(a)
    if arr.shape != shape:
        return f"{name} has shape {arr.shape}, expected {shape}"
    if not np.all(np.isfinite(arr)):
        return f"{name} holds non-finite values"
    return None


# ----------------------------------------------------------------------------------------
# tasks
# ----------------------------------------------------------------------------------------
def check_task_jacobian(
    task: Task,
    robot: Robot | None = None,
    configurations: Configurations = 5,
    seed: int | None = 0,
    delta: float = 1e-6,
    rtol: float = 1e-5,
    atol: float = 1e-6,
) -> ConformanceReport:
    """Check a task's Jacobian against finite differences of its own error function.

    For each configuration q and each controlled dof i, the numeric column is
    (error(x(q+δe_i), x(q)) − error(x(q−δe_i), x(q))) / 2δ, compared with
    ``task.jacobian(kin(q))[:, i]``. For a velocity-level task, instead, x(q, q̇) must equal
    J(q)·q̇ for a random q̇ (within ``atol + rtol·|J·q̇|``). Also checks the shapes (dim,)
    and (dim, dof) and that the values are finite.

    Args:
        task: the task descriptor.
        robot: the robot (default: ``task.robot``).
        configurations: how many seeded random configurations inside the joint limits,
            or explicit joint vectors (each (dof,)).
        seed: seed of the random configurations (and q̇).
        delta: finite-difference step δ [rad or m].
        rtol: relative tolerance.
        atol: absolute tolerance [units of x per unit of q].

    Returns:
        The report (max error and worst entry).

    Raises:
        ConformanceError: a shape is wrong, a value not finite, or an entry out of tolerance.
    """
    robot = task.robot if robot is None else robot
    qs = _configurations(robot, configurations, seed)
    cols = _controlled(robot)
    names = tuple(task.component_names) or tuple(str(i) for i in range(task.dim))
    tracker = _Tracker(robot, rtol, atol)
    problems: list[str] = []
    shape_x, shape_j = (task.dim,), (task.dim, robot.dof)
    velocity = bool(getattr(task, "velocity_level", False))
    rng = np.random.default_rng(None if seed is None else seed + 1)
    for k, q in enumerate(qs):
        if velocity:
            qd = rng.uniform(-1.0, 1.0, robot.dof)
            qd[~np.isin(np.arange(robot.dof), cols)] = 0.0
            kin = robot.kinematics(q, qd)
            x = task.value(kin)
            J = task.jacobian(kin)
            for p in (_shape_problem("value", x, shape_x), _shape_problem("jacobian", J, shape_j)):
                if p:
                    problems.append(f"{p} (configuration {k + 1}: q = {_fmt_q(q)})")
            if problems:
                break
            Jqd = np.asarray(J) @ qd
            tracker.compare("x vs J·q̇", np.asarray(x)[:, None], Jqd[:, None], [-1], names, k, q)
            continue
        kin = robot.kinematics(q)
        x0 = np.asarray(task.value(kin), dtype=float)
        J = task.jacobian(kin)
        for p in (_shape_problem("value", x0, shape_x), _shape_problem("jacobian", J, shape_j)):
            if p:
                problems.append(f"{p} (configuration {k + 1}: q = {_fmt_q(q)})")
        if problems:
            break
        fd = np.empty((task.dim, cols.size))
        for c, i in enumerate(cols):
            qp, qm = q.copy(), q.copy()
            qp[i] += delta
            qm[i] -= delta
            xp = task.value(robot.kinematics(qp))
            xm = task.value(robot.kinematics(qm))
            fd[:, c] = (np.asarray(task.error(xp, x0), dtype=float) - np.asarray(task.error(xm, x0), dtype=float)) / (
                2 * delta
            )
        tracker.compare("J", np.asarray(J)[:, cols], fd, cols, names, k, q)
    if velocity:
        return _finish(
            "task velocity",
            repr(task),
            tracker,
            len(qs),
            problems,
            "value is not J·q̇ for this velocity-level task",
            "J·q̇",
            seed,
        )
    return _finish(
        "task jacobian",
        repr(task),
        tracker,
        len(qs),
        problems,
        "Jacobian does not match finite differences of the task's error function",
        "finite difference",
        seed,
    )


# ----------------------------------------------------------------------------------------
# criteria
# ----------------------------------------------------------------------------------------
def check_criterion_gradient(
    criterion: Criterion,
    robot: Robot | None = None,
    configurations: Configurations = 5,
    seed: int | None = 0,
    delta: float = 1e-6,
    rtol: float = 1e-5,
    atol: float = 1e-6,
) -> ConformanceReport:
    """Check a criterion's gradient against central differences of its cost.

    Also checks that ``evaluate`` returns a :class:`~actionframes.descriptors.criterion.CriterionValue`
    with a finite cost ≥ 0 and a finite gradient of shape (dof,), and that a
    :meth:`~actionframes.descriptors.criterion.Criterion.joint_quadratic` or
    :meth:`~actionframes.descriptors.criterion.Criterion.collision_potential` form, if the criterion
    gives one, has the same cost and gradient (to 1e-9) as ``evaluate``: the controller's
    compiled tick computes the form instead.

    Args:
        criterion: the null-space criterion.
        robot: the robot (default: ``criterion.robot``).
        configurations: how many seeded random configurations, or explicit joint vectors.
        seed: seed of the random configurations.
        delta: finite-difference step δ [rad or m].
        rtol: relative tolerance.
        atol: absolute tolerance [cost per unit of q].

    Raises:
        ConformanceError: on a wrong type, shape, value or an entry out of tolerance.
    """
    robot = criterion.robot if robot is None else robot
    qs = _configurations(robot, configurations, seed)
    cols = _controlled(robot)
    tracker = _Tracker(robot, rtol, atol)
    problems: list[str] = []

    def cost(q: NDArray) -> float:
        return float(criterion.evaluate(robot.kinematics(q)).cost)

    for k, q in enumerate(qs):
        v = criterion.evaluate(robot.kinematics(q))
        if not isinstance(v, CriterionValue):
            problems.append(f"evaluate returned {type(v).__name__}, expected CriterionValue")
            break
        p = _shape_problem("gradient", v.gradient, (robot.dof,))
        if p:
            problems.append(f"{p} (configuration {k + 1}: q = {_fmt_q(q)})")
            break
        if not np.isfinite(v.cost) or v.cost < 0:
            problems.append(f"cost must be finite and >= 0, got {v.cost!r} (configuration {k + 1}: q = {_fmt_q(q)})")
            break
        fd = np.empty((1, cols.size))
        for c, i in enumerate(cols):
            qp, qm = q.copy(), q.copy()
            qp[i] += delta
            qm[i] -= delta
            fd[0, c] = (cost(qp) - cost(qm)) / (2 * delta)
        tracker.compare("gradient", np.asarray(v.gradient, dtype=float)[None, cols], fd, cols, ("H",), k, q)
        form = criterion.joint_quadratic()
        p = None if form is None else _quadratic_problem(form, v, q, robot.dof)
        potential = criterion.collision_potential()
        p = p or (None if potential is None else _potential_problem(potential, v, robot.kinematics(q), criterion))
        if p:
            problems.append(f"{p} (configuration {k + 1}: q = {_fmt_q(q)})")
            break
    return _finish(
        "criterion gradient",
        repr(criterion),
        tracker,
        len(qs),
        problems,
        "gradient does not match finite differences of the cost",
        "finite difference",
        seed,
    )


def _potential_problem(form: Any, v: CriterionValue, kin: Kinematics, criterion: Criterion) -> str | None:
    """What is wrong with a criterion's ``collision_potential`` at ``kin`` against its
    ``evaluate`` value v, or None."""
    if not isinstance(form, CollisionPotential):  # (CollisionPotential checks its own fields)
        return f"collision_potential returned {type(form).__name__}, expected CollisionPotential or None"
    if form.pairs.robot is not criterion.robot:
        return "collision_potential: its pairs were made for another robot than the criterion's"
    u = form.evaluate(kin)
    return _agreement("collision_potential", u.cost, u.gradient, v)


def _agreement(what: str, cost: float, g: NDArray[np.float64], v: CriterionValue) -> str | None:
    """Whether a form's cost and gradient agree with ``evaluate``'s value v (to 1e-9)."""
    scale = 1.0 + float(np.max(np.abs(v.gradient)))
    if not (
        np.allclose(g, v.gradient, rtol=1e-9, atol=1e-12 * scale)
        and math.isclose(cost, float(v.cost), rel_tol=1e-9, abs_tol=1e-12)
    ):
        worst = int(np.argmax(np.abs(g - np.asarray(v.gradient, dtype=float))))
        return (
            f"{what} disagrees with evaluate: cost {cost:.9g} vs {float(v.cost):.9g}, gradient of dof "
            f"{worst} {g[worst]:.9g} vs {float(v.gradient[worst]):.9g}"
        )
    return None


def _quadratic_problem(form: Any, v: CriterionValue, q: NDArray[np.float64], dof: int) -> str | None:
    """What is wrong with a criterion's ``joint_quadratic`` at q against its ``evaluate``
    value v (the controller's compiled tick uses the form instead of ``evaluate``), or None."""
    if not isinstance(form, JointQuadratic):  # (JointQuadratic checks its own fields)
        return f"joint_quadratic returned {type(form).__name__}, expected JointQuadratic or None"
    j, c, k = form.joints, form.centre, form.stiffness
    if j.size and j.max() >= dof:
        return f"joint_quadratic: joints must be dof indices in [0, {dof}), got {int(j.max())}"
    d = q[j] - c
    g = np.zeros(dof)
    g[j] = k * d
    return _agreement("joint_quadratic", 0.5 * float(d @ (k * d)), g, v)


# ----------------------------------------------------------------------------------------
# frames
# ----------------------------------------------------------------------------------------
def check_frame(
    frame: Frame,
    robot: Robot | None = None,
    configurations: Configurations = 5,
    seed: int | None = 0,
    delta: float = 1e-6,
    rtol: float = 1e-5,
    atol: float = 1e-6,
    orthonormal_tol: float = 1e-9,
) -> ConformanceReport:
    """Check a reference frame's pose and Jacobians.

    JT against (p(q+δe_i) − p(q−δe_i)) / 2δ; JR against the angular velocity
    log(R(q+δe_i)·R(q−δe_i)ᵀ)^∨ / 2δ (world coordinates); ``pose().R`` orthonormal with
    determinant +1 (within ``orthonormal_tol``); a derived frame that gives both its
    :meth:`~actionframes.descriptors.frame.DerivedFrame.form` and its own ``compute_blocks``: the two
    agree (the controller's compiled tick uses the form).

    Args:
        frame: the reference frame.
        robot: the robot (default: ``frame.robot``).
        configurations: how many seeded random configurations, or explicit joint vectors.
        seed: seed of the random configurations.
        delta: finite-difference step δ [rad or m].
        rtol: relative tolerance.
        atol: absolute tolerance [m or rad per unit of q].
        orthonormal_tol: allowed max |RᵀR − I| and |det R − 1|.

    Raises:
        ConformanceError: on a wrong type, shape, a non-rotation or an entry out of tolerance.
    """
    robot = frame.robot if robot is None else robot
    qs = _configurations(robot, configurations, seed)
    cols = _controlled(robot)
    tracker = _Tracker(robot, rtol, atol)
    problems: list[str] = []
    xyz = ("x", "y", "z")
    for k, q in enumerate(qs):
        kin = robot.kinematics(q)
        pose = frame.pose(kin)
        jac = frame.jacobians(kin)
        where = f"(configuration {k + 1}: q = {_fmt_q(q)})"
        if not isinstance(pose, Pose):
            problems.append(f"pose returned {type(pose).__name__}, expected Pose")
        if not isinstance(jac, FrameJacobians):
            problems.append(f"jacobians returned {type(jac).__name__}, expected FrameJacobians")
        if problems:
            break
        for p in (
            _shape_problem("pose().R", pose.R, (3, 3)),
            _shape_problem("pose().p", pose.p, (3,)),
            _shape_problem("jacobians().JT", jac.JT, (3, robot.dof)),
            _shape_problem("jacobians().JR", jac.JR, (3, robot.dof)),
        ):
            if p:
                problems.append(f"{p} {where}")
        if problems:
            break
        R = np.asarray(pose.R, dtype=float)
        dev = max(float(np.abs(R.T @ R - np.eye(3)).max()), abs(float(np.linalg.det(R)) - 1.0))
        if dev > orthonormal_tol:
            problems.append(
                f"pose().R is not a rotation matrix: max |RᵀR − I|, |det R − 1| = {dev:.3g} "
                f"> {orthonormal_tol:g} {where}"
            )
            break
        fdT = np.empty((3, cols.size))
        fdR = np.empty((3, cols.size))
        for c, i in enumerate(cols):
            qp, qm = q.copy(), q.copy()
            qp[i] += delta
            qm[i] -= delta
            pp, pm = frame.pose(robot.kinematics(qp)), frame.pose(robot.kinematics(qm))
            fdT[:, c] = (np.asarray(pp.p, dtype=float) - np.asarray(pm.p, dtype=float)) / (2 * delta)
            fdR[:, c] = rotation_vector(np.asarray(pp.R) @ np.asarray(pm.R).T) / (2 * delta)
        tracker.compare("JT", np.asarray(jac.JT, dtype=float)[:, cols], fdT, cols, xyz, k, q)
        tracker.compare("JR", np.asarray(jac.JR, dtype=float)[:, cols], fdR, cols, xyz, k, q)
        p = _form_problem(frame, kin, rtol, atol)
        if p:
            problems.append(f"{p} {where}")
            break
    return _finish(
        "frame",
        repr(frame),
        tracker,
        len(qs),
        problems,
        "frame Jacobians do not match finite differences of its pose",
        "finite difference",
        seed,
    )


def _form_problem(frame: Frame, kin: Kinematics, rtol: float, atol: float) -> str | None:
    """What is wrong with a derived frame's ``form()`` against its own ``compute_blocks``
    at ``kin`` (the controller's compiled tick uses the form), or None; a frame that
    leaves ``compute_blocks`` to its form has nothing to compare."""
    if not isinstance(frame, DerivedFrame) or type(frame).compute_blocks is DerivedFrame.compute_blocks:
        return None
    form = frame.form()
    if form is None:
        return None
    if not isinstance(form, FrameForm):
        return f"form() returned {type(form).__name__}, expected a FrameForm or None"
    P, G = frame.compute_blocks(kin)
    Pf, Gf = form_blocks(form_arrays([form], frame.robot, [type(frame).__name__]), kin)
    if not (np.allclose(P, Pf, rtol=rtol, atol=atol) and np.allclose(G, Gf, rtol=rtol, atol=atol)):
        worst = max(float(np.abs(np.asarray(P) - Pf).max()), float(np.abs(np.asarray(G) - Gf).max()))
        return f"form() and compute_blocks disagree by up to {worst:.3g} (the compiled tick uses the form)"
    return None


# ----------------------------------------------------------------------------------------
# dispatch and class-level contract
# ----------------------------------------------------------------------------------------
def check_conformance(obj: Task | Criterion | Frame, robot: Robot | None = None, **kwargs: Any) -> ConformanceReport:
    """Run the check that fits ``obj``: task Jacobian, criterion gradient or frame."""
    if isinstance(obj, Task):
        return check_task_jacobian(obj, robot, **kwargs)
    if isinstance(obj, Criterion):
        return check_criterion_gradient(obj, robot, **kwargs)
    if isinstance(obj, Frame):
        return check_frame(obj, robot, **kwargs)
    raise TypeError(f"{obj!r} is not a Task, Criterion or Frame")


def check_plugin_class(cls: type, group: str) -> ConformanceReport:
    """Check the class-level contract of a plugin of ``group``.

    A subclass of the group's base class with no abstract method left, whose constructor
    is ``__init__(self, robot, *, ...)``: every other parameter can be passed by keyword
    and is described in the ``Args:`` section of the class docstring (or of a base class,
    for inherited parameters such as a task's ``target`` and ``weight``).

    Raises:
        ConformanceError: listing every problem found.
    """
    subject = f"{getattr(cls, '__module__', '?')}.{getattr(cls, '__qualname__', repr(cls))}"
    problems: list[str] = []
    try:
        registry.check_class(cls, group)
    except PluginError as exc:
        problems.append(str(exc))
    if not problems:
        if not registry.summary(cls):
            problems.append("the class has no docstring of its own (its first line is shown by `actionframes plugins`)")
        try:
            sig = inspect.signature(cls.__init__)  # type: ignore[misc]  # the class's own constructor
        except (TypeError, ValueError) as exc:  # pragma: no cover - C extension classes
            problems.append(f"cannot read the constructor signature: {exc}")
        else:
            params = list(sig.parameters.values())[1:]
            if (
                not params
                or params[0].name != "robot"
                or params[0].kind not in (inspect.Parameter.POSITIONAL_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD)
            ):
                problems.append(
                    "the constructor must take the robot as its first positional parameter: "
                    "__init__(self, robot, *, ...)"
                )
            for p in params[1:]:
                if p.kind is inspect.Parameter.POSITIONAL_ONLY:
                    problems.append(f"parameter {p.name!r} is positional-only; plugins are constructed from keywords")
                elif p.kind is inspect.Parameter.VAR_POSITIONAL:
                    problems.append(f"*{p.name} is not allowed; plugins are constructed from keywords")
            undocumented = [p.name for p in registry.parameters(cls) if not p.description]
            if undocumented:
                problems.append(
                    f"parameter(s) not described in the docstring's Args: section: {', '.join(undocumented)}"
                )
    report = ConformanceReport(
        check="plugin class",
        subject=subject,
        configurations=0,
        entries=0,
        max_error=0.0,
        worst=None,
        problems=tuple(problems),
    )
    if problems:
        raise ConformanceError(f"{subject}: " + "; ".join(problems), report)
    return report


# ----------------------------------------------------------------------------------------
# fake distributions, for testing registry behaviour
# ----------------------------------------------------------------------------------------
def fake_distribution(
    site: str | Path,
    name: str,
    version: str = "1.0",
    entry_points: Mapping[str, Mapping[str, str]] | None = None,
    modules: Mapping[str, str] | None = None,
) -> PathDistribution:
    """Write a minimal installed distribution into the folder ``site`` and return it.

    Creates ``site/<name>-<version>.dist-info/`` with ``METADATA`` and ``entry_points.txt``
    and one ``site/<module>.py`` per entry of ``modules``. Put ``site`` on ``sys.path``
    (e.g. ``monkeypatch.syspath_prepend``) to make the modules importable, and pass the
    returned distribution to the registry's ``distributions=`` argument.

    Args:
        site: folder standing in for site-packages (created if missing).
        name: distribution name, e.g. ``"my-plugins"``.
        version: distribution version.
        entry_points: group → {entry point name: ``"module:attr"``}.
        modules: module name → source text.
    """
    from importlib.metadata import PathDistribution

    site = Path(site)
    info = site / f"{name.replace('-', '_')}-{version}.dist-info"
    info.mkdir(parents=True, exist_ok=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: {version}\n", encoding="utf-8")
    lines: list[str] = []
    for group, eps in (entry_points or {}).items():
        lines.append(f"[{group}]")
        lines.extend(f"{ep} = {value}" for ep, value in eps.items())
        lines.append("")
    (info / "entry_points.txt").write_text("\n".join(lines), encoding="utf-8")
    for mod, source in (modules or {}).items():
        path = site / (mod.replace(".", "/") + ".py")
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(inspect.cleandoc(source) + "\n", encoding="utf-8")
    return PathDistribution(info)


# ----------------------------------------------------------------------------------------
# the reference tick
# ----------------------------------------------------------------------------------------
class ReferenceSolver(Solver):
    """The :class:`~actionframes.control.solver.Solver`, unchanged, as a class that overrides the
    solve: a :class:`~actionframes.control.controller.Controller` with it steps by
    :func:`reference_step` (the compiled tick runs Solver's own numerics, so a solver
    whose class overrides the solve gets the tick task by task), to compare the two."""

    def solve_prepared(self, *args: Any, **kwargs: Any) -> SolveResult:
        return super().solve_prepared(*args, **kwargs)


def reference_step(controller: Controller, dt: float) -> StepResult:
    """One tick of ``controller`` task by task in Python
    (:meth:`~actionframes.control.controller.Controller.step_task_by_task`): the reference the
    compiled tick (:mod:`actionframes.control._tick`) is tested against, to 1e-12.

    Args:
        controller: the controller to advance.
        dt: tick length [s] (> 0).
    """
    return controller.step_task_by_task(dt)


__all__ = [
    "ConformanceError",
    "ConformanceReport",
    "Discrepancy",
    "Configurations",
    "check_task_jacobian",
    "check_criterion_gradient",
    "check_frame",
    "check_conformance",
    "check_plugin_class",
    "rotation_vector",
    "fake_distribution",
    "ReferenceSolver",
    "reference_step",
]
