"""Collision shapes attached to bodies, in URDF conventions (SI units)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class Box:
    """A box with full edge lengths ``size`` (x, y, z) [m], centred on its frame."""

    size: tuple[float, float, float]


@dataclass(frozen=True)
class Sphere:
    """A sphere of ``radius`` [m] centred on its frame."""

    radius: float


@dataclass(frozen=True)
class Cylinder:
    """A cylinder of ``radius`` and ``length`` [m] along its frame's z axis, centred."""

    radius: float
    length: float


@dataclass(frozen=True)
class Capsule:
    """A capsule: a cylinder of ``length`` [m] along z, capped by hemispheres of ``radius``.

    ``length`` is the distance between the two cap centres (PyBullet's URDF capsule).
    """

    radius: float
    length: float


@dataclass(frozen=True)
class Mesh:
    """A mesh file kept by reference.

    ``filename`` is the resolved absolute path once the URDF loader has found it;
    ``scale`` multiplies the file's coordinates per axis (negative: mirrored). The
    distance code collides its convex hull (:func:`actionframes.meshes.convex_hull`).
    """

    filename: str
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)


@dataclass(frozen=True, eq=False)
class ConvexMesh:
    """The convex hull of a mesh, as its vertices in the shape frame [m], (k, 3).

    ``source`` names the mesh file it was made from (for messages).
    """

    vertices: NDArray[np.float64]
    source: str = ""


Shape = Box | Sphere | Cylinder | Capsule | Mesh | ConvexMesh


@dataclass(frozen=True)
class Collision:
    """A collision shape and its pose in the body frame.

    Attributes:
        shape: the primitive or mesh.
        R: rotation shape→body, (3, 3).
        p: position of the shape's centre in the body frame [m], (3,).
    """

    shape: Shape
    R: NDArray[np.float64] = field(default_factory=lambda: np.eye(3))
    p: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))


__all__ = ["Box", "Sphere", "Cylinder", "Capsule", "Mesh", "ConvexMesh", "Shape", "Collision"]
