"""Points of collision shapes that can touch a plane below them (the floor).

Used to place a robot standing (its lowest point on z = 0) and to build support polygons
(the points of the foot geometry near the floor), for any foot geometry: box corners,
sphere and capsule bottoms, cylinder rims, mesh hull vertices.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from actionframes.model.geometry import Box, Capsule, Collision, ConvexMesh, Cylinder, Mesh, Sphere

RIM_POINTS = 16  # points per cylinder rim (for support polygons), plus the rim's exact lowest point


def _unit_circle(n: int) -> NDArray[np.float64]:
    a = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    return np.stack([np.cos(a), np.sin(a), np.zeros(n)], axis=1)


#: The eight corners of a unit box centred on its origin, as signs.
_BOX_SIGNS = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)


def _fixed_candidates(
    shape: object, R: NDArray[np.float64], c: NDArray[np.float64]
) -> tuple[NDArray[np.float64], float] | None:
    """The candidates of a shape posed at (R, c) whose candidates are fixed in its frame,
    before the lowering by its radius toward down: (points (k, 3), radius), or None for a
    cylinder (its rim's lowest point turns with the shape)."""
    if isinstance(shape, Mesh):
        from actionframes.model.meshes import convex_hull

        shape = convex_hull(shape)
    if isinstance(shape, Box):
        return c + (_BOX_SIGNS * (0.5 * np.asarray(shape.size, dtype=float))) @ R.T, 0.0
    if isinstance(shape, ConvexMesh):
        return c + shape.vertices @ R.T, 0.0
    if isinstance(shape, Sphere):
        return c[None, :], shape.radius
    if isinstance(shape, Capsule):
        return c + np.outer([-0.5 * shape.length, 0.5 * shape.length], R[:, 2]), shape.radius
    return None


def floor_candidates(
    collision: Collision, R_body: ArrayLike, p_body: ArrayLike, down: ArrayLike = (0.0, 0.0, -1.0)
) -> NDArray[np.float64]:
    """World points of a body's collision shape among which its lowest point lies, (k, 3) [m].

    Args:
        collision: the shape and its pose in the body frame.
        R_body: body → world rotation, (3, 3).
        p_body: body origin in the world [m], (3,).
        down: the world direction "down" (unit), (3,).
    """
    R_body, p_body, down = np.asarray(R_body, float), np.asarray(p_body, float), np.asarray(down, float)
    R = R_body @ collision.R
    c = R_body @ collision.p + p_body
    shape = collision.shape
    fixed = _fixed_candidates(shape, R, c)
    if fixed is not None:
        points, radius = fixed
        return points + radius * down if radius else points
    if isinstance(shape, Cylinder):
        axis = R[:, 2]
        rim = shape.radius * _unit_circle(RIM_POINTS) @ R.T
        across = down - np.dot(down, axis) * axis  # the rim's exact lowest point lies this way from each cap centre
        norm = np.linalg.norm(across)
        if norm > 1e-12:
            rim = np.concatenate([rim, shape.radius * (across / norm)[None, :]])
        return np.concatenate([c + rim + s * 0.5 * shape.length * axis for s in (-1.0, 1.0)])
    raise TypeError(f"unsupported collision shape {type(shape).__name__}")


def body_floor_candidates(collision: Collision) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
    """:func:`floor_candidates` below a body as points fixed in the body, for a check that
    asks each tick: (k, 3) body-frame points and (k,) depths [m] such that the candidates
    in the world are ``points @ R_body.T + p_body`` lowered by ``depths`` (the radii of
    spheres and capsules, whose lowest points face the world's down). None for a cylinder,
    whose rim's lowest point turns with the body."""
    fixed = _fixed_candidates(collision.shape, collision.R, collision.p)
    if fixed is None:
        return None
    points, radius = fixed
    return points, np.full(points.shape[0], float(radius))


__all__ = ["body_floor_candidates", "floor_candidates", "RIM_POINTS"]
