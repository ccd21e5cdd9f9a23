"""Capsules written in standard URDF, recognised back on load.

Standard URDF has no capsule; a capsule of radius r whose cap centres are L apart is
written as a cylinder (radius r, length L) and two spheres (radius r) centred at ±L/2 on
the cylinder's axis, in the same link. The union of the three is exactly the capsule, so
any URDF tool sees the right volume; :func:`merge_capsules` turns each such triple back
into one :class:`~actionframes.model.geometry.Capsule`, for which the distance code has an exact
closed form (a cylinder's distance is iterative, and three shapes would triple the pairs).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from actionframes.model.geometry import Capsule, Collision, Cylinder, Sphere

#: Relative tolerance on radii and cap positions: URDF files print about 12 digits.
TOLERANCE = 1e-9


def _close(a: float, b: float, scale: float) -> bool:
    return abs(a - b) <= TOLERANCE * max(scale, 1e-3)


def _is_cap(sphere: Collision, cylinder: Collision, side: float) -> bool:
    """Whether ``sphere`` caps ``cylinder`` at the end ``side`` (+1 or −1) of its axis."""
    cyl = cylinder.shape
    assert isinstance(cyl, Cylinder) and isinstance(sphere.shape, Sphere)
    scale = cyl.length + cyl.radius
    if not _close(sphere.shape.radius, cyl.radius, scale):
        return False
    end = cylinder.p + side * cyl.length / 2.0 * cylinder.R[:, 2]  # the cylinder's axis is its z
    return bool(np.all(np.abs(sphere.p - end) <= TOLERANCE * max(scale, 1e-3)))


def merge_capsules(collisions: Sequence[Collision]) -> tuple[Collision, ...]:
    """The shapes of one link with each cylinder-and-two-spheres capsule made one Capsule.

    Args:
        collisions: the link's collision shapes in file order (body frame).

    Returns:
        The same shapes, where each cylinder with a sphere of its radius centred on each end
        of its axis is replaced, in the cylinder's place, by a Capsule with the cylinder's
        pose; the two spheres are dropped. Everything else is kept as it is, in order.
    """
    items = list(collisions)
    used: set[int] = set()
    merged: dict[int, Collision] = {}
    for i, cylinder in enumerate(items):
        if not isinstance(cylinder.shape, Cylinder):
            continue
        caps = []
        for side in (1.0, -1.0):
            cap = next(
                (
                    j
                    for j, s in enumerate(items)
                    if j not in used
                    and j != i
                    and isinstance(s.shape, Sphere)
                    and j not in caps
                    and _is_cap(s, cylinder, side)
                ),
                None,
            )
            caps.append(cap)
        if None in caps:
            continue
        used.update(j for j in caps if j is not None)
        shape = Capsule(cylinder.shape.radius, cylinder.shape.length)
        merged[i] = Collision(shape, cylinder.R, cylinder.p)
    return tuple(merged.get(i, c) for i, c in enumerate(items) if i not in used)


__all__ = ["merge_capsules", "TOLERANCE"]
