"""Standing placement: a floating robot's lowest collision point on z = 0, base level; known
answers on small robots, the G1 cross-checked in PyBullet, the shipped humanoid, scenarios."""

from __future__ import annotations

import numpy as np
import pybullet as pb
import pytest
import trimesh
from pybullet_model import PyBulletModel
from real_robots import G1_URDF, PACKAGE

from actionframes import ParameterError, Robot, load_robot, robots
from actionframes.model.geometry import Box, Cylinder, Mesh, Sphere
from actionframes.model.placement import lowest_point, standing_configuration
from actionframes.scenario import definition as scenario_mod
from actionframes.spatial import rpy_to_matrix

CYL_RPY = (0.3, 0.2, 0.1)  # a generic tilt: the rim's lowest point is none of the 16 rim samples
LEG = f"""<robot name="leg">
  <link name="pelvis"><inertial><mass value="5"/><inertia ixx="0.1" iyy="0.1" izz="0.1"/></inertial>
    <collision><geometry><box size="0.2 0.3 0.1"/></geometry></collision></link>
  <link name="shank"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01"/></inertial>
    <collision><origin xyz="0 0 -0.3"/><geometry><sphere radius="0.05"/></geometry></collision></link>
  <link name="stick"><collision><origin xyz="0.5 0 -0.55" rpy="{" ".join(map(str, CYL_RPY))}"/>
    <geometry><cylinder radius="0.04" length="0.3"/></geometry></collision></link>
  <joint name="knee" type="revolute"><parent link="pelvis"/><child link="shank"/><origin xyz="0 0 -0.5"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2"/></joint>
  <joint name="stick_mount" type="fixed"><parent link="pelvis"/><child link="stick"/></joint>
</robot>"""


@pytest.fixture
def leg(tmp_path):
    path = tmp_path / "leg.urdf"
    path.write_text(LEG)
    return path


def test_known_answer_sphere_foot(leg):
    for knee in (0.0, 0.5, -0.6):
        robot = Robot.from_urdf(leg, floating_base=True, home={"knee": knee})
        assert robot.placed_standing
        assert robot.q_home[:6].tolist()[:2] == [0.0, 0.0] and robot.q_home[3:6].tolist() == [0.0] * 3
        assert robot.q_home[2] == pytest.approx(0.5 + 0.3 * np.cos(knee) + 0.05, abs=1e-12)
        low = lowest_point(robot, robot.q_home)
        assert low.body == "shank" and low.z == pytest.approx(0.0, abs=1e-12)


def test_known_answer_tilted_cylinder_is_exact(leg):
    robot = Robot.from_urdf(leg, floating_base=True, home={"knee": 1.9})  # foot raised: the cylinder is lowest
    axis_z = rpy_to_matrix(CYL_RPY)[2, 2]
    bottom = 0.55 + 0.15 * abs(axis_z) + 0.04 * np.sqrt(1.0 - axis_z**2)  # cap centre, then the rim straight down
    assert lowest_point(robot, robot.q_home).body == "stick"
    assert robot.q_home[2] == pytest.approx(bottom, abs=1e-12)


def test_the_base_is_levelled_and_keeps_its_yaw_and_xy(leg):
    robot = Robot.from_urdf(leg, floating_base=True)
    q = robot.q_home.copy()
    q[:6] = [0.3, -0.2, 5.0, 0.4, -0.3, 1.1]
    stood = standing_configuration(robot, q)
    assert stood[[0, 1, 5]].tolist() == [0.3, -0.2, 1.1] and stood[[3, 4]].tolist() == [0.0, 0.0]
    assert lowest_point(robot, stood).z == pytest.approx(0.0, abs=1e-12)
    tilted = standing_configuration(robot, q, level=False)
    assert np.array_equal(tilted[3:6], q[3:6]) and lowest_point(robot, tilted).z == pytest.approx(0.0, abs=1e-12)


def test_an_explicit_base_pose_wins(leg):
    robot = Robot.from_urdf(leg, floating_base=True, base_pose=(0, 0, 2.0, 0, 0.1, 0))
    assert not robot.placed_standing and robot.q_home[2] == 2.0 and robot.q_home[4] == pytest.approx(0.1)
    robot = load_robot(G1_URDF, floating_base=True, base_pose=(0.1, 0, 1.0, 0, 0, 0))
    assert robot.q_home[:3].tolist() == [0.1, 0.0, 1.0]


def test_fixed_bases_and_shapeless_robots(leg, tmp_path):
    fixed = Robot.from_urdf(leg)
    assert not fixed.placed_standing
    with pytest.raises(ParameterError, match="robot 'leg' has a fixed base: standing placement needs a floating base"):
        standing_configuration(fixed, fixed.q_home)
    bare = tmp_path / "bare.urdf"
    bare.write_text("<robot name='bare'><link name='a'/></robot>")
    robot = Robot.from_urdf(bare, floating_base=True)  # nothing can touch the floor: the base stays put
    assert lowest_point(robot, robot.q_home) is None and robot.q_home.tolist() == [0.0] * 6


def pybullet_ready(tmp_path):
    """The G1 URDF with absolute mesh paths (PyBullet does not resolve package://)."""
    path = tmp_path / "g1.urdf"
    path.write_text(G1_URDF.read_text().replace("package://example-robot-data", str(PACKAGE)))
    return path


def lowest_in_pybullet(model: PyBulletModel, robot: Robot) -> dict[str, float]:
    """Per body, the lowest point of its collision geometry [m], from PyBullet's link frames and
    the raw mesh vertices (trimesh): independent of our kinematics and hulls."""
    out = {}
    for body in robot.bodies:
        zs = []
        for col in body.collisions:
            R_link, p_link = model.link_frame(body.name)
            R, c = R_link @ col.R, R_link @ col.p + p_link
            shape = col.shape
            if isinstance(shape, Mesh):
                vertices = trimesh.load(shape.filename, force="mesh").vertices * shape.scale
                zs.append(float(np.min(c[2] + vertices @ R[2])))
            elif isinstance(shape, Sphere):
                zs.append(c[2] - shape.radius)
            elif isinstance(shape, Box):
                zs.append(c[2] - 0.5 * float(np.abs(R[2]) @ shape.size))
            elif isinstance(shape, Cylinder):
                a = abs(R[2, 2])
                zs.append(c[2] - 0.5 * shape.length * a - shape.radius * np.sqrt(max(0.0, 1 - a * a)))
        if zs:
            out[body.name] = min(zs)
    return out


def test_g1_stands_on_the_floor_level(tmp_path):
    robot = load_robot(G1_URDF, floating_base=True)
    assert robot.placed_standing
    kin = robot.kinematics(robot.q_home)
    assert np.allclose(kin.rotation("pelvis"), np.eye(3), atol=1e-15)  # level
    low = lowest_point(robot, robot.q_home)
    assert low.z == pytest.approx(0.0, abs=1e-9) and "ankle_roll" in low.body
    assert 0.75 < robot.q_home[2] < 0.85  # the pelvis of a 1.3 m robot
    # PyBullet's kinematics and the raw mesh vertices agree: both feet on the floor, nothing below
    twin = Robot.from_urdf(pybullet_ready(tmp_path), floating_base=True)
    model = PyBulletModel(twin, fixed_base=False)
    try:
        model.set_q(robot.q_home, base_R=np.eye(3), base_p=robot.q_home[:3])
        lowest = lowest_in_pybullet(model, twin)
    finally:
        model.close()
    assert min(lowest.values()) == pytest.approx(0.0, abs=1e-9)
    for foot in ("left_ankle_roll_link", "right_ankle_roll_link"):
        assert lowest[foot] == pytest.approx(0.0, abs=1e-9), foot
    assert pb.isConnected(model.client) == 0


def test_the_shipped_humanoid_pose_comes_from_placement():
    desc = robots.get("humanoid")
    robot = load_robot("humanoid")
    assert robot.placed_standing
    assert robot.q_home[:3].tolist() == list(desc.base_pose.xyz) and robot.q_home[3:6].tolist() == [0.0] * 3
    assert lowest_point(robot, robot.q_home).z == pytest.approx(0.0, abs=1e-12)
    kin = robot.kinematics(robot.q_home)
    for sole in ("l_sole", "r_sole"):  # the lowest geometry is the foot boxes: the soles lie on the floor
        assert kin.position(sole)[2] == pytest.approx(0.0, abs=1e-12)
    assert desc.base_pose.xyz[2] == pytest.approx(0.711752331008664, abs=1e-9)  # the value tests rely on
    welded = load_robot("humanoid", floating_base=False)  # a fixed humanoid is welded at the standing pose
    assert welded.kinematics(welded.q_home).position("l_sole")[2] == pytest.approx(0.0, abs=1e-12)


def scenario(tmp_path, robot_table: str):
    path = tmp_path / "s.toml"
    path.write_text(f'{robot_table}\n[[tasks]]\nname = "com"\ntype = "com"\n')
    return scenario_mod.build_robot(scenario_mod.load(path))


def test_scenario_initial_values_are_placed_standing(tmp_path):
    robot, q0 = scenario(
        tmp_path,
        '[robot]\nname = "humanoid"\n[robot.initial]\n'
        + "".join(f"{s}_hip_pitch = -0.5\n{s}_knee = 1.0\n{s}_ankle_pitch = -0.5\n" for s in "lr"),
    )
    assert q0[2] < robot.q_home[2] - 0.02  # deeper knees, lower pelvis
    assert lowest_point(robot, q0).z == pytest.approx(0.0, abs=1e-12)
    robot, q0 = scenario(
        tmp_path,
        f'[robot]\nurdf = "{G1_URDF}"\nfloating_base = true\n'
        "[robot.initial]\nleft_knee_joint = 0.6\nleft_hip_pitch_joint = -0.3\n",
    )
    assert lowest_point(robot, q0).z == pytest.approx(0.0, abs=1e-12)
    assert q0[3:6].tolist() == [0.0, 0.0, 0.0]


def test_scenario_base_pose_wins(tmp_path):
    robot, q0 = scenario(
        tmp_path, '[robot]\nname = "humanoid"\nbase_pose = [0, 0, 1.5, 0, 0, 0.3]\n[robot.initial]\nl_knee = 1.0\n'
    )
    assert q0[:3].tolist() == [0.0, 0.0, 1.5] and q0[5] == pytest.approx(0.3)
    robot, q0 = scenario(tmp_path, '[robot]\nname = "humanoid"\n[robot.initial]\nbase_z = 1.2\nl_knee = 1.0\n')
    assert q0[2] == 1.2  # a base dof given among the initial values is kept
    with pytest.raises(scenario_mod.ScenarioError, match=r"\[robot\] key 'base_pose': must have 6 elements"):
        scenario(tmp_path, '[robot]\nname = "humanoid"\nbase_pose = [0, 0, 1]\n')
    with pytest.raises(
        scenario_mod.ScenarioError,
        match=r"\[robot\] key 'bse_pose': unknown key; did you mean "
        r"'base_pose'",
    ):
        scenario(tmp_path, '[robot]\nname = "humanod"\nbse_pose = [0, 0, 1]\n')  # the unknown key comes first


def test_a_shipped_robot_with_another_home_stands_at_it():
    default = load_robot("humanoid")
    crouched = load_robot("humanoid", home={"l_knee": 1.0, "r_knee": 1.0})
    assert crouched.q_home[crouched.joint_index("l_knee")] == 1.0
    assert crouched.q_home[crouched.joint_index("l_hip_pitch")] == default.q_home[default.joint_index("l_hip_pitch")]
    assert crouched.q_home[2] < default.q_home[2] - 0.02
    assert lowest_point(crouched, crouched.q_home).z == pytest.approx(0.0, abs=1e-12)


# -- standing on flat soles -------------------------------------------------------------------
ANKLES = ("left_ankle_pitch_joint", "right_ankle_pitch_joint")


def _sole_bottom_span(robot, q, foot):
    """Height difference [m] between the foot spheres' bottoms (0 on a flat sole)."""
    from actionframes.model.contact_geometry import floor_candidates

    kin = robot.kinematics(q)
    b = robot.body(foot)
    z = [floor_candidates(c, kin.rotation(b.index), kin.position(b.index))[0, 2] for c in b.collisions]
    return max(z) - min(z)


def test_a_home_pose_that_pitches_both_soles_stands_on_flat_soles():
    """The G1's home with both ankles pitched 0.063 rad (as a real robot's SRDF pose does):
    the base is pitched back so that the four spheres under each foot touch the floor; a
    level base would leave it on its toes (10 mm higher at the heels)."""
    from actionframes.model.placement import sole_tilts, support_bodies

    home = dict.fromkeys(ANKLES, 0.063)
    robot = load_robot(G1_URDF, floating_base=True, home=home)
    q = robot.q_home
    assert q[4] == pytest.approx(-0.063, abs=1e-12) and q[3] == 0.0 and q[5] == 0.0
    feet = ["left_ankle_roll_link", "right_ankle_roll_link"]
    assert [t.body for t in sole_tilts(robot, q)] == feet
    assert max(t.tilt for t in sole_tilts(robot, q)) < 1e-12
    for foot in feet:
        assert _sole_bottom_span(robot, q, foot) < 1e-12
    assert support_bodies(robot, q) == feet and lowest_point(robot, q).z == pytest.approx(0.0, abs=1e-15)
    level = q.copy()
    level[4] = 0.0
    assert _sole_bottom_span(robot, standing_configuration(robot, level, level=False), feet[0]) > 0.008


def test_soles_tilted_unlike_each_other_share_the_residual_tilt():
    from actionframes.model.placement import sole_tilts
    from actionframes.scenario.setup_checks import tilted_soles

    robot = load_robot(G1_URDF, floating_base=True, home={ANKLES[0]: 0.063})
    assert robot.q_home[4] == pytest.approx(-0.0315, abs=1e-12)
    assert [round(t.tilt, 12) for t in sole_tilts(robot, robot.q_home)] == [0.0315, 0.0315]
    message = tilted_soles(robot, robot.q_home)
    assert "left_ankle_roll_link 0.032 rad" in message and "right_ankle_roll_link 0.032 rad" in message
    assert tilted_soles(load_robot(G1_URDF, floating_base=True), load_robot(G1_URDF, floating_base=True).q_home) is None


def test_point_feet_are_not_levelled():
    """A quadruped's ball feet (meshes) have no sole: the base stays level."""
    from actionframes.model.placement import is_point_foot, sole_tilts, support_bodies

    robot = load_robot(PACKAGE / "robots" / "solo_description" / "robots" / "solo12.urdf", floating_base=True)
    feet = support_bodies(robot, robot.q_home)
    assert feet == ["FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"] and all(is_point_foot(robot, f) for f in feet)
    assert sole_tilts(robot, robot.q_home) == () and np.array_equal(robot.q_home[3:6], [0.0, 0.0, 0.0])
    g1 = load_robot(G1_URDF, floating_base=True)
    assert not is_point_foot(g1, "left_ankle_roll_link")  # four small spheres span the sole


def test_the_ankles_the_user_allows_make_the_soles_flat():
    """A bent left knee tilts the left sole by the knee angle; with the ankles allowed, the
    ankle pitch takes it back (−0.3 rad) and the robot stands on both flat soles, no warning."""
    import warnings

    from actionframes.model.placement import level_soles, sole_tilts
    from actionframes.scenario.setup_checks import SetupWarning

    ankles = ["left_ankle_pitch_joint", "left_ankle_roll_joint", "right_ankle_pitch_joint", "right_ankle_roll_joint"]
    text = (
        f'[robot]\nurdf = "{G1_URDF}"\nfloating_base = true\nankles = {ankles!r}\n'.replace("'", '"')
        + '[robot.initial]\nleft_knee_joint = 0.3\n[[tasks]]\ntype = "com"\n'
    )
    robot, q0 = scenario_mod.build_robot(scenario_mod.parse(text, path="g1.toml"))
    assert max(t.tilt for t in sole_tilts(robot, q0)) < 1e-9
    ankle = q0[robot.joint_index("left_ankle_pitch_joint")] - robot.q_home[robot.joint_index("left_ankle_pitch_joint")]
    assert ankle == pytest.approx(-0.3, abs=1e-9) and lowest_point(robot, q0).z == pytest.approx(0.0, abs=1e-15)
    with warnings.catch_warnings():
        warnings.simplefilter("error", SetupWarning)
        scenario_mod.build(scenario_mod.parse(text, path="g1.toml"))
    without = scenario_mod.parse(text.replace("ankles = ", "# "), path="g1.toml")
    with pytest.warns(SetupWarning, match="left_ankle_roll_link 0.300 rad"):
        scenario_mod.build(without)
    with pytest.raises(scenario_mod.ScenarioError, match=r"\[robot\] key 'ankles': unknown joint 'left_ankle'"):
        scenario_mod.build_robot(
            scenario_mod.parse(text.replace('"left_ankle_roll_joint"', '"left_ankle"'), path="g1.toml")
        )
    with pytest.raises(ParameterError, match="non-empty list"):
        level_soles(robot, q0, [])


def test_an_srdf_pose_keeps_its_heading_and_stands_on_flat_soles():
    """iCub's SRDF "half_sitting" (its root turned by π about z) pitches both soles by
    0.063 rad: the base keeps the SRDF's heading and is pitched so that the soles are flat,
    but for the 1.8 mrad by which the pose rolls them apart."""
    from real_robots import ROBOTS

    from actionframes.model.placement import sole_tilts

    urdf = ROBOTS / "icub_description" / "robots" / "icub.urdf"
    srdf = ROBOTS / "icub_description" / "srdf" / "icub.srdf"
    raw = load_robot(urdf, floating_base=True, srdf=srdf, home="half_sitting", base_pose=(0, 0, 1, 0, 0, np.pi))
    assert [round(t.tilt, 4) for t in sole_tilts(raw, raw.q_home)] == [0.0634, 0.0634]  # as the SRDF puts it
    robot = load_robot(urdf, floating_base=True, srdf=srdf, home="half_sitting")
    left, right = sole_tilts(robot, robot.q_home)
    mean = left.up + right.up
    assert np.hypot(mean[0], mean[1]) < 1e-12  # their mean up is vertical; what is left is their 1.8 mrad
    assert left.tilt == pytest.approx(right.tilt, abs=1e-12) and left.tilt < 0.001  # shared (rolled apart)
    assert np.arccos(left.up @ right.up) == pytest.approx(2 * left.tilt, abs=1e-9)
    assert abs(robot.q_home[4]) == pytest.approx(0.0634, abs=1e-4) and abs(abs(robot.q_home[5]) - np.pi) < 1e-3


def test_the_body_frame_floor_candidates_are_the_world_ones_for_every_shape_that_has_them():
    """What the balance check computes once per foot (points fixed in the foot, lowered by
    the round shapes' radii) gives, in any pose, the points :func:`floor_candidates` gives;
    a cylinder, whose lowest rim point turns with the body, has no such form."""
    from actionframes.model.contact_geometry import body_floor_candidates, floor_candidates
    from actionframes.model.geometry import Capsule, Collision, ConvexMesh

    rng = np.random.default_rng(3)
    local = dict(R=rpy_to_matrix(rng.uniform(-np.pi, np.pi, 3)), p=rng.normal(scale=0.05, size=3))
    shapes = [
        Box((0.1, 0.06, 0.02)),
        Sphere(0.01),
        Capsule(0.02, 0.1),
        ConvexMesh(trimesh.creation.icosphere(subdivisions=1, radius=0.03).vertices),
    ]
    for shape in shapes:
        col = Collision(shape, **local)
        points, depths = body_floor_candidates(col)
        for _ in range(5):
            R, p = rpy_to_matrix(rng.uniform(-np.pi, np.pi, 3)), rng.normal(size=3)
            world = points @ R.T + p
            world[:, 2] -= depths
            np.testing.assert_allclose(world, floor_candidates(col, R, p), rtol=0, atol=1e-14)
    assert body_floor_candidates(Collision(Cylinder(0.03, 0.1), **local)) is None
