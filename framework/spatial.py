"""Rotations and small spatial helpers (SI units, radians).

Conventions: rotation matrices map a frame's coordinates to its parent's (A_0F maps
F to world); quaternions are (x, y, z, w) as PyBullet uses them; roll-pitch-yaw is the
URDF convention R = Rz(yaw)·Ry(pitch)·Rx(roll); Euler angles are intrinsic x-y'-z''
(R = Rx(a)·Ry(b)·Rz(c), the floating base's order). This is the one home of the rotation
helpers; their compiled cores (used by the task kernels) are in ``_rotation_kernels``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from actionframes import _rotation_kernels as rk
from actionframes.parameters import read_only_view


def _input(a: ArrayLike) -> NDArray[np.float64]:
    """A kernel's input: contiguous float64, read-only (as the compiled tick passes it: one
    compiled version of the kernel)."""
    return read_only_view(np.ascontiguousarray(a, dtype=float))


def skew(v: ArrayLike) -> NDArray[np.float64]:
    """The cross-product matrix ṽ with ṽ·w = v × w, (3, 3)."""
    x, y, z = np.asarray(v, dtype=float)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def rot_x(angle: float) -> NDArray[np.float64]:
    """Rotation about x by ``angle`` [rad], (3, 3)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(angle: float) -> NDArray[np.float64]:
    """Rotation about y by ``angle`` [rad], (3, 3)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(angle: float) -> NDArray[np.float64]:
    """Rotation about z by ``angle`` [rad], (3, 3)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def axis_angle_to_matrix(axis: ArrayLike, angle: float) -> NDArray[np.float64]:
    """Rotation by ``angle`` [rad] about the unit vector ``axis`` (Rodrigues), (3, 3)."""
    a = np.asarray(axis, dtype=float)
    K = skew(a)
    return np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * (K @ K)


def rpy_to_matrix(rpy: ArrayLike) -> NDArray[np.float64]:
    """URDF roll-pitch-yaw [rad] to a rotation matrix Rz(y)·Ry(p)·Rx(r), (3, 3)."""
    r, p, y = np.asarray(rpy, dtype=float)
    return rot_z(y) @ rot_y(p) @ rot_x(r)


def matrix_to_rpy(R: ArrayLike) -> NDArray[np.float64]:
    """Inverse of :func:`rpy_to_matrix`; pitch in [−π/2, π/2], (3,) [rad]."""
    R = np.asarray(R, dtype=float)
    pitch = np.arcsin(np.clip(-R[2, 0], -1.0, 1.0))
    if abs(R[2, 0]) < 1.0 - 1e-12:
        roll = np.arctan2(R[2, 1], R[2, 2])
        yaw = np.arctan2(R[1, 0], R[0, 0])
    else:  # gimbal lock: put everything into yaw
        roll = 0.0
        yaw = np.arctan2(-R[0, 1], R[1, 1])
    return np.array([roll, pitch, yaw])


def xyz_euler_to_matrix(angles: ArrayLike) -> NDArray[np.float64]:
    """Intrinsic x-y'-z'' Euler angles (a, b, c) [rad] to Rx(a)·Ry(b)·Rz(c), (3, 3).

    This is the order of the floating base's three virtual revolute joints, and the
    convention of the ``euler`` and ``pose`` tasks.
    """
    R = np.empty((3, 3))
    rk.matrix_from_euler(_input(np.asarray(angles, dtype=float).reshape(3)), 0, R)
    return R


def matrix_to_xyz_euler(R: ArrayLike) -> NDArray[np.float64]:
    """Inverse of :func:`xyz_euler_to_matrix`: (a, b, c) [rad], b ∈ [−π/2, π/2], (3,);
    accurate up to and at gimbal lock."""
    out = np.empty(3)
    rk.euler_from_matrix(_input(R), out, 0)
    return out


def quaternion_to_matrix(quat: ArrayLike) -> NDArray[np.float64]:
    """Quaternion (x, y, z, w) to a rotation matrix, (3, 3)."""
    q = np.array(quat, dtype=float)
    # np.linalg.norm's arithmetic, then plain floats (a physics check converts tens of
    # thousands of PyBullet's quaternions: numpy scalars cost several times more)
    x, y, z, w = (q / np.sqrt(q.dot(q))).tolist()
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def matrix_to_quaternion(R: ArrayLike) -> NDArray[np.float64]:
    """Rotation matrix to a unit quaternion (x, y, z, w) with w ≥ 0, (4,)."""
    R = np.asarray(R, dtype=float)
    t = np.trace(R)
    if t > 0:
        s = 2.0 * np.sqrt(t + 1.0)
        q = np.array([(R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, 0.25 * s])
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
        q = np.empty(4)
        q[i] = 0.25 * s
        q[j] = (R[j, i] + R[i, j]) / s
        q[k] = (R[k, i] + R[i, k]) / s
        q[3] = (R[k, j] - R[j, k]) / s
    q /= np.linalg.norm(q)
    return q if q[3] >= 0 else -q


def rotation_vector(R: ArrayLike) -> NDArray[np.float64]:
    """The rotation vector (axis · angle, angle in [0, π]) of R: the matrix log, (3,).

    Accurate near the identity and near a half turn.
    """
    out = np.empty(3)
    rk.log(_input(R), out, 0)
    return out


def euler_error(target: ArrayLike, value: ArrayLike) -> NDArray[np.float64]:
    """log(R(target)·R(value)ᵀ) of two x-y'-z'' Euler angle triples: the rotation from the
    current to the target orientation as a rotation vector [rad], (3,). No jump across ±π."""
    out = np.empty(3)
    rk.euler_error(_input(target), _input(value), out)
    return out


def pose_error(target: ArrayLike, value: ArrayLike) -> NDArray[np.float64]:
    """(position difference [m], :func:`euler_error` [rad]) of two 6d poses, (6,)."""
    out = np.empty(6)
    rk.pose_error(_input(target), _input(value), out)
    return out


def polar_basis(theta: float, phi: float) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """The axis u(θ, φ) = (sin θ cos φ, sin θ sin φ, cos θ) and its basis (b_1, b_2).

    (b_1, b_2, u) is the frame's (x, y, z) turned about (−sin φ, cos φ, 0) by θ: a
    right-handed orthonormal frame for every (θ, φ), equal to (x, y, z) at the north pole
    θ = 0 whatever φ, and continuous through it.
    """
    u, b1, b2 = np.empty(3), np.empty(3), np.empty(3)
    rk.polar_axis_basis(float(theta), float(phi), u, b1, b2)
    return u, b1, b2


def polar_error(target: ArrayLike, value: ArrayLike) -> NDArray[np.float64]:
    """The rotation from the axis u(value) to u(target) (polar angles (θ, φ) [rad]), as
    (b_1, b_2) components of its rotation vector in the basis of ``value`` [rad], (2,)."""
    out = np.empty(2)
    rk.polar_error(_input(target), _input(value), out)
    return out


def transform(R: ArrayLike, p: ArrayLike) -> NDArray[np.float64]:
    """A homogeneous transform from a rotation (3, 3) and a translation (3,), (4, 4)."""
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


__all__ = [
    "skew",
    "rot_x",
    "rot_y",
    "rot_z",
    "axis_angle_to_matrix",
    "rpy_to_matrix",
    "matrix_to_rpy",
    "xyz_euler_to_matrix",
    "matrix_to_xyz_euler",
    "quaternion_to_matrix",
    "matrix_to_quaternion",
    "rotation_vector",
    "euler_error",
    "pose_error",
    "polar_basis",
    "polar_error",
    "transform",
]
