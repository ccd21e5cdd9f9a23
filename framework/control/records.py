"""The records of a control tick: :class:`StepResult` and :class:`Recording`.

The compiled tick (:mod:`actionframes.control._tick`) returns its outputs packed in two arrays.
Its records are :class:`StepResult` and :class:`~actionframes.control.solver.SolveResult` whose
fields are read from those arrays when they are accessed: a 1 kHz loop that reads only q
does not pay for making the rest. They compare, print and copy as the plain records (a
copy or ``dataclasses.replace`` gives a plain one).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field, fields
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from actionframes.collision.potential import CollisionValue
from actionframes.control._tick import FO_DAMPING, FO_SPEED_SCALE, IO_CAPPED, IO_HELD, IO_ITERATIONS, interval_error
from actionframes.control.solver import SolveResult
from actionframes.descriptors.criterion import CriterionValue, JointQuadratic

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.control._tick import TickOutputs
    from actionframes.descriptors.task import Task


@dataclass(frozen=True, slots=True)
class StepResult:
    """The record of one control tick.

    Attributes:
        t: time at the end of the tick [s].
        q: joint vector after the tick (dof,) [rad or m].
        qd: joint velocities of the tick, Δq/Δt (dof,) [rad/s or m/s]; a floating body's rotational
            entries are its body-frame angular velocity [rad/s] (see :class:`Kinematics`).
        errors: task name → Δe (m,), the error toward the commanded target x_c(t), at the
            configuration the tick started from.
        values: task name → the task value x (m,) at that configuration.
        targets: task name → the commanded target x_c(t) used this tick (m,).
        goals: task name → the goal (the end of the task's trajectory) (m,).
        activations: task name → activation a used this tick.
        costs: criterion name → H (weights applied).
        criteria: criterion name → its full value record (e.g. the collision distances).
        solver: the solver's report (requested and achieved task motion, locked joints, ...).
    """

    t: float
    q: NDArray[np.float64]
    qd: NDArray[np.float64]
    errors: Mapping[str, NDArray[np.float64]]
    values: Mapping[str, NDArray[np.float64]]
    targets: Mapping[str, NDArray[np.float64]]
    goals: Mapping[str, NDArray[np.float64]]
    activations: Mapping[str, float]
    costs: Mapping[str, float]
    criteria: Mapping[str, CriterionValue]
    solver: SolveResult
    tasks: Mapping[str, Task] = field(repr=False, default_factory=dict)
    half_widths: Mapping[str, NDArray[np.float64]] = field(repr=False, default_factory=dict)

    @property
    def goal_errors(self) -> dict[str, NDArray[np.float64]]:
        """Task name → the task's error toward its goal, error(goal, x) (m,), at the
        configuration the tick started from (computed on access); for an interval
        component, the distance to the goal interval (0 inside)."""
        tasks, goals, values, halves = self.tasks, self.goals, self.values, self.half_widths
        return {n: _goal_error(tasks[n], goals[n], values[n], halves.get(n)) for n in values}

    def goal_error(self, name: str) -> float:
        """|error(goal, x)| of one task (intervals: the distance outside them)."""
        return float(
            np.linalg.norm(
                _goal_error(self.tasks[name], self.goals[name], self.values[name], self.half_widths.get(name))
            )
        )


def _goal_error(
    task: Task, goal: NDArray[np.float64], x: NDArray[np.float64], half: NDArray[np.float64] | None
) -> NDArray[np.float64]:
    e = np.asarray(task.error(goal, x), dtype=float)
    return e if half is None else interval_error(e, half)[0]


@dataclass(frozen=True)
class Recording:
    """What :meth:`Controller.run` recorded, one row per tick.

    Attributes:
        t: (k,) [s]; q: (k, dof); qd: (k, dof).
        goal_errors: task name → (k, m); costs: criterion name → (k,).
        results: the :class:`StepResult` of every tick.
    """

    t: NDArray[np.float64]
    q: NDArray[np.float64]
    qd: NDArray[np.float64]
    goal_errors: Mapping[str, NDArray[np.float64]]
    costs: Mapping[str, NDArray[np.float64]]
    results: tuple[StepResult, ...] = field(repr=False)


class _OnAccess(Mapping[str, Any]):
    """A tick's record whose entries are made when read: the names in order (``_names``),
    each entry from :meth:`__getitem__`."""

    __slots__ = ("_names",)
    _names: Mapping[str, Any]

    def __iter__(self) -> Iterator[str]:
        return iter(self._names)

    def __len__(self) -> int:
        return len(self._names)

    def __repr__(self) -> str:
        return repr(dict(self))


class CriterionRecords(_OnAccess):
    """Criterion name → its value at the tick's configuration q. The compiled tick
    computes the joint-space quadratics' gradients itself: their records are made from
    their forms on first access, with the operations of their ``evaluate`` (which the
    conformance check holds to the form), and keep only q, not the tick's Kinematics. It
    computes the collision potentials too: their records are read from its outputs ``fo``
    (``at`` says where) on first access."""

    __slots__ = ("_q", "_forms", "_values", "_fo", "_at", "_potentials")

    def __init__(
        self,
        q: NDArray[np.float64],
        forms: Mapping[str, JointQuadratic],
        values: dict[str, CriterionValue],
        names: Mapping[str, Any],
        fo: NDArray[np.float64],
        at: TickOutputs,
        potentials: Mapping[str, tuple],
    ):
        self._q, self._forms, self._values, self._names = q, forms, values, names
        self._fo, self._at, self._potentials = fo, at, potentials

    def __getitem__(self, name: str) -> CriterionValue:
        v = self._values.get(name)
        if v is None:
            potential = self._potentials.get(name)
            v = self._values[name] = self._quadratic(name) if potential is None else self._potential(*potential)
        return v

    def _quadratic(self, name: str) -> CriterionValue:
        form = self._forms[name]
        d = self._q[form.joints] - form.centre
        gd = d * form.stiffness
        g = np.zeros(self._q.shape[0])
        g[form.joints] = gd
        return CriterionValue(0.5 * float(d @ gd), g)

    def _potential(self, c: int, k0: int, k1: int, pairs: tuple[tuple[str, str], ...]) -> CollisionValue:
        fo, at = self._fo, self._at
        n = at.n
        costs, grads, dist = fo[at.costs], fo[at.gradients], fo[at.distances]
        xa, xb, nrm = (fo[span].reshape(-1, 3) for span in (at.points_a, at.points_b, at.normals))
        arrays = (grads[c * n : (c + 1) * n], dist[k0:k1], xa[k0:k1], xb[k0:k1], nrm[k0:k1])
        for a in arrays:
            a.flags.writeable = False
        g, d, pa, pb, nr = arrays
        return CollisionValue(float(costs[c]), g, d, pa, pb, pairs, nr)


class _TaskRows(_OnAccess):
    """Task name → its rows of one stacked array (the compiled tick's x or Δe), read-only
    views made on access."""

    __slots__ = ("_array",)

    def __init__(self, array: NDArray[np.float64], rows: Mapping[str, slice]):
        self._array, self._names = array, rows

    def __getitem__(self, name: str) -> NDArray[np.float64]:
        return self._array[self._names[name]]


class _Costs(_OnAccess):
    """Criterion name → H, read from :class:`CriterionRecords`."""

    __slots__ = ("_records",)

    def __init__(self, records: CriterionRecords):
        self._records, self._names = records, records  # the names in order: the records' own

    def __getitem__(self, name: str) -> float:
        return self._records[name].cost


def _read_only_view(a: NDArray[np.float64], span: slice) -> NDArray[np.float64]:
    v = a[span]
    v.flags.writeable = False
    return v


class _Packed:
    """The parts shared by the records read from the compiled tick's packed outputs: one
    slot, ``_r``, holds what they are made from; the dataclass fields are properties."""

    __slots__ = ()
    _plain: type  # the plain record class

    def __new__(cls, *args: Any, **kwargs: Any) -> Any:
        # what calls the class (dataclasses.replace, copies) gets the plain record
        return cls._plain(*args, **kwargs)

    def __reduce__(self) -> tuple:
        return self._plain, tuple(getattr(self, f.name) for f in fields(self._plain))


class PackedSolveResult(_Packed, SolveResult):
    """A :class:`~actionframes.control.solver.SolveResult` read from the compiled tick's outputs
    ``fo``, ``io`` (:class:`~actionframes.control._tick.TickOutputs` says where each part is)."""

    __slots__ = ("_r",)
    _r: tuple
    _plain = SolveResult

    @classmethod
    def make(
        cls, fo: NDArray[np.float64], io: NDArray[np.int64], at: TickOutputs, col_names: tuple[str, ...]
    ) -> PackedSolveResult:
        """The record of outputs ``fo``, ``io``; ``col_names``: the controlled joints' names."""
        record = object.__new__(cls)
        _SET_SOLVE(record, (fo, io, at, col_names))
        return record

    dq = property(lambda self: _read_only_view(self._r[0], self._r[2].dq))
    task_motion = property(lambda self: _read_only_view(self._r[0], self._r[2].task_motion))
    nullspace_motion = property(lambda self: _read_only_view(self._r[0], self._r[2].nullspace_motion))
    requested = property(lambda self: _read_only_view(self._r[0], self._r[2].active(self._r[1])[0]))
    activation = property(lambda self: _read_only_view(self._r[0], self._r[2].active(self._r[1])[1]))
    achieved = property(lambda self: _read_only_view(self._r[0], self._r[2].active(self._r[1])[2]))
    speed_scale = property(lambda self: float(self._r[0][FO_SPEED_SCALE]))
    damping = property(lambda self: float(self._r[0][FO_DAMPING]))
    iterations = property(lambda self: int(self._r[1][IO_ITERATIONS]))
    capped = property(lambda self: bool(self._r[1][IO_CAPPED]))
    N = property(lambda self: None)

    @property
    def locked(self) -> tuple[str, ...]:
        fo, io, at, names = self._r
        if not io[IO_HELD]:
            return ()
        return tuple(names[j] for j in np.flatnonzero(io[at.locked()]).tolist())


class PackedStepResult(_Packed, StepResult):
    """A :class:`StepResult` read from the compiled tick's outputs (see
    :class:`PackedSolveResult`) and the tick's inputs."""

    __slots__ = ("_r",)
    _r: tuple
    _plain = StepResult

    @classmethod
    def make(
        cls,
        t: float,
        fo: NDArray[np.float64],
        at: TickOutputs,
        rows: Mapping[str, slice],
        names: list[str],
        targets: list[NDArray[np.float64]],
        goals: list[NDArray[np.float64]],
        activations: list[float],
        criteria: CriterionRecords,
        solver: SolveResult,
        tasks: Mapping[str, Task],
        half_widths: Mapping[str, NDArray[np.float64]],
    ) -> PackedStepResult:
        """The record of the tick that ended at ``t`` [s]; ``names`` in stacking order,
        with their commanded ``targets``, ``goals`` and ``activations`` of the tick."""
        record = object.__new__(cls)
        _SET_STEP(record, (t, fo, at, rows, names, targets, goals, activations, criteria, solver, tasks, half_widths))
        return record

    t = property(lambda self: self._r[0])
    q = property(lambda self: _read_only_view(self._r[1], self._r[2].q))
    qd = property(lambda self: _read_only_view(self._r[1], self._r[2].qd))
    errors = property(lambda self: _TaskRows(_read_only_view(self._r[1], self._r[2].errors), self._r[3]))
    values = property(lambda self: _TaskRows(_read_only_view(self._r[1], self._r[2].x), self._r[3]))
    targets = property(lambda self: dict(zip(self._r[4], self._r[5])))
    goals = property(lambda self: dict(zip(self._r[4], self._r[6])))
    activations = property(lambda self: dict(zip(self._r[4], self._r[7])))
    costs = property(lambda self: _Costs(self._r[8]))
    criteria = property(lambda self: self._r[8])
    solver = property(lambda self: self._r[9])
    tasks = property(lambda self: self._r[10])
    half_widths = property(lambda self: self._r[11])


# the slot's own setter: the frozen dataclasses' __setattr__ refuses every name
_SET_SOLVE = PackedSolveResult.__dict__["_r"].__set__
_SET_STEP = PackedStepResult.__dict__["_r"].__set__


__all__ = ["StepResult", "Recording"]
