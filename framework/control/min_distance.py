r"""Hard minimum distances, kept by an active set over the solver's step.

A criterion's :meth:`~actionframes.descriptors.criterion.Criterion.min_distance_rows` (the collision
criterion's ``d_min``) are inequalities on the step of a tick, J_d Δq ≥ b = d_min − d,
linearised at its q (d + J_d Δq is the distance after the step, to first order, eq. 11).
:func:`keep_min_distances` takes the controller's step and:

1. returns it unchanged (the same object) when no row is short of its bound by more than
   ``MIN_DISTANCE_TOLERANCE``: pairs that stay beyond d_min get exactly the step they get
   without it;
2. otherwise adds every violated row to an active set as an equality J_d Δq = t (t = b
   at first), with the weight ``MIN_DISTANCE_WEIGHT`` × the top level's largest row
   weight, and solves the tick again. With two priority levels or more the rows are
   **appended to the top level** (priority 0): its rows (e.g. the feet) and the bounds are
   solved jointly, by the solver's active set together with the joint limits, so when
   they are compatible both are met, the feet's rows as precisely as without a bound
   (a level of bounds above the feet would move them, the feet's damped level below
   restoring only part of it). With one level the rows form a level of their own above
   it (a one-level step is scaled as a whole to the speed limits, which would shrink the
   bounds' share; a top level is scaled only when it alone exceeds them). The lower
   levels and the criteria (the potential among them) move in the null space of the
   bounds, so they cannot push a pair below its bound (but near a singularity of the
   bounds' level, where the projectors are damped: λ_N);
3. raises the target of an active row by what the step still misses of its bound,
   t ← t + (b − J_d Δq), and solves again, until every active row meets its bound within
   ``MIN_DISTANCE_TOLERANCE`` (at most ``MIN_DISTANCE_ITERATIONS`` solves in all). With
   t so tuned the step is the solver's minimiser subject to J_d Δq = b;
4. once every bound is met, releases an active row when the step without it (solved
   again) still keeps its pair at or beyond the bound: the row held the pair closer than
   the step wants (its multiplier was negative). So the active set is the inequalities'
   one: the step is the minimiser subject to J_d Δq ≥ b. (The multiplier is not read off
   the residual w (t − J_d Δq) of the bounds' level: the levels below press on the bounds
   through their exact null space, which that residual does not show.)

Which wins: a bound wins over every task. When the top level (the feet) cannot be met
together with a bound (the pair can be kept apart only by moving the feet), the top
level gives way, in least squares, to the bound; the lower levels keep their priorities
in what is left. A lower level that presses on a bound (a hand driven into an obstacle)
keeps only the freedom the bound leaves it, which can be nearly singular: the solver's
damping (``damping="adaptive"``) governs how fast it then moves the other joints. A bound
that the joint limits make unreachable is met as far as they allow, and the result says
``capped``. Every tick starts with no row active, so a row is released as soon as the
step moves away from its bound. The bounds are linear in the step, one row per body pair
at its closest shapes and points: where these jump (two parallel box faces, a body of
several shapes whose closest one changes), a bound is kept only to the size of the jump.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.control.solver import Solver, SolveResult
    from actionframes.descriptors.criterion import Criterion
    from actionframes.model.kinematics import Kinematics

#: the most solves per tick (the controller's first one included) that keep the bounds
MIN_DISTANCE_ITERATIONS = 12
#: how far [m] an active row's step may miss its bound, to first order
MIN_DISTANCE_TOLERANCE = 1e-7
#: an active row's weight relative to the top level's largest one: most of the row's
#: request is met in the first solve, so the target needs one or two raises at most
MIN_DISTANCE_WEIGHT = 1e4


def stacked_rows(kin: Kinematics, criteria: Iterable[Criterion]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Every criterion's minimum-distance rows at ``kin``, stacked: J_d (r, dof), b (r,) [m]."""
    found = [rows for rows in (c.min_distance_rows(kin) for c in criteria) if rows.b.shape[0]]
    if not found:
        return np.zeros((0, kin.q.shape[0])), np.zeros(0)
    if len(found) == 1:
        return found[0].J, found[0].b
    return np.concatenate([r.J for r in found]), np.concatenate([r.b for r in found])


def keep_min_distances(
    solver: Solver,
    res: SolveResult,
    kin: Kinematics,
    criteria: Iterable[Criterion],
    J: NDArray[np.float64],
    dx: NDArray[np.float64],
    w: NDArray[np.float64] | None,
    act: NDArray[np.float64] | None,
    levels: Sequence[int],
    dt: float,
    gradient: NDArray[np.float64] | None,
    qd: NDArray[np.float64] | None,
) -> SolveResult:
    """The tick's step with the criteria's hard minimum distances kept (module docstring).

    Args:
        solver: the solver that gave ``res``.
        res: its step for the tasks' rows alone.
        kin: the Kinematics of the tick (its q is the step's start).
        criteria: the controller's criteria (those without rows are skipped).
        J, dx, w, act: the tasks' stacked rows (m, dof), requests (m,), weights and
            activations (m,) or None (all 1), as given to the solver.
        levels: rows per priority level, highest first (sum m; empty without tasks).
        dt: tick length [s].
        gradient: the criteria's weighted gradient (dof,) or None, as given to the solver.
        qd: the last joint velocities (dof,), for the solver's acceleration limit.

    Returns:
        ``res`` itself when no bound is violated, else the solve with the active rows;
        its ``requested``, ``achieved`` and ``activation`` are those of the tasks' m rows,
        ``iterations`` counts every solve, ``capped`` is also set when a bound is still
        missed after ``MIN_DISTANCE_ITERATIONS`` solves.
    """
    Jd, b = stacked_rows(kin, criteria)
    if b.shape[0] == 0 or not np.any(b - Jd @ res.dq > MIN_DISTANCE_TOLERANCE):
        return res
    m = dx.shape[0]
    # the tasks' rows that share the bounds' level: priority 0's when there are lower levels,
    # none with one level (the bounds then a level of their own above it, see the docstring)
    top = int(levels[0]) if len(levels) > 1 else 0
    w_tasks = np.ones(m) if w is None else w
    a_tasks = np.ones(m) if act is None else act
    w_bound = MIN_DISTANCE_WEIGHT * max(1.0, float(w_tasks[:top].max()) if top else 1.0)
    lower = [int(k) for k in levels[1:]] if top else ([m] if m else [])
    active = np.zeros(b.shape[0], dtype=bool)  # the rows of the last solve
    target = b.copy()
    first = res
    solves = res.iterations
    budget = MIN_DISTANCE_ITERATIONS - 1  # solves left

    def solve(rows_on: NDArray[np.bool_]) -> SolveResult:
        nonlocal solves, budget
        budget -= 1
        if not rows_on.any():  # (the tasks' own step)
            return first
        r = int(rows_on.sum())
        stacked = solver.solve(
            np.concatenate([J[:top], Jd[rows_on], J[top:]]),
            np.concatenate([dx[:top], target[rows_on], dx[top:]]),
            q=kin.q,
            dt=dt,
            gradient=gradient,
            alpha=1.0,
            task_weights=np.concatenate([w_tasks[:top], np.full(r, w_bound), w_tasks[top:]]),
            activation=np.concatenate([a_tasks[:top], np.ones(r), a_tasks[top:]]),
            levels=[top + r, *lower] if lower else None,
            qd=qd,
        )
        solves += stacked.iterations
        return stacked

    met = False
    while budget > 0:
        short = b - Jd @ res.dq
        off = active & (np.abs(short) > MIN_DISTANCE_TOLERANCE)
        violated = ~active & (short > MIN_DISTANCE_TOLERANCE)
        if off.any() or violated.any():
            target[off] += short[off]
            active = active | violated
            res = solve(active)
            continue
        # every bound met: release a row the step does not need
        for row in np.flatnonzero(active):
            if budget <= 0:
                break
            without = active.copy()
            without[row] = False
            trial = solve(without)
            if np.all((b - Jd @ trial.dq)[~without] <= MIN_DISTANCE_TOLERANCE):
                active, res = without, trial
                target[row] = b[row]
                break
        else:
            met = True
            break
    else:
        met = not np.any(b - Jd @ res.dq > MIN_DISTANCE_TOLERANCE)
    if res is first:
        return res if met else dataclasses.replace(res, capped=True)
    keep = np.r_[0:top, top + int(active.sum()) : res.activation.shape[0]]  # the tasks' rows
    return dataclasses.replace(
        res,
        requested=dx,
        achieved=J @ res.dq,
        activation=res.activation[keep],
        iterations=solves,
        capped=res.capped or not met,
    )


__all__ = [
    "MIN_DISTANCE_ITERATIONS",
    "MIN_DISTANCE_TOLERANCE",
    "MIN_DISTANCE_WEIGHT",
    "keep_min_distances",
    "stacked_rows",
]
