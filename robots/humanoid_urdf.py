"""Generate ``humanoid.urdf``: an ASIMO-like humanoid built from primitive shapes.

Edit this file, not the XML, then run ``python robots/humanoid_urdf.py`` (or
``python -m actionframes.robots.humanoid_urdf``) to rewrite ``humanoid.urdf`` next to it;
``tests/test_robots.py`` fails while the two disagree.

The robot is about 1.3 m tall and weighs about 48 kg (docs/design.md §10). Units: m, kg, rad, N·m,
rad/s. Frames: x forward, y left, z up. The root link ``upper_body`` (torso and pelvis) is
meant to float, so the file has no world link. At zero joint angles every link frame is
parallel to the ``upper_body`` frame: legs and arms hang straight down and the head looks
along +x. The ``upper_body`` origin is the pelvis centre, 0.10 m above the hip joints.

Chains (joint → child link; the axes of each multi-axis joint intersect in one point):

* legs: ``*_hip_yaw`` (z) → ``*_hip_yaw_link``, ``*_hip_roll`` (x) → ``*_hip_roll_link``,
  ``*_hip_pitch`` (y) → ``*_thigh``, ``*_knee`` (y) → ``*_shank``, ``*_ankle_pitch`` (y)
  → ``*_ankle_link``, ``*_ankle_roll`` (x) → ``*_foot``; fixed frame ``*_sole``.
* arms: ``*_shoulder_pitch`` (y), ``*_shoulder_roll`` (x), ``*_shoulder_yaw`` (z) →
  ``*_upper_arm``, ``*_elbow`` (y) → ``*_forearm``, ``*_wrist_yaw`` (z),
  ``*_wrist_pitch`` (y), ``*_wrist_roll`` (x) → ``*_hand``; fixed frame ``*_hand_tip``.
* head: ``head_pan`` (z) → ``neck_pan_link``, ``head_roll`` (x) → ``neck_roll_link``,
  ``head_tilt`` (y) → ``head``. The ``head`` frame sits at the midpoint between the eyes
  with x along the gaze, so the tilt axis passes through the eyes.

Named frames (fixed joints, massless links without geometry):

* ``l_sole``, ``r_sole``: centre of the foot box's bottom face, x forward, z up.
* ``l_hand_tip``, ``r_hand_tip``: the hand's tip, x pointing along the hand away from
  the wrist (so with the arm hanging, x points down and z forward).

Sign conventions. Both sides use the same axes (+x, +y, +z), so a joint about x or z has
mirrored ranges on the right side, and a mirrored motion has the opposite sign there:

* shoulder pitch: negative lifts the arm forward (−π/2 points it straight ahead),
  positive swings it backward. Range −120…180°.
* elbow: negative flexes (the hanging forearm comes forward and up). Range −120…0°.
* hip pitch: negative swings the leg forward. Knee: positive flexes (the shank goes
  backward). Ankle pitch: positive lowers the toes.
* roll joints (about +x): positive moves the left limb outward (to +y) and the right limb
  inward; positive head roll tips the head towards the right shoulder.
* yaw joints (about +z): positive turns to the left; positive head pan looks left.
* head tilt: positive looks down.

Inertias are those of solid primitives (box, capsule, sphere) about the shape's centroid;
the upper body combines its torso and pelvis boxes. Intermediate links of multi-axis
joints carry a small mass (0.1–0.2 kg) and inertia because PyBullet mis-handles massless
moving links. Every shape is standard URDF. Collision shapes are capsules for the limbs
(axis along the link's z), each written as a cylinder and a sphere centred on each end of
its axis (``actionframes`` reads the three back as one capsule), a sphere for the head and
boxes for torso, pelvis and feet; each has a matching ``<visual>``. Colours: left limbs red, right limbs blue, head
yellow with a dark visor showing the gaze, body light grey.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

URDF_PATH = Path(__file__).with_name("humanoid.urdf")

# --- Geometry [m] ---------------------------------------------------------------------
HIP_Y = 0.09  # lateral offset of each hip joint
HIP_Z = -0.10  # hip joints below the upper_body origin (pelvis centre)
THIGH = 0.27  # hip to knee
SHANK = 0.27  # knee to ankle
ANKLE_HEIGHT = 0.08  # ankle axes above the sole
FOOT_SIZE = (0.20, 0.12, 0.04)  # x × y × z
FOOT_FORWARD = 0.02  # foot centre ahead of the ankle axes: the COM stands over mid-foot

PELVIS_SIZE = (0.16, 0.24, 0.15)
PELVIS_CENTRE_Z = -0.025  # pelvis box spans z −0.10…0.05
TORSO_SIZE = (0.20, 0.26, 0.30)
TORSO_CENTRE_Z = 0.20  # torso box spans z 0.05…0.35

SHOULDER_Y = 0.18
SHOULDER_Z = 0.30
UPPER_ARM = 0.20  # shoulder to elbow
FOREARM = 0.19  # elbow to wrist
HAND = 0.10  # wrist to hand tip

NECK_Z = 0.35  # head_pan axis at the top of the torso
NECK = 0.06  # head_pan to head_roll
EYES_FROM_NECK_ROLL = (0.10, 0.0, 0.07)
HEAD_RADIUS = 0.10  # the eyes sit on the front of the head sphere

# --- Masses [kg]: 48.2 kg in total ---------------------------------------------------------
TORSO_MASS = 15.0
PELVIS_MASS = 7.0
HEAD_MASS = 3.0
NECK_MASS = 0.3
THIGH_MASS = 4.0
SHANK_MASS = 2.5
FOOT_MASS = 1.0
UPPER_ARM_MASS = 1.6
FOREARM_MASS = 1.0
HAND_MASS = 0.4
HIP_LINK_MASS = 0.2  # hip_yaw_link, hip_roll_link, ankle_link
SHOULDER_LINK_MASS = 0.1  # shoulder_pitch_link, shoulder_roll_link, neck_roll_link
WRIST_LINK_MASS = 0.05  # wrist_yaw_link, wrist_pitch_link
INTERMEDIATE_RADIUS = 0.03  # inertia of intermediate links: a solid sphere of this radius

# --- Colours (rgba) --------------------------------------------------------------------
BODY = ("body_grey", (0.85, 0.85, 0.88, 1.0))
PELVIS = ("pelvis_grey", (0.55, 0.55, 0.6, 1.0))
LEFT = ("left_red", (0.85, 0.25, 0.2, 1.0))
RIGHT = ("right_blue", (0.2, 0.4, 0.85, 1.0))
HEAD = ("head_yellow", (0.95, 0.75, 0.2, 1.0))
VISOR = ("visor_black", (0.1, 0.1, 0.12, 1.0))
NECK_COLOUR = ("neck_grey", (0.4, 0.4, 0.45, 1.0))

HAND_TIP_RPY = (0.0, math.pi / 2, 0.0)

Vec3 = tuple[float, float, float]
Colour = tuple[str, tuple[float, float, float, float]]  # material name, rgba
#: (joint, child link, xyz from the previous joint [m], axis, range [deg], effort, velocity)
ChainRow = tuple[str, str, Vec3, str, tuple[float, float], float, float]  # turns the frame's x onto the hand's −z


# --- Shapes with their solid inertia -------------------------------------------------------
@dataclass(frozen=True)
class Box:
    size: tuple[float, float, float]

    def inertia(self, mass: float) -> np.ndarray:
        x, y, z = self.size
        return mass / 12.0 * np.diag([y * y + z * z, x * x + z * z, x * x + y * y])

    def elements(self, xyz: Vec3) -> list[tuple[Vec3, ET.Element]]:
        return [(xyz, ET.Element("box", size=_vec(self.size)))]


@dataclass(frozen=True)
class Capsule:
    """Cylinder of ``length`` along z between two hemispheres of ``radius``."""

    radius: float
    length: float

    def inertia(self, mass: float) -> np.ndarray:
        """(3, 3) [kg·m²] about the centroid, solid, uniform density."""
        r, h = self.radius, self.length
        cylinder_volume = math.pi * r * r * h
        sphere_volume = 4.0 / 3.0 * math.pi * r**3
        m_cyl = mass * cylinder_volume / (cylinder_volume + sphere_volume)
        m_sph = mass - m_cyl  # both hemispheres together
        axial = m_cyl * r * r / 2.0 + m_sph * 2.0 * r * r / 5.0
        # Parallel axis through each hemisphere's centroid, 3r/8 beyond the cylinder's end.
        transverse = m_cyl * (r * r / 4.0 + h * h / 12.0) + m_sph * (
            2.0 * r * r / 5.0 + h * h / 4.0 + 3.0 * h * r / 8.0
        )
        return np.diag([transverse, transverse, axial])

    def elements(self, xyz: Vec3) -> list[tuple[Vec3, ET.Element]]:
        """Standard URDF has no capsule: a cylinder and a sphere centred on each end of its
        axis (``actionframes`` reads the three back as one capsule)."""
        x, y, z = xyz
        r = _num(self.radius)
        return [
            (xyz, ET.Element("cylinder", radius=r, length=_num(self.length))),
            ((x, y, z + self.length / 2.0), ET.Element("sphere", radius=r)),
            ((x, y, z - self.length / 2.0), ET.Element("sphere", radius=r)),
        ]


@dataclass(frozen=True)
class Sphere:
    radius: float

    def inertia(self, mass: float) -> np.ndarray:
        return np.eye(3) * 2.0 / 5.0 * mass * self.radius**2

    def elements(self, xyz: Vec3) -> list[tuple[Vec3, ET.Element]]:
        return [(xyz, ET.Element("sphere", radius=_num(self.radius)))]


Shape = Box | Capsule | Sphere


@dataclass(frozen=True)
class Solid:
    """A primitive body: its shape at ``xyz`` in the link frame, mass [kg] and colour."""

    shape: Shape
    mass: float
    xyz: tuple[float, float, float]
    colour: tuple[str, tuple[float, float, float, float]]
    collides: bool = True  # False: a visual-only marking


@dataclass(frozen=True)
class Link:
    name: str
    solids: tuple[Solid, ...] = ()
    point_mass: float = 0.0  # intermediate links: a small sphere's mass, no geometry


@dataclass(frozen=True)
class Joint:
    name: str
    parent: str
    child: str
    xyz: tuple[float, float, float]
    axis: str | None = None  # "x", "y", "z"; None for a fixed joint
    range_deg: tuple[float, float] = (0.0, 0.0)
    effort: float = 0.0  # [N·m]
    velocity: float = 0.0  # [rad/s]
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)


def capsule_between(z_start: float, z_end: float, radius: float, mass: float, colour: Colour) -> Solid:
    """A capsule along the link's z axis with its hemisphere centres at the two heights."""
    return Solid(Capsule(radius, abs(z_end - z_start)), mass, (0.0, 0.0, (z_start + z_end) / 2.0), colour)


def capsule_spanning(z_start: float, z_end: float, radius: float, mass: float, colour: Colour) -> Solid:
    """A capsule along the link's z axis whose surface just reaches the two heights."""
    return Solid(
        Capsule(radius, abs(z_end - z_start) - 2.0 * radius),
        mass,
        (0.0, 0.0, (z_start + z_end) / 2.0),
        colour,
    )


# --- The robot -----------------------------------------------------------------------------
def mirrored(range_deg: tuple[float, float], axis: str, side: str) -> tuple[float, float]:
    """The right side's range of a left-side joint: mirroring in the x–z plane negates
    rotations about x and z."""
    if side == "r" and axis in ("x", "z"):
        return (-range_deg[1], -range_deg[0])
    return range_deg


def serial_chain(side: str, parent: str, rows: Sequence[ChainRow]) -> list[Joint]:
    """Revolute joints in series: each row is (joint, child link, xyz from the previous
    joint [m], axis, left-side range [deg], effort [N·m], velocity [rad/s])."""
    joints = []
    for name, child, xyz, axis, range_deg, effort, velocity in rows:
        child = f"{side}_{child}"
        range_deg = mirrored(range_deg, axis, side)
        joint = Joint(f"{side}_{name}", parent, child, xyz, axis, range_deg, effort, velocity)
        joints.append(joint)
        parent = child
    return joints


def leg(side: str) -> tuple[list[Link], list[Joint]]:
    y = HIP_Y if side == "l" else -HIP_Y
    colour = LEFT if side == "l" else RIGHT
    p = f"{side}_"
    sole_z = -ANKLE_HEIGHT
    foot_centre = (FOOT_FORWARD, 0.0, sole_z + FOOT_SIZE[2] / 2.0)
    links = [
        Link(p + "hip_yaw_link", point_mass=HIP_LINK_MASS),
        Link(p + "hip_roll_link", point_mass=HIP_LINK_MASS),
        Link(p + "thigh", (capsule_between(0.0, -THIGH, 0.055, THIGH_MASS, colour),)),
        Link(p + "shank", (capsule_between(0.0, -SHANK, 0.045, SHANK_MASS, colour),)),
        Link(p + "ankle_link", point_mass=HIP_LINK_MASS),
        Link(p + "foot", (Solid(Box(FOOT_SIZE), FOOT_MASS, foot_centre, colour),)),
        Link(p + "sole"),
    ]
    origin = (0.0, 0.0, 0.0)
    joints = serial_chain(side, "upper_body", [
        ("hip_yaw", "hip_yaw_link", (0.0, y, HIP_Z), "z", (-45, 45), 60, 6),
        ("hip_roll", "hip_roll_link", origin, "x", (-25, 45), 120, 6),
        ("hip_pitch", "thigh", origin, "y", (-100, 100), 150, 8),
        ("knee", "shank", (0.0, 0.0, -THIGH), "y", (0, 130), 150, 8),
        ("ankle_pitch", "ankle_link", (0.0, 0.0, -SHANK), "y", (-30, 30), 100, 8),
        ("ankle_roll", "foot", origin, "x", (-20, 20), 60, 6),
    ])  # fmt: skip
    joints.append(Joint(p + "sole_joint", p + "foot", p + "sole", (FOOT_FORWARD, 0.0, sole_z)))
    return links, joints


def arm(side: str) -> tuple[list[Link], list[Joint]]:
    y = SHOULDER_Y if side == "l" else -SHOULDER_Y
    colour = LEFT if side == "l" else RIGHT
    p = f"{side}_"
    links = [
        Link(p + "shoulder_pitch_link", point_mass=SHOULDER_LINK_MASS),
        Link(p + "shoulder_roll_link", point_mass=SHOULDER_LINK_MASS),
        Link(p + "upper_arm", (capsule_between(0.0, -UPPER_ARM, 0.04, UPPER_ARM_MASS, colour),)),
        Link(p + "forearm", (capsule_between(0.0, -FOREARM, 0.035, FOREARM_MASS, colour),)),
        Link(p + "wrist_yaw_link", point_mass=WRIST_LINK_MASS),
        Link(p + "wrist_pitch_link", point_mass=WRIST_LINK_MASS),
        Link(p + "hand", (capsule_spanning(0.0, -HAND, 0.03, HAND_MASS, colour),)),
        Link(p + "hand_tip"),
    ]
    origin = (0.0, 0.0, 0.0)
    joints = serial_chain(side, "upper_body", [
        ("shoulder_pitch", "shoulder_pitch_link", (0.0, y, SHOULDER_Z), "y", (-120, 180), 40, 6),
        ("shoulder_roll", "shoulder_roll_link", origin, "x", (-20, 160), 40, 6),
        ("shoulder_yaw", "upper_arm", origin, "z", (-90, 90), 25, 6),
        ("elbow", "forearm", (0.0, 0.0, -UPPER_ARM), "y", (-120, 0), 25, 6),
        ("wrist_yaw", "wrist_yaw_link", (0.0, 0.0, -FOREARM), "z", (-90, 90), 8, 6),
        ("wrist_pitch", "wrist_pitch_link", origin, "y", (-60, 60), 8, 6),
        ("wrist_roll", "hand", origin, "x", (-30, 30), 8, 6),
    ])  # fmt: skip
    joints.append(Joint(p + "hand_tip_joint", p + "hand", p + "hand_tip", (0.0, 0.0, -HAND),
                        rpy=HAND_TIP_RPY))  # fmt: skip
    return links, joints


def head() -> tuple[list[Link], list[Joint]]:
    links = [
        Link("neck_pan_link", (capsule_between(0.0, NECK, 0.035, NECK_MASS, NECK_COLOUR),)),
        Link("neck_roll_link", point_mass=SHOULDER_LINK_MASS),
        Link(
            "head",
            (
                Solid(Sphere(HEAD_RADIUS), HEAD_MASS, (-HEAD_RADIUS, 0.0, 0.0), HEAD),
                # A dark visor makes the gaze visible in pictures; its front face lies in
                # the eyes' plane, so a camera at the head frame sees past it.
                Solid(Box((0.04, 0.14, 0.05)), 0.0, (-0.02, 0.0, 0.0), VISOR, collides=False),
            ),
        ),
    ]
    joints = [
        Joint("head_pan", "upper_body", "neck_pan_link", (0, 0, NECK_Z), "z", (-90, 90), 10, 4),
        Joint("head_roll", "neck_pan_link", "neck_roll_link", (0, 0, NECK), "x", (-30, 30), 10, 4),
        Joint("head_tilt", "neck_roll_link", "head", EYES_FROM_NECK_ROLL, "y", (-30, 30), 10, 4),
    ]
    return links, joints


def robot() -> tuple[list[Link], list[Joint]]:
    """All links (root first) and joints of the humanoid."""
    links = [
        Link(
            "upper_body",
            (
                Solid(Box(TORSO_SIZE), TORSO_MASS, (0.0, 0.0, TORSO_CENTRE_Z), BODY),
                Solid(Box(PELVIS_SIZE), PELVIS_MASS, (0.0, 0.0, PELVIS_CENTRE_Z), PELVIS),
            ),
        )
    ]
    joints: list[Joint] = []
    for part in (leg("l"), leg("r"), arm("l"), arm("r"), head()):
        links += part[0]
        joints += part[1]
    return links, joints


# --- XML -----------------------------------------------------------------------------------
def _num(x: float) -> str:
    text = f"{x:.12g}"  # enough for angles: rpy π/2 must turn axes onto axes to 1e-12
    return "0" if text == "-0" else text


def _vec(values: Iterable[float]) -> str:
    return " ".join(_num(v) for v in values)


def _origin(parent: ET.Element, xyz: Iterable[float], rpy: Iterable[float] = (0.0, 0.0, 0.0)) -> None:
    ET.SubElement(parent, "origin", xyz=_vec(xyz), rpy=_vec(rpy))


def _inertial(link: Link) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass [kg], centroid [m] (link frame) and inertia about the centroid [kg·m²]."""
    massive = [s for s in link.solids if s.mass > 0.0]
    if not massive:  # an intermediate link, or a named frame (mass 0)
        point = Sphere(INTERMEDIATE_RADIUS)
        return link.point_mass, np.zeros(3), point.inertia(link.point_mass)
    mass = float(sum(s.mass for s in massive))
    com = np.sum([s.mass * np.array(s.xyz) for s in massive], axis=0) / mass
    inertia = np.zeros((3, 3))
    for s in massive:
        d = np.array(s.xyz) - com  # parallel-axis theorem
        inertia += s.shape.inertia(s.mass) + s.mass * (d @ d * np.eye(3) - np.outer(d, d))
    return mass, com, inertia


def link_element(link: Link) -> ET.Element:
    element = ET.Element("link", name=link.name)
    # Always explicit: PyBullet gives a link without <inertial> a mass of 1 kg.
    mass, com, inertia = _inertial(link)
    inertial = ET.SubElement(element, "inertial")
    _origin(inertial, com)
    ET.SubElement(inertial, "mass", value=_num(mass))
    ET.SubElement(
        inertial,
        "inertia",
        {
            "ixx": _num(inertia[0, 0]), "ixy": _num(inertia[0, 1]), "ixz": _num(inertia[0, 2]),
            "iyy": _num(inertia[1, 1]), "iyz": _num(inertia[1, 2]), "izz": _num(inertia[2, 2]),
        },
    )  # fmt: skip
    for solid in link.solids:
        for xyz, geometry in solid.shape.elements(solid.xyz):
            visual = ET.SubElement(element, "visual")
            _origin(visual, xyz)
            ET.SubElement(visual, "geometry").append(geometry)
            colour_name, rgba = solid.colour
            ET.SubElement(ET.SubElement(visual, "material", name=colour_name), "color", rgba=_vec(rgba))
        if solid.collides:
            for xyz, geometry in solid.shape.elements(solid.xyz):
                collision = ET.SubElement(element, "collision")
                _origin(collision, xyz)
                ET.SubElement(collision, "geometry").append(geometry)
    return element


def joint_element(joint: Joint) -> ET.Element:
    kind = "fixed" if joint.axis is None else "revolute"
    element = ET.Element("joint", name=joint.name, type=kind)
    _origin(element, joint.xyz, joint.rpy)
    ET.SubElement(element, "parent", link=joint.parent)
    ET.SubElement(element, "child", link=joint.child)
    if joint.axis is not None:
        ET.SubElement(element, "axis", xyz=_vec(np.eye(3)["xyz".index(joint.axis)]))
        lower, upper = (math.radians(a) for a in joint.range_deg)
        ET.SubElement(
            element,
            "limit",
            lower=_num(lower),
            upper=_num(upper),
            effort=_num(joint.effort),
            velocity=_num(joint.velocity),
        )
    return element


def urdf_text() -> str:
    """The complete humanoid.urdf as a string (deterministic)."""
    links, joints = robot()
    root = ET.Element("robot", name="humanoid")
    root.append(ET.Comment(" Generated by humanoid_urdf.py: edit that file, not this one. "))
    children: dict[str, list[Joint]] = {j.parent: [] for j in joints}
    for j in joints:
        children[j.parent].append(j)
    by_name = {link.name: link for link in links}

    def emit(link_name: str) -> None:  # depth first: each joint next to its child link
        root.append(link_element(by_name[link_name]))
        for j in children.get(link_name, []):
            root.append(joint_element(j))
            emit(j.child)

    emit("upper_body")
    ET.indent(root, space="  ")
    return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def main() -> None:
    URDF_PATH.write_text(urdf_text(), encoding="utf-8")
    links, _ = robot()
    total = sum(_inertial(link)[0] for link in links)
    print(f"wrote {URDF_PATH} ({total:.2f} kg)")


if __name__ == "__main__":
    main()
