"""Compiled inner loops of the kinematics (numba).

The tree is a list of *nodes* in topological order. Node i has a parent node
(−1: the world), a fixed offset (R_off, p_off) from the parent's frame to its joint
frame, and at most one scalar joint (type 0 fixed, 1 revolute, 2 prismatic) with a
unit axis in the joint frame and an index into q. Bodies are nodes; a floating base
is a chain of six nodes. Plain loops over nodes cost ~2 µs here against ~80 µs for the
same pass batched in numpy, whose cost is call overhead (docs/design.md §9).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from actionframes._jit import cache as _numba_cache

# before the first @njit(cache=True): numba refuses a cached function it has nowhere to keep
_numba_cache.configure()

FIXED, REVOLUTE, PRISMATIC = 0, 1, 2


@njit(cache=True, nogil=True)
def forward(parent, jtype, dof, R_off, p_off, axis, q, R, p, axes_w, anchors_w, rot_dof, rot_node):
    """World rotation R (nn,3,3) and position p (nn,3) of every node, and the world
    axis (dof,3) and anchor (dof,3) of every scalar joint, written in place; then, for the
    floating bodies whose first rotational dof and node are listed in rot_dof, rot_node,
    their three rotational axes become the body's own axes (the columns of R: the
    ``"body"`` velocity convention; none listed: the joints' axes)."""
    Rl = np.empty((3, 3))
    for i in range(parent.shape[0]):
        k = parent[i]
        t = jtype[i]
        # local rotation: offset, then the joint's rotation about its axis (Rodrigues)
        if t == REVOLUTE:
            a0, a1, a2 = axis[i, 0], axis[i, 1], axis[i, 2]
            th = q[dof[i]]
            c = np.cos(th)
            s = np.sin(th)
            v = 1.0 - c
            J00 = c + a0 * a0 * v
            J01 = a0 * a1 * v - a2 * s
            J02 = a0 * a2 * v + a1 * s
            J10 = a1 * a0 * v + a2 * s
            J11 = c + a1 * a1 * v
            J12 = a1 * a2 * v - a0 * s
            J20 = a2 * a0 * v - a1 * s
            J21 = a2 * a1 * v + a0 * s
            J22 = c + a2 * a2 * v
            for r in range(3):
                o0, o1, o2 = R_off[i, r, 0], R_off[i, r, 1], R_off[i, r, 2]
                Rl[r, 0] = o0 * J00 + o1 * J10 + o2 * J20
                Rl[r, 1] = o0 * J01 + o1 * J11 + o2 * J21
                Rl[r, 2] = o0 * J02 + o1 * J12 + o2 * J22
        else:
            for r in range(3):
                for c2 in range(3):
                    Rl[r, c2] = R_off[i, r, c2]
        # local translation: offset, plus the prismatic displacement along the axis
        l0, l1, l2 = p_off[i, 0], p_off[i, 1], p_off[i, 2]
        if t == PRISMATIC:
            d = q[dof[i]]
            for r in range(3):
                w = (R_off[i, r, 0] * axis[i, 0] + R_off[i, r, 1] * axis[i, 1] + R_off[i, r, 2] * axis[i, 2]) * d
                if r == 0:
                    l0 += w
                elif r == 1:
                    l1 += w
                else:
                    l2 += w
        if k < 0:
            for r in range(3):
                for c2 in range(3):
                    R[i, r, c2] = Rl[r, c2]
            p[i, 0], p[i, 1], p[i, 2] = l0, l1, l2
        else:
            for r in range(3):
                p[i, r] = p[k, r] + R[k, r, 0] * l0 + R[k, r, 1] * l1 + R[k, r, 2] * l2
                for c2 in range(3):
                    R[i, r, c2] = R[k, r, 0] * Rl[0, c2] + R[k, r, 1] * Rl[1, c2] + R[k, r, 2] * Rl[2, c2]
        if t != FIXED:
            j = dof[i]
            for r in range(3):
                axes_w[j, r] = R[i, r, 0] * axis[i, 0] + R[i, r, 1] * axis[i, 1] + R[i, r, 2] * axis[i, 2]
                anchors_w[j, r] = p[i, r]
    for k in range(rot_dof.shape[0]):
        d, i = rot_dof[k], rot_node[k]
        for c in range(3):
            for r in range(3):
                axes_w[d + c, r] = R[i, r, c]


@njit(cache=True, nogil=True)
def point_jacobian(parent, jtype, dof, axes_w, anchors_w, node, point, out):
    """Fill out (6, n) with the world Jacobian of a point [m] fixed to ``node``:
    translational rows 0–2, rotational rows 3–5 (out (3, n): the translational rows only).
    ``out`` must be zero on entry."""
    rotational = out.shape[0] == 6
    i = node
    while i >= 0:
        t = jtype[i]
        if t != FIXED:
            j = dof[i]
            a0, a1, a2 = axes_w[j, 0], axes_w[j, 1], axes_w[j, 2]
            if t == REVOLUTE:
                d0 = point[0] - anchors_w[j, 0]
                d1 = point[1] - anchors_w[j, 1]
                d2 = point[2] - anchors_w[j, 2]
                out[0, j] = a1 * d2 - a2 * d1
                out[1, j] = a2 * d0 - a0 * d2
                out[2, j] = a0 * d1 - a1 * d0
                if rotational:
                    out[3, j] = a0
                    out[4, j] = a1
                    out[5, j] = a2
            else:
                out[0, j] = a0
                out[1, j] = a1
                out[2, j] = a2
        i = parent[i]


@njit(cache=True, nogil=True)
def points_jacobians(parent, jtype, dof, axes_w, anchors_w, nodes, points, out):
    """Translational Jacobians of several points at once: out (k, 3, n), zero on entry;
    point k [m] is fixed to node nodes[k]."""
    for k in range(nodes.shape[0]):
        i = nodes[k]
        while i >= 0:
            t = jtype[i]
            if t != FIXED:
                j = dof[i]
                a0, a1, a2 = axes_w[j, 0], axes_w[j, 1], axes_w[j, 2]
                if t == REVOLUTE:
                    d0 = points[k, 0] - anchors_w[j, 0]
                    d1 = points[k, 1] - anchors_w[j, 1]
                    d2 = points[k, 2] - anchors_w[j, 2]
                    out[k, 0, j] = a1 * d2 - a2 * d1
                    out[k, 1, j] = a2 * d0 - a0 * d2
                    out[k, 2, j] = a0 * d1 - a1 * d0
                else:
                    out[k, 0, j] = a0
                    out[k, 1, j] = a1
                    out[k, 2, j] = a2
            i = parent[i]


@njit(cache=True, nogil=True)
def body_coms(body_node, R, p, com_local, com_w):
    """World centre of mass (nb, 3) of every body from its local COM."""
    for b in range(body_node.shape[0]):
        i = body_node[b]
        for r in range(3):
            com_w[b, r] = (
                p[i, r] + R[i, r, 0] * com_local[b, 0] + R[i, r, 1] * com_local[b, 1] + R[i, r, 2] * com_local[b, 2]
            )


@njit(cache=True, nogil=True)
def com_jacobian(parent, jtype, dof, axes_w, anchors_w, body_node, mass, com_w, bodies, out):
    """Σ_b m_b J_T(c_b) over the listed bodies into out (3, n), zero on entry
    (the caller divides by the total mass)."""
    for kb in range(bodies.shape[0]):
        b = bodies[kb]
        m = mass[b]
        if m <= 0.0:
            continue
        i = body_node[b]
        while i >= 0:
            t = jtype[i]
            if t != FIXED:
                j = dof[i]
                a0, a1, a2 = axes_w[j, 0], axes_w[j, 1], axes_w[j, 2]
                if t == REVOLUTE:
                    d0 = com_w[b, 0] - anchors_w[j, 0]
                    d1 = com_w[b, 1] - anchors_w[j, 1]
                    d2 = com_w[b, 2] - anchors_w[j, 2]
                    out[0, j] += m * (a1 * d2 - a2 * d1)
                    out[1, j] += m * (a2 * d0 - a0 * d2)
                    out[2, j] += m * (a0 * d1 - a1 * d0)
                else:
                    out[0, j] += m * a0
                    out[1, j] += m * a1
                    out[2, j] += m * a2
            i = parent[i]


@njit(cache=True, nogil=True)
def angular_momentum_jacobian(parent, jtype, dof, axes_w, anchors_w, body_node, mass, com_w, inertia_w, bodies, c, out):
    """Jacobian of the angular momentum about the point c [m] into out (3, n), zero on
    entry: Σ_b m_b (c_b − c) × J_T(c_b) + I_b J_R(b), with I_b the world inertia."""
    for kb in range(bodies.shape[0]):
        b = bodies[kb]
        m = mass[b]
        if m <= 0.0:
            continue
        r0 = com_w[b, 0] - c[0]
        r1 = com_w[b, 1] - c[1]
        r2 = com_w[b, 2] - c[2]
        i = body_node[b]
        while i >= 0:
            t = jtype[i]
            if t != FIXED:
                j = dof[i]
                a0, a1, a2 = axes_w[j, 0], axes_w[j, 1], axes_w[j, 2]
                if t == REVOLUTE:
                    d0 = com_w[b, 0] - anchors_w[j, 0]
                    d1 = com_w[b, 1] - anchors_w[j, 1]
                    d2 = com_w[b, 2] - anchors_w[j, 2]
                    v0 = a1 * d2 - a2 * d1
                    v1 = a2 * d0 - a0 * d2
                    v2 = a0 * d1 - a1 * d0
                    out[0, j] += (
                        m * (r1 * v2 - r2 * v1)
                        + inertia_w[b, 0, 0] * a0
                        + inertia_w[b, 0, 1] * a1
                        + inertia_w[b, 0, 2] * a2
                    )
                    out[1, j] += (
                        m * (r2 * v0 - r0 * v2)
                        + inertia_w[b, 1, 0] * a0
                        + inertia_w[b, 1, 1] * a1
                        + inertia_w[b, 1, 2] * a2
                    )
                    out[2, j] += (
                        m * (r0 * v1 - r1 * v0)
                        + inertia_w[b, 2, 0] * a0
                        + inertia_w[b, 2, 1] * a1
                        + inertia_w[b, 2, 2] * a2
                    )
                else:
                    out[0, j] += m * (r1 * a2 - r2 * a1)
                    out[1, j] += m * (r2 * a0 - r0 * a2)
                    out[2, j] += m * (r0 * a1 - r1 * a0)
            i = parent[i]


@njit(cache=True, nogil=True)
def body_jacobians(parent, jtype, dof, axes_w, anchors_w, body_node, p, out):
    """Jacobians of every body's origin into out (nb, 6, n), zero on entry."""
    for b in range(body_node.shape[0]):
        point_jacobian(parent, jtype, dof, axes_w, anchors_w, body_node[b], p[body_node[b]], out[b])


@njit(cache=True, nogil=True)
def mass_center(mass, com_w, bodies):
    """Centre of mass (3,) [m] of the listed bodies from their world COMs (a total mass > 0)."""
    c = np.zeros(3)
    total = 0.0
    for k in range(bodies.shape[0]):
        b = bodies[k]
        m = mass[b]
        total += m
        for r in range(3):
            c[r] += m * com_w[b, r]
    for r in range(3):
        c[r] /= total
    return c


@njit(cache=True, nogil=True)
def forward_packed(tree, offsets, q, R, p, axes_w, anchors_w, body):
    """:func:`forward` of a robot's packed tree (``Robot._tree``): the int arrays parent,
    jtype, dof, rot_dof, rot_node end to end in ``tree`` and the offsets R_off (nn, 3, 3),
    p_off and axis (nn, 3) in ``offsets``; with ``body`` the floating bodies' rotational
    axes are their own. Fewer arguments: each costs on every call."""
    nn = R.shape[0]
    nr = (tree.shape[0] - 3 * nn) // 2
    parent, jtype, dof = tree[:nn], tree[nn : 2 * nn], tree[2 * nn : 3 * nn]
    rot_dof, rot_node = tree[3 * nn : 3 * nn + nr], tree[3 * nn + nr :]
    if not body:
        rot_dof, rot_node = rot_dof[:0], rot_node[:0]
    forward(
        parent,
        jtype,
        dof,
        offsets[: 9 * nn].reshape((nn, 3, 3)),
        offsets[9 * nn : 12 * nn].reshape((nn, 3)),
        offsets[12 * nn :].reshape((nn, 3)),
        q,
        R,
        p,
        axes_w,
        anchors_w,
        rot_dof,
        rot_node,
    )
