"""A copy of the robot's URDF that PyBullet loads as the robot really is.

What in real URDFs makes PyBullet load a different robot, and what the copy does:

* mesh references (``package://PKG/...``, ``file://``, paths relative to the URDF) that
  PyBullet cannot resolve: it fails with an opaque "Cannot load URDF file". The copy names
  every mesh by its absolute path (:func:`actionframes.model.packages.resolve_uri`, with the
  robot's ``urdf_path`` and ``package_dirs``); a missing mesh is a
  :class:`~actionframes.errors.URDFError` naming the mesh, the link and where it looked.
* links without ``<inertial>`` get 1 kg and unit inertia in PyBullet (the Unitree G1 has
  four such sensor links: 4 kg of phantom mass in its torso and head), and a zero mass on a
  link that moves makes PyBullet's articulated dynamics singular. The copy gives them
  :data:`NEGLIGIBLE_MASS` and :data:`NEGLIGIBLE_INERTIA`.
* mesh files PyBullet reads differently from the controller (COLLADA's up axis and unit,
  OBJ's objects, ASCII STL): the copy names a converted binary STL (:mod:`.mesh_files`).
  A visual whose mesh is missing (a load warning of the robot) is left out: PyBullet
  refuses the whole file for it.
* an inertia PyBullet would set to zero, or none for the link's mass: the copy gives the
  link the inertia of its collision geometry (:mod:`.inertia`), or refuses with
  ``inertia="strict"``.
"""

from __future__ import annotations

import dataclasses
import math
import os
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from actionframes.errors import ParameterError, URDFError
from actionframes.model.geometry import Mesh
from actionframes.model.meshes import body_hull
from actionframes.model.packages import resolve_uri
from actionframes.physics.inertia import INERTIA_MODES, InertiaRepair, geometry_inertia, pybullet_problem
from actionframes.physics.mesh_files import collision_file, visual_file
from actionframes.spatial import rpy_to_matrix

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.model.robot import Robot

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


def _inertia_as_written(link: ET.Element) -> np.ndarray | None:
    """The tensor about the COM in the link axes [kg m²] (3, 3), None when unreadable."""
    el = link.find("inertial/inertia")
    if el is None:
        return np.zeros((3, 3))
    try:
        ixx, ixy, ixz, iyy, iyz, izz = (float(el.get(k, "0")) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"))
        origin = link.find("inertial/origin")
        rpy = [float(v) for v in (origin.get("rpy", "0 0 0") if origin is not None else "0 0 0").split()]
    except ValueError:
        return None
    R = rpy_to_matrix(np.array(rpy))
    return R @ np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]) @ R.T


def _set_inertia(link: ET.Element, I: np.ndarray) -> None:
    """Write a tensor given in the link axes (the inertial origin keeps its xyz, loses its rpy)."""
    inertial = link.find("inertial")
    assert inertial is not None
    origin = inertial.find("origin")
    if origin is not None and "rpy" in origin.attrib:
        del origin.attrib["rpy"]
    old = inertial.find("inertia")
    if old is not None:
        inertial.remove(old)
    keys = {"ixx": I[0, 0], "ixy": I[0, 1], "ixz": I[0, 2], "iyy": I[1, 1], "iyz": I[1, 2], "izz": I[2, 2]}
    ET.SubElement(inertial, "inertia", {k: repr(float(v)) for k, v in keys.items()})


def _repair(robot: Robot, name: str, mass: float, I: np.ndarray, reason: str) -> tuple[np.ndarray, InertiaRepair]:
    body = robot.body(name)
    hulls = [body_hull(robot, name, c.shape) if isinstance(c.shape, Mesh) else None for c in body.collisions]
    new, source = geometry_inertia(body.collisions, hulls, mass)
    old = np.linalg.eigvalsh(0.5 * (I + I.T))
    moments = np.linalg.eigvalsh(new)
    record = InertiaRepair(
        name,
        reason,
        mass,
        tuple(float(m) for m in old),  # type: ignore[arg-type]
        tuple(float(m) for m in moments),  # type: ignore[arg-type]
        source,
    )
    return new, record


def pybullet_urdf_text(robot: Robot, inertia: str = "repair") -> tuple[str, list[str]]:
    """The URDF text PyBullet should load, and the links given negligible mass.

    See :class:`PyBulletURDF` for the inertia repairs (:func:`pybullet_copy` returns them).

    Raises:
        URDFError: a collision mesh file cannot be found (the message names it, its link
            and the places looked in) or read; with ``inertia="strict"``, links whose
            inertia PyBullet cannot simulate (named, with the reason).
    """
    text, light, _ = pybullet_copy(robot, inertia)
    return text, light


def pybullet_copy(
    robot: Robot, inertia: str = "repair", visuals: bool = True
) -> tuple[str, list[str], list[InertiaRepair]]:
    """The URDF text PyBullet should load, the links given negligible mass, and the links
    given the inertia of their geometry (``inertia="repair"``). Without ``visuals`` the
    copy has no ``<visual>`` elements: PyBullet's loading of a robot's visual meshes takes
    most of its ``loadURDF`` (1.7 of 1.8 s for a 61-dof humanoid) and no physics needs them.

    Raises:
        ParameterError: ``inertia`` is not one of :data:`~.inertia.INERTIA_MODES`.
        URDFError: as :func:`pybullet_urdf_text`.
    """
    if inertia not in INERTIA_MODES:
        raise ParameterError(f"inertia must be one of {', '.join(map(repr, INERTIA_MODES))}, got {inertia!r}")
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
    bodies = set(robot.body_names)
    light: list[str] = []
    repairs: list[InertiaRepair] = []
    for link in root.findall("link"):
        name = link.get("name", "")
        for shape in link.findall("collision/geometry/mesh"):
            filename = shape.get("filename")
            if filename:
                shape.set("filename", collision_file(mesh_path(robot, filename, f"collision mesh of link {name!r}")))
        for visual in link.findall("visual"):
            if not visuals:
                link.remove(visual)
                continue
            mesh = visual.find("geometry/mesh")
            filename = None if mesh is None else mesh.get("filename")
            if mesh is None or not filename:
                continue
            try:
                mesh.set("filename", visual_file(mesh_path(robot, filename, f"visual mesh of link {name!r}")))
            except URDFError:  # missing: the robot's load warnings say so; PyBullet would refuse the file
                link.remove(visual)
        mass = _mass(link)
        if mass is None or (mass <= 0.0 and name in moving):
            _give_negligible_mass(link)
            light.append(name)
            continue
        I = _inertia_as_written(link)
        if I is None or name not in moving or not math.isfinite(mass) or name not in bodies:
            continue
        reason = pybullet_problem(mass, I)
        if reason is not None:
            new, record = _repair(robot, name, mass, I, reason)
            repairs.append(record)
            _set_inertia(link, new)
    if inertia == "strict" and repairs:
        listed = "; ".join(f"{r.link!r} ({r.mass:g} kg): {r.reason}" for r in repairs)
        raise URDFError(
            f"{path}: PyBullet cannot simulate the inertia of {len(repairs)} link(s) as written: {listed}. "
            "Fix them in the URDF, or let the simulation give them the inertia of their collision "
            'geometry: [simulation] inertia = "repair" (the default)'
        )
    return ET.tostring(root, encoding="unicode"), light, repairs


class PyBulletURDF:
    """The PyBullet-ready copy as a temporary file, removed on leaving the ``with`` block.

    Args:
        robot: the robot (its ``urdf_path`` is copied).
        inertia: ``"repair"`` gives the links whose inertia PyBullet would zero (or that
            have none for their mass) the inertia of their collision geometry with the
            link's mass and COM; ``"strict"`` refuses them.
        visuals: keep the ``<visual>`` elements (for pictures; physics does not need them).

    Attributes:
        path: the temporary file (valid inside the block).
        light_links: links that got :data:`NEGLIGIBLE_MASS`.
        inertia_repairs: the links given the inertia of their geometry, with the reason.
    """

    def __init__(self, robot: Robot, inertia: str = "repair", visuals: bool = True) -> None:
        self.text, self.light_links, self.inertia_repairs = pybullet_copy(robot, inertia, visuals)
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


__all__ = [
    "PyBulletURDF",
    "pybullet_urdf_text",
    "pybullet_copy",
    "mesh_path",
    "resolved_collisions",
    "package_dirs",
    "NEGLIGIBLE_MASS",
    "NEGLIGIBLE_INERTIA",
]
