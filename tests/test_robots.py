"""The shipped robot registry and its URDF files (checked with PyBullet, DIRECT mode)."""

from __future__ import annotations

import dataclasses
import math
import xml.etree.ElementTree as ET

import numpy as np
import pybullet as pb
import pytest

from actionframes import robots
from actionframes.errors import UnknownNameError
from actionframes.robots import humanoid_urdf

# joint → (axis, child link), left side; the right side has the same with r_.
HUMANOID_SIDE_JOINTS = {
    "hip_yaw": ("z", "hip_yaw_link"),
    "hip_roll": ("x", "hip_roll_link"),
    "hip_pitch": ("y", "thigh"),
    "knee": ("y", "shank"),
    "ankle_pitch": ("y", "ankle_link"),
    "ankle_roll": ("x", "foot"),
    "shoulder_pitch": ("y", "shoulder_pitch_link"),
    "shoulder_roll": ("x", "shoulder_roll_link"),
    "shoulder_yaw": ("z", "upper_arm"),
    "elbow": ("y", "forearm"),
    "wrist_yaw": ("z", "wrist_yaw_link"),
    "wrist_pitch": ("y", "wrist_pitch_link"),
    "wrist_roll": ("x", "hand"),
}
HUMANOID_JOINTS = {
    **{f"{side}_{joint}": (axis, f"{side}_{link}")
       for side in "lr" for joint, (axis, link) in HUMANOID_SIDE_JOINTS.items()},
    "head_pan": ("z", "neck_pan_link"),
    "head_roll": ("x", "neck_roll_link"),
    "head_tilt": ("y", "head"),
}  # fmt: skip
HUMANOID_FRAMES = {"l_sole", "r_sole", "l_hand_tip", "r_hand_tip"}
AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


@pytest.fixture(scope="module")
def client():
    cid = pb.connect(pb.DIRECT)
    yield cid
    pb.disconnect(cid)


def load(client: int, name: str, at_home: bool = True) -> int:
    """Load a registered robot at its base pose, joints at home (or at zero)."""
    robot = robots.get(name)
    body = pb.loadURDF(
        str(robot.urdf),
        robot.base_pose.xyz,
        pb.getQuaternionFromEuler(robot.base_pose.rpy),
        useFixedBase=not robot.floating_base,
        flags=pb.URDF_USE_INERTIA_FROM_FILE,
        physicsClientId=client,
    )
    if at_home:
        for j, info in joint_infos(client, body).items():
            if info[1].decode() in robot.home:
                pb.resetJointState(body, j, robot.home[info[1].decode()], physicsClientId=client)
    return body


def joint_infos(client: int, body: int) -> dict[int, tuple]:
    return {
        j: pb.getJointInfo(body, j, physicsClientId=client)
        for j in range(pb.getNumJoints(body, physicsClientId=client))
    }


def link_index(client: int, body: int, link: str) -> int:
    for j, info in joint_infos(client, body).items():
        if info[12].decode() == link:
            return j
    raise AssertionError(f"no link {link!r}")


def link_frame(client: int, body: int, link: int) -> tuple[np.ndarray, np.ndarray]:
    """World position (3,) [m] and rotation (3, 3) of a URDF link frame, in float64.

    getLinkState's link frame ([4], [5]) is only float32-precise, so rebuild it from the
    COM frame ([0], [1]) and the link's inertial offset ([2], [3]), in numpy, since
    pb.multiplyTransforms rounds to float32 too. Link -1 is the base.
    """
    if link == -1:
        com_position, com_orientation = pb.getBasePositionAndOrientation(body, physicsClientId=client)
        inertial_position, inertial_orientation = pb.getDynamicsInfo(body, -1, physicsClientId=client)[3:5]
    else:
        state = pb.getLinkState(body, link, computeForwardKinematics=True, physicsClientId=client)
        com_position, com_orientation, inertial_position, inertial_orientation = state[:4]
    com_rotation = rotation_matrix(com_orientation)
    rotation = com_rotation @ rotation_matrix(inertial_orientation).T
    position = np.array(com_position) - rotation @ np.array(inertial_position)
    return position, rotation


def rotation_matrix(quaternion) -> np.ndarray:
    """(3, 3) rotation of a unit quaternion (x, y, z, w), in float64."""
    x, y, z, w = quaternion
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])  # fmt: skip


# --- The registry --------------------------------------------------------------------------
def test_names_are_sorted_and_complete():
    assert robots.names() == sorted(["humanoid", "planar_arm", "kuka_iiwa", "franka_panda"])


def test_unknown_robot_names_the_valid_ones():
    with pytest.raises(UnknownNameError) as error:
        robots.get("humaniod")
    assert error.value.kind == "robot"
    assert "'humanoid'" in str(error.value)
    assert error.value.choices == robots.names()


def test_records_are_frozen_and_home_is_read_only():
    robot = robots.get("humanoid")
    with pytest.raises(dataclasses.FrozenInstanceError):
        robot.name = "other"  # type: ignore[misc]
    with pytest.raises(TypeError):
        robot.home["l_knee"] = 1.0  # type: ignore[index]


def test_all_names_resolve():
    for name in robots.__all__:
        assert hasattr(robots, name), name


@pytest.mark.parametrize("name", robots.names())
def test_urdf_exists_loads_and_home_is_complete_and_in_range(client, name):
    robot = robots.get(name)
    assert robot.urdf.is_absolute() and robot.urdf.is_file(), robot.urdf
    assert robot.description
    body = load(client, name)
    movable = {
        info[1].decode(): (info[8], info[9]) for info in joint_infos(client, body).values() if info[2] != pb.JOINT_FIXED
    }
    assert set(robot.home) == set(movable)
    for joint, q in robot.home.items():
        lower, upper = movable[joint]
        assert lower <= q <= upper, f"{joint}: home {q} outside [{lower}, {upper}]"


# --- The humanoid --------------------------------------------------------------------------
def test_committed_humanoid_urdf_matches_its_generator():
    committed = humanoid_urdf.URDF_PATH.read_text(encoding="utf-8")
    assert committed == humanoid_urdf.urdf_text(), (
        "robots/humanoid.urdf is stale: edit robots/humanoid_urdf.py and run it"
    )


def test_humanoid_has_exactly_the_named_joints_axes_and_links(client):
    body = load(client, "humanoid")
    revolute, fixed = {}, set()
    for info in joint_infos(client, body).values():
        if info[2] == pb.JOINT_REVOLUTE:
            revolute[info[1].decode()] = (tuple(info[13]), info[12].decode())
        else:
            assert info[2] == pb.JOINT_FIXED, info[1]
            fixed.add(info[12].decode())
            assert pb.getDynamicsInfo(body, info[0], physicsClientId=client)[0] == 0.0
    expected = {joint: (AXES[axis], link) for joint, (axis, link) in HUMANOID_JOINTS.items()}
    assert len(revolute) == 29
    assert revolute == expected
    assert fixed == HUMANOID_FRAMES
    assert pb.getBodyInfo(body, physicsClientId=client)[0].decode() == "upper_body"


def test_humanoid_ranges_and_sign_conventions():
    root = ET.parse(robots.get("humanoid").urdf).getroot()
    limits = {
        joint.get("name"): (float(joint.find("limit").get("lower")),
                            float(joint.find("limit").get("upper")))
        for joint in root.iter("joint") if joint.get("type") == "revolute"
    }  # fmt: skip
    degrees = {name: tuple(round(math.degrees(v)) for v in lim) for name, lim in limits.items()}
    for side in "lr":
        assert degrees[f"{side}_hip_pitch"] == (-100, 100)
        assert degrees[f"{side}_knee"] == (0, 130)
        assert degrees[f"{side}_ankle_pitch"] == (-30, 30)
        assert degrees[f"{side}_ankle_roll"] == (-20, 20)
        assert degrees[f"{side}_shoulder_pitch"] == (-120, 180)
        assert degrees[f"{side}_elbow"] == (-120, 0)
    assert degrees["head_pan"] == (-90, 90)
    assert degrees["head_roll"] == (-30, 30)
    assert degrees["head_tilt"] == (-30, 30)
    # Same axes on both sides: ranges about x and z are mirrored.
    lower, upper = limits["l_shoulder_roll"]
    assert limits["r_shoulder_roll"] == (-upper, -lower)
    efforts = {j.get("name"): float(j.find("limit").get("effort")) for j in root.iter("joint")
               if j.get("type") == "revolute"}  # fmt: skip
    assert min(efforts["l_knee"], efforts["r_knee"]) >= 15.0


def test_humanoid_total_mass_and_height(client):
    body = load(client, "humanoid")
    masses = [pb.getDynamicsInfo(body, j, physicsClientId=client)[0]
              for j in [-1, *joint_infos(client, body)]]  # fmt: skip
    assert 45.0 <= sum(masses) <= 55.0
    # Intermediate links of multi-axis joints keep a small mass for PyBullet.
    for j, info in joint_infos(client, body).items():
        if info[2] == pb.JOINT_REVOLUTE:
            assert masses[j + 1] >= 0.05, info[12]
    aabb_min, aabb_max = np.inf, -np.inf
    for j in [-1, *joint_infos(client, body)]:
        low, high = pb.getAABB(body, j, physicsClientId=client)
        aabb_min, aabb_max = min(aabb_min, low[2]), max(aabb_max, high[2])
    assert 1.2 <= aabb_max - aabb_min <= 1.4  # standing at home, knees bent


def test_humanoid_soles_lie_flat_on_the_floor_at_home(client):
    robot = robots.get("humanoid")
    assert np.allclose(robot.base_pose.rpy, 0.0, atol=1e-12)  # the upper body is upright
    body = load(client, "humanoid")
    for sole in ("l_sole", "r_sole"):
        position, rotation = link_frame(client, body, link_index(client, body, sole))
        assert position[2] == pytest.approx(0.0, abs=1e-6), sole
        assert np.allclose(rotation, np.eye(3), atol=1e-6), sole  # level, x forward
    left = link_frame(client, body, link_index(client, body, "l_sole"))[0]
    right = link_frame(client, body, link_index(client, body, "r_sole"))[0]
    assert left[1] - right[1] == pytest.approx(2 * humanoid_urdf.HIP_Y, abs=1e-9)
    assert left[0] == pytest.approx(right[0], abs=1e-9)


def test_humanoid_sole_is_the_bottom_centre_of_the_foot_box(client):
    body = load(client, "humanoid", at_home=False)
    foot = link_index(client, body, "l_foot")
    position, _ = link_frame(client, body, link_index(client, body, "l_sole"))
    low, high = pb.getAABB(body, foot, physicsClientId=client)
    margin = 0.02  # PyBullet pads AABBs by its collision margin
    assert position[2] == pytest.approx(low[2], abs=margin)
    assert position[:2] == pytest.approx((np.array(low[:2]) + high[:2]) / 2, abs=1e-3)
    size = np.array(high) - low
    assert size[:2] == pytest.approx(humanoid_urdf.FOOT_SIZE[:2], abs=margin)


def test_humanoid_hand_tip_points_along_the_hand_away_from_the_wrist(client):
    body = load(client, "humanoid", at_home=False)  # arms hang straight down
    for side in "lr":
        wrist, _ = link_frame(client, body, link_index(client, body, f"{side}_hand"))
        tip, rotation = link_frame(client, body, link_index(client, body, f"{side}_hand_tip"))
        assert tip - wrist == pytest.approx([0.0, 0.0, -humanoid_urdf.HAND], abs=1e-9)
        assert rotation[:, 0] == pytest.approx([0.0, 0.0, -1.0], abs=1e-9)


def test_humanoid_head_frame_looks_straight_ahead_from_the_eyes(client):
    body = load(client, "humanoid", at_home=False)
    eyes, rotation = link_frame(client, body, link_index(client, body, "head"))
    assert np.allclose(rotation, np.eye(3), atol=1e-9)  # x along the gaze
    low, high = pb.getAABB(body, link_index(client, body, "head"), physicsClientId=client)
    centre = (np.array(low) + high) / 2
    # On the front of the head sphere, at its centre height.
    assert eyes[0] - centre[0] == pytest.approx(humanoid_urdf.HEAD_RADIUS, abs=1e-3)
    assert eyes[1:] == pytest.approx(centre[1:], abs=1e-3)


def joint_index(client: int, body: int, joint: str) -> int:
    for j, info in joint_infos(client, body).items():
        if info[1].decode() == joint:
            return j
    raise AssertionError(f"no joint {joint!r}")


@pytest.mark.parametrize(
    ("joint", "angle", "moved_link", "forward"),
    [
        ("l_knee", 0.5, "l_ankle_link", False),  # flexion: the shank goes backward
        ("r_knee", 0.5, "r_ankle_link", False),
        ("l_elbow", -0.5, "l_hand", True),  # flexion: the forearm comes forward
        ("r_elbow", -0.5, "r_hand", True),
        ("l_shoulder_pitch", -0.5, "l_hand", True),  # negative pitch lifts the arm forward
        ("r_shoulder_pitch", -0.5, "r_hand", True),
        ("l_hip_pitch", -0.5, "l_foot", True),  # negative pitch swings the leg forward
    ],
)
def test_humanoid_sign_conventions(client, joint, angle, moved_link, forward):
    body = load(client, "humanoid", at_home=False)
    link = link_index(client, body, moved_link)
    before, _ = link_frame(client, body, link)
    pb.resetJointState(body, joint_index(client, body, joint), angle, physicsClientId=client)
    after, _ = link_frame(client, body, link)
    assert (after[0] - before[0] > 0.05) if forward else (after[0] - before[0] < -0.05)


def _inertials(urdf):
    for link in ET.parse(urdf).getroot().iter("link"):
        inertial = link.find("inertial")
        if inertial is None:
            yield link.get("name"), None, None
            continue
        element = inertial.find("inertia")
        i = {k: float(element.get(k)) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
        tensor = np.array([[i["ixx"], i["ixy"], i["ixz"]],
                           [i["ixy"], i["iyy"], i["iyz"]],
                           [i["ixz"], i["iyz"], i["izz"]]])  # fmt: skip
        yield link.get("name"), float(inertial.find("mass").get("value")), tensor


@pytest.mark.parametrize("name", ["humanoid", "planar_arm"])
def test_shipped_inertias_are_physical(name):
    for link, mass, tensor in _inertials(robots.get(name).urdf):
        assert mass is not None, f"{link}: no <inertial> (PyBullet would assume 1 kg)"
        if mass == 0.0:
            assert not tensor.any(), link
            continue
        moments = np.linalg.eigvalsh(tensor)
        assert moments.min() > 0.0, link
        # Principal moments of a real body satisfy the triangle inequality.
        assert moments[2] <= moments[0] + moments[1] + 1e-12, link


def test_humanoid_shapes_have_coloured_visuals_and_distinguish_sides():
    root = ET.parse(robots.get("humanoid").urdf).getroot()
    colours = {}
    for link in root.iter("link"):
        visuals, collisions = link.findall("visual"), link.findall("collision")
        assert len(visuals) >= len(collisions), link.get("name")
        for collision in collisions:
            assert collision.find("geometry")[0].tag in ("box", "cylinder", "sphere")
        for visual in visuals:
            colours.setdefault(link.get("name"), visual.find("material/color").get("rgba"))
    assert root.find("link[@name='l_thigh']/collision/geometry/cylinder") is not None
    assert root.find("link[@name='head']/collision/geometry/sphere") is not None
    assert root.find("link[@name='l_foot']/collision/geometry/box") is not None
    distinct = {colours[link] for link in ("l_thigh", "r_thigh", "head", "upper_body")}
    assert len(distinct) == 4


# --- The planar arm ------------------------------------------------------------------------
def test_planar_arm_tip_is_at_the_known_position(client):
    body = load(client, "planar_arm")
    q = np.array([robots.get("planar_arm").home[f"joint{i}"] for i in (1, 2, 3)])
    angles = np.cumsum(q)
    lengths = np.array([0.4, 0.3, 0.2])
    expected = [lengths @ np.cos(angles), lengths @ np.sin(angles), 0.0]
    tip, rotation = link_frame(client, body, link_index(client, body, "tip"))
    assert tip == pytest.approx(expected, abs=1e-9)
    assert math.atan2(rotation[1, 0], rotation[0, 0]) == pytest.approx(angles[-1], abs=1e-9)
    names = {info[1].decode(): info[12].decode() for info in joint_infos(client, body).values()}
    assert names == {"joint1": "link1", "joint2": "link2", "joint3": "link3", "tip_joint": "tip"}
    assert pb.getBodyInfo(body, physicsClientId=client)[0].decode() == "base"


# --- Placement: the humanoid's base pose is derived, not written down ---------------------
def test_humanoid_base_pose_is_derived_by_standing_placement():
    from actionframes.model.placement import lowest_point
    from actionframes.model.robot import Robot

    desc = robots.get("humanoid")
    crouched = {
        **desc.home,
        **{f"{s}_{j}": v for s in "lr" for j, v in (("hip_pitch", -0.5), ("knee", 1.0), ("ankle_pitch", -0.5))},
    }
    pose = robots._standing_base_pose(desc.urdf, crouched)  # the registry's own function, at another home
    robot = Robot.from_urdf(desc.urdf, floating_base=True, home=crouched, base_pose=(*pose.xyz, *pose.rpy))
    assert lowest_point(robot, robot.q_home).z == pytest.approx(0.0, abs=1e-12)
    assert pose.xyz[2] < desc.base_pose.xyz[2] - 0.05 and pose.rpy == (0.0, 0.0, 0.0)
