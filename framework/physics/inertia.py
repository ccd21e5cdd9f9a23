"""Inertias PyBullet can simulate: the links whose tensor it would zero, repaired from geometry.

PyBullet's URDF importer diagonalises each link's tensor and, when a principal moment is
negative or exceeds the sum of the other two, prints "Bad inertia tensor properties,
setting inertia to zero" and simulates the link with no rotational inertia at all. An
all-zero tensor on a link with mass is taken as it is. Either way a moving link with mass
and (next to) no inertia makes the articulated dynamics blow up: the robot simulated is not
the robot described.

Such links get the inertia of their collision geometry carrying the link's mass (MuJoCo's
``inertiafromgeom``): each shape's solid of uniform density (mesh: its convex hull), the
shapes' volumes sharing the mass, combined about their common centroid with the parallel
axis theorem; the tensor is placed at the link's COM as the URDF gives it (mass and COM,
which the controller's balance depends on, are kept). A link without collision geometry gets
a solid sphere of water's density carrying its mass.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from actionframes.model.geometry import Box, Capsule, Collision, ConvexMesh, Cylinder, Mesh, Sphere

#: A link whose largest principal moment is below mass × this² [m] has, for its mass, no
#: rotational inertia (a radius of gyration under a millimetre): a point mass.
DEGENERATE_GYRATION = 1e-3
#: Density [kg/m³] of the sphere given to a link without collision geometry.
FALLBACK_DENSITY = 1000.0
#: The choices of ``Simulation(inertia=...)`` (``[simulation] inertia``).
INERTIA_MODES = ("repair", "strict")


@dataclass(frozen=True)
class InertiaRepair:
    """A link given the inertia of its geometry in the physics copy.

    Attributes:
        link: the link name.
        reason: what PyBullet would have done with the tensor as written.
        mass: the link's mass [kg] (kept).
        moments: the principal moments as written [kg m²], ascending, (3,).
        repaired: the principal moments given [kg m²], ascending, (3,).
        source: "collision geometry" or "a water-density sphere (no collision geometry)".
    """

    link: str
    reason: str
    mass: float
    moments: tuple[float, float, float]
    repaired: tuple[float, float, float]
    source: str

    def __str__(self) -> str:
        old = ", ".join(f"{m:.3g}" for m in self.moments)
        new = ", ".join(f"{m:.3g}" for m in self.repaired)
        return (
            f"link {self.link!r} ({self.mass:g} kg): {self.reason}; given the inertia of {self.source} "
            f"(principal moments {new} kg m², were {old})"
        )


def pybullet_problem(mass: float, inertia: NDArray[np.float64]) -> str | None:
    """Why PyBullet would not simulate this tensor as a rigid body's, or None.

    Args:
        mass: [kg] (massless links are never a problem here).
        inertia: about the COM [kg m²], (3, 3), symmetric.
    """
    if not mass > 0:
        return None
    moments = np.linalg.eigvalsh(0.5 * (inertia + inertia.T))
    a, b, c = moments
    if c < mass * DEGENERATE_GYRATION**2:  # first: an all-zero tensor's rounding noise is no real moment
        return (
            "no rotational inertia for its mass"
            if c <= 0
            else f"next to no rotational inertia for its mass (radius of gyration {np.sqrt(c / mass) * 1e3:.2g} mm)"
        )
    if a < 0:
        return "a negative principal moment (PyBullet sets the inertia to zero)"
    if c > a + b:
        return "principal moments violating the triangle inequality (PyBullet sets the inertia to zero)"
    return None


def _solid(shape, hull: ConvexMesh | None) -> tuple[float, NDArray[np.float64], NDArray[np.float64]] | None:
    """(volume [m³], centroid (3,), inertia about the centroid per unit density (3, 3)) in the
    shape frame, or None for a shape without volume."""
    import trimesh

    if isinstance(shape, Box):
        x, y, z = shape.size
        v = x * y * z
        return v, np.zeros(3), v / 12.0 * np.diag([y * y + z * z, x * x + z * z, x * x + y * y])
    if isinstance(shape, Sphere):
        v = 4.0 / 3.0 * np.pi * shape.radius**3
        return v, np.zeros(3), 0.4 * v * shape.radius**2 * np.eye(3)
    if isinstance(shape, Cylinder):
        r, h = shape.radius, shape.length
        v = np.pi * r * r * h
        side = v * (3 * r * r + h * h) / 12.0
        return v, np.zeros(3), np.diag([side, side, 0.5 * v * r * r])
    if isinstance(shape, Capsule):
        mesh = trimesh.creation.capsule(height=shape.length, radius=shape.radius, count=[32, 32])
    else:
        if hull is None or len(hull.vertices) < 4:
            return None
        try:
            mesh = trimesh.convex.convex_hull(hull.vertices)
        except Exception:  # flat: no volume
            return None
    v = float(mesh.volume)
    if not v > 0:
        return None
    return v, np.asarray(mesh.center_mass, dtype=float), np.asarray(mesh.moment_inertia, dtype=float)


def geometry_inertia(
    collisions: Sequence[Collision], hulls: Sequence[ConvexMesh | None], mass: float
) -> tuple[NDArray[np.float64], str]:
    """The inertia [kg m²] (3, 3) about its centroid, in the link frame, of a link's collision
    geometry carrying ``mass`` [kg], and what it came from.

    Args:
        collisions: the link's shapes (link frame).
        hulls: for each shape, its convex hull when it is a mesh (None otherwise).
        mass: [kg], > 0.
    """
    solids = []
    for col, hull in zip(collisions, hulls):
        solid = _solid(col.shape, hull if isinstance(col.shape, Mesh) else None)
        if solid is not None:
            v, c, I = solid
            solids.append((v, col.R @ c + col.p, col.R @ I @ col.R.T))
    volume = sum(v for v, _, _ in solids)
    if not volume > 0:
        r = (3.0 * mass / (4.0 * np.pi * FALLBACK_DENSITY)) ** (1.0 / 3.0)
        return 0.4 * mass * r * r * np.eye(3), "a water-density sphere (no collision geometry)"
    density = mass / volume
    centroid = sum(v * c for v, c, _ in solids) / volume
    out = np.zeros((3, 3))
    for v, c, I in solids:
        d = c - centroid
        out += density * (I + v * (d @ d * np.eye(3) - np.outer(d, d)))
    return 0.5 * (out + out.T), "collision geometry"


__all__ = [
    "InertiaRepair",
    "pybullet_problem",
    "geometry_inertia",
    "DEGENERATE_GYRATION",
    "FALLBACK_DENSITY",
    "INERTIA_MODES",
]
