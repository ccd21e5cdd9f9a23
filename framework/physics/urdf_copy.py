"""A copy of the robot's URDF that PyBullet loads as the robot really is.

Two things in real URDFs make PyBullet load a different robot (DESIGN §11):

* mesh references (``package://PKG/...``, ``file://``, paths relative to the URDF) that
  PyBullet cannot resolve: it fails with an opaque "Cannot load URDF file". The copy names
  every mesh by its absolute path (:func:`actionframes.packages.resolve_uri`, with the
  robot's ``urdf_path`` and ``package_dirs``); a missing mesh is a
  :class:`~actionframes.errors.URDFError` naming the mesh, the link and where it looked.
* links without ``<inertial>`` get 1 kg and unit inertia in PyBullet (the Unitree G1 has
  four such sensor links: 4 kg of phantom mass in its torso and head), and a zero mass on a
  link that moves makes PyBullet's articulated dynamics singular. The copy gives them
  :data:`NEGLIGIBLE_MASS` and :data:`NEGLIGIBLE_INERTIA`.
"""

from __future__ import annotations

import dataclasses
import os
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import ParameterError, URDFError
from ..geometry import Mesh
from ..meshes import body_hull
from ..packages import resolve_uri

if TYPE_CHECKING:  # pragma: no cover
    from ..robot import Robot

#: Mass [kg] given to links without one: PyBullet would give them 1 kg.
NEGLIGIBLE_MASS = 1e-3
#: Principal moments [kg m²] given with it (a 1 g sphere of ≈ 5 cm radius).
NEGLIGIBLE_INERTIA = 1e-6


def package_dirs(robot: Robot) -> tuple:
    """The robot's explicit package folders (none when the loader gave none)."""
    return tuple(getattr(robot, "package_dirs", ()) or ())


def mesh_path(robot: Robot, filename: str, what: str) -> str:
    """The absolute path of a mesh the robot's URDF names (``what`` says whose it is)."""
    if os.path.isabs(filename) and os.path.isfile(filename):
        return filename
    return str(resolve_uri(filename, urdf_path=robot.urdf_path, package_dirs=package_dirs(robot), what=what))


def resolved_collisions(robot: Robot, body: str) -> list:
    """The collision shapes of a body, its meshes named by absolute path."""
    out = []
    for col in robot.body(body).collisions:
        if isinstance(col.shape, Mesh):
            path = mesh_path(robot, col.shape.filename, f"collision mesh of link {body!r}")
            col = dataclasses.replace(col, shape=dataclasses.replace(col.shape, filename=path))
        out.append(col)
    return out


def _moving_links(root: ET.Element, floating: bool) -> set[str]:
    """Links PyBullet moves: below a non-fixed joint, or every link of a floating robot."""
    children: dict[str, list[tuple[str, str]]] = {}
    child_links = set()
    for joint in root.findall("joint"):
        parent, child = joint.find("parent"), joint.find("child")
        if parent is None or child is None:
            continue
        children.setdefault(parent.get("link", ""), []).append((child.get("link", ""), joint.get("type", "")))
        child_links.add(child.get("link", ""))
    roots = [link.get("name", "") for link in root.findall("link") if link.get("name") not in child_links]
    moving: set[str] = set()
    stack = [(r, floating) for r in roots]
    while stack:
        name, moves = stack.pop()
        if moves:
            moving.add(name)
        for child_name, jtype in children.get(name, ()):
            stack.append((child_name, moves or jtype != "fixed"))
    return moving


def _give_negligible_mass(link: ET.Element) -> None:
    inertial = link.find("inertial")
    if inertial is None:
        inertial = ET.SubElement(link, "inertial")
    for tag in ("mass", "inertia"):
        old = inertial.find(tag)
        if old is not None:
            inertial.remove(old)
    ET.SubElement(inertial, "mass", value=repr(NEGLIGIBLE_MASS))
    i = repr(NEGLIGIBLE_INERTIA)
    ET.SubElement(inertial, "inertia", ixx=i, iyy=i, izz=i, ixy="0", ixz="0", iyz="0")


def _mass(link: ET.Element) -> float | None:
    mass = link.find("inertial/mass")
    if mass is None:
        return None
    try:
        return float(mass.get("value", "0"))
    except ValueError:
        return None


def pybullet_urdf_text(robot: Robot) -> tuple[str, list[str]]:
    """The URDF text PyBullet should load, and the links given negligible mass.

    Raises:
        URDFError: a mesh file cannot be found (the message names it, its link and the
            places looked in) or a collision mesh cannot be read.
    """
    if robot.urdf_path is None:
        raise ParameterError(f"robot {robot.name!r} has no urdf_path: PyBullet loads the URDF file")
    path = Path(robot.urdf_path)
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as exc:
        raise URDFError(f"{path}: cannot read the URDF ({exc})") from exc
    # PyBullet skips a collision mesh it cannot read without a word, leaving the link without
    # that geometry: read each one here (its hull, cached for the distance code) to name it
    for body in robot.bodies:
        for col in body.collisions:
            if isinstance(col.shape, Mesh):
                body_hull(robot, body.name, col.shape)
    moving = _moving_links(root, bool(robot.floating_base))
    light = []
    for link in root.findall("link"):
        name = link.get("name", "")
        for kind in ("collision", "visual"):
            for mesh in link.findall(f"{kind}/geometry/mesh"):
                filename = mesh.get("filename")
                if filename:
                    mesh.set("filename", mesh_path(robot, filename, f"{kind} mesh of link {name!r}"))
        mass = _mass(link)
        if mass is None or (mass <= 0.0 and name in moving):
            _give_negligible_mass(link)
            light.append(name)
    return ET.tostring(root, encoding="unicode"), light


class PyBulletURDF:
    """The PyBullet-ready copy as a temporary file, removed on leaving the ``with`` block.

    Attributes:
        path: the temporary file (valid inside the block).
        light_links: links that got :data:`NEGLIGIBLE_MASS`.
    """

    def __init__(self, robot: Robot) -> None:
        self.text, self.light_links = pybullet_urdf_text(robot)
        self._dir: tempfile.TemporaryDirectory | None = None
        self.path: Path | None = None
        assert robot.urdf_path is not None  # pybullet_urdf_text refuses a robot without one
        self.name = Path(robot.urdf_path).name

    def __enter__(self) -> PyBulletURDF:
        self._dir = tempfile.TemporaryDirectory(prefix="actionframes-urdf-")
        self.path = Path(self._dir.name) / self.name
        self.path.write_text(self.text)
        return self

    def __exit__(self, *exc) -> None:
        if self._dir is not None:
            self._dir.cleanup()
        self._dir = None


__all__ = ["PyBulletURDF", "pybullet_urdf_text", "mesh_path", "resolved_collisions", "package_dirs", "NEGLIGIBLE_MASS",
           "NEGLIGIBLE_INERTIA"]
