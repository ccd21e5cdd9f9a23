"""The controller's compiled tick: the tasks, the criteria, the solve and the integration
in one compiled call.

A controller takes it when every task is on the algebra (one
:class:`~actionframes.plan.DescriptorPlan`, each task with its flavour's standard error)
and the solver is a :class:`~actionframes.solver.Solver`. A tick is then: the target
generators, ``evaluate`` of the criteria that the call does not compute (neither a
joint-space quadratic nor a collision potential, or with minimum distances), the blocks
of the frames that have no :meth:`~actionframes.frame.DerivedFrame.form` - those two
from a Kinematics made in Python, only when there are any - and **one** call
(:func:`_tick`) that

0. computes the Kinematics of q (one forward pass; the one made in Python, when there is
   one, is taken instead) and the blocks of the derived frames given by their
   :class:`~actionframes.frame_form.FrameForm` (the support and COM frames);
1. evaluates every task's x, J and error toward its commanded target (the plan's kernel);
2. forms the rows: interval targets (``controller.interval_error``), gains, activations,
   weights; the rows of tasks at activation 0 are left out;
3. sums the criteria's gradients, in the order they were added, each times its α: the
   joint-space quadratics (:meth:`~actionframes.criterion.Criterion.joint_quadratic`)
   and the collision potentials
   (:meth:`~actionframes.criterion.Criterion.collision_potential`) computed there, the
   others given;
4. solves (the solver's kernel; with two or more priority levels among the active tasks,
   its levels kernel) and integrates (a floating body on SO(3)), clipped to the
   joint limits.

Then the criteria that give hard minimum distances are asked for their rows, and a tick
whose step would violate one is solved again with them, in Python
(:func:`~actionframes.min_distance.keep_min_distances`).

It computes what the tick task by task computes, with the same operations in the same
order, so the two agree to rounding (the tests require 1e-12; the compiled solver's
rounding depends on the code it is compiled into, and where a lower priority level's
saturations hinge on the last bits, such a tick's step can differ more). Between Python
and compiled code every call costs a few µs (its arguments unboxed, its results boxed),
more than the arithmetic of a humanoid's tick: hence one call, with its fixed arrays
packed into two (:mod:`actionframes.packing`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from . import _kernels as K
from ._relative_kernels import SCRATCH_ROWS, WORK_ROWS, _plan_with_errors
from .base_rotation import integrate_rotations
from .borrowed import borrowed
from .collision_potential import CollisionPotential, potential_kernel
from .criterion import Criterion, JointQuadratic
from .errors import ConfigurationError
from .frame import DerivedFrame
from .frame_form import as_form, form_arrays, forms_kernel
from .packing import float_part, int_part, pack
from .solver import MAX_ITERATIONS, _levels_kernel, _solve_kernel

if TYPE_CHECKING:  # pragma: no cover
    from .kinematics import Kinematics
    from .plan import DescriptorPlan
    from .solver import Solver

#: Width of the zone inside each bound of an interval target over which its row blends
#: in, as a fraction of the interval's half width (``controller.INTERVAL_BLEND``).
INTERVAL_BLEND = 0.2


@njit(cache=True, nogil=True)
def _rows(e, half, gain, act, weight, row, J, eI, dx, w, a):
    """Δe after the interval targets into eI (dim,), and the active tasks' rows: Δx =
    gain·Δe, weights and activations into the first m of dx, w, a (dim,), and their rows of
    J (dim, n) moved up to its first m. Returns m (see ``_tick``)."""
    dim = e.shape[0]
    for r in range(dim):
        h = half[r]
        if h > 0.0:
            d = abs(e[r]) - h
            eI[r] = np.sign(e[r]) * max(d, 0.0)
            zone = INTERVAL_BLEND * h
            s = min(max(-d / zone, 0.0), 1.0) if zone > 0.0 else 0.0
            a[r] = 1.0 - s * s * (3.0 - 2.0 * s)  # the row's blend, times the activation below
        else:
            eI[r] = e[r]
            a[r] = 1.0
    i = 0
    for k in range(act.shape[0]):
        if act[k] > 0.0:
            for r in range(row[k], row[k + 1]):  # i ≤ r: what row i is written over was read
                dx[i] = eI[r] * gain[k] if gain[k] != 1.0 else eI[r]
                w[i] = weight[r]
                a[i] = act[k] * a[r]
                if i != r:
                    J[i] = J[r]
                i += 1
    return i


#: the parts of the packed inputs (:mod:`actionframes.packing`, :func:`_tick`), in their order
INT_PARTS = ("I", "ioff", "woff", "code", "row", "g1", "gF", "ecode", "kind", "index", "qj", "qoff", "priority",
             "cols", "body_node", "rot_dof", "tree", "fbody", "fheading", "fnode", "fchain_off", "fchain", "fslot",
             "parent", "jtype", "dof", "cp_ints", "cp_ioff", "cp_foff", "cp_koff")
FLOAT_PARTS = ("wts", "half", "gain", "weight", "qc", "qk", "qmin", "qmax", "com_local", "Winv", "no_vmax",
               "tree_offsets", "fpoint", "fweight", "cp_floats", "cp_params")
#: the order of the tick's numbers at the end of its per-tick array (written by
#: :meth:`CompiledTick.run`, read by :func:`_tick`)
PARAMETERS = ("dt", "damping", "damping_min", "damping_max", "singular_threshold", "brake", "limit_margin",
              "limit_zone", "acc_dt2", "nullspace_damping", "adaptive", "lock_limits", "need_com")
_N_PARAMETERS = len(PARAMETERS)


@njit(cache=True, nogil=True)
def _tick(H, ints, floats, dyn, given, work):
    """:func:`_tick_parts` of packed inputs, for a tick without collision potentials (the
    distance code is not compiled into it; :func:`_tick_with_potentials` has it). Six
    arguments, since from cold caches each array argument costs up to 1 µs to unbox: the
    plan's header H, the plan's, rows', criteria's, solver's, tree's and frame forms' fixed
    arrays in ``ints`` and ``floats``
    (:mod:`actionframes.packing`, parts ``INT_PARTS`` and ``FLOAT_PARTS``), and per tick
    ``dyn`` = [commanded targets (dim,), the tasks' activations, the criteria's α, q̇Δt of
    the last step and the speed limits times Δt (n_c each), the ``PARAMETERS``, q (dof,),
    the warm start (n_c,)] and ``given`` = [whether a Kinematics is given, whether frame
    blocks are, the number g of frame slots, the number k of gradients, then those given:
    the Kinematics' node rotations (nodes, 3, 3) and positions (nodes, 3), joint axes and
    anchors (dof, 3 each), the frames' blocks P (g, 4, 3) and G (g, 6, dof), the criteria's
    gradients (k, dof), each flattened], and ``work``, the call's scratch (its parts:
    :func:`work_sizes`; its contents on entry do not matter).

    The arguments are :func:`~actionframes.borrowed.borrowed` on entry, and every
    scratch array is a part of ``work``: the kernels then pass and view arrays that are
    not reference counted (counting took about 40% of the call's time).

    The Kinematics of q (the body-rate convention) is computed here, unless one made in
    Python is given; so are the blocks of the frames given by their forms (written into
    their slots of the blocks given, or of zeros).

    Returns the outputs packed into two arrays (one boxed array costs less than a tuple
    of many; :class:`TickOutputs` reads them): floats [λ, speed scale, q after the tick,
    q̇, dq, J#Δx, N z (dof each), the collision potentials' costs, gradients (dof each),
    distances, closest points a and b and normals (k, 3k, 3k, 3k over all pairs), x, Δe (dim
    each), Δx, activations, achieved (m each)] and ints [finite, held, iterations, capped,
    m, locked, the warm start (n_c each)]."""
    H, ints, floats, dyn, given, work = _borrowed_inputs(H, ints, floats, dyn, given, work)
    sizes = work_sizes(ints, floats, int(given[2]))
    Rn, pn, axes, anchors = _kinematics(ints, floats, dyn, given, work, sizes)
    none, n = work[:0], axes.shape[0]  # no potentials: empty views
    return _pack_outputs(*_tick_parts(H, ints, floats, dyn, given, work, sizes, Rn, pn, axes, anchors, none,
                                      none.reshape((0, n)), none, none.reshape((0, 3)), none.reshape((0, 3)),
                                      none.reshape((0, 3))))


@njit(cache=True, nogil=True)
def _tick_with_potentials(H, ints, floats, dyn, given, work):
    """:func:`_tick` with the collision potentials computed in the call."""
    H, ints, floats, dyn, given, work = _borrowed_inputs(H, ints, floats, dyn, given, work)
    sizes = work_sizes(ints, floats, int(given[2]))
    Rn, pn, axes, anchors = _kinematics(ints, floats, dyn, given, work, sizes)
    # named, not *_potentials(...): numba inlines _tick_parts only into a call without *args
    pcost, pgrad, pdist, pxa, pxb, pnrm = _potentials(ints, floats, Rn, pn, axes, anchors)
    return _pack_outputs(*_tick_parts(H, ints, floats, dyn, given, work, sizes, Rn, pn, axes, anchors, pcost, pgrad,
                                      pdist, pxa, pxb, pnrm))


@njit(cache=True, nogil=True)
def _borrowed_inputs(H, ints, floats, dyn, given, work):
    """The tick's arguments :func:`~actionframes.borrowed.borrowed`: they outlive the call,
    and nothing it returns is a view of them."""
    return borrowed(H), borrowed(ints), borrowed(floats), borrowed(dyn), borrowed(given), borrowed(work)


@njit(cache=True, nogil=True)
def work_sizes(ints, floats, slots):
    """The sizes of the parts of the tick's workspace (see :func:`_tick`), in their order:
    the Kinematics (node rotations and positions, joint axes and anchors), the bodies'
    COMs, the frames' blocks P and G (``slots`` of them), x, J, e, the plan's S and W, Δe,
    Δx, weights, activations (dim each), and two gradients (dof each)."""
    body_node, row, qmin, offsets = int_part(ints, 14), int_part(ints, 4), float_part(ints, floats, 6), \
        float_part(ints, floats, 11)
    nn, n, dim = offsets.shape[0] // 15, qmin.shape[0], row[-1]
    return (12 * nn + 6 * n, 3 * body_node.shape[0], 12 * slots, 6 * slots * n, dim, dim * n, dim,
            3 * SCRATCH_ROWS, WORK_ROWS * n, dim, dim, dim, dim, n, n)


@njit(cache=True, nogil=True)
def _work_part(work, sizes, k):
    """Part k of the workspace (1-d; see :func:`work_sizes`)."""
    o = 0
    for i in range(k):
        o += sizes[i]
    return work[o:o + sizes[k]]


@njit(cache=True, nogil=True)
def _pack_outputs(finite, x, eI, dx, a, dq, tm, nm, achieved, locked, held, side, iterations, lam, scale, capped, q1,
                  qd, pcost, pgrad, pdist, pxa, pxb, pnrm):
    """:func:`_tick_parts`'s outputs in :func:`_tick`'s two arrays."""
    dim, n, nc = x.shape[0], q1.shape[0], locked.shape[0]
    m = dx.shape[0]
    fo = np.empty(2 + 5 * n + pcost.shape[0] + pgrad.size + 10 * pdist.shape[0] + 2 * dim + 3 * m)
    fo[0], fo[1] = lam, scale
    k = 2
    for v in (q1, qd, dq, tm, nm, pcost, pgrad.reshape(-1), pdist, pxa.reshape(-1), pxb.reshape(-1),
              pnrm.reshape(-1), x, eI, dx, a, achieved):
        fo[k:k + v.shape[0]] = v
        k += v.shape[0]
    io = np.empty(5 + 2 * nc, dtype=np.int64)
    io[0], io[1], io[2], io[3], io[4] = finite, held, iterations, capped, m
    for j in range(nc):
        io[5 + j] = locked[j]
        io[5 + nc + j] = side[j]
    return fo, io


class TickOutputs:
    """Where :func:`_tick`'s outputs are in its two packed arrays, for a robot of ``n``
    dofs, ``dim`` task rows and ``nc`` controlled dofs; the parts that depend on the
    number m of active rows (``fo`` beyond ``x``) start at :attr:`rows`."""

    __slots__ = ("n", "dim", "nc", "q", "qd", "dq", "task_motion", "nullspace_motion", "costs", "gradients",
                 "distances", "points_a", "points_b", "normals", "x", "errors", "rows")

    def __init__(self, n: int, dim: int, nc: int, potentials: int = 0, pairs: int = 0):
        self.n, self.dim, self.nc = n, dim, nc
        spans = [slice(2 + k * n, 2 + (k + 1) * n) for k in range(5)]
        self.q, self.qd, self.dq, self.task_motion, self.nullspace_motion = spans
        o = 2 + 5 * n
        #: the collision potentials' parts: costs (potentials,), gradients (potentials × dof),
        #: then over all their pairs distances (pairs,) and points a, b, normals (pairs × 3)
        self.costs, o = slice(o, o + potentials), o + potentials
        self.gradients, o = slice(o, o + potentials * n), o + potentials * n
        self.distances, o = slice(o, o + pairs), o + pairs
        self.points_a, self.points_b, self.normals = (slice(o + 3 * pairs * k, o + 3 * pairs * (k + 1))
                                                       for k in range(3))
        o += 9 * pairs
        self.x, self.errors = slice(o, o + dim), slice(o + dim, o + 2 * dim)
        self.rows = o + 2 * dim

    def active(self, io: NDArray[np.int64]) -> tuple[slice, slice, slice]:
        """The spans of Δx, the activations and the achieved motion (m each) in ``fo``."""
        m, o = int(io[4]), self.rows
        return slice(o, o + m), slice(o + m, o + 2 * m), slice(o + 2 * m, o + 3 * m)


@njit(cache=True, nogil=True)
def _level_ends(act, priority, row):
    """The row ends of the priority levels among the active rows: a level per run of
    active tasks of one priority (the tasks are sorted by priority)."""
    ends = np.empty(act.shape[0], dtype=np.int64)
    count = 0
    m = 0
    last = -1
    for k in range(act.shape[0]):
        if act[k] > 0.0:
            if count and priority[k] == last:
                count -= 1
            m += row[k + 1] - row[k]
            ends[count] = m
            count += 1
            last = priority[k]
    return ends[:count]


@njit(cache=True, nogil=True)
def _gradient(q, alpha, kind, index, qj, qoff, qc, qk, G, GP, g, gc):
    """Σ α_c ∂H_c/∂q over the criteria in their order (those with α > 0) into g (dof,), gc
    (dof,) scratch: kind 0, the joint-space quadratic ``index`` (its joints qj, centres qc,
    stiffnesses qk at qoff[index]:qoff[index + 1]); kind 1, the given gradient G[index];
    kind 2, the collision potential's GP[index]. Returns whether any criterion counted."""
    n = q.shape[0]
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
        if alpha[c] != 1.0:
            for j in range(n):
                gc[j] = alpha[c] * gc[j]
        for j in range(n):
            g[j] = gc[j] if first else g[j] + gc[j]
        first = False
    if first:
        g[:] = 0.0
    return not first


@njit(cache=True, nogil=True)
def _q_start(ints):
    """Where q starts in the per-tick numbers ``dyn`` (see :func:`_tick`)."""
    row, kind, cols = int_part(ints, 4), int_part(ints, 8), int_part(ints, 13)
    return row[-1] + row.shape[0] - 1 + kind.shape[0] + 2 * cols.shape[0] + _N_PARAMETERS


@njit(cache=True, nogil=True)
def _kinematics(ints, floats, dyn, given, work, sizes):
    """The Kinematics of the tick's q as the kernels read it (node rotations and positions,
    joint axes and anchors): the one given, else one forward pass into part 0 of the
    workspace (``sizes``: :func:`work_sizes`)."""
    tree, offsets, qmin = int_part(ints, 16), float_part(ints, floats, 11), float_part(ints, floats, 6)
    n, nn = qmin.shape[0], offsets.shape[0] // 15  # the tree's nodes: R_off (9), p_off (3) and axis (3) each
    if given[0] != 0.0:  # the Kinematics made in Python (for its criteria or frames): its arrays
        o = 4
        return (given[o:o + 9 * nn].reshape((nn, 3, 3)), given[o + 9 * nn:o + 12 * nn].reshape((nn, 3)),
                given[o + 12 * nn:o + 12 * nn + 3 * n].reshape((n, 3)),
                given[o + 12 * nn + 3 * n:o + 12 * nn + 6 * n].reshape((n, 3)))
    o = _q_start(ints)
    w = _work_part(work, sizes, 0)
    Rn, pn = w[:9 * nn].reshape((nn, 3, 3)), w[9 * nn:12 * nn].reshape((nn, 3))
    axes, anchors = w[12 * nn:12 * nn + 3 * n].reshape((n, 3)), w[12 * nn + 3 * n:].reshape((n, 3))
    K.forward_packed(tree, offsets, dyn[o:o + n], Rn, pn, axes, anchors, True)
    return Rn, pn, axes, anchors


@njit(cache=True, nogil=True)
def _potentials(ints, floats, Rn, pn, axes, anchors):
    """The collision potentials at the tick's Kinematics, each from its packed geometry:
    costs (potentials,), gradients (potentials, dof), and over all their pairs distances
    (pairs,), points a, b and normals (pairs, 3)."""
    parent, jtype, dof, body_node = int_part(ints, 23), int_part(ints, 24), int_part(ints, 25), int_part(ints, 14)
    cp_ints, cp_ioff, cp_foff, cp_koff = int_part(ints, 26), int_part(ints, 27), int_part(ints, 28), int_part(ints, 29)
    cp_floats, cp_params = float_part(ints, floats, 14), float_part(ints, floats, 15)
    n = axes.shape[0]
    npot, pairs = cp_ioff.shape[0] - 1, cp_koff[-1]
    pcost, pgrad = np.empty(npot), np.empty((npot, n))
    pdist, pxa, pxb, pnrm = np.empty(pairs), np.empty((pairs, 3)), np.empty((pairs, 3)), np.empty((pairs, 3))
    for c in range(npot):
        k0, k1 = cp_koff[c], cp_koff[c + 1]
        pcost[c] = potential_kernel(parent, jtype, dof, body_node, axes, anchors, Rn, pn,
                                    cp_ints[cp_ioff[c]:cp_ioff[c + 1]], cp_floats[cp_foff[c]:cp_foff[c + 1]],
                                    cp_params[4 * c:4 * c + 4], pdist[k0:k1], pxa[k0:k1], pxb[k0:k1], pnrm[k0:k1],
                                    pgrad[c])
    return pcost, pgrad, pdist, pxa, pxb, pnrm


@njit(cache=True, nogil=True, inline="always")
def _tick_parts(H, ints, floats, dyn, given, work, sizes, Rn, pn, axes, anchors, pcost, pgrad, pdist, pxa, pxb,
                pnrm):
    """One tick (see the module docstring) of :func:`_tick`'s inputs (the workspace's part
    sizes: :func:`work_sizes`, computed once per call), at the Kinematics of
    :func:`_kinematics` and with the collision potentials of :func:`_potentials` (or none:
    apart, so that a tick without them does not compile the distance code). Returns (finite, x
    and Δe after the intervals (dim,), Δx and the activations of the active rows (m,), the
    solver kernel's dq, J#Δx, N z (dof,), achieved (m,), locked (n_c,), how many are,
    their sides (0 elsewhere: the next warm start), iterations, λ, speed scale, whether an
    iteration cap was hit, q after the tick and q̇ = dq/dt, and the collision potentials'
    costs, gradients (potentials, dof), distances (pairs,), points a, b and normals (pairs,
    3)); when ``finite`` is False (a task or criterion gave NaN or inf) nothing is solved
    and the rest are placeholders."""
    # one call each, not comprehensions: a list of arrays costs reference counting per element
    I, ioff, woff, code = int_part(ints, 0), int_part(ints, 1), int_part(ints, 2), int_part(ints, 3)
    row, g1, gF, ecode = int_part(ints, 4), int_part(ints, 5), int_part(ints, 6), int_part(ints, 7)
    kind, index, qj, qoff = int_part(ints, 8), int_part(ints, 9), int_part(ints, 10), int_part(ints, 11)
    priority, cols, body_node, rot_dof = int_part(ints, 12), int_part(ints, 13), int_part(ints, 14), int_part(ints, 15)
    fbody, fheading, fnode = int_part(ints, 17), int_part(ints, 18), int_part(ints, 19)
    fchain_off, fchain, fslot = int_part(ints, 20), int_part(ints, 21), int_part(ints, 22)
    wts, half, gain = float_part(ints, floats, 0), float_part(ints, floats, 1), float_part(ints, floats, 2)
    weight, qc, qk = float_part(ints, floats, 3), float_part(ints, floats, 4), float_part(ints, floats, 5)
    qmin, qmax, com_flat = float_part(ints, floats, 6), float_part(ints, floats, 7), float_part(ints, floats, 8)
    Winv0, no_vmax, offsets = float_part(ints, floats, 9), float_part(ints, floats, 10), float_part(ints, floats, 11)
    fpoint, fweight = float_part(ints, floats, 12), float_part(ints, floats, 13)
    com_local = com_flat.reshape((body_node.shape[0], 3))
    dim, tasks, nc, n = row[-1], row.shape[0] - 1, cols.shape[0], qmin.shape[0]
    xc = dyn[:dim]
    act = dyn[dim:dim + tasks]
    alpha = dyn[dim + tasks:dim + tasks + kind.shape[0]]
    o = dim + tasks + kind.shape[0]
    vprev_dt, vmax_dt = dyn[o:o + nc], dyn[o + nc:o + 2 * nc]
    o += 2 * nc
    p = dyn[o:o + _N_PARAMETERS]
    o += _N_PARAMETERS
    q = dyn[o:o + n]
    warm = np.empty(nc, dtype=np.int64)
    for j in range(nc):
        warm[j] = int(dyn[o + n + j])
    nn = offsets.shape[0] // 15  # the tree's nodes: R_off (9), p_off (3) and axis (3) each
    slots, k = int(given[2]), int(given[3])  # frame slots, given gradients
    com_w = _work_part(work, sizes, 1).reshape((body_node.shape[0], 3))
    o = 4 + (12 * nn + 6 * n if given[0] != 0.0 else 0)  # past the Kinematics given
    if given[1] != 0.0:  # the blocks of the frames computed in Python (the forms' slots are written
        # over: ``given`` is made for this tick)
        Pg = given[o:o + 12 * slots].reshape((slots, 4, 3))
        Gg = given[o + 12 * slots:o + 12 * slots + 6 * slots * n].reshape((slots, 6, n))
        o += 12 * slots + 6 * slots * n
    else:
        Pg, Gg = (_work_part(work, sizes, 2).reshape((slots, 4, 3)),
                  _work_part(work, sizes, 3).reshape((slots, 6, n)))
        Pg[:] = 0.0
        Gg[:] = 0.0
    G = given[o:o + k * n].reshape((k, n))
    x, J, e = _work_part(work, sizes, 4), _work_part(work, sizes, 5).reshape((dim, n)), _work_part(work, sizes, 6)
    S, W = _work_part(work, sizes, 7).reshape((SCRATCH_ROWS, 3)), _work_part(work, sizes, 8).reshape((WORK_ROWS, n))
    eI, dx, w, a = (_work_part(work, sizes, 9), _work_part(work, sizes, 10), _work_part(work, sizes, 11),
                    _work_part(work, sizes, 12))
    g, gc = _work_part(work, sizes, 13), _work_part(work, sizes, 14)
    forms_kernel(axes, anchors, Rn, pn, fbody, fheading, fnode, fchain_off, fchain, fslot, fpoint, fweight, Pg, Gg)
    dt, lam, lam_min, lam_max, eps, brake, margin, zone, acc_dt2, lam_n = p[0], p[1], p[2], p[3], p[4], p[5], p[6], \
        p[7], p[8], p[9]
    adaptive, lock, need_com = p[10] != 0.0, p[11] != 0.0, p[12] != 0.0
    if need_com:
        K.body_coms(body_node, Rn, pn, com_local, com_w)
    _plan_with_errors(axes, anchors, Rn, pn, com_w, H, I, ioff, wts, woff, code, row, g1, gF, Pg, Gg, x, J, ecode,
                      xc, e, S, W)
    m = _rows(e, half, gain, act, weight, row, J, eI, dx, w, a)
    Jm, dx, w, a = J[:m], dx[:m], w[:m], a[:m]
    has_g = _gradient(q, alpha, kind, index, qj, qoff, qc, qk, G, pgrad, g, gc)
    s = 0.0  # NaN or inf anywhere makes this sum of squares non-finite
    for i in range(m):
        s += dx[i] * dx[i]
        for j in range(n):
            s += Jm[i, j] * Jm[i, j]
    for j in range(n):
        s += g[j] * g[j]
    if not np.isfinite(s):
        z, nb = np.zeros(n), np.zeros(cols.shape[0], dtype=np.bool_)
        return (False, x, eI, dx, a, z, z, z, np.zeros(m), nb, 0, np.zeros(cols.shape[0], dtype=np.int64), 0, 0.0, 0.0,
                False, q.copy(), z, pcost, pgrad, pdist, pxa, pxb, pnrm)
    ends = _level_ends(act, priority, row)
    zs = -dt if has_g else 0.0
    if ends.shape[0] > 1:
        dq, tm, nm, achieved, locked, side, iterations, lam, scale, capped, _N = _levels_kernel(
            Jm, ends, dx, w, a, cols, q, qmin, qmax, g, zs, Winv0, no_vmax, vmax_dt, lam, adaptive, lam_min, lam_max,
            eps, lock, brake, margin, zone, warm, vprev_dt, acc_dt2, lam_n, False)
    else:
        dq, tm, nm, achieved, locked, side, _M, _BW, _B, iterations, lam, scale = _solve_kernel(
            Jm, dx, w, a, cols, q, qmin, qmax, g, zs, Winv0, vmax_dt, lam, adaptive, lam_min, lam_max, eps, lock,
            brake, margin, zone, warm, vprev_dt, acc_dt2)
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
    return (True, x, eI, dx, a, dq, tm, nm, achieved, locked, held, side, iterations, lam, scale, capped, q1, dq / dt,
            pcost, pgrad, pdist, pxa, pxb, pnrm)


def _collision_potential(criterion: Criterion, name: str) -> CollisionPotential | None:
    """The criterion's :meth:`~actionframes.criterion.Criterion.collision_potential`,
    checked; None for a criterion with minimum distances (its rows need the Kinematics in
    Python, and the distances of its own ``evaluate``)."""
    form = criterion.collision_potential()
    if form is None or criterion.has_min_distances:
        return None
    if not isinstance(form, CollisionPotential):
        raise ConfigurationError(f"Controller: criterion {name!r} ({type(criterion).__name__}): collision_potential "
                                 f"returned {type(form).__name__}, expected a CollisionPotential or None")
    if form.pairs.robot is not criterion.robot:
        raise ConfigurationError(f"Controller: criterion {name!r} ({type(criterion).__name__}): collision_potential's "
                                 f"pairs were made for another robot than the criterion's "
                                 f"({criterion.robot.name!r}): make them from the criterion's robot")
    return form


def _joint_quadratic(criterion: Criterion, name: str, dof: int) -> JointQuadratic | None:
    """The criterion's :meth:`~actionframes.criterion.Criterion.joint_quadratic`, checked
    against the robot's dofs (the compiled call indexes q by its joints)."""
    form = criterion.joint_quadratic()
    if form is None:
        return None
    if not isinstance(form, JointQuadratic):
        raise ConfigurationError(f"Controller: criterion {name!r} ({type(criterion).__name__}): joint_quadratic "
                                 f"returned {type(form).__name__}, expected a JointQuadratic or None")
    if form.joints.size and form.joints.max() >= dof:
        raise ConfigurationError(f"Controller: criterion {name!r} ({type(criterion).__name__}): joint_quadratic "
                                 f"names dof {int(form.joints.max())}; robot {criterion.robot.name!r} has {dof}")
    return form


class CompiledTick:
    """The fixed inputs of the compiled tick for one set of tasks and criteria.

    Args:
        plan: the tasks' plan, every task in stacking order, standard errors.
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
                self.potentials[name] = (len(self.potentials), cp_koff[-1], cp_koff[-1] + len(potential.pairs),
                                         potential.pairs.names)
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
        self._need_com = bool(np.any(plan._code == 6))  # a COM effector: the bodies' COMs
        # the derived frames given by their forms are computed in the call; the others in Python
        forms = [as_form(f.form(), repr(f)) if isinstance(f, DerivedFrame) else None for f in plan._frames]
        slots_f = [i for i, f in enumerate(forms) if f is not None]
        (fbody, fheading, fnode, fchain_off, fchain, fslot), (fpoint, fweight) = form_arrays(
            [f for f in forms if f is not None], robot, [repr(plan._frames[i]) for i in slots_f], slots_f)
        #: whether some frames are computed in Python (from a Kinematics made before the call)
        self.python_frames = len(slots_f) < len(forms)
        #: whether a tick needs a Kinematics made in Python: for the Python criteria or frames
        self.needs_kinematics = bool(self.python) or self.python_frames
        self._slots = max(len(forms), 1)  # the frames' slots of the blocks (one, unused, when none)
        self._nothing_given = np.array([0.0, 0.0, self._slots, 0.0])  # _tick's ``given`` when nothing is
        tree, tree_offsets = robot._tree
        parts_i = {"I": plan._I, "ioff": plan._ioff, "woff": plan._woff, "code": plan._code, "row": plan._row,
                   "g1": plan._g1, "gF": plan._gF, "ecode": plan._ecode, "kind": np.array(kind),
                   "index": np.array(index), "qj": qj, "qoff": np.array(offsets),
                   "priority": np.array([s.priority for s in slots]), "cols": solver.cols,
                   "body_node": robot._body_node_arr, "rot_dof": robot._rot_dof, "tree": tree, "fbody": fbody,
                   "fheading": fheading, "fnode": fnode, "fchain_off": fchain_off, "fchain": fchain, "fslot": fslot,
                   "parent": robot._parent, "jtype": robot._jtype, "dof": robot._dof,
                   "cp_ints": np.concatenate(cp_ints) if cp_ints else np.zeros(0, dtype=np.int64),
                   "cp_ioff": np.array(cp_ioff), "cp_foff": np.array(cp_foff), "cp_koff": np.array(cp_koff)}
        parts_f = {"wts": plan._w, "half": half, "gain": np.array([s.gain for s in slots], dtype=np.float64),
                   "weight": np.concatenate([np.asarray(s.task.weight, dtype=np.float64) for s in slots]),
                   "qc": qc, "qk": qk,
                   "qmin": robot.q_min, "qmax": robot.q_max, "com_local": robot._com_local, "Winv": solver._Winv,
                   "no_vmax": solver._no_vmax, "tree_offsets": tree_offsets, "fpoint": fpoint, "fweight": fweight,
                   "cp_floats": np.concatenate(cp_floats) if cp_floats else np.zeros(0),
                   "cp_params": np.concatenate(cp_params) if cp_params else np.zeros(0)}
        self._ints, self._floats = pack([parts_i[k] for k in INT_PARTS], [parts_f[k] for k in FLOAT_PARTS])
        #: name → rows of every task, in stacking order
        self.rows = {s.name: r for s, r in zip(slots, plan.slices)}
        self.names = [s.name for s in slots]
        #: where the parts of :meth:`run`'s outputs are
        self.outputs = TickOutputs(robot.dof, dim, solver.cols.shape[0], len(self.potentials), cp_koff[-1])
        #: the robot's tree it was made for (objects added since: make a new one)
        self.tree = robot._tree
        #: the call's scratch (its parts: :func:`work_sizes`), held here so that the call can
        #: pass its views without reference counting (:mod:`actionframes.borrowed`)
        self._work = np.empty(sum(work_sizes(self._ints, self._floats, self._slots)))
        self._parameters: tuple = ()  # the last tick's PARAMETERS, and as an array
        self._parameter_array = np.zeros(0)

    def run(self, kin: Kinematics | None, xcs: list[NDArray[np.float64]], act: list[float],
            gradients: list[NDArray[np.float64]], q: NDArray[np.float64], qd: NDArray[np.float64] | None,
            dt: float) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        """The packed outputs of :func:`_tick` (:attr:`outputs` says where each part is) for
        the tick from q toward the tasks' commanded targets ``xcs``, with their activations
        ``act``, the gradients of :attr:`python` (unscaled, in their order; a zero
        placeholder for those at α = 0), the last q̇ and ``dt`` [s]; ``kin`` is the
        Kinematics of q (the body-rate convention) when :attr:`needs_kinematics`, else
        None."""
        alphas = [slot.alpha for slot in self._criteria]
        sv = self.solver
        given = self._nothing_given
        if kin is not None or gradients:
            parts: list[Any] = [(kin is not None, self.python_frames, self._slots, len(gradients))]
            if kin is not None:
                parts += [kin._R.reshape(-1), kin._p.reshape(-1), kin._axes.reshape(-1), kin._anchors.reshape(-1)]
            if self.python_frames:
                assert kin is not None
                Pg, Gg = self.plan._frame_arrays(kin)
                parts += [Pg.reshape(-1), Gg.reshape(-1)]
            parts += [gr.reshape(-1) for gr in gradients]
            given = np.concatenate(parts)
        vmax_dt, brake, vprev_dt, acc_dt2 = sv._tick_settings(dt, qd)
        parameters = (dt, sv.damping, sv.damping_min, sv.damping_max, sv.singular_threshold, brake, sv.limit_margin,
                      sv.limit_zone, acc_dt2, sv.nullspace_damping, sv.adaptive, sv.lock_limits, self._need_com)
        if parameters != self._parameters:  # dt or the solver's settings changed (a tuple to an array: 1 µs)
            self._parameters, self._parameter_array = parameters, np.array(parameters, dtype=np.float64)
        dyn = np.concatenate((*xcs, act + alphas, vprev_dt, vmax_dt, self._parameter_array, q, sv._warm_side))
        tick = _tick_with_potentials if self.potentials else _tick
        return tick(self.plan._H, self._ints, self._floats, dyn, given, self._work)


__all__ = ["CompiledTick", "INTERVAL_BLEND"]
