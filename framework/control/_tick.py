"""The controller's compiled tick: the tasks, the criteria, the solve and the integration
in one compiled call.

Every controller ticks by it, unless its solver's class overrides the solve. A tick is:
the target generators; in Python, from a Kinematics of q (views of the forward pass the
previous call made at its q after the tick, when nothing changed q since), the tasks the
call does not compute (``value``/``jacobian`` of their own, or an error of their own), the
criteria it does not compute (neither a joint-space quadratic nor a collision potential,
or with minimum distances) and the blocks of the frames that have no
:meth:`~actionframes.descriptors.frame.DerivedFrame.form` - only when there are any - and **one** call
(:func:`_tick`) that

0. computes the Kinematics of q (one forward pass; the one made in Python, when there is
   one, is taken instead) and the blocks of the derived frames given by their
   :class:`~actionframes.descriptors.frame_form.FrameForm` (the support and COM frames);
1. evaluates every task's x, J and error toward its commanded target: those on the algebra
   by the plan's kernel, the joint, momentum and distance tasks by their
   :class:`~actionframes.descriptors.task_form.TaskForm`, the others from the rows given;
2. forms the rows: interval targets (:func:`interval_rows`), gains, activations,
   weights; the rows of tasks at activation 0 are left out;
3. sums the criteria's gradients (:func:`weighted_gradient`'s terms), in the order they
   were added, each times its α: the
   joint-space quadratics (:meth:`~actionframes.descriptors.criterion.Criterion.joint_quadratic`)
   and the collision potentials
   (:meth:`~actionframes.descriptors.criterion.Criterion.collision_potential`) computed there, the
   others given;
4. solves (the solver's kernel; with two or more priority levels among the active tasks,
   its levels kernel) and integrates (a floating body on SO(3)), clipped to the
   joint limits;
5. when a tick needs a Kinematics in Python, makes the forward pass at the q after the tick
   for the next one.

Then the criteria that give hard minimum distances are asked for their rows, and a tick
whose step would violate one is solved again with them, in Python
(:func:`~actionframes.control.min_distance.keep_min_distances`).

It computes what the tick task by task computes, with the same operations in the same
order, so the two agree to rounding (the tests require 1e-12; the compiled solver's
rounding depends on the code it is compiled into, and where a lower priority level's
saturations hinge on the last bits, such a tick's step can differ more). Between Python
and compiled code every call costs a few µs (its arguments unboxed, its results boxed),
more than the arithmetic of a humanoid's tick: hence one call, with its fixed arrays
packed into two (:mod:`actionframes._jit.packing`).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from actionframes._jit.borrowed import borrowed
from actionframes._jit.packing import float_part, indices, int_part, pack
from actionframes.collision.potential import CollisionPotential, potential_kernel
from actionframes.control._plan import standard_error_code
from actionframes.control.solver import MAX_ITERATIONS, level_ends, squares_finite
from actionframes.control.solver import levels_kernel as _levels_kernel
from actionframes.control.solver import solve_kernel as _solve_kernel
from actionframes.descriptors._relative_kernels import PLAN_CODES, SCRATCH_ROWS, WORK_ROWS, _plan_with_errors
from actionframes.descriptors.criterion import Criterion, JointQuadratic
from actionframes.descriptors.frame import DerivedFrame
from actionframes.descriptors.frame_form import as_form, form_arrays, forms_kernel
from actionframes.descriptors.relative import tree_arrays
from actionframes.descriptors.task import Task
from actionframes.descriptors.task_form import FORM_CODES, checked_form, distance_forms_kernel, task_forms_kernel
from actionframes.errors import ConfigurationError
from actionframes.model import _kernels as K
from actionframes.model.base_rotation import integrate_rotations

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.control._plan import DescriptorPlan
    from actionframes.control.solver import Solver
    from actionframes.model.kinematics import Kinematics

#: Width of the zone inside each bound of an interval target over which its row blends
#: in, as a fraction of the interval's half width (``controller.INTERVAL_BLEND``).
INTERVAL_BLEND = 0.2


@njit(cache=True, nogil=True)
def interval_rows(e, half, eI, a):
    """The error and row activation of interval components, into eI and a (dim,): with
    e the error toward the interval's centre (dim,) and half its half widths h (dim,; 0: a
    plain component, passed through with activation 1), Δe = 0 inside, the distance to the
    nearer bound outside (sign(e)·(|e| − h)); a = 1 outside and at the bound, 0 deeper
    inside than ``INTERVAL_BLEND``·h, smoothstep in between, so a row blends in
    continuously as the value nears a bound and drops out (leaving its freedom to the
    other tasks) inside. The compiled tick's and the Python code's one copy
    (:func:`interval_error`)."""
    for r in range(e.shape[0]):
        h = half[r]
        if h > 0.0:
            d = abs(e[r]) - h  # > 0 outside
            eI[r] = np.sign(e[r]) * max(d, 0.0)
            zone = INTERVAL_BLEND * h
            s = min(max(-d / zone, 0.0), 1.0) if zone > 0.0 else 0.0  # depth inside the zone, 0..1
            a[r] = 1.0 - s * s * (3.0 - 2.0 * s)
        else:
            eI[r] = e[r]
            a[r] = 1.0


def interval_error(
    e: NDArray[np.float64], half: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(Δe, a), both (dim,): :func:`interval_rows` of the error e (dim,) toward the
    interval's centre and the half widths ``half`` (dim,), as new arrays."""
    e = np.ascontiguousarray(e, dtype=np.float64)
    out, a = np.empty(e.shape[0]), np.empty(e.shape[0])
    interval_rows(e, np.ascontiguousarray(half, dtype=np.float64), out, a)
    return out, a


@njit(cache=True, nogil=True)
def _add_weighted(g, gc, alpha, first):
    """g ← α·gc when ``first``, else g + α·gc (dof,): one criterion's term of the sum of
    the gradients, α = 1 not multiplied."""
    for j in range(g.shape[0]):
        v = gc[j] if alpha == 1.0 else alpha * gc[j]
        g[j] = v if first else g[j] + v


@njit(cache=True, nogil=True)
def weighted_gradient(alpha, G, g):
    """Σ α_c G[c] into g (dof,) over the criteria c (their gradients G (k, dof), their α
    (k,)) in their order, those with α > 0 only (g = 0 when none is). Returns whether any
    counted. The compiled tick sums its criteria by the same terms (:func:`_gradient`)."""
    first = True
    for c in range(alpha.shape[0]):
        if alpha[c] > 0.0:
            _add_weighted(g, G[c], alpha[c], first)
            first = False
    if first:
        g[:] = 0.0
    return not first


@njit(cache=True, nogil=True)
def _rows(e, half, gain, act, weight, row, velocity, xc, dt, J, eI, dx, w, a):
    """Δe after the interval targets into eI (dim,), and the active tasks' rows: Δx =
    gain·Δe (a velocity-level task: Δx = x_c·Δt), weights and activations into the first m
    of dx, w, a (dim,), and their rows of J (dim, n) moved up to its first m. Returns m (see
    ``_tick``)."""
    interval_rows(e, half, eI, a)  # a: the rows' blends, times the activations below
    i = 0
    for k in range(act.shape[0]):
        if act[k] > 0.0:
            for r in range(row[k], row[k + 1]):  # i ≤ r: what row i is written over was read
                if velocity[k]:
                    dx[i] = xc[r] * dt
                else:
                    dx[i] = eI[r] * gain[k] if gain[k] != 1.0 else eI[r]
                w[i] = weight[r]
                a[i] = act[k] * a[r]
                if i != r:
                    J[i] = J[r]
                i += 1
    return i


#: the parts of the packed inputs (:mod:`actionframes._jit.packing`, :func:`_tick`), in their order
INT_PARTS = (
    "I",
    "ioff",
    "woff",
    "code",
    "row",
    "g1",
    "gF",
    "ecode",
    "kind",
    "index",
    "qj",
    "qoff",
    "priority",
    "cols",
    "body_node",
    "rot_dof",
    "tree",
    "fbody",
    "fheading",
    "fnode",
    "fchain_off",
    "fchain",
    "fslot",
    "parent",
    "jtype",
    "dof",
    "cp_ints",
    "cp_ioff",
    "cp_foff",
    "cp_koff",
    "velocity",
    "given_rows",
    "given_own",
    "tf_code",
    "tf_ints",
    "tf_off",
    "tf_row0",
    "tf_row1",
    "td_pairs",
    "td_ints",
    "td_ioff",
    "td_foff",
    "td_row",
)
FLOAT_PARTS = (
    "wts",
    "half",
    "gain",
    "weight",
    "qc",
    "qk",
    "qmin",
    "qmax",
    "com_local",
    "Winv",
    "no_vmax",
    "tree_offsets",
    "fpoint",
    "fweight",
    "cp_floats",
    "cp_params",
    "mass",
    "inertia_local",
    "td_floats",
)
#: each part's index, by name (``INTS.row``): constants in the compiled code
INTS, FLOATS = indices("IntParts", INT_PARTS), indices("FloatParts", FLOAT_PARTS)
#: the order of the tick's numbers at the end of its per-tick array (written by
#: :meth:`CompiledTick.run`, read by :func:`_tick`)
PARAMETERS = (
    "dt",
    "damping",
    "damping_min",
    "damping_max",
    "singular_threshold",
    "brake",
    "limit_margin",
    "limit_zone",
    "acc_dt2",
    "nullspace_damping",
    "adaptive",
    "lock_limits",
    "need_com",
    "next_kinematics",
)
_N_PARAMETERS = len(PARAMETERS)
PARAM = indices("Parameters", PARAMETERS)
#: the head of the per-tick ``given`` array (:func:`_tick`): whether frame blocks are given,
#: the number of frame slots, the number of gradients given
GIVEN = indices("GivenHead", ("frames", "slots", "gradients"))
_GIVEN_HEAD = len(GIVEN)
#: the floats per node of the packed tree (``Robot``'s tree offsets): R_off (9), p_off (3), axis (3)
_NODE_FLOATS = 15


@njit(cache=True, nogil=True)
def _tick(H, ints, floats, dyn, given, work):
    """:func:`_tick_parts` of packed inputs, for a tick without collision potentials (the
    distance code is not compiled into it; :func:`_tick_with_potentials` has it). Six
    arguments, since from cold caches each array argument costs up to 1 µs to unbox: the
    plan's header H, the plan's, rows', criteria's, solver's, tree's and frame forms' fixed
    arrays in ``ints`` and ``floats``
    (:mod:`actionframes._jit.packing`, parts ``INT_PARTS`` and ``FLOAT_PARTS``), and per tick
    ``dyn`` = [commanded targets (dim,), the tasks' activations, the criteria's α, q̇Δt of
    the last step and the speed limits times Δt (n_c each), the ``PARAMETERS``, q (dof,),
    the warm start (n_c,), the Kinematics' q̇ (dof,)] and ``given`` = [its head ``GIVEN``:
    whether a Kinematics is given, whether frame blocks are, the number g of frame slots,
    the number k of gradients; then those given: the Kinematics' node rotations (nodes, 3,
    3) and positions (nodes, 3), joint axes and anchors (dof, 3 each), the frames' blocks P
    (g, 4, 3) and G (g, 6, dof), the criteria's gradients (k, dof), the Python tasks' x and
    J (their rows), and the errors of those of an error of their own, each flattened], and
    ``work``, the call's scratch (its parts:
    :func:`work_sizes`; its contents on entry do not matter).

    The arguments are :func:`~actionframes._jit.borrowed.borrowed` on entry, and every
    scratch array is a part of ``work``: the kernels then pass and view arrays that are
    not reference counted (counting took about 40% of the call's time).

    The Kinematics of q (the body-rate convention) is computed here, unless one made in
    Python is given; so are the blocks of the frames given by their forms (written into
    their slots of the blocks given, or of zeros).

    Returns the outputs packed into two arrays (one boxed array costs less than a tuple
    of many; :class:`TickOutputs` reads them): floats [λ, speed scale, q after the tick,
    q̇, dq, J#Δx, N z (dof each), the collision potentials' costs, gradients (dof each),
    distances, closest points a and b and normals (k, 3k, 3k, 3k over all pairs), x, Δe (dim
    each), the forward pass at q after the tick when parameter ``next_kinematics`` asks for
    it (zeros if nothing was solved), Δx, activations, achieved (m each)] and ints [finite, held, iterations, capped,
    m, locked, the warm start (n_c each)]."""
    H, ints, floats, dyn, given, work = _borrowed_inputs(H, ints, floats, dyn, given, work)
    sizes = work_sizes(ints, floats, int(given[GIVEN.slots]))
    Rn, pn, axes, anchors = _kinematics(ints, floats, dyn, work, sizes)
    none, n = work[:0], axes.shape[0]  # no potentials, no distance tasks: empty views
    return _pack_outputs(
        *_tick_parts(
            H,
            ints,
            floats,
            dyn,
            given,
            work,
            sizes,
            Rn,
            pn,
            axes,
            anchors,
            none,
            none.reshape((0, n)),
            none,
            none.reshape((0, 3)),
            none.reshape((0, 3)),
            none.reshape((0, 3)),
            none,
            none.reshape((0, n)),
        )
    )


@njit(cache=True, nogil=True)
def _tick_with_potentials(H, ints, floats, dyn, given, work):
    """:func:`_tick` with the collision potentials and the distance tasks
    (:func:`~actionframes.descriptors.task_form.distance_forms_kernel`) computed in the call."""
    H, ints, floats, dyn, given, work = _borrowed_inputs(H, ints, floats, dyn, given, work)
    sizes = work_sizes(ints, floats, int(given[GIVEN.slots]))
    Rn, pn, axes, anchors = _kinematics(ints, floats, dyn, work, sizes)
    # named, not *_potentials(...): numba inlines _tick_parts only into a call without *args
    pcost, pgrad, pdist, pxa, pxb, pnrm = _potentials(ints, floats, Rn, pn, axes, anchors)
    dist_x, dist_J = _distances(ints, floats, Rn, pn, axes, anchors)
    return _pack_outputs(
        *_tick_parts(
            H,
            ints,
            floats,
            dyn,
            given,
            work,
            sizes,
            Rn,
            pn,
            axes,
            anchors,
            pcost,
            pgrad,
            pdist,
            pxa,
            pxb,
            pnrm,
            dist_x,
            dist_J,
        )
    )


@njit(cache=True, nogil=True)
def _borrowed_inputs(H, ints, floats, dyn, given, work):
    """The tick's arguments :func:`~actionframes._jit.borrowed.borrowed`: they outlive the call,
    and nothing it returns is a view of them."""
    return borrowed(H), borrowed(ints), borrowed(floats), borrowed(dyn), borrowed(given), borrowed(work)


#: the workspace's parts (:func:`work_sizes`), by name
WORK = indices(
    "WorkParts",
    (
        "kinematics",
        "kinematics_at",
        "coms",
        "P",
        "G",
        "x",
        "J",
        "e",
        "S",
        "W",
        "eI",
        "dx",
        "weights",
        "activations",
        "gradient",
        "gradient_scratch",
    ),
)
#: the int outputs (:func:`_pack_outputs`): finite, held, iterations, capped, m, then the
#: locked joints and the warm start (n_c each) from ``IO_LOCKED``
IO_FINITE, IO_HELD, IO_ITERATIONS, IO_CAPPED, IO_M, IO_LOCKED = range(6)
#: the float outputs' first two: the damping λ and the speed scale (the parts after them:
#: :class:`TickOutputs`)
FO_DAMPING, FO_SPEED_SCALE, _FO_PARTS = range(3)


@njit(cache=True, nogil=True)
def work_sizes(ints, floats, slots):
    """The sizes of the parts of the tick's workspace (see :func:`_tick`), in the order of
    ``WORK``: the Kinematics (node rotations and positions, joint axes and anchors) and the q it
    was made of (a flag and q: the next call need not make it again), the bodies'
    COMs, the frames' blocks P and G (``slots`` of them), x, J, e, the plan's S and W, Δe,
    Δx, weights, activations (dim each), and two gradients (dof each)."""
    body_node, row, qmin, offsets = (
        int_part(ints, INTS.body_node),
        int_part(ints, INTS.row),
        float_part(ints, floats, FLOATS.qmin),
        float_part(ints, floats, FLOATS.tree_offsets),
    )
    nn, n, dim = offsets.shape[0] // _NODE_FLOATS, qmin.shape[0], row[-1]
    return (
        12 * nn + 6 * n,
        8 * ((n + 8) // 8),  # 1 + n, rounded up to 64 bytes: the parts after it keep their alignment
        3 * body_node.shape[0],
        12 * slots,
        6 * slots * n,
        dim,
        dim * n,
        dim,
        3 * SCRATCH_ROWS,
        WORK_ROWS * n,
        dim,
        dim,
        dim,
        dim,
        n,
        n,
    )


@njit(cache=True, nogil=True)
def _work_part(work, sizes, k):
    """Part k of the workspace (1-d; see :func:`work_sizes`)."""
    o = 0
    for i in range(k):
        o += sizes[i]
    return work[o : o + sizes[k]]


@njit(cache=True, nogil=True)
def _pack_outputs(
    finite,
    x,
    eI,
    dx,
    a,
    dq,
    tm,
    nm,
    achieved,
    locked,
    held,
    side,
    iterations,
    lam,
    scale,
    capped,
    q1,
    qd,
    pcost,
    pgrad,
    pdist,
    pxa,
    pxb,
    pnrm,
    kin_next,
):
    """:func:`_tick_parts`'s outputs in :func:`_tick`'s two arrays."""
    dim, n, nc = x.shape[0], q1.shape[0], locked.shape[0]
    m = dx.shape[0]
    fo = np.empty(
        _FO_PARTS + 5 * n + pcost.shape[0] + pgrad.size + 10 * pdist.shape[0] + 2 * dim + 3 * m + kin_next.shape[0]
    )
    fo[FO_DAMPING], fo[FO_SPEED_SCALE] = lam, scale
    k = _FO_PARTS
    for v in (
        q1,
        qd,
        dq,
        tm,
        nm,
        pcost,
        pgrad.reshape(-1),
        pdist,
        pxa.reshape(-1),
        pxb.reshape(-1),
        pnrm.reshape(-1),
        x,
        eI,
        kin_next,
        dx,
        a,
        achieved,
    ):
        fo[k : k + v.shape[0]] = v
        k += v.shape[0]
    io = np.empty(IO_LOCKED + 2 * nc, dtype=np.int64)
    io[IO_FINITE], io[IO_HELD], io[IO_ITERATIONS], io[IO_CAPPED], io[IO_M] = finite, held, iterations, capped, m
    for j in range(nc):
        io[IO_LOCKED + j] = locked[j]
        io[IO_LOCKED + nc + j] = side[j]
    return fo, io


class TickOutputs:
    """Where :func:`_tick`'s outputs are in its two packed arrays, for a robot of ``n``
    dofs, ``dim`` task rows and ``nc`` controlled dofs; the parts that depend on the
    number m of active rows start at :attr:`rows`; ``kinematics``: the size of the forward
    pass after the tick (:attr:`next_kinematics`), 0 when not asked for."""

    __slots__ = (
        "n",
        "dim",
        "nc",
        "q",
        "qd",
        "dq",
        "task_motion",
        "nullspace_motion",
        "costs",
        "gradients",
        "distances",
        "points_a",
        "points_b",
        "normals",
        "x",
        "errors",
        "next_kinematics",
        "rows",
    )

    def __init__(self, n: int, dim: int, nc: int, potentials: int = 0, pairs: int = 0, kinematics: int = 0):
        self.n, self.dim, self.nc = n, dim, nc
        spans = [slice(_FO_PARTS + k * n, _FO_PARTS + (k + 1) * n) for k in range(5)]
        self.q, self.qd, self.dq, self.task_motion, self.nullspace_motion = spans
        o = _FO_PARTS + 5 * n
        #: the collision potentials' parts: costs (potentials,), gradients (potentials × dof),
        #: then over all their pairs distances (pairs,) and points a, b, normals (pairs × 3)
        self.costs, o = slice(o, o + potentials), o + potentials
        self.gradients, o = slice(o, o + potentials * n), o + potentials * n
        self.distances, o = slice(o, o + pairs), o + pairs
        self.points_a, self.points_b, self.normals = (
            slice(o + 3 * pairs * k, o + 3 * pairs * (k + 1)) for k in range(3)
        )
        o += 9 * pairs
        self.x, self.errors = slice(o, o + dim), slice(o + dim, o + 2 * dim)
        o += 2 * dim
        #: the span of the forward pass at the q after the tick (the Kinematics' node
        #: rotations and positions, joint axes and anchors, flattened)
        self.next_kinematics = slice(o, o + kinematics)
        self.rows = o + kinematics

    def locked(self) -> slice:
        """The span of the locked joints' flags (n_c,) in ``io``."""
        return slice(IO_LOCKED, IO_LOCKED + self.nc)

    def warm_start(self) -> slice:
        """The span of the next tick's warm start (n_c,) in ``io``."""
        return slice(IO_LOCKED + self.nc, IO_LOCKED + 2 * self.nc)

    def active(self, io: NDArray[np.int64]) -> tuple[slice, slice, slice]:
        """The spans of Δx, the activations and the achieved motion (m each) in ``fo``."""
        m, o = int(io[IO_M]), self.rows
        return slice(o, o + m), slice(o + m, o + 2 * m), slice(o + 2 * m, o + 3 * m)


@njit(cache=True, nogil=True)
def _gradient(q, alpha, kind, index, qj, qoff, qc, qk, G, GP, g, gc):
    """Σ α_c ∂H_c/∂q over the criteria in their order (those with α > 0) into g (dof,), gc
    (dof,) scratch: kind 0, the joint-space quadratic ``index`` (its joints qj, centres qc,
    stiffnesses qk at qoff[index]:qoff[index + 1]); kind 1, the given gradient G[index];
    kind 2, the collision potential's GP[index]. Returns whether any criterion counted."""
    first = True
    for c in range(alpha.shape[0]):
        if alpha[c] <= 0.0:
            continue
        if kind[c] == 0:
            gc[:] = 0.0
            for t in range(qoff[index[c]], qoff[index[c] + 1]):
                j = qj[t]
                gc[j] = (q[j] - qc[t]) * qk[t]
        elif kind[c] == 1:
            gc[:] = G[index[c]]
        else:
            gc[:] = GP[index[c]]
        _add_weighted(g, gc, alpha[c], first)
        first = False
    if first:
        g[:] = 0.0
    return not first


@njit(cache=True, nogil=True)
def _q_start(ints):
    """Where q starts in the per-tick numbers ``dyn`` (see :func:`_tick`)."""
    row, kind, cols = int_part(ints, INTS.row), int_part(ints, INTS.kind), int_part(ints, INTS.cols)
    return row[-1] + row.shape[0] - 1 + kind.shape[0] + 2 * cols.shape[0] + _N_PARAMETERS


@njit(cache=True, nogil=True)
def _kinematics(ints, floats, dyn, work, sizes):
    """The Kinematics of the tick's q as the kernels read it (node rotations and positions,
    joint axes and anchors): one forward pass into its part of the workspace (``sizes``:
    :func:`work_sizes`). (A Kinematics made in Python of the same q is this one to the
    bit, the same kernel of the same arrays: passing it in would cost more than this.)"""
    tree, offsets = int_part(ints, INTS.tree), float_part(ints, floats, FLOATS.tree_offsets)
    qmin = float_part(ints, floats, FLOATS.qmin)
    n, nn = qmin.shape[0], offsets.shape[0] // _NODE_FLOATS  # the tree's nodes: R_off (9), p_off (3) and axis (3) each
    o = _q_start(ints)
    q = dyn[o : o + n]
    w = _work_part(work, sizes, WORK.kinematics)
    Rn, pn = w[: 9 * nn].reshape((nn, 3, 3)), w[9 * nn : 12 * nn].reshape((nn, 3))
    axes, anchors = w[12 * nn : 12 * nn + 3 * n].reshape((n, 3)), w[12 * nn + 3 * n :].reshape((n, 3))
    at = _work_part(work, sizes, WORK.kinematics_at)
    if not _holds_pass_at(at, q):  # (it does when the last call ended with the pass at this q)
        K.forward_packed(tree, offsets, q, Rn, pn, axes, anchors, True)
        _mark_pass_at(at, q)
    return Rn, pn, axes, anchors


@njit(cache=True, nogil=True)
def _holds_pass_at(at, q):
    """Whether the workspace's forward pass is of q, bit for bit (``at``: a flag, then the q
    it was made of; a NaN never matches, and neither does 0 for -0)."""
    if at[0] == 0.0:
        return False
    for j in range(q.shape[0]):
        if q[j] != at[1 + j] or math.copysign(1.0, q[j]) != math.copysign(1.0, at[1 + j]):
            return False
    return True


@njit(cache=True, nogil=True)
def _mark_pass_at(at, q):
    """Record that the workspace's forward pass is of q (see :func:`_holds_pass_at`)."""
    at[0] = 1.0
    at[1 : 1 + q.shape[0]] = q


@njit(cache=True, nogil=True)
def _potentials(ints, floats, Rn, pn, axes, anchors):
    """The collision potentials at the tick's Kinematics, each from its packed geometry:
    costs (potentials,), gradients (potentials, dof), and over all their pairs distances
    (pairs,), points a, b and normals (pairs, 3)."""
    parent, jtype, dof = int_part(ints, INTS.parent), int_part(ints, INTS.jtype), int_part(ints, INTS.dof)
    body_node = int_part(ints, INTS.body_node)
    cp_ints, cp_ioff = int_part(ints, INTS.cp_ints), int_part(ints, INTS.cp_ioff)
    cp_foff, cp_koff = int_part(ints, INTS.cp_foff), int_part(ints, INTS.cp_koff)
    cp_floats, cp_params = float_part(ints, floats, FLOATS.cp_floats), float_part(ints, floats, FLOATS.cp_params)
    n = axes.shape[0]
    npot, pairs = cp_ioff.shape[0] - 1, cp_koff[-1]
    pcost, pgrad = np.empty(npot), np.empty((npot, n))
    pdist, pxa, pxb, pnrm = np.empty(pairs), np.empty((pairs, 3)), np.empty((pairs, 3)), np.empty((pairs, 3))
    for c in range(npot):
        k0, k1 = cp_koff[c], cp_koff[c + 1]
        pcost[c] = potential_kernel(
            parent,
            jtype,
            dof,
            body_node,
            axes,
            anchors,
            Rn,
            pn,
            cp_ints[cp_ioff[c] : cp_ioff[c + 1]],
            cp_floats[cp_foff[c] : cp_foff[c + 1]],
            cp_params[4 * c : 4 * c + 4],
            pdist[k0:k1],
            pxa[k0:k1],
            pxb[k0:k1],
            pnrm[k0:k1],
            pgrad[c],
        )
    return pcost, pgrad, pdist, pxa, pxb, pnrm


@njit(cache=True, nogil=True)
def _distances(ints, floats, Rn, pn, axes, anchors):
    """The distance tasks' x (k,) and J (k, dof) at the tick's Kinematics."""
    pairs = int_part(ints, INTS.td_pairs).reshape((-1, 2))
    x, J = np.empty(pairs.shape[0]), np.empty((pairs.shape[0], axes.shape[0]))
    distance_forms_kernel(
        int_part(ints, INTS.parent),
        int_part(ints, INTS.jtype),
        int_part(ints, INTS.dof),
        int_part(ints, INTS.body_node),
        axes,
        anchors,
        Rn,
        pn,
        pairs,
        int_part(ints, INTS.td_ints),
        int_part(ints, INTS.td_ioff),
        float_part(ints, floats, FLOATS.td_floats),
        int_part(ints, INTS.td_foff),
        x,
        J,
    )
    return x, J


@njit(cache=True, nogil=True, inline="always")
def _tick_parts(
    H, ints, floats, dyn, given, work, sizes, Rn, pn, axes, anchors, pcost, pgrad, pdist, pxa, pxb, pnrm, dist_x, dist_J
):
    """One tick (see the module docstring) of :func:`_tick`'s inputs (the workspace's part
    sizes: :func:`work_sizes`, computed once per call), at the Kinematics of
    :func:`_kinematics` and with the collision potentials of :func:`_potentials` and the
    distance tasks' x and J of :func:`_distances` (or none: apart, so that a tick without
    them does not compile the distance code). Returns (finite, x
    and Δe after the intervals (dim,), Δx and the activations of the active rows (m,), the
    solver kernel's dq, J#Δx, N z (dof,), achieved (m,), locked (n_c,), how many are,
    their sides (0 elsewhere: the next warm start), iterations, λ, speed scale, whether an
    iteration cap was hit, q after the tick and q̇ = dq/dt, and the collision potentials'
    costs, gradients (potentials, dof), distances (pairs,), points a, b and normals (pairs,
    3)); when ``finite`` is False (a task or criterion gave NaN or inf) nothing is solved
    and the rest are placeholders."""
    # one call each, not comprehensions: a list of arrays costs reference counting per element
    I, ioff, woff = int_part(ints, INTS.I), int_part(ints, INTS.ioff), int_part(ints, INTS.woff)
    code, row, g1 = int_part(ints, INTS.code), int_part(ints, INTS.row), int_part(ints, INTS.g1)
    gF, ecode = int_part(ints, INTS.gF), int_part(ints, INTS.ecode)
    kind, index, qj = int_part(ints, INTS.kind), int_part(ints, INTS.index), int_part(ints, INTS.qj)
    qoff, priority, cols = int_part(ints, INTS.qoff), int_part(ints, INTS.priority), int_part(ints, INTS.cols)
    body_node, rot_dof = int_part(ints, INTS.body_node), int_part(ints, INTS.rot_dof)
    fbody, fheading, fnode = int_part(ints, INTS.fbody), int_part(ints, INTS.fheading), int_part(ints, INTS.fnode)
    fchain_off, fchain, fslot = int_part(ints, INTS.fchain_off), int_part(ints, INTS.fchain), int_part(ints, INTS.fslot)
    velocity, given_rows, given_own = (
        int_part(ints, INTS.velocity),
        int_part(ints, INTS.given_rows),
        int_part(ints, INTS.given_own),
    )
    tf_code, tf_ints, tf_off = int_part(ints, INTS.tf_code), int_part(ints, INTS.tf_ints), int_part(ints, INTS.tf_off)
    tf_row0, tf_row1 = int_part(ints, INTS.tf_row0), int_part(ints, INTS.tf_row1)
    wts, half = float_part(ints, floats, FLOATS.wts), float_part(ints, floats, FLOATS.half)
    gain, weight = float_part(ints, floats, FLOATS.gain), float_part(ints, floats, FLOATS.weight)
    qc, qk = float_part(ints, floats, FLOATS.qc), float_part(ints, floats, FLOATS.qk)
    qmin, qmax = float_part(ints, floats, FLOATS.qmin), float_part(ints, floats, FLOATS.qmax)
    com_flat, Winv0 = float_part(ints, floats, FLOATS.com_local), float_part(ints, floats, FLOATS.Winv)
    no_vmax, offsets = float_part(ints, floats, FLOATS.no_vmax), float_part(ints, floats, FLOATS.tree_offsets)
    fpoint, fweight = float_part(ints, floats, FLOATS.fpoint), float_part(ints, floats, FLOATS.fweight)
    com_local = com_flat.reshape((body_node.shape[0], 3))
    dim, tasks, nc, n = row[-1], row.shape[0] - 1, cols.shape[0], qmin.shape[0]
    xc = dyn[:dim]
    act = dyn[dim : dim + tasks]
    alpha = dyn[dim + tasks : dim + tasks + kind.shape[0]]
    o = dim + tasks + kind.shape[0]
    vprev_dt, vmax_dt = dyn[o : o + nc], dyn[o + nc : o + 2 * nc]
    o += 2 * nc
    p = dyn[o : o + _N_PARAMETERS]
    o += _N_PARAMETERS
    q = dyn[o : o + n]
    warm = np.empty(nc, dtype=np.int64)
    for j in range(nc):
        warm[j] = int(dyn[o + n + j])
    qd_now = dyn[o + n + nc : o + 2 * n + nc]  # the Kinematics' q̇ (the momenta's x = J q̇)
    nn = offsets.shape[0] // _NODE_FLOATS  # the tree's nodes: R_off (9), p_off (3) and axis (3) each
    slots, k = int(given[GIVEN.slots]), int(given[GIVEN.gradients])  # frame slots, given gradients
    com_w = _work_part(work, sizes, WORK.coms).reshape((body_node.shape[0], 3))
    o = _GIVEN_HEAD
    if given[GIVEN.frames] != 0.0:  # the blocks of the frames computed in Python (the forms' slots are written
        # over: ``given`` is made for this tick)
        Pg = given[o : o + 12 * slots].reshape((slots, 4, 3))
        Gg = given[o + 12 * slots : o + 12 * slots + 6 * slots * n].reshape((slots, 6, n))
        o += 12 * slots + 6 * slots * n
    else:
        Pg, Gg = (
            _work_part(work, sizes, WORK.P).reshape((slots, 4, 3)),
            _work_part(work, sizes, WORK.G).reshape((slots, 6, n)),
        )
        Pg[:] = 0.0
        Gg[:] = 0.0
    G = given[o : o + k * n].reshape((k, n))
    o += k * n
    rg = given_rows.shape[0]  # the rows of the tasks evaluated in Python: x, J, e (those of an error of their own)
    gx, gJ = given[o : o + rg], given[o + rg : o + rg + rg * n].reshape((rg, n))
    ge = given[o + rg + rg * n :]
    x, e = _work_part(work, sizes, WORK.x), _work_part(work, sizes, WORK.e)
    J = _work_part(work, sizes, WORK.J).reshape((dim, n))
    S = _work_part(work, sizes, WORK.S).reshape((SCRATCH_ROWS, 3))
    W = _work_part(work, sizes, WORK.W).reshape((WORK_ROWS, n))
    eI, dx = _work_part(work, sizes, WORK.eI), _work_part(work, sizes, WORK.dx)
    w, a = _work_part(work, sizes, WORK.weights), _work_part(work, sizes, WORK.activations)
    g, gc = _work_part(work, sizes, WORK.gradient), _work_part(work, sizes, WORK.gradient_scratch)
    forms_kernel(axes, anchors, Rn, pn, fbody, fheading, fnode, fchain_off, fchain, fslot, fpoint, fweight, Pg, Gg)
    dt, lam, lam_min, lam_max = p[PARAM.dt], p[PARAM.damping], p[PARAM.damping_min], p[PARAM.damping_max]
    eps, brake, margin, zone = p[PARAM.singular_threshold], p[PARAM.brake], p[PARAM.limit_margin], p[PARAM.limit_zone]
    acc_dt2, lam_n = p[PARAM.acc_dt2], p[PARAM.nullspace_damping]
    adaptive, lock, need_com = p[PARAM.adaptive] != 0.0, p[PARAM.lock_limits] != 0.0, p[PARAM.need_com] != 0.0
    if need_com:
        K.body_coms(body_node, Rn, pn, com_local, com_w)
    _plan_with_errors(
        axes, anchors, Rn, pn, com_w, H, I, ioff, wts, woff, code, row, g1, gF, Pg, Gg, x, J, ecode, xc, e, S, W
    )
    if tf_code.shape[0]:  # the tasks of a compiled form of their own (actionframes.descriptors.task_form)
        parent, jtype, dof = int_part(ints, INTS.parent), int_part(ints, INTS.jtype), int_part(ints, INTS.dof)
        mass = float_part(ints, floats, FLOATS.mass)
        inertia_local = float_part(ints, floats, FLOATS.inertia_local).reshape((body_node.shape[0], 3, 3))
        task_forms_kernel(
            tf_code,
            tf_ints,
            tf_off,
            tf_row0,
            parent,
            jtype,
            dof,
            body_node,
            mass,
            inertia_local,
            axes,
            anchors,
            Rn,
            com_w,
            q,
            qd_now,
            x,
            J,
            np.empty((3, n)),
        )
        for k in range(tf_code.shape[0]):  # their error: the difference
            for r in range(tf_row0[k], tf_row1[k]):
                e[r] = xc[r] - x[r]
    if dist_x.shape[0]:  # the distance tasks (computed in _tick_with_potentials)
        td_row = int_part(ints, INTS.td_row)
        for k in range(dist_x.shape[0]):
            r = td_row[k]
            x[r] = dist_x[k]
            J[r] = dist_J[k]
            e[r] = xc[r] - x[r]
    o = 0
    for i in range(rg):
        r = given_rows[i]
        x[r] = gx[i]
        J[r] = gJ[i]
        if given_own[i]:
            e[r] = ge[o]
            o += 1
        else:  # Task's own error: the difference
            e[r] = xc[r] - x[r]
    m = _rows(e, half, gain, act, weight, row, velocity, xc, dt, J, eI, dx, w, a)
    Jm, dx, w, a = J[:m], dx[:m], w[:m], a[:m]
    has_g = _gradient(q, alpha, kind, index, qj, qoff, qc, qk, G, pgrad, g, gc)
    if not squares_finite(Jm, dx, g):
        z, nb = np.zeros(n), np.zeros(cols.shape[0], dtype=np.bool_)
        kin_none = np.zeros(12 * nn + 6 * n if p[PARAM.next_kinematics] != 0.0 else 0)  # (the outputs' layout)
        return (
            False,
            x,
            eI,
            dx,
            a,
            z,
            z,
            z,
            np.zeros(m),
            nb,
            0,
            np.zeros(cols.shape[0], dtype=np.int64),
            0,
            0.0,
            0.0,
            False,
            q.copy(),
            z,
            pcost,
            pgrad,
            pdist,
            pxa,
            pxb,
            pnrm,
            kin_none,
        )
    ends = level_ends(act, priority, row)
    zs = -dt if has_g else 0.0
    if ends.shape[0] > 1:
        dq, tm, nm, achieved, locked, side, iterations, lam, scale, capped, _N = _levels_kernel(
            Jm,
            ends,
            dx,
            w,
            a,
            cols,
            q,
            qmin,
            qmax,
            g,
            zs,
            Winv0,
            no_vmax,
            vmax_dt,
            lam,
            adaptive,
            lam_min,
            lam_max,
            eps,
            lock,
            brake,
            margin,
            zone,
            warm,
            vprev_dt,
            acc_dt2,
            lam_n,
            False,
        )
    else:
        dq, tm, nm, achieved, locked, side, _M, _BW, _B, iterations, lam, scale = _solve_kernel(
            Jm,
            dx,
            w,
            a,
            cols,
            q,
            qmin,
            qmax,
            g,
            zs,
            Winv0,
            vmax_dt,
            lam,
            adaptive,
            lam_min,
            lam_max,
            eps,
            lock,
            brake,
            margin,
            zone,
            warm,
            vprev_dt,
            acc_dt2,
        )
        capped = iterations >= MAX_ITERATIONS
    held = 0
    for j in range(cols.shape[0]):  # the warm start of the next tick: the side of each held joint
        if locked[j]:
            held += 1
        else:
            side[j] = 0
    q1 = q + dq
    if rot_dof.shape[0]:
        integrate_rotations(q, dq, rot_dof, q1)
    for j in range(n):
        q1[j] = min(max(q1[j], qmin[j]), qmax[j])
    kin_next = work[:0]
    if p[PARAM.next_kinematics] != 0.0:  # the forward pass at q1, for the next tick's Kinematics in Python
        # (into a workspace part free now)
        kin_next = _work_part(work, sizes, WORK.kinematics)
        K.forward_packed(
            int_part(ints, INTS.tree),
            offsets,
            q1,
            kin_next[: 9 * nn].reshape((nn, 3, 3)),
            kin_next[9 * nn : 12 * nn].reshape((nn, 3)),
            kin_next[12 * nn : 12 * nn + 3 * n].reshape((n, 3)),
            kin_next[12 * nn + 3 * n :].reshape((n, 3)),
            True,
        )
        _mark_pass_at(_work_part(work, sizes, WORK.kinematics_at), q1)  # the next call's q, as a rule
    return (
        True,
        x,
        eI,
        dx,
        a,
        dq,
        tm,
        nm,
        achieved,
        locked,
        held,
        side,
        iterations,
        lam,
        scale,
        capped,
        q1,
        dq / dt,
        pcost,
        pgrad,
        pdist,
        pxa,
        pxb,
        pnrm,
        kin_next,
    )


def _collision_potential(criterion: Criterion, name: str) -> CollisionPotential | None:
    """The criterion's :meth:`~actionframes.descriptors.criterion.Criterion.collision_potential`,
    checked; None for a criterion with minimum distances (its rows need the Kinematics in
    Python, and the distances of its own ``evaluate``)."""
    form = criterion.collision_potential()
    if form is None or criterion.has_min_distances:
        return None
    if not isinstance(form, CollisionPotential):
        raise ConfigurationError(
            f"Controller: criterion {name!r} ({type(criterion).__name__}): collision_potential "
            f"returned {type(form).__name__}, expected a CollisionPotential or None"
        )
    if form.pairs.robot is not criterion.robot:
        raise ConfigurationError(
            f"Controller: criterion {name!r} ({type(criterion).__name__}): collision_potential's "
            f"pairs were made for another robot than the criterion's "
            f"({criterion.robot.name!r}): make them from the criterion's robot"
        )
    return form


def _joint_quadratic(criterion: Criterion, name: str, dof: int) -> JointQuadratic | None:
    """The criterion's :meth:`~actionframes.descriptors.criterion.Criterion.joint_quadratic`, checked
    against the robot's dofs (the compiled call indexes q by its joints)."""
    form = criterion.joint_quadratic()
    if form is None:
        return None
    if not isinstance(form, JointQuadratic):
        raise ConfigurationError(
            f"Controller: criterion {name!r} ({type(criterion).__name__}): joint_quadratic "
            f"returned {type(form).__name__}, expected a JointQuadratic or None"
        )
    if form.joints.size and form.joints.max() >= dof:
        raise ConfigurationError(
            f"Controller: criterion {name!r} ({type(criterion).__name__}): joint_quadratic "
            f"names dof {int(form.joints.max())}; robot {criterion.robot.name!r} has {dof}"
        )
    return form


def _given_head(frames: bool, slots: int, gradients: int) -> NDArray[np.float64]:
    """The head (``GIVEN``) of :func:`_tick`'s ``given`` array."""
    head = np.empty(_GIVEN_HEAD)
    head[GIVEN.frames], head[GIVEN.slots], head[GIVEN.gradients] = frames, slots, gradients
    return head


class GivenTask:
    """A task the compiled call does not compute, as :meth:`CompiledTick.run` takes its rows:
    its slot's ``name`` and ``task``, its place ``index`` in the stacking order, whether its
    error is its own (``own_error``; else the call takes the difference), the shapes its
    value and Jacobian must have, and the views of the call's ``given`` array that its
    value ``x`` (dim,), Jacobian ``J`` (dim, dof) and own error ``e`` (dim,) (None when
    not its own) are written into, each tick."""

    __slots__ = ("name", "task", "index", "own_error", "x_shape", "J_shape", "x", "J", "e")

    def __init__(
        self,
        name: str,
        task: Task,
        index: int,
        own_error: bool,
        x: NDArray[np.float64],
        J: NDArray[np.float64],
        e: NDArray[np.float64] | None,
    ):
        self.name, self.task, self.index, self.own_error = name, task, index, own_error
        self.x_shape, self.J_shape = x.shape, J.shape
        self.x, self.J, self.e = x, J, e


class CompiledTick:
    """The fixed inputs of the compiled tick for one set of tasks and criteria.

    Args:
        plan: the tasks' plan (made with ``given=True``), every task in stacking order: those
            it does not compute (:attr:`~actionframes.control._plan.DescriptorPlan.reasons`) are
            evaluated in Python each tick and their rows passed in (:meth:`run`).
        slots: the task slots in stacking order (``gain``, ``half``, ``task.weight``).
        criteria: the criterion slots (``name``, ``criterion``, ``alpha``, read each tick) in
            the order they were added.
        solver: the controller's solver.

    The controller makes a new one when its tasks, their targets' intervals or its criteria
    change.
    """

    def __init__(self, plan: DescriptorPlan, slots: list[Any], criteria: list[Any], solver: Solver):
        self.plan = plan
        self.solver = solver
        robot = solver.robot
        dim = plan.dim
        half = np.zeros(dim)
        for s, rows in zip(slots, plan.slices):
            if s.half is not None:
                half[rows] = s.half
        kind, index, joints, centres, stiffness, offsets = [], [], [], [], [], [0]
        self._criteria = criteria
        #: the slots of the criteria evaluated in Python (not joint-space quadratics)
        self.python: list[Any] = []
        #: name → why the criterion is evaluated in Python (those that are)
        self.reasons: dict[str, str] = {}
        #: name → form of the joint-space quadratics (their records are made from it on access)
        self.quadratic: dict[str, JointQuadratic] = {}
        #: name → (index, first and end pair, pair names) of the collision potentials computed in
        #: the call (their records are made from its outputs on access)
        self.potentials: dict[str, tuple[int, int, int, tuple[tuple[str, str], ...]]] = {}
        cp_ints, cp_floats, cp_params, cp_ioff, cp_foff, cp_koff = [], [], [], [0], [0], [0]
        for slot in criteria:
            name, criterion = slot.name, slot.criterion
            form = _joint_quadratic(criterion, name, robot.dof)
            potential = None if form is not None else _collision_potential(criterion, name)
            if potential is not None:
                kind.append(2)
                index.append(len(self.potentials))
                self.potentials[name] = (
                    len(self.potentials),
                    cp_koff[-1],
                    cp_koff[-1] + len(potential.pairs),
                    potential.pairs.names,
                )
                cp_ints.append(potential.geometry[0])
                cp_floats.append(potential.geometry[1])
                cp_params.append(potential.parameters)
                cp_ioff.append(cp_ioff[-1] + potential.geometry[0].size)
                cp_foff.append(cp_foff[-1] + potential.geometry[1].size)
                cp_koff.append(cp_koff[-1] + len(potential.pairs))
            elif form is None:
                kind.append(1)
                index.append(len(self.python))
                self.python.append(slot)
                self.reasons[name] = (
                    "it gives hard minimum distances (its evaluate and rows are Python's)"
                    if criterion.has_min_distances
                    else "it has no compiled form (neither joint_quadratic nor collision_potential)"
                )
            else:
                kind.append(0)
                index.append(len(offsets) - 1)
                joints.append(np.asarray(form.joints, dtype=np.int64))
                centres.append(np.asarray(form.centre, dtype=np.float64))
                stiffness.append(np.asarray(form.stiffness, dtype=np.float64))
                offsets.append(offsets[-1] + joints[-1].size)
                self.quadratic[name] = form
        qj = np.concatenate(joints) if joints else np.zeros(0, dtype=np.int64)
        qc = np.concatenate(centres) if centres else np.zeros(0)
        qk = np.concatenate(stiffness) if stiffness else np.zeros(0)
        #: the slots of the tasks evaluated in Python, with their rows, in stacking order
        self.given_tasks: list[tuple[Any, slice]] = []
        #: task name → why it is evaluated in Python (those that are)
        self.task_reasons: dict[str, str] = {}
        task_forms: list[tuple[Any, slice, Any]] = []  # the tasks of a compiled form of their own
        for s, r, why in zip(slots, plan.slices, plan.reasons):
            if why is None:
                continue
            declared = s.task.compiled_form()
            if declared is not None:
                tf = checked_form(declared, s.name, s.task, robot.dof, len(robot.bodies))
                if standard_error_code(s.task, "position") >= 0:
                    task_forms.append((s, r, tf))
                    continue
                why = "its error is its own, not the difference its compiled form has"
            self.given_tasks.append((s, r))
            self.task_reasons[s.name] = why
        given_rows = np.array([i for _, r in self.given_tasks for i in range(r.start, r.stop)], dtype=np.int64)
        #: per task of :attr:`given_tasks`, whether its error is its own (else the call takes
        #: the difference, as Task.error: its ``error`` is not called)
        self.own_error = [type(s.task).error is not Task.error for s, _ in self.given_tasks]
        given_own = np.array(
            [own for (_, r), own in zip(self.given_tasks, self.own_error) for _ in range(r.start, r.stop)],
            dtype=np.int64,
        )
        distances = [(r, f) for _, r, f in task_forms if f.kind == "distance"]  # computed apart (_distances)
        task_forms = [(s, r, f) for s, r, f in task_forms if f.kind != "distance"]
        td_ints = [f.geometry[0] for _, f in distances]
        td_floats = [f.geometry[1] for _, f in distances]
        #: whether there are distance tasks (the call with the distance code computes them)
        self.with_distances = bool(distances)
        tf_ints = [f.ints() for _, _, f in task_forms]
        # a COM effector or a momentum: the bodies' COMs
        self._need_com = bool(np.any(plan.arrays.code == PLAN_CODES["com"])) or any(
            f.kind != "joint" for _, _, f in task_forms
        )
        # the derived frames given by their forms are computed in the call; the others in Python
        forms = [as_form(f.form(), repr(f)) if isinstance(f, DerivedFrame) else None for f in plan.frames]
        slots_f = [i for i, f in enumerate(forms) if f is not None]
        (fbody, fheading, fnode, fchain_off, fchain, fslot), (fpoint, fweight) = form_arrays(
            [f for f in forms if f is not None], robot, [repr(plan.frames[i]) for i in slots_f], slots_f
        )
        #: whether some frames are computed in Python (from a Kinematics made before the call)
        self.python_frames = len(slots_f) < len(forms)
        #: the frames computed in Python
        self.frames_in_python = [f for f, form in zip(plan.frames, forms) if form is None]
        #: whether a tick needs a Kinematics made in Python: for the Python criteria or frames
        self.needs_kinematics = bool(self.python) or self.python_frames or bool(self.given_tasks)
        self._slots = max(len(forms), 1)  # the frames' slots of the blocks (one, unused, when none)
        self._nothing_given = _given_head(False, self._slots, 0)  # _tick's ``given`` when nothing is
        tree, tree_offsets = robot.tree.forward
        parent, jtype, dof, body_node = tree_arrays(robot)
        parts_i = {
            "I": (pa := plan.arrays).ints,
            "ioff": pa.ioff,
            "woff": pa.woff,
            "code": pa.code,
            "row": pa.row,
            "g1": pa.g1,
            "gF": pa.gF,
            "ecode": pa.ecode,
            "kind": np.array(kind),
            "index": np.array(index),
            "qj": qj,
            "qoff": np.array(offsets),
            "priority": np.array([s.priority for s in slots]),
            "cols": solver.cols,
            "body_node": body_node,
            "rot_dof": robot.tree.rotation_dof,
            "tree": tree,
            "fbody": fbody,
            "fheading": fheading,
            "fnode": fnode,
            "fchain_off": fchain_off,
            "fchain": fchain,
            "fslot": fslot,
            "parent": parent,
            "jtype": jtype,
            "dof": dof,
            "cp_ints": np.concatenate(cp_ints) if cp_ints else np.zeros(0, dtype=np.int64),
            "cp_ioff": np.array(cp_ioff),
            "cp_foff": np.array(cp_foff),
            "cp_koff": np.array(cp_koff),
            "velocity": np.array([s.task.velocity_level for s in slots], dtype=np.int64),
            "given_rows": given_rows,
            "given_own": given_own,
            "tf_code": np.array([FORM_CODES[f.kind] for _, _, f in task_forms], dtype=np.int64),
            "tf_ints": np.concatenate(tf_ints) if tf_ints else np.zeros(0, dtype=np.int64),
            "tf_off": np.cumsum([0] + [a.size for a in tf_ints]),
            "tf_row0": np.array([r.start for _, r, _ in task_forms], dtype=np.int64),
            "tf_row1": np.array([r.stop for _, r, _ in task_forms], dtype=np.int64),
            "td_pairs": np.array([f.bodies for _, f in distances], dtype=np.int64).reshape(-1),
            "td_ints": np.concatenate(td_ints) if td_ints else np.zeros(0, dtype=np.int64),
            "td_ioff": np.cumsum([0] + [a.size for a in td_ints]),
            "td_foff": np.cumsum([0] + [a.size for a in td_floats]),
            "td_row": np.array([r.start for r, _ in distances], dtype=np.int64),
        }
        parts_f = {
            "wts": pa.weights,
            "half": half,
            "gain": np.array([s.gain for s in slots], dtype=np.float64),
            "weight": np.concatenate([np.asarray(s.task.weight, dtype=np.float64) for s in slots] or [np.zeros(0)]),
            "qc": qc,
            "qk": qk,
            "qmin": robot.q_min,
            "qmax": robot.q_max,
            "com_local": robot.tree.com_local,
            "Winv": solver.inverse_weights,
            "no_vmax": np.full(solver.cols.size, np.inf),
            "tree_offsets": tree_offsets,
            "fpoint": fpoint,
            "fweight": fweight,
            "cp_floats": np.concatenate(cp_floats) if cp_floats else np.zeros(0),
            "cp_params": np.concatenate(cp_params) if cp_params else np.zeros(0),
            "mass": robot.tree.mass,
            "inertia_local": robot.tree.inertia_local,
            "td_floats": np.concatenate(td_floats) if td_floats else np.zeros(0),
        }
        self._ints, self._floats = pack([parts_i[k] for k in INT_PARTS], [parts_f[k] for k in FLOAT_PARTS])
        #: name → rows of every task, in stacking order
        self.rows = {s.name: r for s, r in zip(slots, plan.slices)}
        self.names = [s.name for s in slots]
        #: name → the task's place in the stacking order
        self.index = {name: k for k, name in enumerate(self.names)}
        #: the places of :attr:`given_tasks` in the stacking order
        self.given_index = [self.index[s.name] for s, _ in self.given_tasks]
        #: where the parts of :meth:`run`'s outputs are
        self.outputs = TickOutputs(
            robot.dof,
            dim,
            solver.cols.shape[0],
            len(self.potentials),
            cp_koff[-1],
            12 * (tree_offsets.shape[0] // _NODE_FLOATS) + 6 * robot.dof if self.needs_kinematics else 0,
        )
        #: the robot's tree it was made for (objects added since: make a new one)
        self.tree = robot.tree.forward
        #: the call's scratch (its parts: :func:`work_sizes`), held here so that the call can
        #: pass its views without reference counting (:mod:`actionframes._jit.borrowed`)
        self._sizes = work_sizes(self._ints, self._floats, self._slots)
        self._work = np.zeros(sum(self._sizes))  # (zeros: no forward pass made yet, see _holds_pass_at)
        self._parameters: tuple = ()  # the last tick's PARAMETERS, and as an array
        self._parameter_array = np.zeros(0)
        # ``given``, made once: what Python evaluates is written into its views each tick (the
        # call only reads it, but for the frames' blocks, all written again each tick)
        n, nslots = robot.dof, self._slots
        frame_size = (12 + 6 * n) * nslots if self.python_frames else 0
        rg, re = given_rows.shape[0], int(given_own.sum())
        buf = np.zeros(_GIVEN_HEAD + frame_size + len(self.python) * n + rg * (1 + n) + re)
        buf[:_GIVEN_HEAD] = _given_head(self.python_frames, nslots, len(self.python))
        self._given = buf if self.needs_kinematics else self._nothing_given
        o = _GIVEN_HEAD
        if self.python_frames:
            self._given_P = buf[o : o + 12 * nslots].reshape((nslots, 4, 3))
            self._given_G = buf[o + 12 * nslots : o + frame_size].reshape((nslots, 6, n))
        o += frame_size
        #: per criterion of :attr:`python`, the view (dof,) of ``given`` its gradient is
        #: written into (left as it is at α = 0: the call skips it)
        self.gradients = [buf[o + i * n : o + (i + 1) * n] for i in range(len(self.python))]
        o += len(self.python) * n
        ox, oJ, oe = o, o + rg, o + rg * (1 + n)
        #: the tasks evaluated in Python with their views of ``given``, in stacking order
        self.given: list[GivenTask] = []
        for (s, r), own, k in zip(self.given_tasks, self.own_error, self.given_index):
            d = r.stop - r.start
            self.given.append(
                GivenTask(
                    s.name,
                    s.task,
                    k,
                    own,
                    buf[ox : ox + d],
                    buf[oJ : oJ + d * n].reshape((d, n)),
                    buf[oe : oe + d] if own else None,
                )
            )
            ox, oJ, oe = ox + d, oJ + d * n, oe + (d if own else 0)

    def active_rows(self, io: NDArray[np.int64]) -> tuple[NDArray[np.float64], ...]:
        """Copies of the rows the last :meth:`run` solved: J (m, dof), weights and
        activations (m,) (read from the call's workspace)."""
        m, n = int(io[IO_M]), self.solver.robot.dof
        ends = np.cumsum(self._sizes)
        part = lambda k: self._work[ends[k] - self._sizes[k] : ends[k]]  # noqa: E731
        return (
            part(WORK.J)[: m * n].reshape((m, n)).copy(),
            part(WORK.weights)[:m].copy(),
            part(WORK.activations)[:m].copy(),
        )

    def run(
        self,
        kin: Kinematics | None,
        xcs: list[NDArray[np.float64]],
        act: list[float],
        q: NDArray[np.float64],
        qd: NDArray[np.float64] | None,
        dt: float,
        qd_now: NDArray[np.float64] | None = None,
    ) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        """The packed outputs of :func:`_tick` (:attr:`outputs` says where each part is) for
        the tick from q toward the tasks' commanded targets ``xcs``, with their activations
        ``act``, the last q̇ and ``dt`` [s]; ``kin`` is the Kinematics of q (the body-rate
        convention) when :attr:`needs_kinematics`, else None; ``qd_now`` the Kinematics' q̇
        (default zeros), for the momenta. Before it, the caller writes the gradients of
        :attr:`python` (unscaled, in their order; those at α > 0) into :attr:`gradients`, and
        the values, Jacobians (those active) and own errors of :attr:`given` into their
        views."""
        alphas = [slot.alpha for slot in self._criteria]
        sv = self.solver
        if self.python_frames:
            assert kin is not None
            Pg, Gg = self.plan.frame_arrays(kin)
            self._given_P[...] = Pg
            self._given_G[...] = Gg
        vmax_dt, brake, vprev_dt, acc_dt2 = sv.tick_settings(dt, qd)
        parameters = (
            dt,
            sv.damping,
            sv.damping_min,
            sv.damping_max,
            sv.singular_threshold,
            brake,
            sv.limit_margin,
            sv.limit_zone,
            acc_dt2,
            sv.nullspace_damping,
            sv.adaptive,
            sv.lock_limits,
            self._need_com,
            self.needs_kinematics,
        )
        if parameters != self._parameters:  # dt or the solver's settings changed (a tuple to an array: 1 µs)
            self._parameters, self._parameter_array = parameters, np.array(parameters, dtype=np.float64)
        dyn = np.concatenate(
            (
                *xcs,
                act + alphas,
                vprev_dt,
                vmax_dt,
                self._parameter_array,
                q,
                sv.warm_side,
                np.zeros(q.shape[0]) if qd_now is None else qd_now,
            )
        )
        tick = _tick_with_potentials if self.potentials or self.with_distances else _tick
        return tick(self.plan.arrays.header, self._ints, self._floats, dyn, self._given, self._work)


#: the compiled tick without potentials: the kernel :mod:`actionframes.control.compile_ahead` compiles ahead
TICK_KERNEL = _tick
#: the compiled tick with collision potentials or distance tasks (compiled ahead at install)
TICK_WITH_POTENTIALS_KERNEL = _tick_with_potentials

__all__ = [
    "CompiledTick",
    "TICK_KERNEL",
    "TICK_WITH_POTENTIALS_KERNEL",
    "INTERVAL_BLEND",
    "interval_rows",
    "interval_error",
    "weighted_gradient",
    "INTS",
    "FLOATS",
    "PARAM",
    "GIVEN",
    "WORK",
    "IO_FINITE",
    "IO_HELD",
    "IO_ITERATIONS",
    "IO_CAPPED",
    "IO_M",
    "FO_DAMPING",
    "FO_SPEED_SCALE",
]
