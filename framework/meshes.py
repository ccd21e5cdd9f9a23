"""Mesh files as convex hulls: the collision geometry the distance code and PyBullet use.

Meshes are read with trimesh (STL binary and ASCII, OBJ; DAE through pycollada), scaled
(a negative factor mirrors), and reduced to the vertices of their convex hull. Hulls are
kept in memory per (file, scale).
"""

from __future__ import annotations

from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .errors import URDFError
from .geometry import ConvexMesh, Mesh

if TYPE_CHECKING:  # pragma: no cover
    from .robot import Robot


@cache
def _hull(filename: str, scale: tuple[float, float, float]) -> ConvexMesh:
    import trimesh

    path = Path(filename)
    if not path.is_file():
        raise URDFError(f"mesh file not found: {filename}")
    try:
        mesh = trimesh.load(str(path), force="mesh", process=False)
    except Exception as exc:  # trimesh raises many kinds for a bad or unsupported file
        raise URDFError(f"{filename}: cannot read the mesh ({type(exc).__name__}: {exc})") from exc
    vertices = np.asarray(getattr(mesh, "vertices", np.zeros((0, 3))), dtype=float)
    if len(vertices) < 4 or not np.all(np.isfinite(vertices)):
        raise URDFError(f"{filename}: the mesh has no volume (fewer than 4 finite vertices)")
    vertices = vertices * np.asarray(scale, dtype=float)
    try:
        hull = trimesh.convex.convex_hull(vertices)
        points = np.asarray(hull.vertices, dtype=float)
    except Exception:  # flat or degenerate meshes: keep every vertex (still a valid support set)
        points = vertices
    points.setflags(write=False)
    return ConvexMesh(points, str(path))


def body_hull(robot: Robot, body: str, mesh: Mesh) -> ConvexMesh:
    """The convex hull of a body's collision mesh, its file found from the robot's URDF.

    The URDF loader stores meshes with absolute paths; a relative, ``file://`` or
    ``package://`` filename (a hand-made shape) is resolved with
    :func:`actionframes.packages.resolve_uri` against the robot's URDF and package_dirs.

    Args:
        robot: the robot (its ``urdf_path`` and ``package_dirs``, if any, are used).
        body: the body's name, for messages.
        mesh: the collision mesh.

    Raises:
        URDFError: the file is missing or unreadable; the message names the body and file.
    """
    from .packages import resolve_uri

    what = f"collision mesh of body {body!r}"
    path = resolve_uri(str(mesh.filename), urdf_path=getattr(robot, "urdf_path", None),
                       package_dirs=getattr(robot, "package_dirs", ()) or (), what=what)
    try:
        return convex_hull(Mesh(str(path), mesh.scale))
    except URDFError as exc:
        raise URDFError(f"{what}: {exc}") from exc


def convex_hull(mesh: Mesh) -> ConvexMesh:
    """The convex hull of a mesh shape, in the shape frame (its ``scale`` applied).

    Raises:
        URDFError: the file is missing, unreadable, or has no volume; the message names it.
    """
    return _hull(str(mesh.filename), tuple(float(s) for s in mesh.scale))


__all__ = ["body_hull", "convex_hull"]
