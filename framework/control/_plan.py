"""Many descriptors built on the algebra evaluated in one compiled call: :class:`DescriptorPlan`.

A task built on :class:`~actionframes.descriptors.relative.RelativeKinematics` says so with an
``algebra`` attribute, ``(rel, flavour)``: the object and the flavour its x and J are
(every built-in on the algebra does, and a third-party task can). A plan made from such
tasks precomputes, once, the stacked headers, joint paths and rows of all of them; per
Kinematics it computes each derived frame's blocks once (the support frame...) and then x
(Σ dim,) and J (Σ dim, dof) of every task with one call, instead of one Python round trip
and one compiled call per task (docs/design.md §3). Make a new plan when the set of tasks changes;
the controller does (:func:`plan_for`, :meth:`DescriptorPlan.prime`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from numpy.typing import NDArray

from actionframes.descriptors._relative_kernels import (
    ERROR_CODES,
    GIVEN,
    HEADER,
    PLAN_CODES,
    SCRATCH_ROWS,
    WORK_ROWS,
    _plan,
    _plan_errors,
    _plan_with_errors,
)
from actionframes.descriptors.relative import Evaluation, RelativeKinematics, frame_blocks
from actionframes.errors import ParameterError
from actionframes.parameters import read_only

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.descriptors.frame import Frame
    from actionframes.descriptors.task import Task
    from actionframes.model.kinematics import Kinematics


def _compiled_spec(task: Task) -> tuple[tuple[RelativeKinematics, str] | None, str | None]:
    """The task's ``(RelativeKinematics, flavour)`` when a plan can compute it, else
    (None, why not)."""
    if task.velocity_level:
        return None, "a velocity-level task (its value depends on q̇)"
    spec = algebra_of(task)
    if spec is None:
        return None, f"{type(task).__name__} declares no 'algebra' (its own value and jacobian)"
    return spec, None


def _plan_flavour(task: Task, rel: RelativeKinematics, flavour: str) -> str:
    """The plan's flavour of a task on the algebra: "com" for a centre of mass, "euler_in"
    for Euler angles expressed in another frame than the reference."""
    if rel.is_com:
        if flavour != "position":
            raise ParameterError(f"DescriptorPlan: {type(task).__name__}: a centre of mass has position only")
        return "com"
    same = rel.algebra_inputs.same_rotation
    if flavour == "euler" and not same:
        return "euler_in"
    if flavour == "pose" and not same:
        raise ParameterError(f"DescriptorPlan: {type(task).__name__}: the pose flavour needs F = the reference")
    return flavour


def algebra_of(task: Task) -> tuple[RelativeKinematics, str] | None:
    """The ``(RelativeKinematics, flavour)`` a task declares as its ``algebra``, or None."""
    spec = getattr(task, "algebra", None)
    if spec is None:
        return None
    rel, flavour = spec
    if not isinstance(rel, RelativeKinematics) or flavour not in ("position", "euler", "pose", "polar", "inclination"):
        raise ParameterError(
            f"{type(task).__name__}: 'algebra' must be (RelativeKinematics, flavour) with a flavour "
            f"of position, euler, pose, polar, inclination; got {spec!r}"
        )
    return rel, flavour


class PlanArrays(NamedTuple):
    """A plan's stacked inputs of the compiled kernels (``_relative_kernels._plan``), one
    entry per task where not said otherwise; read-only arrays, made once by the plan."""

    #: every task's header (tasks,) of dtype ``HEADER``
    header: NDArray[np.void]
    #: the tasks' int parts (joint paths, rows, COM tables) concatenated
    ints: NDArray[np.int64]
    #: where each task's int part starts in ``ints`` (tasks + 1,)
    ioff: NDArray[np.int64]
    #: the tasks' COM weights concatenated
    weights: NDArray[np.float64]
    #: where each task's weights start in ``weights`` (tasks + 1,)
    woff: NDArray[np.int64]
    #: every task's flavour code (``PLAN_CODES``; ``GIVEN``: evaluated in Python)
    code: NDArray[np.int64]
    #: where each task's rows start in the stacked x and J (tasks + 1,)
    row: NDArray[np.int64]
    #: every task's reference slot in :attr:`DescriptorPlan.frames` (−1: none)
    g1: NDArray[np.int64]
    #: every task's F slot in :attr:`DescriptorPlan.frames` (−1: none)
    gF: NDArray[np.int64]
    #: every task's error code (``ERROR_CODES``; −1: its own error)
    ecode: NDArray[np.int64]


class DescriptorPlan:
    """x and J of several algebra-built tasks, stacked in their order, from one compiled call.

    Args:
        tasks: tasks that declare an ``algebra`` (see :func:`algebra_of`), of one robot.
        given: allow any task: those the call cannot compute (no ``algebra``, a
            velocity-level task, and, here, an error of its own) are evaluated in Python,
            their rows left to the caller by the kernels (flavour and error code ``GIVEN``)
            and filled by :meth:`evaluate` and :meth:`evaluate_errors` (the controller's
            compiled tick passes them in; :attr:`reasons` says why each is).

    Raises:
        ParameterError: a task without ``algebra``, or tasks of different robots.
    """

    def __init__(self, tasks: Sequence[Task], *, given: bool = False):
        self.tasks = list(tasks)
        if not self.tasks and not given:
            raise ParameterError("DescriptorPlan: give at least one task")
        from actionframes.descriptors.task import Task

        wrong = next((t for t in self.tasks if not isinstance(t, Task)), None)
        if wrong is not None:
            raise ParameterError(f"DescriptorPlan: every task must be a Task, got {type(wrong).__name__} {wrong!r}")
        self.robot = self.tasks[0].robot if self.tasks else None
        headers, ints, weights, codes, rows, g1, gF, errors = [], [], [], [], [0], [], [], []
        ioff, woff = [0], [0]
        self._frames: list[Frame] = []
        self._no_frames: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None
        #: why each task evaluated in Python is (None: compiled), in the tasks' order
        self.reasons: list[str | None] = []
        for task in self.tasks:
            if task.robot is not self.robot:
                raise ParameterError(f"DescriptorPlan: {type(task).__name__} is a task of another robot")
            spec, reason = _compiled_spec(task)
            if spec is not None:
                rel, flavour = spec
                flavour = _plan_flavour(task, rel, flavour)
                error = standard_error_code(task, flavour)
                if error < 0 and given:
                    spec, reason = None, "its error is its own, not its flavour's standard one"
            if spec is None:
                if not given:
                    raise ParameterError(f"DescriptorPlan: {type(task).__name__} declares no 'algebra'")
                self.reasons.append(reason)
                headers.append(np.zeros(1, dtype=HEADER))
                ioff.append(ioff[-1])
                woff.append(woff[-1])
                codes.append(GIVEN)
                errors.append(GIVEN)
                rows.append(rows[-1] + task.dim)
                g1.append(-1)
                gF.append(-1)
                continue
            self.reasons.append(None)
            inputs = rel.algebra_inputs
            headers.append(inputs.header)
            ints.append(inputs.ints)
            weights.append(inputs.weights)
            ioff.append(ioff[-1] + inputs.ints.shape[0])
            woff.append(woff[-1] + inputs.weights.shape[0])
            codes.append(PLAN_CODES[flavour])
            errors.append(error)
            rows.append(rows[-1] + task.dim)
            g1.append(self._frame_slot(inputs.reference_frame))
            gF.append(self._frame_slot(inputs.expressed_frame))
        ro = lambda a, t: _read_only(np.asarray(a, dtype=t))  # noqa: E731
        self._H = _read_only(np.concatenate(headers).astype(HEADER) if headers else np.zeros(0, dtype=HEADER))
        self._I = ro(np.concatenate(ints) if ints else np.zeros(0), np.int64)
        self._w = ro(np.concatenate(weights) if weights else np.zeros(0), np.float64)
        self._ioff, self._woff = ro(ioff, np.int64), ro(woff, np.int64)
        self._code, self._row = ro(codes, np.int64), ro(rows, np.int64)
        self._g1, self._gF = ro(g1, np.int64), ro(gF, np.int64)
        #: whether every task's ``error`` is its flavour's standard one (checked on sample
        #: values), so that :meth:`evaluate_errors` can compute them all in the same call
        self.standard_errors = all(e >= 0 for e, c in zip(errors, codes) if c != GIVEN)
        #: whether some tasks are evaluated in Python (a plan made with ``given=True``)
        self.has_given = any(c == GIVEN for c in codes)
        self._ecode = ro(errors, np.int64)
        #: rows of each task in the stacked x and J
        self.slices = tuple(slice(int(a), int(b)) for a, b in zip(rows[:-1], rows[1:]))
        self.dim = int(rows[-1])
        #: the stacked kernel inputs (:class:`PlanArrays`), read-only
        self.arrays = PlanArrays(
            self._H, self._I, self._ioff, self._w, self._woff, self._code, self._row, self._g1, self._gF, self._ecode
        )

    @property
    def frames(self) -> tuple[Frame, ...]:
        """The derived frames the tasks use (references and F evaluated through their
        methods), in the order of their slots (``arrays.g1``, ``arrays.gF``)."""
        return tuple(self._frames)

    def _frame_slot(self, frame: Frame | None) -> int:
        if frame is None:
            return -1
        for i, f in enumerate(self._frames):
            if f is frame:
                return i
        self._frames.append(frame)
        return len(self._frames) - 1

    def frame_arrays(self, kin: Kinematics) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The blocks of the derived frames the tasks use, stacked: (g, 4, 3), (g, 6, dof)."""
        n = kin.joint_axes.shape[0]
        if not self._frames:
            if self._no_frames is None or self._no_frames[1].shape[2] != n:
                self._no_frames = (read_only(np.zeros((1, 4, 3))), read_only(np.zeros((1, 6, n))))
            return self._no_frames
        if len(self._frames) == 1:  # views: no copies
            P, G = frame_blocks(self._frames[0], kin)
            return P[None], G[None]
        Pg = np.empty((len(self._frames), 4, 3))
        Gg = np.empty((len(self._frames), 6, n))
        for i, frame in enumerate(self._frames):
            Pg[i], Gg[i] = frame_blocks(frame, kin)
        return read_only(Pg), read_only(Gg)  # (all read-only: one signature per kernel)

    def evaluate(self, kin: Kinematics) -> Evaluation:
        """x (dim,) and J (dim, dof) of all tasks stacked in their order, fresh arrays."""
        Pg, Gg = self.frame_arrays(kin)
        x = np.empty(self.dim)
        J = np.empty((self.dim, kin.joint_axes.shape[0]))
        _plan(
            kin.joint_axes,
            kin.joint_anchors,
            kin.node_rotations,
            kin.node_positions,
            kin.body_coms,
            self._H,
            self._I,
            self._ioff,
            self._w,
            self._woff,
            self._code,
            self._row,
            self._g1,
            self._gF,
            Pg,
            Gg,
            x,
            J,
            *_scratch(J),
        )
        for task, rows in self._given():
            x[rows], J[rows] = task.value(kin), task.jacobian(kin)
        return Evaluation(x, J)

    def _given(self) -> list[tuple[Task, slice]]:
        """(task, rows) of the tasks evaluated in Python."""
        return [(t, r) for t, r, why in zip(self.tasks, self.slices, self.reasons) if why is not None]

    def evaluate_errors(self, kin: Kinematics, xc: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
        """x (dim,), J (dim, dof) and the errors e (dim,) of all tasks toward their commanded
        targets ``xc`` (dim,) (stacked in the tasks' order), from one compiled call; e_k is
        task k's ``error(xc_k, x_k)``. Only when :attr:`standard_errors` (else a
        ParameterError); fresh arrays."""
        if not self.standard_errors:
            raise ParameterError(
                "DescriptorPlan.evaluate_errors: a task of this plan has an error of its own; call each task's error"
            )
        xc = np.asarray(xc, dtype=np.float64)
        if xc.shape != (self.dim,):
            raise ParameterError(f"DescriptorPlan.evaluate_errors: xc must have shape ({self.dim},), got {xc.shape}")
        Pg, Gg = self.frame_arrays(kin)
        x = np.empty(self.dim)
        J = np.empty((self.dim, kin.joint_axes.shape[0]))
        e = np.empty(self.dim)
        _plan_with_errors(
            kin.joint_axes,
            kin.joint_anchors,
            kin.node_rotations,
            kin.node_positions,
            kin.body_coms,
            self._H,
            self._I,
            self._ioff,
            self._w,
            self._woff,
            self._code,
            self._row,
            self._g1,
            self._gF,
            Pg,
            Gg,
            x,
            J,
            self._ecode,
            xc,
            e,
            *_scratch(J),
        )
        for task, rows in self._given():
            x[rows], J[rows] = task.value(kin), task.jacobian(kin)
            e[rows] = task.error(xc[rows].copy(), x[rows].copy())
        return x, J, e

    def prime(self, kin: Kinematics) -> NDArray[np.float64]:
        """Evaluate all tasks at ``kin`` in one call and hand each its rows, so that its
        ``value(kin)`` and ``jacobian(kin)`` (an :class:`~actionframes.descriptors.evaluated_task.EvaluatedTask`'s)
        are served without another call. The tasks get read-only views of one stacked pair;
        returns the stacked J (dim, dof) (the controller's, which passes it to the solver
        instead of stacking the tasks' rows again)."""
        x, J = self.evaluate(kin)
        x.flags.writeable = False
        for task, rows, why in zip(self.tasks, self.slices, self.reasons):
            if why is not None:
                continue
            Jt = J[rows]
            Jt.flags.writeable = False
            task.serve(kin, x[rows], Jt)  # type: ignore[attr-defined]  # an EvaluatedTask (its algebra says so)
        return J

    def __repr__(self) -> str:
        given = sum(why is not None for why in self.reasons)
        return f"DescriptorPlan({len(self.tasks)} tasks, dim={self.dim}{f', {given} given' if given else ''})"


_SAMPLES = 3  # sample pairs on which a task's error is compared with its flavour's standard one


def standard_error_code(task: Task, flavour: str) -> int:
    """The ``ERROR_CODES`` entry of the flavour's standard error when ``task.error`` gives
    the same on sample (target, value) pairs (to 1e-12), else −1 (its own error)."""
    kind = {"euler": "euler", "euler_in": "euler", "pose": "pose", "polar": "polar"}.get(flavour, "difference")
    code = ERROR_CODES[kind]
    rng = np.random.default_rng(0)
    row = np.array([0, task.dim], dtype=np.int64)
    for _ in range(_SAMPLES):
        t, v = rng.uniform(-1.0, 1.0, (2, task.dim))
        if kind == "polar":  # (θ, φ) away from the poles
            t[0], v[0] = 0.7 + 0.4 * t[0], 0.7 + 0.4 * v[0]
        want = np.empty(task.dim)
        _plan_errors(read_only(np.array([code], dtype=np.int64)), read_only(row), read_only(t), read_only(v), want)
        try:
            got = np.asarray(task.error(t.copy(), v.copy()), dtype=float)
        except Exception:  # noqa: BLE001  # any failure: the task keeps its own path
            return -1
        if got.shape != want.shape or not np.allclose(got, want, rtol=0.0, atol=1e-12):
            return -1
    return code


def plan_for(tasks: list[Task], least: int = 2) -> DescriptorPlan | None:
    """A plan of those ``tasks`` that it can prime (an EvaluatedTask declaring its ``algebra``),
    or None when fewer than ``least`` are (below two, one call each is as good, unless the
    plan is for the compiled tick)."""
    from actionframes.descriptors.evaluated_task import EvaluatedTask

    chosen = [t for t in tasks if isinstance(t, EvaluatedTask) and algebra_of(t) is not None]
    return DescriptorPlan(chosen) if chosen and len(chosen) >= least else None


def _scratch(J: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The plan kernel's scratch for a J of J.shape[1] dofs."""
    return np.empty((SCRATCH_ROWS, 3)), np.empty((WORK_ROWS, J.shape[1]))


def _read_only(a: NDArray) -> NDArray:
    a.flags.writeable = False
    return a


__all__ = ["DescriptorPlan", "PlanArrays", "algebra_of", "plan_for"]
