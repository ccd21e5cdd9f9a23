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
from numpy.typing import ArrayLike, NDArray

from .spatial import rot_x, skew, xyz_euler_to_matrix

#: Below this |cos b| the chart is taken as locked: a is kept and c alone absorbs the turn.
LOCK_THRESHOLD = 1e-9


def exp_rotation(w: ArrayLike) -> NDArray[np.float64]:
    """exp(ŵ) for a rotation vector w [rad] (3,) (Rodrigues, series near 0), (3, 3)."""
    w = np.asarray(w, dtype=float)
    th2 = float(w @ w)
    K = skew(w)
    if th2 < 1e-12:
        return np.eye(3) + K + 0.5 * (K @ K)
    th = math.sqrt(th2)
    return np.eye(3) + (math.sin(th) / th) * K + ((1.0 - math.cos(th)) / th2) * (K @ K)


def _near(x: float, ref: float) -> float:
    """x shifted by a multiple of 2π to lie within π of ref."""
    return x + 2.0 * math.pi * round((ref - x) / (2.0 * math.pi))


def _after_a(R: NDArray[np.float64], a: float, prev: NDArray[np.float64]) -> NDArray[np.float64]:
    """(a, b, c) with b and c read from Ry(b)·Rz(c) = Rx(a)ᵀ·R, each near its previous value."""
    M = rot_x(a).T @ R
    b = _near(math.atan2(M[0, 2], M[2, 2]), prev[1])  # Ry(b)·Rz(c)·e_z = (sin b, 0, cos b)
    c = _near(math.atan2(M[1, 0], M[1, 1]), prev[2])  # row 1 of Ry(b)·Rz(c) = (sin c, cos c, 0)
    return np.array([a, b, c])


def xyz_euler_near(R: ArrayLike, prev: ArrayLike) -> NDArray[np.float64]:
    """The x-y'-z'' angles (a, b, c) [rad] of R nearest ``prev`` (3,) (see the module doc)."""
    R = np.asarray(R, dtype=float)
    prev = np.asarray(prev, dtype=float)
    s, k = -R[1, 2], R[2, 2]  # R·e_z = (sin b, −sin a cos b, cos a cos b)
    if math.hypot(s, k) < LOCK_THRESHOLD:
        return _after_a(R, float(prev[0]), prev)
    a0 = math.atan2(s, k)
    best = None
    for a in (_near(a0, prev[0]), _near(a0 + math.pi, prev[0])):
        cand = _after_a(R, a, prev)
        d = float(np.sum((cand - prev) ** 2))
        if best is None or d < best[0]:
            best = (d, cand)
    return best[1]


def step_rotation(angles: ArrayLike, w: ArrayLike) -> NDArray[np.float64]:
    """The x-y'-z'' angles (3,) [rad] after turning the body by the body-frame rotation
    vector ``w`` [rad] (3,): R(angles)·exp(ŵ), read back near ``angles``."""
    angles = np.asarray(angles, dtype=float)
    return xyz_euler_near(xyz_euler_to_matrix(angles) @ exp_rotation(w), angles)


__all__ = ["exp_rotation", "xyz_euler_near", "step_rotation", "LOCK_THRESHOLD"]
