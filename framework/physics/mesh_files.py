"""Mesh files PyBullet reads as the controller does: anything else written out as binary STL.

PyBullet reads a binary STL as the convex hull of its vertices, like
:mod:`actionframes.model.meshes`. Other files it reads differently: a COLLADA file without its
``<up_axis>`` and ``<unit>`` (a Y-up humanoid's thighs point forward), an OBJ as one hull
per object instead of one for the file, an ASCII STL not at all. For those the physics copy
names a binary STL holding what the controller uses: the hull of the file's vertices as
:func:`actionframes.model.meshes.file_vertices` reads them (collision), or the whole mesh turned
and scaled the same way (visual; only where the file's conventions change its geometry).

The files are cached (``ACTIONFRAMES_CACHE``, else ``$XDG_CACHE_HOME/actionframes`` or
``~/.cache/actionframes``, else the temporary folder), named by a hash of the source's
bytes, and written to a temporary name first then renamed: never half-written, safe for
parallel runs.
"""

from __future__ import annotations

import hashlib
import os
import struct
import tempfile
from functools import cache
from pathlib import Path

import numpy as np

from actionframes.errors import URDFError
from actionframes.model.geometry import Mesh
from actionframes.model.meshes import collada_frame, convex_hull, file_vertices

#: Bumped when the written files change, so that older cached ones are not reused.
FORMAT_VERSION = "1"


def cache_folder() -> Path:
    """The folder converted meshes are written to (created on first use)."""
    explicit = os.environ.get("ACTIONFRAMES_CACHE")
    if explicit:
        base = Path(explicit)
    else:
        xdg = os.environ.get("XDG_CACHE_HOME")
        base = Path(xdg) / "actionframes" if xdg else Path.home() / ".cache" / "actionframes"
    folder = base / "pybullet-meshes"
    try:
        folder.mkdir(parents=True, exist_ok=True)
        if os.access(folder, os.W_OK):
            return folder
    except OSError:
        pass
    folder = Path(tempfile.gettempdir()) / f"actionframes-pybullet-meshes-{os.getuid() if hasattr(os, 'getuid') else 0}"
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def is_binary_stl(path: Path) -> bool:
    """Whether ``path`` is a binary STL (its size matches its triangle count)."""
    try:
        size = path.stat().st_size
        with path.open("rb") as f:
            head = f.read(84)
    except OSError:
        return False
    if path.suffix.lower() != ".stl" or len(head) < 84:
        return False
    (count,) = struct.unpack("<I", head[80:84])
    return size == 84 + 50 * count


def _write_stl(triangles: np.ndarray, target: Path) -> None:
    """Write triangles (k, 3, 3) [m] as a binary STL, atomically."""
    data = np.zeros(len(triangles), dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")]))
    data["v"] = triangles
    normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    data["n"] = np.divide(normals, length, out=np.zeros_like(normals), where=length > 0)
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.stem}-", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(b"actionframes mesh for PyBullet".ljust(80, b" "))
            f.write(struct.pack("<I", len(triangles)))
            f.write(data.tobytes())
        os.replace(tmp, target)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _key(path: Path, kind: str) -> str:
    digest = hashlib.sha256(path.read_bytes())
    digest.update(f"{kind}:{FORMAT_VERSION}".encode())
    return digest.hexdigest()[:32]


@cache
def collision_file(filename: str) -> str:
    """The file PyBullet should read for a collision mesh: the file itself when it is a
    binary STL, else a binary STL of its convex hull (cached).

    Raises:
        URDFError: the mesh is missing or unreadable.
    """
    import trimesh

    path = Path(filename)
    if is_binary_stl(path):
        return filename
    target = cache_folder() / f"{path.stem}-{_key(path, 'hull')}.stl"
    if not target.is_file():
        hull = convex_hull(Mesh(filename))
        try:
            mesh = trimesh.convex.convex_hull(hull.vertices)
            triangles = np.asarray(mesh.triangles, dtype=float)
        except Exception as exc:  # a flat mesh has no hull: PyBullet cannot collide it as a solid either
            raise URDFError(f"{filename}: the collision mesh is flat, it has no convex hull ({exc})") from exc
        _write_stl(triangles, target)
    return str(target)


@cache
def visual_file(filename: str) -> str:
    """The file PyBullet should read for a visual mesh: the file itself unless it is a
    COLLADA file whose up axis or unit changes its geometry, else a binary STL of the mesh
    read as its author meant (cached; the file's colours are not kept)."""
    path = Path(filename)
    if path.suffix.lower() != ".dae":
        return filename
    R, unit = collada_frame(path)
    if unit == 1.0 and np.array_equal(R, np.eye(3)):
        return filename
    target = cache_folder() / f"{path.stem}-{_key(path, 'visual')}.stl"
    if not target.is_file():
        import trimesh

        mesh = trimesh.load(str(path), force="mesh", process=False)
        vertices = file_vertices(path)
        faces = np.asarray(mesh.faces, dtype=np.int64)  # type: ignore[attr-defined]  # a Trimesh (force="mesh")
        _write_stl(vertices[faces], target)
    return str(target)


__all__ = ["collision_file", "visual_file", "cache_folder", "is_binary_stl", "FORMAT_VERSION"]
