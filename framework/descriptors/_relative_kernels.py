"""Compiled kernels of the relative kinematics (paper eq. 1–3); the Python builder that
packs their inputs is :mod:`actionframes.descriptors.relative`."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from actionframes._rotation_kernels import euler_error, euler_from_matrix, polar_axis_basis, polar_error, pose_error
from actionframes.model._kernels import REVOLUTE

# -- participant kinds ------------------------------------------------------------------
#: constant pose (the world, or a frame fixed to it): R, p from the offsets
WORLD = 0
#: rigidly attached to a body node: Jacobians walked along the tree
BODY = 1
#: any other moving frame: pose and Jacobians given per evaluation (blocks P, G)
GENERIC = 2
#: any other fixed frame: pose given, no Jacobians
GENERIC_FIXED = 3
#: effector kind: the centre of mass of a set of bodies
COM = 4

#: The typed header of one relative-kinematics descriptor (a one-element structured array
#: H; the kernels read ``h = H[0]``): participant kinds and tree nodes, whether F has the
#: reference's rotation, where each variable-length part starts in the int array I (and
#: its length), and the constant geometry.
HEADER = np.dtype(
    [
        ("k2", np.int64),
        ("n2", np.int64),  # effector: kind (BODY or COM), node
        ("k1", np.int64),
        ("n1", np.int64),  # reference: kind, node
        ("kF", np.int64),
        ("nF", np.int64),  # expressed-in frame F: kind, node
        ("same", np.int64),  # 1: F has the reference's rotation
        ("o2", np.int64),
        ("l2", np.int64),  # the effector's path in I: (dof, joint type) pairs
        ("o1", np.int64),
        ("l1", np.int64),  # the reference's path
        ("oF", np.int64),
        ("lF", np.int64),  # F's path
        ("orow", np.int64),
        ("nrow", np.int64),  # the selected position rows
        ("ocom", np.int64),
        ("ncom", np.int64),  # COM table: (body, path offset, path length) triplets
        ("point", np.float64, (3,)),  # effector point, body coordinates [m]
        ("R1", np.float64, (3, 3)),  # reference rotation offset (attachment)
        ("p1", np.float64, (3,)),  # reference origin offset [m]
        ("RF", np.float64, (3, 3)),  # F's rotation offset
        ("ax2", np.float64, (3,)),  # effector axis (polar, inclination)
        ("ax1", np.float64, (3,)),  # reference axis (inclination)
    ]
)

_NO_P = np.zeros((4, 3))
_NO_G = np.zeros((6, 1))
for _a in (_NO_P, _NO_G):
    _a.flags.writeable = False


# ========================================================================================
# compiled helpers
# ========================================================================================
@njit(cache=True, nogil=True)
def _walk(I, off, count, axes, anchors, point, sT, sR, c0, c1, c2, use_c, WT, WR, doT, doR):
    """Add the columns of the joints listed at I[off:off+2*count] (dof, type pairs):
    sT · a × (point − anchor) (+ c × a when use_c) to WT, sR · a to WR."""
    for k in range(count):
        j = I[off + 2 * k]
        t = I[off + 2 * k + 1]
        a0 = axes[j, 0]
        a1 = axes[j, 1]
        a2 = axes[j, 2]
        if t == REVOLUTE:
            if doT:
                if sT != 0.0:
                    d0 = point[0] - anchors[j, 0]
                    d1 = point[1] - anchors[j, 1]
                    d2 = point[2] - anchors[j, 2]
                    WT[0, j] += sT * (a1 * d2 - a2 * d1)
                    WT[1, j] += sT * (a2 * d0 - a0 * d2)
                    WT[2, j] += sT * (a0 * d1 - a1 * d0)
                if use_c:
                    WT[0, j] += c1 * a2 - c2 * a1
                    WT[1, j] += c2 * a0 - c0 * a2
                    WT[2, j] += c0 * a1 - c1 * a0
            if doR:
                WR[0, j] += sR * a0
                WR[1, j] += sR * a1
                WR[2, j] += sR * a2
        elif doT and sT != 0.0:  # prismatic: translation only
            WT[0, j] += sT * a0
            WT[1, j] += sT * a1
            WT[2, j] += sT * a2


@njit(cache=True, nogil=True)
def _com_point(H, I, wts, axes, anchors, com_w, c, JT):
    """Weighted COM c = Σ w_b c_b (3,) and its Jacobian Σ w_b J_T(c_b) added to JT (3, n),
    over the COM table of I (weights wts, one per body).

    Per joint j, Σ_b w_b a_j × (c_b − o_j) = a_j × (S_j − W_j o_j) with S_j = Σ w_b c_b and
    W_j = Σ w_b over the bodies it moves: one cross product per joint."""
    h = H[0]
    o, count = h.ocom, h.ncom
    n = JT.shape[1]
    acc = np.zeros((n, 4))
    kind = np.zeros(n, dtype=np.int64)
    c[0] = c[1] = c[2] = 0.0
    for k in range(count):
        b = I[o + 3 * k]
        w = wts[k]
        x0, x1, x2 = w * com_w[b, 0], w * com_w[b, 1], w * com_w[b, 2]
        c[0] += x0
        c[1] += x1
        c[2] += x2
        po = I[o + 3 * k + 1]
        for q in range(I[o + 3 * k + 2]):
            j = I[po + 2 * q]
            kind[j] = I[po + 2 * q + 1]
            acc[j, 0] += x0
            acc[j, 1] += x1
            acc[j, 2] += x2
            acc[j, 3] += w
    for j in range(n):
        t = kind[j]
        if t == 0:
            continue
        a0, a1, a2 = axes[j, 0], axes[j, 1], axes[j, 2]
        W = acc[j, 3]
        if t == REVOLUTE:
            d0 = acc[j, 0] - W * anchors[j, 0]
            d1 = acc[j, 1] - W * anchors[j, 1]
            d2 = acc[j, 2] - W * anchors[j, 2]
            JT[0, j] += a1 * d2 - a2 * d1
            JT[1, j] += a2 * d0 - a0 * d2
            JT[2, j] += a0 * d1 - a1 * d0
        else:
            JT[0, j] += W * a0
            JT[1, j] += W * a1
            JT[2, j] += W * a2


@njit(cache=True, nogil=True)
def _pose(kind, node, Ro, po, Rn, pn, Pg, R, p, with_p):
    """World pose of a participant into R (3, 3) and (when with_p) p (3,); Ro (3, 3), po (3,)
    are its offsets from its body (or the world)."""
    if kind == BODY:
        for r in range(3):
            for c in range(3):
                R[r, c] = Rn[node, r, 0] * Ro[0, c] + Rn[node, r, 1] * Ro[1, c] + Rn[node, r, 2] * Ro[2, c]
            if with_p:
                p[r] = pn[node, r] + Rn[node, r, 0] * po[0] + Rn[node, r, 1] * po[1] + Rn[node, r, 2] * po[2]
    elif kind == WORLD:
        for r in range(3):
            for c in range(3):
                R[r, c] = Ro[r, c]
            if with_p:
                p[r] = po[r]
    else:
        for r in range(3):
            for c in range(3):
                R[r, c] = Pg[r, c]
            if with_p:
                p[r] = Pg[3, r]


@njit(cache=True, nogil=True)
def _core(axes, anchors, Rn, pn, H, I, P1, G1, PF, GF, pe, JTe, doT, doR, S, W):
    """Poses of effector, reference and F, r_12, and (world frame, before A_F0)
    WT = J_T2 − J_T1 + r̃_12 J_RF, WR = J_R2 − J_R1.

    S (12, 3) receives R1 (rows 0–2), R2 (3–5), RF (6–8), p1 (9), p2 (10), r12 (11);
    W (6, n), zero on entry, receives WT (rows 0–2) and WR (3–5). A COM effector's
    point pe (3,) and Jacobian JTe (3, n) are given."""
    h = H[0]
    k2, n2, k1, n1, kF, nF, same = h.k2, h.n2, h.k1, h.n1, h.kF, h.nF, h.same
    pt = h.point
    R1 = S[0:3]
    R2 = S[3:6]
    RF = S[6:9]
    p1 = S[9]
    p2 = S[10]
    r12 = S[11]
    WT = W[0:3]
    WR = W[3:6]
    n = W.shape[1]
    # effector
    if k2 == BODY:
        for r in range(3):
            for c in range(3):
                R2[r, c] = Rn[n2, r, c]
            p2[r] = pn[n2, r] + Rn[n2, r, 0] * pt[0] + Rn[n2, r, 1] * pt[1] + Rn[n2, r, 2] * pt[2]
    else:
        for r in range(3):
            for c in range(3):
                R2[r, c] = 1.0 if r == c else 0.0
            p2[r] = pe[r]
    # reference and F
    _pose(k1, n1, h.R1, h.p1, Rn, pn, P1, R1, p1, True)
    if same == 1:
        for r in range(3):
            for c in range(3):
                RF[r, c] = R1[r, c]
    else:
        _pose(kF, nF, h.RF, h.p1, Rn, pn, PF, RF, p1, False)
    for r in range(3):
        r12[r] = p2[r] - p1[r]
    c0, c1, c2 = r12[0], r12[1], r12[2]
    # effector columns
    if k2 == BODY:
        _walk(I, h.o2, h.l2, axes, anchors, p2, 1.0, 1.0, 0.0, 0.0, 0.0, False, WT, WR, doT, doR)
    elif doT:
        for r in range(3):
            for j in range(n):
                WT[r, j] += JTe[r, j]
    # reference columns; with F = 1 the cross term makes them the Jacobian of the point of
    # body 1 at r_2
    if k1 == BODY:
        _walk(I, h.o1, h.l1, axes, anchors, p2 if same == 1 else p1, -1.0, -1.0, 0.0, 0.0, 0.0, False, WT, WR, doT, doR)
    elif k1 == GENERIC:
        for j in range(n):
            w0, w1, w2 = G1[3, j], G1[4, j], G1[5, j]
            if doT:
                WT[0, j] -= G1[0, j]
                WT[1, j] -= G1[1, j]
                WT[2, j] -= G1[2, j]
                if same == 1:
                    WT[0, j] += c1 * w2 - c2 * w1
                    WT[1, j] += c2 * w0 - c0 * w2
                    WT[2, j] += c0 * w1 - c1 * w0
            if doR:
                WR[0, j] -= w0
                WR[1, j] -= w1
                WR[2, j] -= w2
    # the rotation of a third frame F
    if doT and same != 1:
        if kF == BODY:
            _walk(I, h.oF, h.lF, axes, anchors, p2, 0.0, 0.0, c0, c1, c2, True, WT, WR, True, False)
        elif kF == GENERIC:
            for j in range(n):
                w0, w1, w2 = GF[3, j], GF[4, j], GF[5, j]
                WT[0, j] += c1 * w2 - c2 * w1
                WT[1, j] += c2 * w0 - c0 * w2
                WT[2, j] += c0 * w1 - c1 * w0


#: the flavours' scratch: S (SCRATCH_ROWS, 3) for poses and vectors, W (WORK_ROWS, n) for
#: Jacobian rows; the plan passes one pair to all its tasks, the entry points make their own
SCRATCH_ROWS, WORK_ROWS = 21, 9


@njit(cache=True, nogil=True)
def _S():
    return np.empty((SCRATCH_ROWS, 3))


@njit(cache=True, nogil=True)
def _W(J):
    return np.empty((WORK_ROWS, J.shape[1]))


@njit(cache=True, nogil=True)
def _zeroed(W, rows):
    """W[:rows], zeroed."""
    Wr = W[:rows]
    for r in range(rows):
        for j in range(W.shape[1]):
            Wr[r, j] = 0.0
    return Wr


@njit(cache=True, nogil=True)
def _rotate_rows(A, W, wrow, J, row):
    """J[row + k, :] = A[:, k]ᵀ W[wrow:wrow+3] for k = 0..2, i.e. Aᵀ W into rows row..row+2."""
    n = W.shape[1]
    for k in range(3):
        a0, a1, a2 = A[0, k], A[1, k], A[2, k]
        for j in range(n):
            J[row + k, j] = a0 * W[wrow, j] + a1 * W[wrow + 1, j] + a2 * W[wrow + 2, j]


# -- the descriptor flavours: one compiled call each -----------------------------------------
@njit(cache=True, nogil=True)
def _out_position(H, I, S, W, x, J):
    RF = S[6:9]
    r12 = S[11]
    n = J.shape[1]
    o = H[0].orow
    for k in range(H[0].nrow):
        i = I[o + k]
        a0, a1, a2 = RF[0, i], RF[1, i], RF[2, i]
        x[k] = a0 * r12[0] + a1 * r12[1] + a2 * r12[2]
        for j in range(n):
            J[k, j] = a0 * W[0, j] + a1 * W[1, j] + a2 * W[2, j]


@njit(cache=True, nogil=True)
def _f_position(axes, anchors, Rn, pn, H, I, P1, G1, PF, GF, x, J, S, W):
    W = _zeroed(W, 6)
    _core(axes, anchors, Rn, pn, H, I, P1, G1, PF, GF, S[0], W, True, False, S, W)
    _out_position(H, I, S, W, x, J)


@njit(cache=True, nogil=True)
def _f_com_position(axes, anchors, Rn, pn, H, I, wts, P1, G1, PF, GF, com_w, x, J, S, W):
    W = _zeroed(W, 9)
    _com_point(H, I, wts, axes, anchors, com_w, S[12], W[6:9])
    _core(axes, anchors, Rn, pn, H, I, P1, G1, PF, GF, S[12], W[6:9], True, False, S, W[0:6])
    _out_position(H, I, S, W, x, J)


@njit(cache=True, nogil=True)
def _k_com_position(axes, anchors, Rn, pn, H, I, wts, P1, G1, PF, GF, com_w, x, J):
    _f_com_position(axes, anchors, Rn, pn, H, I, wts, P1, G1, PF, GF, com_w, x, J, _S(), _W(J))


@njit(cache=True, nogil=True)
def _kb_com_position(axes, anchors, Rn, pn, H, I, wts, com_w, x, J):
    _f_com_position(axes, anchors, Rn, pn, H, I, wts, _NO_P, _NO_G, _NO_P, _NO_G, com_w, x, J, _S(), _W(J))


@njit(cache=True, nogil=True)
def _relative_rotation(S, Rr):
    """A_12 = R_1ᵀ R_2 from the scratch S."""
    for r in range(3):
        for c in range(3):
            Rr[r, c] = S[0, r] * S[3, c] + S[1, r] * S[4, c] + S[2, r] * S[5, c]


@njit(cache=True, nogil=True)
def _f_euler(axes, anchors, Rn, pn, H, I, P1, G1, PF, GF, x, J, S, W):
    W = _zeroed(W, 6)
    _core(axes, anchors, Rn, pn, H, I, P1, G1, PF, GF, S[0], W, False, True, S, W)
    _relative_rotation(S, S[12:15])
    euler_from_matrix(S[12:15], x, 0)
    _rotate_rows(S[0:3], W, 3, J, 0)


@njit(cache=True, nogil=True)
def _f_pose(axes, anchors, Rn, pn, H, I, P1, G1, PF, GF, x, J, S, W):
    W = _zeroed(W, 6)
    _core(axes, anchors, Rn, pn, H, I, P1, G1, PF, GF, S[0], W, True, True, S, W)
    for r in range(3):
        x[r] = S[0, r] * S[11, 0] + S[1, r] * S[11, 1] + S[2, r] * S[11, 2]
    _relative_rotation(S, S[12:15])
    euler_from_matrix(S[12:15], x, 3)
    _rotate_rows(S[0:3], W, 0, J, 0)
    _rotate_rows(S[0:3], W, 3, J, 3)


@njit(cache=True, nogil=True)
def _f_polar(axes, anchors, Rn, pn, H, I, P1, G1, PF, GF, x, J, S, W):
    n = J.shape[1]
    W = _zeroed(W, 6)
    _core(axes, anchors, Rn, pn, H, I, P1, G1, PF, GF, S[0], W, False, True, S, W)
    ax2 = H[0].ax2
    R1 = S[0:3]
    R2 = S[3:6]
    # the effector axis in world (w) and reference (u) coordinates
    w = S[12]
    for r in range(3):
        w[r] = R2[r, 0] * ax2[0] + R2[r, 1] * ax2[1] + R2[r, 2] * ax2[2]
    u0 = R1[0, 0] * w[0] + R1[1, 0] * w[1] + R1[2, 0] * w[2]
    u1 = R1[0, 1] * w[0] + R1[1, 1] * w[1] + R1[2, 1] * w[2]
    u2 = R1[0, 2] * w[0] + R1[1, 2] * w[1] + R1[2, 2] * w[2]
    th = math.atan2(math.hypot(u0, u1), u2)
    ph = math.atan2(u1, u0)
    x[0] = th
    x[1] = ph
    b1 = S[13]
    b2 = S[14]
    polar_axis_basis(th, ph, S[15], b1, b2)
    # rows: b_kᵀ A_10 (J_R2 − J_R1) = (R_1 b_k)ᵀ WR
    B1 = S[16]
    B2 = S[17]
    for r in range(3):
        B1[r] = R1[r, 0] * b1[0] + R1[r, 1] * b1[1] + R1[r, 2] * b1[2]
        B2[r] = R1[r, 0] * b2[0] + R1[r, 1] * b2[1] + R1[r, 2] * b2[2]
    for j in range(n):
        J[0, j] = B1[0] * W[3, j] + B1[1] * W[4, j] + B1[2] * W[5, j]
        J[1, j] = B2[0] * W[3, j] + B2[1] * W[4, j] + B2[2] * W[5, j]


@njit(cache=True, nogil=True)
def _f_inclination(axes, anchors, Rn, pn, H, I, P1, G1, PF, GF, x, J, S, W):
    n = J.shape[1]
    W = _zeroed(W, 6)
    _core(axes, anchors, Rn, pn, H, I, P1, G1, PF, GF, S[0], W, False, True, S, W)
    ax1, ax2 = H[0].ax1, H[0].ax2
    R1 = S[0:3]
    R2 = S[3:6]
    a = S[12]
    b = S[13]
    for r in range(3):
        a[r] = R2[r, 0] * ax2[0] + R2[r, 1] * ax2[1] + R2[r, 2] * ax2[2]
        b[r] = R1[r, 0] * ax1[0] + R1[r, 1] * ax1[1] + R1[r, 2] * ax1[2]
    n0 = a[1] * b[2] - a[2] * b[1]
    n1 = a[2] * b[0] - a[0] * b[2]
    n2 = a[0] * b[1] - a[1] * b[0]
    s = math.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
    x[0] = math.atan2(s, a[0] * b[0] + a[1] * b[1] + a[2] * b[2])
    if s > 1e-12:
        n0, n1, n2 = n0 / s, n1 / s, n2 / s
    else:  # aligned or opposite: every rotation axis ⟂ a changes the angle; pick one
        i = 0
        for k in range(1, 3):
            if abs(a[k]) < abs(a[i]):
                i = k
        e0 = 1.0 if i == 0 else 0.0
        e1 = 1.0 if i == 1 else 0.0
        e2 = 1.0 if i == 2 else 0.0
        n0 = a[1] * e2 - a[2] * e1
        n1 = a[2] * e0 - a[0] * e2
        n2 = a[0] * e1 - a[1] * e0
        m = math.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
        n0, n1, n2 = n0 / m, n1 / m, n2 / m
    # dγ/dt = −n · (ω_2 − ω_1), n = a × b / |a × b|
    for j in range(n):
        J[0, j] = -(n0 * W[3, j] + n1 * W[4, j] + n2 * W[5, j])


# entry points: with generic frame blocks (12 arguments) and without (8: each argument
# costs ~0.1 µs of dispatch, more than the arithmetic of a task)
@njit(cache=True, nogil=True)
def _k_position(axes, anchors, Rn, pn, H, I, P1, G1, PF, GF, x, J):
    _f_position(axes, anchors, Rn, pn, H, I, P1, G1, PF, GF, x, J, _S(), _W(J))


@njit(cache=True, nogil=True)
def _kb_position(axes, anchors, Rn, pn, H, I, x, J):
    _f_position(axes, anchors, Rn, pn, H, I, _NO_P, _NO_G, _NO_P, _NO_G, x, J, _S(), _W(J))


@njit(cache=True, nogil=True)
def _k_euler(axes, anchors, Rn, pn, H, I, P1, G1, PF, GF, x, J):
    _f_euler(axes, anchors, Rn, pn, H, I, P1, G1, PF, GF, x, J, _S(), _W(J))


@njit(cache=True, nogil=True)
def _kb_euler(axes, anchors, Rn, pn, H, I, x, J):
    _f_euler(axes, anchors, Rn, pn, H, I, _NO_P, _NO_G, _NO_P, _NO_G, x, J, _S(), _W(J))


@njit(cache=True, nogil=True)
def _k_pose(axes, anchors, Rn, pn, H, I, P1, G1, PF, GF, x, J):
    _f_pose(axes, anchors, Rn, pn, H, I, P1, G1, PF, GF, x, J, _S(), _W(J))


@njit(cache=True, nogil=True)
def _kb_pose(axes, anchors, Rn, pn, H, I, x, J):
    _f_pose(axes, anchors, Rn, pn, H, I, _NO_P, _NO_G, _NO_P, _NO_G, x, J, _S(), _W(J))


@njit(cache=True, nogil=True)
def _k_polar(axes, anchors, Rn, pn, H, I, P1, G1, PF, GF, x, J):
    _f_polar(axes, anchors, Rn, pn, H, I, P1, G1, PF, GF, x, J, _S(), _W(J))


@njit(cache=True, nogil=True)
def _kb_polar(axes, anchors, Rn, pn, H, I, x, J):
    _f_polar(axes, anchors, Rn, pn, H, I, _NO_P, _NO_G, _NO_P, _NO_G, x, J, _S(), _W(J))


@njit(cache=True, nogil=True)
def _k_inclination(axes, anchors, Rn, pn, H, I, P1, G1, PF, GF, x, J):
    _f_inclination(axes, anchors, Rn, pn, H, I, P1, G1, PF, GF, x, J, _S(), _W(J))


@njit(cache=True, nogil=True)
def _kb_inclination(axes, anchors, Rn, pn, H, I, x, J):
    _f_inclination(axes, anchors, Rn, pn, H, I, _NO_P, _NO_G, _NO_P, _NO_G, x, J, _S(), _W(J))


@njit(cache=True, nogil=True)
def _f_transform(axes, anchors, Rn, pn, H, I, P1, G1, PF, GF, P, G, S, W):
    """P (4, 3) = [A_12; A_F0 r_12], G (6, n) = [A_F0 (J_T2 − J_T1 + r̃_12 J_RF); A_F0 (J_R2 − J_R1)]."""
    W = _zeroed(W, 6)
    _core(axes, anchors, Rn, pn, H, I, P1, G1, PF, GF, S[0], W, True, True, S, W)
    RF = S[6:9]
    for r in range(3):
        P[3, r] = RF[0, r] * S[11, 0] + RF[1, r] * S[11, 1] + RF[2, r] * S[11, 2]
    _relative_rotation(S, P[0:3])
    _rotate_rows(RF, W, 0, G, 0)
    _rotate_rows(RF, W, 3, G, 3)


@njit(cache=True, nogil=True)
def _f_euler_in(axes, anchors, Rn, pn, H, I, P1, G1, PF, GF, x, J, S, W):
    """Euler angles of M = A_F1 A_12 A_1F (the relative rotation in F's axes) and
    J = A_F0 (J_R2 − J_R1 + (I − N)(J_R1 − J_RF)), N = R_2 R_1ᵀ.

    Ṁ = Ω̃ M with Ω = A_F0 (ω_2 − ω_F − N (ω_1 − ω_F)): differentiate R_Fᵀ N R_F."""
    n = J.shape[1]
    W = _zeroed(W, 9)
    _core(axes, anchors, Rn, pn, H, I, P1, G1, PF, GF, S[0], W[0:3], False, True, S, W[0:6])
    D = W[6:9]  # J_R1 − J_RF
    h = H[0]
    if h.k1 == BODY:
        _walk(I, h.o1, h.l1, axes, anchors, S[0], 0.0, 1.0, 0.0, 0.0, 0.0, False, D, D, False, True)
    elif h.k1 == GENERIC:
        for r in range(3):
            for j in range(n):
                D[r, j] += G1[3 + r, j]
    if h.kF == BODY:
        _walk(I, h.oF, h.lF, axes, anchors, S[0], 0.0, -1.0, 0.0, 0.0, 0.0, False, D, D, False, True)
    elif h.kF == GENERIC:
        for r in range(3):
            for j in range(n):
                D[r, j] -= GF[3 + r, j]
    R1, R2, RF = S[0:3], S[3:6], S[6:9]
    N, T, M = S[12:15], S[15:18], S[18:21]
    for r in range(3):
        for c in range(3):
            N[r, c] = R2[r, 0] * R1[c, 0] + R2[r, 1] * R1[c, 1] + R2[r, 2] * R1[c, 2]
    for r in range(3):
        for c in range(3):
            T[r, c] = N[r, 0] * RF[0, c] + N[r, 1] * RF[1, c] + N[r, 2] * RF[2, c]
    for r in range(3):
        for c in range(3):
            M[r, c] = RF[0, r] * T[0, c] + RF[1, r] * T[1, c] + RF[2, r] * T[2, c]
    euler_from_matrix(M, x, 0)
    for j in range(n):
        d0, d1, d2 = D[0, j], D[1, j], D[2, j]
        v0 = W[3, j] + d0 - (N[0, 0] * d0 + N[0, 1] * d1 + N[0, 2] * d2)
        v1 = W[4, j] + d1 - (N[1, 0] * d0 + N[1, 1] * d1 + N[1, 2] * d2)
        v2 = W[5, j] + d2 - (N[2, 0] * d0 + N[2, 1] * d1 + N[2, 2] * d2)
        for k in range(3):
            J[k, j] = RF[0, k] * v0 + RF[1, k] * v1 + RF[2, k] * v2


@njit(cache=True, nogil=True)
def _k_transform(axes, anchors, Rn, pn, H, I, P1, G1, PF, GF, x, J):
    _f_transform(axes, anchors, Rn, pn, H, I, P1, G1, PF, GF, x, J, _S(), _W(J))


@njit(cache=True, nogil=True)
def _kb_transform(axes, anchors, Rn, pn, H, I, x, J):
    _f_transform(axes, anchors, Rn, pn, H, I, _NO_P, _NO_G, _NO_P, _NO_G, x, J, _S(), _W(J))


@njit(cache=True, nogil=True)
def _k_euler_in(axes, anchors, Rn, pn, H, I, P1, G1, PF, GF, x, J):
    _f_euler_in(axes, anchors, Rn, pn, H, I, P1, G1, PF, GF, x, J, _S(), _W(J))


@njit(cache=True, nogil=True)
def _kb_euler_in(axes, anchors, Rn, pn, H, I, x, J):
    _f_euler_in(axes, anchors, Rn, pn, H, I, _NO_P, _NO_G, _NO_P, _NO_G, x, J, _S(), _W(J))


_FLAVOURS = {
    "position": (_k_position, _kb_position, None),
    "euler": (_k_euler, _kb_euler, 3),
    "pose": (_k_pose, _kb_pose, 6),
    "polar": (_k_polar, _kb_polar, 2),
    "inclination": (_k_inclination, _kb_inclination, 1),
    "euler_in": (_k_euler_in, _kb_euler_in, 3),
}


# -- a plan: many descriptors in one call --------------------------------------------------------
#: flavour codes of a plan (``_plan``); "com" is the position of a centre-of-mass effector
PLAN_CODES = {"position": 0, "euler": 1, "pose": 2, "polar": 3, "inclination": 4, "euler_in": 5, "com": 6}
#: the flavour and error code of a task evaluated in Python: the kernels leave its rows as
#: they are (the caller fills them)
GIVEN = -1


@njit(cache=True, nogil=True, inline="always")
def _plan(axes, anchors, Rn, pn, com_w, H, I, ioff, wts, woff, code, row, g1, gF, Pg, Gg, x, J, S, W):
    """Descriptor k (H[k], its ints I[ioff[k]:ioff[k+1]], COM weights wts[woff[k]:woff[k+1]])
    of flavour ``code[k]`` into x[row[k]:row[k+1]] and J[row[k]:row[k+1]]; g1, gF index the
    blocks (Pg (g, 4, 3), Gg (g, 6, n)) of its generic reference and F, −1 for none; S
    (SCRATCH_ROWS, 3) and W (WORK_ROWS, n) are scratch. Rows of code ``GIVEN`` are not
    touched."""
    for k in range(H.shape[0]):
        Hk = H[k : k + 1]
        Ik = I[ioff[k] : ioff[k + 1]]
        i1 = g1[k] if g1[k] >= 0 else 0
        iF = gF[k] if gF[k] >= 0 else 0
        P1, G1, PF, GF = Pg[i1], Gg[i1], Pg[iF], Gg[iF]
        r0, r1 = row[k], row[k + 1]
        c = code[k]
        if c == 0:
            _f_position(axes, anchors, Rn, pn, Hk, Ik, P1, G1, PF, GF, x[r0:r1], J[r0:r1], S, W)
        elif c == 1:
            _f_euler(axes, anchors, Rn, pn, Hk, Ik, P1, G1, PF, GF, x[r0:r1], J[r0:r1], S, W)
        elif c == 2:
            _f_pose(axes, anchors, Rn, pn, Hk, Ik, P1, G1, PF, GF, x[r0:r1], J[r0:r1], S, W)
        elif c == 3:
            _f_polar(axes, anchors, Rn, pn, Hk, Ik, P1, G1, PF, GF, x[r0:r1], J[r0:r1], S, W)
        elif c == 4:
            _f_inclination(axes, anchors, Rn, pn, Hk, Ik, P1, G1, PF, GF, x[r0:r1], J[r0:r1], S, W)
        elif c == 5:
            _f_euler_in(axes, anchors, Rn, pn, Hk, Ik, P1, G1, PF, GF, x[r0:r1], J[r0:r1], S, W)
        elif c == 6:
            _f_com_position(
                axes,
                anchors,
                Rn,
                pn,
                Hk,
                Ik,
                wts[woff[k] : woff[k + 1]],
                P1,
                G1,
                PF,
                GF,
                com_w,
                x[r0:r1],
                J[r0:r1],
                S,
                W,
            )


#: error codes of a plan (``_plan_errors``): the standard error of each flavour
ERROR_CODES = {"difference": 0, "euler": 1, "pose": 2, "polar": 3}


@njit(cache=True, nogil=True)
def _plan_errors(code, row, xc, x, e):
    """Descriptor k's standard error toward its commanded target, error(xc_k, x_k), into
    e[row[k]:row[k+1]] (code[k] of ``ERROR_CODES``: the difference, the rotation vector
    between Euler triples, both for a pose, the rotation between polar axes; ``GIVEN``:
    not touched)."""
    for k in range(code.shape[0]):
        r0, r1 = row[k], row[k + 1]
        c = code[k]
        if c == 0:
            for r in range(r0, r1):
                e[r] = xc[r] - x[r]
        elif c == 1:
            euler_error(xc[r0:r1], x[r0:r1], e[r0:r1])
        elif c == 2:
            pose_error(xc[r0:r1], x[r0:r1], e[r0:r1])
        elif c == 3:
            polar_error(xc[r0:r1], x[r0:r1], e[r0:r1])


@njit(cache=True, nogil=True, inline="always")
def _plan_with_errors(
    axes, anchors, Rn, pn, com_w, H, I, ioff, wts, woff, code, row, g1, gF, Pg, Gg, x, J, ecode, xc, e, S, W
):
    """:func:`_plan`, then :func:`_plan_errors` toward the commanded targets xc: one call."""
    _plan(axes, anchors, Rn, pn, com_w, H, I, ioff, wts, woff, code, row, g1, gF, Pg, Gg, x, J, S, W)
    _plan_errors(ecode, row, xc, x, e)
