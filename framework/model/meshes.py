"""Mesh files as convex hulls: the collision geometry the distance code and PyBullet use.

Meshes are read with trimesh (STL binary and ASCII, OBJ; DAE through pycollada), read as
their authors meant, scaled (a negative factor mirrors), and reduced to the vertices of
their convex hull. Hulls are kept in memory per (file, scale).

A COLLADA file carries its own conventions in ``<asset>``: ``<up_axis>`` (Y_UP, the
format's default, or X_UP files are turned to the Z-up frame a URDF means) and
``<unit meter="...">`` (the length of one file unit in metres). trimesh, PyBullet and coal
read the coordinates raw; :func:`file_vertices` applies both (:func:`collada_frame`).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from functools import cache
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from actionframes.errors import URDFError
from actionframes.model.geometry import ConvexMesh, Mesh

#: COLLADA's ``<up_axis>`` → the rotation taking the file's coordinates to Z-up ones. The
#: axes of each convention (COLLADA 1.4 spec, ``asset``): Y_UP right +x, up +y, in +z; X_UP
#: right −y, up +x, in +z; Z_UP right +x, up +z, in −y.
UP_AXIS_ROTATIONS = {
    "Z_UP": np.eye(3),
    "Y_UP": np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]),  # (x, y, z) → (x, −z, y)
    "X_UP": np.array([[0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]]),  # (x, y, z) → (−y, −z, x)
}


def collada_frame(filename: str | Path) -> tuple[NDArray[np.float64], float]:
    """A COLLADA file's conventions: the rotation (3, 3) from its axes to Z-up and its unit [m].

    A file without ``<up_axis>`` is Y-up (the format's default) and without ``<unit>`` in
    metres. Only the document's ``<asset>`` is read.

    Raises:
        URDFError: the file is not well-formed XML or names an unknown up axis.
    """
    try:
        root = ET.parse(filename).getroot()
    except (ET.ParseError, OSError) as exc:
        raise URDFError(f"{filename}: cannot read the COLLADA file ({exc})") from exc
    ns = root.tag[: root.tag.index("}") + 1] if root.tag.startswith("{") else ""
    asset = root.find(f"{ns}asset")
    up_el = None if asset is None else asset.find(f"{ns}up_axis")
    unit_el = None if asset is None else asset.find(f"{ns}unit")
    up = (up_el.text or "").strip().upper() if up_el is not None else "Y_UP"
    if up not in UP_AXIS_ROTATIONS:
        raise URDFError(f"{filename}: unknown <up_axis> {up!r} (valid: {', '.join(UP_AXIS_ROTATIONS)})")
    unit = 1.0
    if unit_el is not None and unit_el.get("meter") is not None:
        try:
            unit = float(unit_el.get("meter", "1"))
        except ValueError:
            unit = float("nan")
        if not (np.isfinite(unit) and unit > 0):
            raise URDFError(f"{filename}: <unit meter={unit_el.get('meter')!r}> must be a finite number > 0")
    return UP_AXIS_ROTATIONS[up], unit


@cache
def _file_vertices(filename: str) -> NDArray[np.float64]:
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
    if path.suffix.lower() == ".dae":
        R, unit = collada_frame(path)
        vertices = unit * vertices @ R.T
    vertices.setflags(write=False)
    return vertices


def file_vertices(filename: str | Path) -> NDArray[np.float64]:
    """A mesh file's vertices [m] (k, 3), in the frame its author meant (COLLADA's up axis
    and unit applied), before any URDF ``scale``. Read-only, cached per file.

    Raises:
        URDFError: the file is missing, unreadable, or has fewer than 4 finite vertices.
    """
    return _file_vertices(str(filename))


@cache
def _hull(filename: str, scale: tuple[float, float, float]) -> ConvexMesh:
    import trimesh

    path = Path(filename)
    vertices = file_vertices(path) * np.asarray(scale, dtype=float)
    try:
        hull = trimesh.convex.convex_hull(vertices)
        points = np.asarray(hull.vertices, dtype=float)
    except Exception:  # flat or degenerate meshes: keep every vertex (still a valid support set)
        points = vertices
    points.setflags(write=False)
    return ConvexMesh(points, str(path))


def body_hull(robot: object, body: str, mesh: Mesh) -> ConvexMesh:
    """The convex hull of a body's collision mesh, its file found from the robot's URDF.

    The URDF loader stores meshes with absolute paths; a relative, ``file://`` or
    ``package://`` filename (a hand-made shape) is resolved with
    :func:`actionframes.model.packages.resolve_uri` against the robot's URDF and package_dirs.

    Args:
        robot: the robot (only its ``urdf_path`` and ``package_dirs``, if any, are read).
        body: the body's name, for messages.
        mesh: the collision mesh.

    Raises:
        URDFError: the file is missing or unreadable; the message names the body and file.
    """
    from actionframes.model.packages import resolve_uri

    what = f"collision mesh of body {body!r}"
    path = resolve_uri(
        str(mesh.filename),
        urdf_path=getattr(robot, "urdf_path", None),
        package_dirs=getattr(robot, "package_dirs", ()) or (),
        what=what,
    )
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


__all__ = ["body_hull", "convex_hull", "file_vertices", "collada_frame", "UP_AXIS_ROTATIONS"]
