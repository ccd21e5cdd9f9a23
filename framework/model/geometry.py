"""Collision shapes attached to bodies, in URDF conventions (SI units)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from actionframes.errors import ParameterError


def _length(owner: str, param: str, value: object, *, allow_zero: bool = False) -> float:
    """A finite length > 0 [m] (≥ 0 with ``allow_zero``)."""
    try:
        x = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ParameterError(f"{owner}: {param} must be a number [m], got {value!r}") from None
    if not math.isfinite(x) or x < 0 or (x == 0 and not allow_zero):
        raise ParameterError(f"{owner}: {param} must be finite and {'≥' if allow_zero else '>'} 0 [m], got {value!r}")
    return x


def _triple(owner: str, param: str, value: object) -> tuple[float, float, float]:
    try:
        a = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"{owner}: {param} must be 3 numbers, got {value!r}") from None
    if a.shape != (3,):
        raise ParameterError(f"{owner}: {param} must be 3 numbers, got {value!r}")
    if not np.isfinite(a).all():
        raise ParameterError(f"{owner}: {param} must be finite, got {value!r}")
    return (float(a[0]), float(a[1]), float(a[2]))


@dataclass(frozen=True)
class Box:
    """A box with full edge lengths ``size`` (x, y, z) [m], centred on its frame."""

    size: tuple[float, float, float]

    def __post_init__(self) -> None:
        size = _triple("Box", "size", self.size)
        if min(size) <= 0:
            raise ParameterError(f"Box: size must be 3 edge lengths > 0 [m], got {self.size!r}")
        object.__setattr__(self, "size", size)


@dataclass(frozen=True)
class Sphere:
    """A sphere of ``radius`` [m] centred on its frame."""

    radius: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", _length("Sphere", "radius", self.radius))


@dataclass(frozen=True)
class Cylinder:
    """A cylinder of ``radius`` and ``length`` [m] along its frame's z axis, centred."""

    radius: float
    length: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", _length("Cylinder", "radius", self.radius))
        object.__setattr__(self, "length", _length("Cylinder", "length", self.length))


@dataclass(frozen=True)
class Capsule:
    """A capsule: a cylinder of ``length`` [m] along z, capped by hemispheres of ``radius``.

    ``length`` is the distance between the two cap centres (PyBullet's URDF capsule);
    0 makes a sphere.
    """

    radius: float
    length: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", _length("Capsule", "radius", self.radius))
        object.__setattr__(self, "length", _length("Capsule", "length", self.length, allow_zero=True))


@dataclass(frozen=True)
class Mesh:
    """A mesh file kept by reference.

    ``filename`` is the resolved absolute path once the URDF loader has found it;
    ``scale`` multiplies the file's coordinates per axis (negative: mirrored). The
    distance code collides its convex hull (:func:`actionframes.model.meshes.convex_hull`).
    """

    filename: str
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)

    def __post_init__(self) -> None:
        if not isinstance(self.filename, str) or not self.filename:
            raise ParameterError(f"Mesh: filename must be a non-empty string, got {self.filename!r}")
        scale = _triple("Mesh", f"scale of {self.filename!r}", self.scale)
        if 0.0 in scale:
            raise ParameterError(
                f"Mesh: scale of {self.filename!r} must be nonzero per axis (negative mirrors), got {self.scale!r}"
            )
        object.__setattr__(self, "scale", scale)


@dataclass(frozen=True, eq=False)
class ConvexMesh:
    """The convex hull of a mesh, as its vertices in the shape frame [m], (k, 3).

    ``source`` names the mesh file it was made from (for messages).
    """

    vertices: NDArray[np.float64]
    source: str = ""

    def __post_init__(self) -> None:
        try:
            v = np.asarray(self.vertices, dtype=float)
        except (TypeError, ValueError):
            v = np.zeros((0, 0))
        if v.ndim != 2 or v.shape[1] != 3 or v.shape[0] == 0 or not np.isfinite(v).all():
            raise ParameterError(
                f"ConvexMesh{f' of {self.source!r}' if self.source else ''}: vertices must be "
                f"(k, 3) finite numbers, k ≥ 1, got shape {v.shape}"
            )
        object.__setattr__(self, "vertices", v)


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

    def __post_init__(self) -> None:
        if not isinstance(self.shape, (Box, Sphere, Cylinder, Capsule, Mesh, ConvexMesh)):
            raise ParameterError(
                f"Collision: shape must be a Box, Sphere, Cylinder, Capsule, Mesh or ConvexMesh, got {self.shape!r}"
            )
        try:
            R = np.asarray(self.R, dtype=float)
            p = np.asarray(self.p, dtype=float)
        except (TypeError, ValueError):
            raise ParameterError(
                f"Collision: R must be a (3, 3) rotation and p 3 numbers [m], got {self.R!r}, {self.p!r}"
            ) from None
        if (
            R.shape != (3, 3)
            or not np.isfinite(R).all()
            or not np.allclose(R @ R.T, np.eye(3), atol=1e-6)
            or np.linalg.det(R) < 0
        ):
            raise ParameterError(f"Collision: R must be a (3, 3) rotation matrix, got {R.tolist()}")
        if p.shape != (3,) or not np.isfinite(p).all():
            raise ParameterError(f"Collision: p must be 3 finite numbers [m], got {p.tolist()}")
        object.__setattr__(self, "R", R)
        object.__setattr__(self, "p", p)


__all__ = ["Box", "Sphere", "Cylinder", "Capsule", "Mesh", "ConvexMesh", "Shape", "Collision"]
