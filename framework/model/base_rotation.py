"""Rotation of a floating body: a step on SO(3), read back as continuous x-y'-z'' angles.

A floating body's three rotational dofs ``<name>_rx, _ry, _rz`` are the intrinsic
x-y'-z'' Euler angles (a, b, c) of its rotation R = Rx(a)·Ry(b)·Rz(c). The chart is
singular at b = ±π/2 (the x and z'' axes align), so the controller never steps the angles
themselves: the solver returns the body-frame rotation ω·Δt [rad] (the columns of
``Kinematics(..., base_velocity="body")``), the rotation is advanced as R ← R·exp(ω̂ Δt),
and the angles are read back choosing, of the two triples (a, b, c) and
(a + π, π − b, c + π) that give R, and of their 2π shifts, the one nearest the previous
angles. The angles therefore move continuously with the body (no wrap at ±π, no jump when
the pitch passes ±π/2); only through the exact singularity a and c are split by keeping a.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from actionframes._jit import cache as _numba_cache
from actionframes.parameters import read_only, read_only_view, vector

_numba_cache.configure()  # before the first @njit(cache=True)

#: Below this |cos b| the chart is taken as locked: a is kept and c alone absorbs the turn.
LOCK_THRESHOLD = 1e-9


# The 3 × 3 products are written out in scalars: the step of a tick integrates each
# floating body, and small arrays and matrix products cost ten times the arithmetic.
@njit(cache=True, nogil=True)
def _exp(w0, w1, w2):
    """exp(ŵ) = I + s ŵ + c ŵ² row by row (9,) (Rodrigues, ŵ² = w wᵀ − |w|² I; second-order
    series below |w| = 1e-6)."""
    th2 = w0 * w0 + w1 * w1 + w2 * w2
    if th2 < 1e-12:
        s, c = 1.0, 0.5
    else:
        th = math.sqrt(th2)
        s, c = math.sin(th) / th, (1.0 - math.cos(th)) / th2
    return (
        1.0 - c * (w1 * w1 + w2 * w2),
        -s * w2 + c * w0 * w1,
        s * w1 + c * w0 * w2,
        s * w2 + c * w0 * w1,
        1.0 - c * (w0 * w0 + w2 * w2),
        -s * w0 + c * w1 * w2,
        -s * w1 + c * w0 * w2,
        s * w0 + c * w1 * w2,
        1.0 - c * (w0 * w0 + w1 * w1),
    )


@njit(cache=True, nogil=True)
def _xyz(a, b, c):
    """Rx(a)·Ry(b)·Rz(c) row by row (9,)."""
    ca, sa, cb, sb, cc, sc = math.cos(a), math.sin(a), math.cos(b), math.sin(b), math.cos(c), math.sin(c)
    return (
        cb * cc,
        -cb * sc,
        sb,
        sa * sb * cc + ca * sc,
        -sa * sb * sc + ca * cc,
        -sa * cb,
        -ca * sb * cc + sa * sc,
        ca * sb * sc + sa * cc,
        ca * cb,
    )


@njit(cache=True, nogil=True)
def _near(x, ref):
    """x shifted by a multiple of 2π to lie within π of ref."""
    return x + 2.0 * math.pi * math.floor((ref - x) / (2.0 * math.pi) + 0.5)


@njit(cache=True, nogil=True)
def _after_a(R, a, p0, p1, p2, out):
    """(a, b, c) into out, b and c read from Ry(b)·Rz(c) = Rx(a)ᵀ·R near p1, p2; returns
    the squared distance to (p0, p1, p2)."""
    ca, sa = math.cos(a), math.sin(a)
    # rows 0 and 1 of Rx(a)ᵀ·R: Rx(a)ᵀ = [[1, 0, 0], [0, ca, sa], [0, -sa, ca]]
    m02, m22 = R[0, 2], -sa * R[1, 2] + ca * R[2, 2]
    m10, m11 = ca * R[1, 0] + sa * R[2, 0], ca * R[1, 1] + sa * R[2, 1]
    b = _near(math.atan2(m02, m22), p1)  # Ry(b)·Rz(c)·e_z = (sin b, 0, cos b)
    c = _near(math.atan2(m10, m11), p2)  # row 1 of Ry(b)·Rz(c) = (sin c, cos c, 0)
    out[0], out[1], out[2] = a, b, c
    return (a - p0) ** 2 + (b - p1) ** 2 + (c - p2) ** 2


@njit(cache=True, nogil=True)
def _read_back(R, p0, p1, p2, out):
    s, k = -R[1, 2], R[2, 2]  # R·e_z = (sin b, −sin a cos b, cos a cos b)
    if math.hypot(s, k) < LOCK_THRESHOLD:
        _after_a(R, p0, p0, p1, p2, out)
        return
    a0 = math.atan2(s, k)
    d1 = _after_a(R, _near(a0, p0), p0, p1, p2, out)
    o0, o1, o2 = out[0], out[1], out[2]
    d2 = _after_a(R, _near(a0 + math.pi, p0), p0, p1, p2, out)
    if d1 <= d2:
        out[0], out[1], out[2] = o0, o1, o2


@njit(cache=True, nogil=True)
def integrate_rotations(q, dq, rot_dof, out):
    """For every floating body whose rotation starts at q[d] (d in rot_dof): out[d:d+3] =
    the angles of R(q[d:d+3])·exp(dq[d:d+3]^) nearest q[d:d+3]; bodies with a zero step
    keep their angles exactly."""
    R = np.empty((3, 3))
    for k in range(rot_dof.shape[0]):
        d = rot_dof[k]
        if dq[d] == 0.0 and dq[d + 1] == 0.0 and dq[d + 2] == 0.0:
            continue
        X, E = _xyz(q[d], q[d + 1], q[d + 2]), _exp(dq[d], dq[d + 1], dq[d + 2])
        for r in range(3):
            for c in range(3):
                R[r, c] = X[3 * r] * E[c] + X[3 * r + 1] * E[3 + c] + X[3 * r + 2] * E[6 + c]
        _read_back(R, q[d], q[d + 1], q[d + 2], out[d : d + 3])


def exp_rotation(w: ArrayLike) -> NDArray[np.float64]:
    """exp(ŵ) for a rotation vector w [rad] (3,), (3, 3)."""
    w = np.asarray(w, dtype=float)
    return np.array(_exp(float(w[0]), float(w[1]), float(w[2]))).reshape(3, 3)


def xyz_euler_near(R: ArrayLike, prev: ArrayLike) -> NDArray[np.float64]:
    """The x-y'-z'' angles (a, b, c) [rad] of R nearest ``prev`` (3,) (see the module doc)."""
    R = np.ascontiguousarray(R, dtype=float)
    prev = np.asarray(prev, dtype=float)
    out = np.empty(3)
    _read_back(R, float(prev[0]), float(prev[1]), float(prev[2]), out)
    return out


def step_rotation(angles: ArrayLike, w: ArrayLike) -> NDArray[np.float64]:
    """The x-y'-z'' angles (3,) [rad] after turning the body by the body-frame rotation
    vector ``w`` [rad] (3,): R(angles)·exp(ŵ), read back near ``angles``."""
    angles = np.array(angles, dtype=float)
    out = angles.copy()
    w = read_only_view(np.asarray(w, dtype=float))
    integrate_rotations(read_only_view(angles), w, read_only(np.zeros(1, dtype=np.int64)), out)
    return out


def angle_rates(angles: ArrayLike) -> NDArray[np.float64]:
    """T (3, 3): the rates of the x-y'-z'' angles (ȧ, ḃ, ċ) = T·ω of a body turning with
    the body-frame angular velocity ω [rad/s] (3,), at ``angles`` = (a, b, c) [rad]:

        T = 1/cos b · [[cos c, −sin c, 0], [cos b sin c, cos b cos c, 0], [−sin b cos c, sin b sin c, cos b]],

    the inverse of ω = E·(ȧ, ḃ, ċ), E = Rᵀ [x, Rx(a) y, Rx(a) Ry(b) z]. Unbounded at
    b = ±π/2 (the chart's singularity); |cos b| is kept ≥ ``LOCK_THRESHOLD`` there."""
    _, b, c = (float(v) for v in vector(angles, 3, "angles", "angle_rates"))
    cb, sb, cc, sc = math.cos(b), math.sin(b), math.cos(c), math.sin(c)
    k = 1.0 / math.copysign(max(abs(cb), LOCK_THRESHOLD), cb)
    return np.array([[cc * k, -sc * k, 0.0], [sc, cc, 0.0], [-sb * cc * k, sb * sc * k, 1.0]])


__all__ = ["exp_rotation", "xyz_euler_near", "step_rotation", "angle_rates", "integrate_rotations", "LOCK_THRESHOLD"]
