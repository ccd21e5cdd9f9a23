"""Compiled rotation helpers (numba): Euler angles, the rotation log, the polar basis and
the task errors built on them. The public numpy wrappers are in :mod:`actionframes.spatial`."""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def euler_from_matrix(R, out, o):
    """Intrinsic x-y'-z'' angles (a, b, c) of R = Rx(a)·Ry(b)·Rz(c), b ∈ [−π/2, π/2];
    accurate up to and at gimbal lock (there c comes from the well-conditioned row 1)."""
    cb = math.hypot(R[1, 2], R[2, 2])
    b = math.atan2(R[0, 2], cb)
    a = math.atan2(-R[1, 2], R[2, 2])
    if cb > 0.5:
        c = math.atan2(-R[0, 1], R[0, 0])
    else:  # near lock: solve row 1 (R10, R11) for (cos c, sin c) given a and sin b
        sa, ca = math.sin(a), math.cos(a)
        al = sa * math.sin(b)
        c = math.atan2(ca * R[1, 0] - al * R[1, 1], al * R[1, 0] + ca * R[1, 1])
    out[o] = a
    out[o + 1] = b
    out[o + 2] = c


@njit(cache=True, nogil=True)
def matrix_from_euler(e, o, R):
    """R = Rx(a)·Ry(b)·Rz(c) from e[o:o+3] = (a, b, c)."""
    sa, ca = math.sin(e[o]), math.cos(e[o])
    sb, cb = math.sin(e[o + 1]), math.cos(e[o + 1])
    sc, cc = math.sin(e[o + 2]), math.cos(e[o + 2])
    R[0, 0] = cb * cc
    R[0, 1] = -cb * sc
    R[0, 2] = sb
    R[1, 0] = sa * sb * cc + ca * sc
    R[1, 1] = ca * cc - sa * sb * sc
    R[1, 2] = -sa * cb
    R[2, 0] = sa * sc - ca * sb * cc
    R[2, 1] = ca * sb * sc + sa * cc
    R[2, 2] = ca * cb


@njit(cache=True, nogil=True)
def log(R, out, o):
    """Rotation vector (axis · angle, angle ∈ [0, π]) of R into out[o:o+3]."""
    w0 = R[2, 1] - R[1, 2]
    w1 = R[0, 2] - R[2, 0]
    w2 = R[1, 0] - R[0, 1]
    s = 0.5 * math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
    c = 0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0)
    angle = math.atan2(s, c)
    if s > 1e-7:
        f = angle / (2.0 * s)
        out[o], out[o + 1], out[o + 2] = w0 * f, w1 * f, w2 * f
    elif c > 0.0:  # near the identity: angle/sin(angle) = 1 + O(1e-14)
        out[o], out[o + 1], out[o + 2] = 0.5 * w0, 0.5 * w1, 0.5 * w2
    else:  # near a half turn: kkᵀ = (sym(R) − c I) / (1 − c), sign from w
        i = 0
        best = R[0, 0]
        for k in range(1, 3):
            if R[k, k] > best:
                best = R[k, k]
                i = k
        den = 1.0 - c
        kk = math.sqrt(max((R[i, i] - c) / den, 1e-300))
        k0 = (0.5 * (R[0, i] + R[i, 0]) - (c if i == 0 else 0.0)) / (den * kk)
        k1 = (0.5 * (R[1, i] + R[i, 1]) - (c if i == 1 else 0.0)) / (den * kk)
        k2 = (0.5 * (R[2, i] + R[i, 2]) - (c if i == 2 else 0.0)) / (den * kk)
        if k0 * w0 + k1 * w1 + k2 * w2 < 0.0:
            k0, k1, k2 = -k0, -k1, -k2
        norm = math.sqrt(k0 * k0 + k1 * k1 + k2 * k2)
        out[o], out[o + 1], out[o + 2] = k0 * angle / norm, k1 * angle / norm, k2 * angle / norm


@njit(cache=True, nogil=True)
def polar_axis_basis(th, ph, u, b1, b2):
    """Axis u(θ, φ) and the basis (b1, b2) ⟂ u: the reference x and y axes carried along the
    meridian from the north pole (rotation about (−sin φ, cos φ, 0) by θ)."""
    st, ct = math.sin(th), math.cos(th)
    sp, cp = math.sin(ph), math.cos(ph)
    v = 1.0 - ct
    u[0], u[1], u[2] = st * cp, st * sp, ct
    b1[0], b1[1], b1[2] = ct + sp * sp * v, -sp * cp * v, -cp * st
    b2[0], b2[1], b2[2] = -sp * cp * v, ct + cp * cp * v, -sp * st


@njit(cache=True, nogil=True)
def euler_error_k(t, ot, v, ov, out, oo):
    """log(R(t) R(v)ᵀ) into out[oo:oo+3]."""
    M = np.empty((9, 3))
    Rt = M[0:3]
    Rv = M[3:6]
    D = M[6:9]
    matrix_from_euler(t, ot, Rt)
    matrix_from_euler(v, ov, Rv)
    for r in range(3):
        for c in range(3):
            D[r, c] = Rt[r, 0] * Rv[c, 0] + Rt[r, 1] * Rv[c, 1] + Rt[r, 2] * Rv[c, 2]
    log(D, out, oo)


@njit(cache=True, nogil=True)
def euler_error(t, v, out):
    euler_error_k(t, 0, v, 0, out, 0)


@njit(cache=True, nogil=True)
def pose_error(t, v, out):
    for k in range(3):
        out[k] = t[k] - v[k]
    euler_error_k(t, 3, v, 3, out, 3)


@njit(cache=True, nogil=True)
def polar_error(t, v, out):
    M = np.empty((4, 3))
    ut, uc, b1, b2 = M[0], M[1], M[2], M[3]
    polar_axis_basis(t[0], t[1], ut, b1, b2)
    polar_axis_basis(v[0], v[1], uc, b1, b2)
    x0 = uc[1] * ut[2] - uc[2] * ut[1]
    x1 = uc[2] * ut[0] - uc[0] * ut[2]
    x2 = uc[0] * ut[1] - uc[1] * ut[0]
    s = math.sqrt(x0 * x0 + x1 * x1 + x2 * x2)
    d = uc[0] * ut[0] + uc[1] * ut[1] + uc[2] * ut[2]
    angle = math.atan2(s, d)
    if s > 1e-12:
        f = angle / s
        x0, x1, x2 = x0 * f, x1 * f, x2 * f
    elif d < 0.0:  # opposite axes: any axis ⟂ u turns one into the other; take b1
        x0, x1, x2 = b1[0] * angle, b1[1] * angle, b1[2] * angle
    out[0] = b1[0] * x0 + b1[1] * x1 + b1[2] * x2
    out[1] = b2[0] * x0 + b2[1] * x1 + b2[2] * x2
