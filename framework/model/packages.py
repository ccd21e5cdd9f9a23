"""Resolving the file references of robot descriptions the ROS way.

A URDF names its meshes as ``package://PKG/rel/path``, ``file:///abs/path`` or a path
relative to the URDF's folder. ``package://`` is resolved, in this order, through:

1. explicit ``package_dirs`` (folders that *are* a package, named by their folder name
   or by their ``package.xml``, or folders that *contain* packages);
2. ``ROS_PACKAGE_PATH`` (folders searched recursively for ``package.xml``, ROS 1);
3. ``AMENT_PREFIX_PATH`` (prefixes holding ``share/PKG``, ROS 2 and cmeel wheels);
4. the Python environment's ``cmeel.prefix/share/PKG`` (robot-description wheels);
5. the folders above the URDF, up to a folder holding a ``package.xml`` naming PKG
   (or a folder called PKG);
6. PyBullet's reading, when no package PKG exists: ``PKG/rel/path`` relative to the URDF's
   folder (``pybullet_data``'s Panda writes ``package://meshes/collision/link0.obj``).
"""

from __future__ import annotations

import os
import re
import sysconfig
from collections.abc import Iterable, Sequence
from functools import cache
from pathlib import Path
from urllib.parse import unquote, urlparse

from actionframes.errors import ParameterError, URDFError

_NAME = re.compile(r"<name>\s*([^<\s]+)\s*</name>")


def _package_name(folder: Path) -> str | None:
    """The name a ``package.xml`` in ``folder`` declares, or None."""
    xml = folder / "package.xml"
    if not xml.is_file():
        return None
    try:
        match = _NAME.search(xml.read_text(errors="replace"))
    except OSError:
        return None
    return match.group(1) if match else None


def _is_package(folder: Path, pkg: str) -> bool:
    return folder.is_dir() and (_package_name(folder) == pkg or folder.name == pkg)


@cache
def _environment_share() -> Path:
    """The Python environment's ``cmeel.prefix/share`` (sysconfig is slow: asked once)."""
    return Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share"


def _search_roots(pkg: str, package_dirs: Sequence[str | Path], urdf_dir: Path | None) -> Iterable[tuple[str, Path]]:
    """Candidate package folders for ``pkg``, in resolution order, with where each came from."""
    for d in package_dirs:
        d = Path(d).expanduser()
        yield "package_dirs", d
        yield "package_dirs", d / pkg
    for d in filter(None, os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep)):
        d = Path(d)
        yield "ROS_PACKAGE_PATH", d
        yield "ROS_PACKAGE_PATH", d / pkg
        if d.is_dir():
            for xml in sorted(d.glob("**/package.xml")):
                yield "ROS_PACKAGE_PATH", xml.parent
    for d in filter(None, os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep)):
        yield "AMENT_PREFIX_PATH", Path(d) / "share" / pkg
    # robot-description wheels built with cmeel (example-robot-data, ...) install ROS packages here
    yield "the Python environment", _environment_share() / pkg
    if urdf_dir is not None:
        for d in (urdf_dir, *urdf_dir.parents):
            yield "the folders above the URDF", d


def package_folders(package_dirs: Sequence[str | Path] | str | Path) -> tuple[Path, ...]:
    """Explicit package folders as absolute paths (one folder may be given bare).

    Raises:
        ParameterError: not a list of paths, or one is not an existing folder.
    """
    if isinstance(package_dirs, (str, os.PathLike)):
        package_dirs = (package_dirs,)
    if not isinstance(package_dirs, (list, tuple)):
        raise ParameterError(
            f"package_dirs must be a list of folders, got {type(package_dirs).__name__} {package_dirs!r}"
        )
    out = []
    for d in package_dirs:
        if not isinstance(d, (str, os.PathLike)) or not str(d):
            raise ParameterError(f"package_dirs: each entry must be a folder path, got {type(d).__name__} {d!r}")
        path = Path(d).expanduser().resolve()
        if not path.is_dir():
            raise ParameterError(f"package_dirs: {str(d)!r} is not a folder")
        out.append(path)
    return tuple(dict.fromkeys(out))


def find_package(pkg: str, *, package_dirs: Sequence[str | Path] = (), urdf_dir: Path | None = None) -> Path | None:
    """The folder of ROS package ``pkg``, or None when no search location holds it."""
    for _, folder in _search_roots(pkg, package_dirs, urdf_dir):
        if _is_package(folder, pkg):
            return folder
    return None


def resolve_uri(
    uri: str, *, urdf_path: str | Path | None = None, package_dirs: Sequence[str | Path] = (), what: str = "file"
) -> Path:
    """The absolute path of a file a URDF refers to.

    Args:
        uri: ``package://PKG/rel``, ``file://...``, an absolute or a relative path.
        urdf_path: the URDF file, for relative paths and the upward package search.
        package_dirs: explicit package locations, searched first.
        what: what is referred to, for the error message (e.g. "mesh of link 'hand'").

    Raises:
        ParameterError: ``uri`` is not a string.
        URDFError: an unsupported scheme, a malformed ``package://`` URI, or the package or
            the file does not exist; the message names the URI, what refers to it and every
            place looked in.
    """
    if not isinstance(uri, str):
        raise ParameterError(f"resolve_uri: the URI must be a string, got {type(uri).__name__} {uri!r}")
    urdf_dir = Path(urdf_path).resolve().parent if urdf_path is not None else None
    source = f"{urdf_path}: " if urdf_path is not None else ""
    scheme = uri.partition("://")[0] if "://" in uri else ""
    if scheme and scheme not in ("package", "file"):
        raise URDFError(
            f"{source}{what} {uri!r}: unsupported URI scheme {scheme!r} (valid: package://, file://, or a path)"
        )
    if uri.startswith("package://"):
        # "package:///PKG/..." (an empty host) is common in exported URDFs: same meaning
        pkg, _, rel = uri[len("package://") :].lstrip("/").partition("/")
        if not pkg or not rel:
            raise URDFError(f"{source}{what} {uri!r}: expected package://PKG/path/in/package")
        folder = find_package(pkg, package_dirs=package_dirs, urdf_dir=urdf_dir)
        pybullet_style = urdf_dir / pkg / rel if urdf_dir is not None else None
        if folder is None and pybullet_style is not None and pybullet_style.is_file():
            return pybullet_style.resolve()
        if folder is None:
            looked = [
                f"package_dirs {list(map(str, package_dirs))}" if package_dirs else "no package_dirs given",
                "ROS_PACKAGE_PATH" + ("" if os.environ.get("ROS_PACKAGE_PATH") else " (unset)"),
                "AMENT_PREFIX_PATH" + ("" if os.environ.get("AMENT_PREFIX_PATH") else " (unset)"),
                "the Python environment's cmeel.prefix/share",
                "the folders above the URDF" if urdf_dir else "no URDF folder",
            ]
            if pybullet_style is not None:
                looked.append(f"{pybullet_style} (PyBullet's reading)")
            raise URDFError(
                f"{source}{what} {uri!r}: package {pkg!r} not found (looked in: {'; '.join(looked)}); "
                f"pass package_dirs=[...] (scenario key [robot] package_dirs)"
            )
        path = folder / rel
    elif uri.startswith("file://"):
        path = Path(unquote(urlparse(uri).path))
    else:
        path = Path(uri)
        if not path.is_absolute() and urdf_dir is not None:
            path = urdf_dir / path
    if not path.is_file():
        raise URDFError(f"{source}{what} {uri!r}: file not found (looked at {path})")
    return path.resolve()


__all__ = ["find_package", "package_folders", "resolve_uri"]
