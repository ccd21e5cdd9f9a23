"""URDF parsing into plain records (the standard library's XML parser).

Only what the kinematics, dynamics checks and collision criteria need is kept:
links with inertia and collision shapes, joints with origin, axis and limits. Mesh
filenames (``package://``, ``file://``, relative) are resolved to absolute paths when the
file is read (:mod:`actionframes.model.packages`). Errors name the file and the element at fault.

What Pinocchio builds, this builds. Refused (a :class:`~actionframes.errors.URDFError`),
because the results would be wrong or undefined: malformed XML, a non-finite number, a
negative mass, a non-symmetric tensor, a joint without limits or axis, a missing or unreadable
collision mesh. Loaded with a :class:`~actionframes.errors.LoadWarning` instead (collected on
:attr:`URDFModel.warnings`): an unphysical inertia (a negative or triangle-violating
principal moment: kept as written, as Pinocchio keeps it; the kinematics and the COM do not
depend on it and the simulation gives such links the inertia of their collision geometry),
a missing visual mesh (left out: visuals do not enter any result).
"""

from __future__ import annotations

import math
import warnings
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from actionframes.errors import LoadWarning, ParameterError, URDFError
from actionframes.model.capsules import merge_capsules
from actionframes.model.geometry import Box, Capsule, Collision, Cylinder, Mesh, Sphere
from actionframes.model.packages import package_folders, resolve_uri
from actionframes.spatial import rpy_to_matrix

JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating")
#: Relative slack of the inertia checks: exported tensors are printed with ~6 digits.
INERTIA_TOLERANCE = 1e-6
#: Links lighter than this [kg] are placeholders (Go1's, ANYmal's 1e-6 kg base): their
#: inertia is irrelevant, so the triangle inequality is not asked of it.
PLACEHOLDER_MASS = 1e-3


@dataclass(frozen=True)
class Inertial:
    """Mass properties of a link.

    Attributes:
        mass: [kg].
        com: centre of mass in the link frame [m], (3,).
        inertia: inertia tensor about the COM, in the link frame's axes [kg m²], (3, 3).
    """

    mass: float = 0.0
    com: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    inertia: NDArray[np.float64] = field(default_factory=lambda: np.zeros((3, 3)))


@dataclass(frozen=True)
class LinkSpec:
    """A URDF link: name, mass properties and collision shapes (link frame)."""

    name: str
    inertial: Inertial
    collisions: tuple[Collision, ...] = ()


@dataclass(frozen=True)
class JointSpec:
    """A URDF joint.

    Attributes:
        name, type, parent, child: as in the file; type is one of JOINT_TYPES.
        R, p: the joint origin, parent link frame → joint frame, (3, 3) and (3,) [m].
        axis: unit axis in the joint frame, (3,).
        lower, upper: position limits [rad or m] (±inf for continuous and floating).
        velocity: speed limit [rad/s or m/s] (inf when not given).
        effort: force/torque limit [N·m or N] (inf when not given).
        mimic: the joint this one mimics (``<mimic joint=...>``), None for none; the loader
            makes a mimic joint an independent dof (as Pinocchio does by default).
    """

    name: str
    type: str
    parent: str
    child: str
    R: NDArray[np.float64]
    p: NDArray[np.float64]
    axis: NDArray[np.float64]
    lower: float = -math.inf
    upper: float = math.inf
    velocity: float = math.inf
    effort: float = math.inf
    mimic: str | None = None


@dataclass(frozen=True)
class URDFModel:
    """A parsed URDF: links and joints in file order, its path, and the package folders
    its ``package://`` URIs were resolved with."""

    name: str
    links: tuple[LinkSpec, ...]
    joints: tuple[JointSpec, ...]
    path: Path | None = None
    package_dirs: tuple[Path, ...] = ()
    #: what was loaded other than as written (each also issued once with ``warnings.warn``).
    warnings: tuple[LoadWarning, ...] = ()


def check_inertial(mass: float, inertia: NDArray[np.float64], where: str) -> None:
    """Refuse unphysical mass properties (:func:`inertia_problem`, its findings as errors).

    Raises:
        URDFError: naming ``where`` and the offending quantity.
    """
    problem = inertia_problem(mass, inertia, where)
    if problem is not None:
        raise URDFError(f"{where}: {problem}")


def inertia_problem(mass: float, inertia: NDArray[np.float64], where: str) -> str | None:
    """What is unphysical about a link's mass properties, or None.

    The mass must be finite and ≥ 0, the tensor 3 × 3, finite and symmetric (else an
    error: nothing meaningful can be made of it). Its principal moments should be
    non-negative and obey the triangle inequality (each at most the sum of the other two),
    within :data:`INERTIA_TOLERANCE` of the largest (plus 1e-12 kg m² of rounding noise);
    a tensor that does not is described in the returned text (no rigid body has it, but the
    kinematics does not need it). Semi-definite tensors are accepted: point masses and thin
    rods are the limits real descriptions use for sensor frames and dummy links; links
    under :data:`PLACEHOLDER_MASS` are not asked the triangle inequality.

    Raises:
        URDFError: a non-finite or negative mass, a non-finite or non-symmetric tensor;
            naming ``where`` and the offending quantity.
    """
    if not math.isfinite(mass) or mass < 0:
        raise URDFError(f"{where}: mass must be a finite number >= 0, got {mass}")
    I = np.asarray(inertia, dtype=float)
    if I.shape != (3, 3) or not np.all(np.isfinite(I)):
        raise URDFError(f"{where}: the inertia tensor must be 3 x 3 finite numbers, got {I.tolist()}")
    scale = float(np.max(np.abs(I))) if I.size else 0.0
    if scale == 0.0:
        return None
    if not np.allclose(I, I.T, rtol=0.0, atol=INERTIA_TOLERANCE * scale):
        raise URDFError(f"{where}: the inertia tensor is not symmetric: {I.tolist()}")
    moments = np.linalg.eigvalsh(0.5 * (I + I.T))
    tol = INERTIA_TOLERANCE * scale + 1e-12  # absolute part: rounding noise (icub's head has ±2e-35)
    if moments[0] < -tol:
        return f"the inertia tensor has a negative principal moment: {moments.tolist()} kg m²"
    a, b, c = moments
    # the largest against the two others is the only inequality that can fail
    if c > a + b + tol and mass >= PLACEHOLDER_MASS:
        return (
            f"the principal moments {moments.tolist()} kg m² violate the triangle inequality "
            f"({c:g} > {a:g} + {b:g}): no rigid body has them"
        )
    return None


#: What is done with an unphysical inertia (the text of its LoadWarning).
INERTIA_KEPT = (
    "kept as written for the kinematics and the COM (as Pinocchio does); the simulation gives the "
    'link the inertia of its collision geometry ([simulation] inertia = "repair")'
)


def issue(warning: LoadWarning, sink: list[LoadWarning]) -> None:
    """Collect a load warning and issue it once with :func:`warnings.warn`."""
    sink.append(warning)
    warnings.warn(warning, stacklevel=3)


def _floats(text: str | None, n: int, where: str, default: tuple[float, ...]) -> NDArray[np.float64]:
    if text is None:
        return np.array(default, dtype=float)
    try:
        values = [float(v) for v in text.split()]
    except ValueError as exc:
        raise URDFError(f"{where}: expected {n} numbers, got {text!r}") from exc
    if len(values) != n or not all(math.isfinite(v) for v in values):
        raise URDFError(f"{where}: expected {n} finite numbers, got {text!r}")
    return np.array(values, dtype=float)


def _number(el: ET.Element, key: str, where: str, default: float | None = None) -> float:
    text = el.get(key)
    if text is None:
        if default is None:
            raise URDFError(f"{where}: missing attribute {key!r}")
        return default
    try:
        value = float(text)
    except ValueError as exc:
        raise URDFError(f"{where}: attribute {key!r} must be a number, got {text!r}") from exc
    if not math.isfinite(value):
        raise URDFError(f"{where}: attribute {key!r} must be a finite number, got {text!r}")
    return value


def _origin(el: ET.Element | None, where: str) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    if el is None:
        return np.eye(3), np.zeros(3)
    p = _floats(el.get("xyz"), 3, f"{where} <origin xyz>", (0.0, 0.0, 0.0))
    rpy = _floats(el.get("rpy"), 3, f"{where} <origin rpy>", (0.0, 0.0, 0.0))
    return rpy_to_matrix(rpy), p


@dataclass(frozen=True)
class _Context:
    """Where a URDF came from: its name for messages, and how to find its mesh files."""

    source: str
    path: Path | None
    package_dirs: tuple[Path, ...]
    warnings: list[LoadWarning] = field(default_factory=list)


def _geometry(el: ET.Element, where: str, ctx: _Context):
    try:
        return _shape(el, where, ctx)
    except ParameterError as exc:  # the shapes' own size checks: name the file and the link too
        raise URDFError(f"{where}: {exc}") from exc


def _shape(el: ET.Element, where: str, ctx: _Context):
    geom = el.find("geometry")
    if geom is None or len(geom) == 0:
        raise URDFError(f"{where}: <geometry> is missing or empty")
    g = geom[0]
    if g.tag == "box":
        return Box(tuple(_floats(g.get("size"), 3, f"{where} <box size>", ())))
    if g.tag == "sphere":
        return Sphere(_number(g, "radius", f"{where} <sphere>"))
    if g.tag == "cylinder":
        return Cylinder(_number(g, "radius", f"{where} <cylinder>"), _number(g, "length", f"{where} <cylinder>"))
    if g.tag == "capsule":
        return Capsule(_number(g, "radius", f"{where} <capsule>"), _number(g, "length", f"{where} <capsule>"))
    if g.tag == "mesh":
        filename = g.get("filename")
        if not filename:
            raise URDFError(f"{where} <mesh>: missing attribute 'filename'")
        sx, sy, sz = (float(v) for v in _floats(g.get("scale"), 3, f"{where} <mesh scale>", (1.0, 1.0, 1.0)))
        scale = (sx, sy, sz)
        if 0.0 in scale:
            raise URDFError(f"{where} <mesh scale>: a zero factor flattens the mesh, got {g.get('scale')!r}")
        resolved = resolve_uri(
            filename,
            urdf_path=ctx.path,
            package_dirs=ctx.package_dirs,
            what=f"{where.split(': ', 1)[-1]} <mesh filename>",
        )
        return Mesh(str(resolved), scale)
    raise URDFError(f"{where}: unknown geometry <{g.tag}> (valid: box, sphere, cylinder, capsule, mesh)")


def _link(el: ET.Element, ctx: _Context) -> LinkSpec:
    source = ctx.source
    name = el.get("name")
    if not name:
        raise URDFError(f"{source}: a <link> has no name")
    where = f"{source}: link {name!r}"
    inertial = Inertial()
    iel = el.find("inertial")
    if iel is not None:
        R, p = _origin(iel.find("origin"), f"{where} <inertial>")
        mel = iel.find("mass")
        mass = 0.0 if mel is None else _number(mel, "value", f"{where} <mass>")
        if mass < 0:
            raise URDFError(f"{where} <mass>: negative mass {mass}")
        I = np.zeros((3, 3))
        ine = iel.find("inertia")
        if ine is not None:
            ixx, ixy, ixz, iyy, iyz, izz = (
                _number(ine, k, f"{where} <inertia>", 0.0) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
            )
            I = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        problem = inertia_problem(mass, I, f"{where} <inertia>")
        if problem is not None:
            issue(LoadWarning(source, f"link {name!r}", f"{problem}; {INERTIA_KEPT}"), ctx.warnings)
        inertial = Inertial(mass, p, R @ I @ R.T)  # tensor re-expressed in the link axes
    collisions = []
    for k, cel in enumerate(el.findall("collision")):
        cwhere = f"{where} <collision #{k}>"
        R, p = _origin(cel.find("origin"), cwhere)
        collisions.append(Collision(_geometry(cel, cwhere, ctx), R, p))
    for k, vel in enumerate(el.findall("visual")):
        # visuals are not kept, but PyBullet refuses a URDF whose visual mesh is missing: find it now
        mel = vel.find("geometry/mesh")
        filename = None if mel is None else mel.get("filename")
        if filename:
            try:
                resolve_uri(
                    filename, urdf_path=ctx.path, package_dirs=ctx.package_dirs, what=f"<visual #{k}> <mesh filename>"
                )
            except URDFError as exc:
                reason = str(exc).removeprefix(f"{source}: ")
                issue(
                    LoadWarning(
                        source,
                        f"link {name!r}",
                        f"{reason}; the visual is left out (the physics copy drops it; visuals enter no result)",
                    ),
                    ctx.warnings,
                )
    return LinkSpec(name, inertial, merge_capsules(collisions))  # standard-URDF capsules back to one shape


def _joint(el: ET.Element, source: str) -> JointSpec:
    name = el.get("name")
    if not name:
        raise URDFError(f"{source}: a <joint> has no name")
    where = f"{source}: joint {name!r}"
    jtype = el.get("type")
    if jtype not in JOINT_TYPES:
        raise URDFError(f"{where}: unsupported type {jtype!r} (valid: {', '.join(JOINT_TYPES)})")
    parent, child = el.find("parent"), el.find("child")
    if parent is None or not parent.get("link"):
        raise URDFError(f"{where}: missing <parent link=...>")
    if child is None or not child.get("link"):
        raise URDFError(f"{where}: missing <child link=...>")
    R, p = _origin(el.find("origin"), where)
    axis_el = el.find("axis")
    axis = _floats(axis_el.get("xyz") if axis_el is not None else None, 3, f"{where} <axis>", (1.0, 0.0, 0.0))
    norm = np.linalg.norm(axis)
    if jtype in ("revolute", "continuous", "prismatic") and norm < 1e-12:
        raise URDFError(f"{where}: <axis> has zero length")
    axis = axis / norm if norm > 0 else axis
    lower, upper, velocity, effort = -math.inf, math.inf, math.inf, math.inf
    lim = el.find("limit")
    if lim is not None:
        velocity = _number(lim, "velocity", f"{where} <limit>", math.inf)
        effort = _number(lim, "effort", f"{where} <limit>", math.inf)
        for key, value in (("velocity", velocity), ("effort", effort)):
            if value < 0:
                raise URDFError(f"{where} <limit>: attribute {key!r} must be >= 0, got {value:g}")
        if jtype in ("revolute", "prismatic"):
            lower = _number(lim, "lower", f"{where} <limit>", 0.0)
            upper = _number(lim, "upper", f"{where} <limit>", 0.0)
    elif jtype in ("revolute", "prismatic"):
        raise URDFError(f"{where}: a {jtype} joint needs a <limit> element")
    if lower > upper:
        raise URDFError(f"{where}: <limit> lower {lower} exceeds upper {upper}")
    mimic = el.find("mimic")
    return JointSpec(
        name,
        jtype,
        parent.get("link", ""),
        child.get("link", ""),
        R,
        p,
        axis,
        lower,
        upper,
        velocity,
        effort,
        None if mimic is None else mimic.get("joint"),
    )


def parse_urdf(source: str | Path, *, package_dirs: Sequence[str | Path] = ()) -> URDFModel:
    """Parse a URDF file; its mesh filenames become absolute paths.

    Args:
        source: path of the file.
        package_dirs: folders searched first for ``package://`` packages (see
            :func:`actionframes.model.packages.resolve_uri` for the rest of the search).

    Raises:
        URDFError: the file is missing or malformed, a number is not finite, a mass is
            negative, a collision mesh file cannot be found; the message names the file and
            element. An unphysical inertia or a missing visual mesh is a
            :class:`~actionframes.errors.LoadWarning` (see :attr:`URDFModel.warnings`).
    """
    path = Path(source)
    root = read_xml(path, "URDF")
    return _parse_root(root, _Context(str(path), path, package_folders(package_dirs)))


def read_xml(path: Path, kind: str) -> ET.Element:
    """The root element of a robot description file (``kind``: "URDF", "SRDF").

    Raises:
        URDFError: the file is missing or not well-formed XML; the message names it.
    """
    if not path.is_file():
        raise URDFError(f"{path}: {kind} file not found")
    try:
        return ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise URDFError(f"{path}: malformed XML ({exc})") from exc


def parse_urdf_string(text: str, source: str = "<string>", *, package_dirs: Sequence[str | Path] = ()) -> URDFModel:
    """Parse URDF text; ``source`` names it in error messages (relative mesh paths are
    relative to the working directory)."""
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise URDFError(f"{source}: malformed XML ({exc})") from exc
    return _parse_root(root, _Context(source, None, package_folders(package_dirs)))


def _parse_root(root: ET.Element, ctx: _Context) -> URDFModel:
    source, path = ctx.source, ctx.path
    if root.tag != "robot":
        raise URDFError(f"{source}: the root element is <{root.tag}>, expected <robot>")
    links = tuple(_link(el, ctx) for el in root.findall("link"))
    joints = tuple(_joint(el, source) for el in root.findall("joint"))
    if not links:
        raise URDFError(
            f"{source}: no <link> elements: the file describes no robot (xacro writes such a file for "
            "a file of macros that calls none)"
        )
    for kind, names in (("link", [link.name for link in links]), ("joint", [j.name for j in joints])):
        seen: set[str] = set()
        for name in names:
            if name in seen:
                raise URDFError(f"{source}: {kind} {name!r} is defined twice")
            seen.add(name)
    return URDFModel(
        root.get("name", path.stem if path else "robot"), links, joints, path, ctx.package_dirs, tuple(ctx.warnings)
    )


__all__ = [
    "Inertial",
    "LinkSpec",
    "JointSpec",
    "URDFModel",
    "parse_urdf",
    "parse_urdf_string",
    "check_inertial",
    "inertia_problem",
    "read_xml",
    "INERTIA_KEPT",
    "JOINT_TYPES",
    "INERTIA_TOLERANCE",
    "PLACEHOLDER_MASS",
]
